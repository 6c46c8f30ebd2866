"""The write-up's kitchen (tasks/kitchen_faucet.yaml): the oracle chain fills the cup from the
faucet and carries it, full, to the table; the goal variant loads with the same scene."""

from __future__ import annotations

import pytest

from skillchain.graph.spec import load_task_spec
from skillchain.tasks.executor import ChainExecutor, task_actors
from skillchain.tasks.high_level import HighLevelEnv

from .conftest import ROOT


def test_the_goal_variant_is_the_same_scene_with_no_order() -> None:
    ordered = load_task_spec(ROOT / "tasks" / "kitchen_faucet.yaml")
    goal = load_task_spec(ROOT / "tasks" / "kitchen_faucet_goal.yaml")
    assert goal.scene == ordered.scene
    assert {s.id for s in goal.subtasks} == {s.id for s in ordered.subtasks}
    assert goal.subtasks[0].id == "open_faucet"  # file order gives nothing away: it is the trap
    assert all(not s.after for s in goal.subtasks) and goal.goal is not None
    assert task_actors(goal, "mixed")[1]["fill"] == "scripted"


@pytest.mark.mujoco
def test_the_oracle_chain_fills_the_cup_and_carries_it_to_the_table() -> None:
    spec = load_task_spec(ROOT / "tasks" / "kitchen_faucet.yaml")
    ex = ChainExecutor(spec, task_actors(spec, "oracle")[0])
    try:
        for seed in (1, 2):
            ep = ex.run(seed=seed)
            assert ep.completed == len(spec.subtasks), (seed, [a for a in ep.attempts if not a.success])
            state = ex.scene.state
            assert state.fill("cup") >= 0.7 and state.joints["faucet/valve"] <= 0.1
    finally:
        ex.close()


@pytest.mark.mujoco
@pytest.mark.parametrize("end_when_impossible", [True, False])
def test_opening_the_faucet_first_spoils_the_goal_and_ends_the_episode(end_when_impossible: bool) -> None:
    spec = load_task_spec(ROOT / "tasks" / "kitchen_faucet_goal.yaml")
    env = HighLevelEnv(spec, actors="oracle", end_when_impossible=end_when_impossible)
    try:
        env.reset(seed=3)
        ids = env.subtask_ids
        _, _, terminated, _, info = env.step(ids.index("open_faucet"))
        assert info["outcome"] == "success" and not terminated  # the water is still falling
        _, _, terminated, truncated, info = env.step(ids.index("open_cabinet"))
        assert env.scene.state.lost("water") == spec.scene.particles[0].count  # all on the counter
        assert info["impossible"] == terminated == info["dead_end"] == end_when_impossible
        assert not truncated and not env.complete()
    finally:
        env.close()
