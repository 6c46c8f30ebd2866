"""The chain executor and `skillchain evaluate` on the shipped kitchen task (oracles)."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from skillchain.graph.spec import load_task_spec
from skillchain.tasks.executor import ChainExecutor, task_actors

from .conftest import ROOT


@pytest.mark.mujoco
def test_oracle_executor_follows_the_graph_and_retries() -> None:
    spec = load_task_spec(ROOT / "tasks" / "kitchen.yaml")
    ex = ChainExecutor(spec, task_actors(spec, "oracle")[0])
    try:
        ep = ex.run(seed=3)
    finally:
        ex.close()
    order = [s.id for s in spec.subtasks]
    tried = [a.subtask for a in ep.attempts]
    # Subtasks are tried in DAG order, each only after its predecessors succeeded.
    assert tried[0] == "open_drawer" and ep.attempts[0].success
    done_before: set[str] = set()
    for a in ep.attempts:
        assert set(spec.subtasks[order.index(a.subtask)].after) <= done_before
        if a.success:
            done_before.add(a.subtask)
    assert list(ep.done) == order and ep.completed == len(done_before)
    # A subtask is tried at most 1 + retries times.
    assert all(tried.count(s.id) <= 1 + s.retries for s in spec.subtasks)


@pytest.mark.mujoco
def test_evaluate_command_writes_per_subtask_json(tmp_path: Path) -> None:
    out = tmp_path / "kitchen.json"
    res = subprocess.run(
        [
            sys.executable,
            "-m",
            "skillchain",
            "evaluate",
            "tasks/kitchen.yaml",
            "--policy",
            "oracle",
            "--episodes",
            "1",
            "--json",
            str(out),
            "--plot",
            str(tmp_path / "k.png"),
            "--no-progress",
        ],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert res.returncode == 0, res.stderr[-2000:]
    assert "full task" in res.stdout and "success when reached" in res.stdout
    data = json.loads(out.read_text())
    assert data["episodes"] == 1 and set(data["subtask_success"]) >= {"open_drawer", "pour_beads"}
    rows = {r["id"]: r for r in data["subtasks"]}
    assert rows["open_drawer"]["reached"] == 1.0  # the first subtask is always reachable
    assert data["full_success_rate"] == data["chain_success"]
    assert (tmp_path / "k.png").stat().st_size > 0


def test_evaluate_rejects_an_unknown_policy() -> None:
    res = subprocess.run(
        [sys.executable, "-m", "skillchain", "evaluate", "tasks/kitchen.yaml", "--policy", "nope"],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert res.returncode == 2 and res.stderr.count("\n") <= 2 and "--policy" in res.stderr
