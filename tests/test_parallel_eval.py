"""Evaluations on Ray workers equal the serial ones: a task chain (workers 1 vs 2) and a skill
evaluation run across a two-node cluster on this machine."""

from __future__ import annotations

import dataclasses
import functools
from collections.abc import Iterator

import pytest

from skillchain.graph.spec import load_task_spec
from skillchain.parallel import Parallel, placement
from skillchain.seeding import Stream, seeds
from skillchain.skills.env import SkillEnv
from skillchain.skills.evaluate import SkillWorker, run_episodes, skill_actor
from skillchain.skills.spec import load_skill_spec
from skillchain.tasks.evaluate import evaluate_task

from .conftest import ROOT

pytestmark = [pytest.mark.mujoco, pytest.mark.timeout(600)]


@pytest.fixture(autouse=True)
def _no_ray_address(monkeypatch: pytest.MonkeyPatch) -> Iterator[None]:
    monkeypatch.delenv("RAY_ADDRESS", raising=False)
    yield


def test_task_evaluation_on_two_workers_equals_serial() -> None:
    spec = load_task_spec(ROOT / "tasks" / "drawer_to_table.yaml")
    eps = seeds(Stream.HELD_OUT, 0, 4)
    serial = evaluate_task(spec, "oracle", eps, progress=False)
    parallel = evaluate_task(spec, "oracle", eps, progress=False, parallel=Parallel(2))
    assert parallel.per_episode == serial.per_episode  # every flag, attempt and step count
    assert dataclasses.asdict(parallel) == dataclasses.asdict(serial)


def test_skill_evaluation_across_two_nodes_equals_serial() -> None:
    from ray.cluster_utils import Cluster

    spec = load_skill_spec(ROOT / "skills" / "reach.yaml")
    eps = seeds(Stream.HELD_OUT, 0, 6)

    def evaluate(parallel: Parallel) -> dict[str, object]:
        env = SkillEnv(spec)
        actor, name = skill_actor(spec, "oracle", env)
        factory = functools.partial(SkillWorker.build, spec, "oracle", False)
        res = run_episodes(env, actor, eps, name=name, seed=0, parallel=parallel, factory=factory)
        env.close()
        return dataclasses.asdict(res)

    normal = {"worker_niceness": 0}  # workers at normal priority, as our embedded Ray's
    cluster = Cluster(initialize_head=True, head_node_args={"num_cpus": 1, "_system_config": normal})
    try:
        cluster.add_node(num_cpus=1)
        cluster.wait_for_nodes()
        across = Parallel(2, address=cluster.address)
        assert len({node for node, _ in placement(across)}) == 2  # one worker on each node
        assert evaluate(across) == evaluate(Parallel(1))
    finally:
        cluster.shutdown()
