"""Reports: the one classification of attempts, captions drawn on frames, curves written as
PNG, console tables (no simulator)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from skillchain.metrics import Outcome, SkillEvalResult
from skillchain.report import Curve, caption, outcome_colour, plot_curves, plot_task_run, skill_table


@pytest.mark.parametrize(
    ("done", "skill_ok", "skill_failed", "expected"),
    [
        (True, True, False, Outcome.SUCCESS),
        (True, False, False, Outcome.SUCCESS),  # the subtask's predicate decides
        (False, True, False, Outcome.UNMET),
        (False, False, True, Outcome.FAILURE),
        (False, False, False, Outcome.TIMEOUT),
    ],
)
def test_an_attempt_is_classified_once(
    done: bool, skill_ok: bool, skill_failed: bool, expected: Outcome
) -> None:
    assert Outcome.of_run(done, skill_ok, skill_failed) is expected
    assert expected == expected.value  # JSON and info dicts see the plain string


def test_a_caption_darkens_a_band_and_writes_in_it() -> None:
    frame = np.full((480, 640, 3), 200, dtype=np.uint8)
    out = caption(frame, ["kitchen: subtask 1/7", "open_drawer"], outcome_colour("success"))
    assert out.shape == frame.shape and out.dtype == np.uint8
    band, below = out[:60], out[200:]
    assert band.mean() < 150 and (band == outcome_colour("success")).all(axis=2).any()  # text in green
    np.testing.assert_array_equal(below, frame[200:])  # the rest of the picture is untouched
    assert outcome_colour("timeout") != outcome_colour("success")


def test_curves_and_a_task_run_are_written(tmp_path: Path) -> None:
    plot_curves([Curve("a", [0, 1], [0.0, 1.0])], tmp_path / "c.png", title="t", xlabel="x", ylabel="y")
    rows = [
        {"low_level_steps": 0, "full_success": 0.0, "mean_completed": 1.0, "subtasks": {"a": 1.0, "b": 0.0}},
        {"low_level_steps": 50, "full_success": 0.5, "mean_completed": 1.5, "subtasks": {"a": 1.0, "b": 0.5}},
    ]
    plot_task_run(rows, tmp_path / "run.png", "stool")
    for name in ("c.png", "run.png"):
        assert (tmp_path / name).read_bytes()[:4] == b"\x89PNG"


def test_skill_table_shows_predecessor_failures_only_when_there_are_some() -> None:
    res = SkillEvalResult("reach", "oracle", 10, 9, 0.9, (0.6, 0.98), 12.0, -3.0, 0)
    assert len(skill_table(res).columns) == 6
    res.predecessor_failures = 2
    assert skill_table(res).columns[-1].header == "predecessor failures"


def test_an_unstable_run_is_its_own_outcome() -> None:
    assert Outcome.of_run(True, True, False, unstable=True) is Outcome.SIM_UNSTABLE
