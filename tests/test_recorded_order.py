"""A backward curriculum's play order read from recorded successes (goal-only tasks): the
shared order of the successful episodes, where it stops when they part ways, and the refusals."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from skillchain.curricula.backward_starts import BackwardStarts
from skillchain.curricula.recorded import recorded_order, shared_order, success_sequences
from skillchain.curricula.spec import BackwardSpec, check_backward_references
from skillchain.errors import CurriculumError, SpecError
from skillchain.graph.spec import TaskSpec, load_task_spec

ROOT = Path(__file__).resolve().parents[1]
FREE_PAD = load_task_spec(ROOT / "tasks" / "free_pad_goal.yaml")


def _episode(goal: bool, *attempts: tuple[str, bool], task: TaskSpec = FREE_PAD) -> dict[str, Any]:
    done = {s.id: False for s in task.subtasks}
    for sid, ok in attempts:
        done[sid] = done[sid] or ok
    return {
        "seed": 0,
        "done": done,
        "goal_met": goal,
        "attempts": [{"subtask": s, "success": ok, "outcome": "x", "steps": 1} for s, ok in attempts],
    }


A = ("reach_cube", "grasp_cube", "lift_cube", "carry_to_a", "place_on_a")
B = ("reach_cube", "grasp_cube", "lift_cube", "carry_to_b", "place_on_b")


def test_the_order_is_what_the_successes_share_and_stops_where_they_part() -> None:
    seqs = [list(A)] * 5 + [list(B)] * 5
    assert shared_order(seqs, 0.8) == ["reach_cube", "grasp_cube", "lift_cube"]  # then a choice
    assert shared_order([list(A)] * 9 + [list(B)], 0.8) == list(A)
    assert shared_order([list(A)] * 7 + [list(B)] * 3, 0.8) == ["reach_cube", "grasp_cube", "lift_cube"]
    with pytest.raises(CurriculumError, match="no successful episode"):
        shared_order([], 0.8)


def test_failures_and_redone_subtasks_are_read_as_the_episode_built_on_them() -> None:
    per_episode = [
        _episode(True, *((s, True) for s in A)),
        # place missed, so the chain ran again: each subtask counts where it was last done
        _episode(
            True,
            ("reach_cube", True),
            ("grasp_cube", True),
            ("carry_to_b", False),
            ("reach_cube", True),
            ("grasp_cube", True),
            ("lift_cube", True),
            ("carry_to_a", True),
            ("place_on_a", True),
        ),
        _episode(False, ("reach_cube", True), ("place_on_b", False)),  # not a success: ignored
    ]
    assert success_sequences(per_episode) == [list(A), list(A)]


def test_a_backward_curriculum_plays_the_recorded_order(tmp_path: Path) -> None:
    path = tmp_path / "eval.json"
    episodes = [_episode(True, *((s, True) for s in (A if k % 2 else B))) for k in range(10)]
    path.write_text(json.dumps({"per_episode": episodes}))
    spec = BackwardSpec.model_validate({"type": "backward", "task": "free_pad_goal", "order_from": str(path)})
    starts = BackwardStarts(spec, FREE_PAD, np.random.default_rng(0))
    assert starts.order == ("reach_cube", "grasp_cube", "lift_cube")
    assert starts.prefixes == [(), ("reach_cube",), ("reach_cube", "grasp_cube")]
    assert recorded_order(path, 0.5, [s.id for s in FREE_PAD.subtasks])[:4] in (list(A[:4]), list(B[:4]))
    other = tmp_path / "other.json"
    other.write_text(json.dumps({"per_episode": [{"done": {"x": True}, "attempts": []}]}))
    with pytest.raises(CurriculumError, match="not the task's"):
        recorded_order(other, 0.8, [s.id for s in FREE_PAD.subtasks])


def test_stages_at_objects_keep_the_last_run_whole_and_each_earlier_start(tmp_path: Path) -> None:
    table = load_task_spec(ROOT / "tasks" / "table_assembly_goal.yaml")
    skills = ("reach", "grasp", "lift", "carry", "insert")
    order = [f"{k}_leg{leg}" for leg in (1, 3, 0, 2) for k in skills]
    path = tmp_path / "eval.json"
    episode = _episode(True, *((s, True) for s in order), task=table)
    path.write_text(json.dumps({"per_episode": [episode] * 3}))
    data = {"type": "backward", "task": "table_assembly_goal", "order_from": str(path)}
    every = BackwardStarts(BackwardSpec.model_validate(data), table, np.random.default_rng(0))
    assert every.stage_ids == tuple(order)
    spec = BackwardSpec.model_validate({**data, "stage_at": "object"})
    starts = BackwardStarts(spec, table, np.random.default_rng(0))
    assert starts.stage_ids == ("reach_leg1", "reach_leg3", "reach_leg0", *order[15:])
    assert starts.prefixes[1] == tuple(order[:5]) and starts.prefixes[-1] == tuple(order[:-1])
    with pytest.raises(ValueError, match="not both"):
        BackwardSpec.model_validate({**data, "stage_at": "object", "stages": ["reach_leg1"]})


def test_validate_names_the_order_from_line(tmp_path: Path) -> None:
    cur = tmp_path / "cur.yaml"
    cur.write_text(f"type: backward\ntask: free_pad_goal\norder_from: {tmp_path / 'missing.json'}\n")
    spec = BackwardSpec.model_validate(
        {"type": "backward", "task": "free_pad_goal", "order_from": str(tmp_path / "missing.json")}
    )
    with pytest.raises(SpecError) as err:
        check_backward_references(spec, cur)
    assert f"{cur}:3:" in str(err.value) and "not an evaluation JSON" in str(err.value)
