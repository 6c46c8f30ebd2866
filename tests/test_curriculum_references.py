"""What a backward curriculum names is checked before anything runs: its task and its stages
(file:line, did you mean), by validate and by train-task, which then writes nothing (no
simulator)."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

from .conftest import line_of

ROOT = Path(__file__).resolve().parents[1]
STOOL = (ROOT / "curricula" / "backward_stool.yaml").read_text()


def _cli(*args: str, cwd: Path) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "skillchain", *args], cwd=cwd, capture_output=True, text=True
    )


@pytest.mark.parametrize(
    ("old", "new", "needle", "message"),
    [
        ("task: stool", "task: stol", "task: stol", "unknown task 'stol'; did you mean 'stool'?"),
        (
            "  - carry_leg1\n",
            "  - cary_leg1\n",
            "cary_leg1",
            "unknown subtask 'cary_leg1'; did you mean 'carry_leg1'",
        ),
        (
            "  - reach_leg1\n  - carry_leg1\n",
            "  - carry_leg1\n  - reach_leg1\n",
            "  - reach_leg1",
            "stages must follow the task's order",
        ),
    ],
)
def test_validate_and_train_task_name_the_bad_reference(
    tmp_path: Path, old: str, new: str, needle: str, message: str
) -> None:
    assert old in STOOL
    spec = tmp_path / "bw.yaml"
    spec.write_text(STOOL.replace(old, new, 1))
    where = f"{spec}:{line_of(spec, needle)}:"
    res = _cli("validate", str(spec), cwd=tmp_path)
    assert res.returncode == 2 and where in res.stderr and message in res.stderr, res.stderr
    run = tmp_path / "run"
    args = ("train-task", str(ROOT / "tasks" / "stool.yaml"), "--curriculum", str(spec), "--timesteps", "64")
    res = _cli(*args, "--run-dir", str(run), cwd=tmp_path)
    assert res.returncode == 2 and where in res.stderr and len(res.stderr.strip().splitlines()) == 1, (
        res.stderr
    )
    assert not run.exists()  # no run folder, no config.json left behind


def test_train_task_refuses_a_curriculum_of_another_task(tmp_path: Path) -> None:
    args = (
        "train-task",
        str(ROOT / "tasks" / "kitchen.yaml"),
        "--curriculum",
        "curricula/backward_stool.yaml",
    )
    res = _cli(*args, "--timesteps", "64", "--run-dir", str(tmp_path / "run"), cwd=ROOT)
    assert res.returncode == 2 and "is for task 'stool', not 'kitchen'" in res.stderr
    assert not (tmp_path / "run").exists()
