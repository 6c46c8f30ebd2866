"""What a backward curriculum names is checked before anything runs: its task and its stages
(file:line, did you mean), by validate and by train-task, which then writes nothing (no
simulator)."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

from skillchain.curricula.spec import BackwardSpec, check_backward_references, load_curriculum_spec
from skillchain.errors import SpecError
from skillchain.graph.spec import load_task_spec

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
def test_a_bad_reference_names_its_line(
    tmp_path: Path, old: str, new: str, needle: str, message: str
) -> None:
    assert old in STOOL
    spec = tmp_path / "bw.yaml"
    spec.write_text(STOOL.replace(old, new, 1))
    cur = load_curriculum_spec(spec)
    assert isinstance(cur, BackwardSpec)
    with pytest.raises(SpecError) as exc:
        check_backward_references(cur, spec)
    assert str(exc.value).startswith(f"{spec}:{line_of(spec, needle)}:") and message in str(exc.value)


def test_validate_and_train_task_refuse_it_before_anything_is_written(tmp_path: Path) -> None:
    spec = tmp_path / "bw.yaml"
    spec.write_text(STOOL.replace("task: stool", "task: stol", 1))
    where = f"{spec}:{line_of(spec, 'task: stol')}:"
    res = _cli("validate", str(spec), cwd=tmp_path)
    assert res.returncode == 2 and where in res.stderr, res.stderr
    run = tmp_path / "run"
    args = ("train-task", str(ROOT / "tasks" / "stool.yaml"), "--curriculum", str(spec), "--timesteps", "64")
    res = _cli(*args, "--run-dir", str(run), cwd=tmp_path)
    assert res.returncode == 2 and len(res.stderr.strip().splitlines()) == 1, res.stderr
    assert "is for task 'stol', not 'stool'" in res.stderr and where in res.stderr
    assert not run.exists()  # no run folder, no config.json left behind


def test_train_task_refuses_a_curriculum_of_another_task(tmp_path: Path) -> None:
    task = load_task_spec(ROOT / "tasks" / "kitchen.yaml")
    cur = load_curriculum_spec(ROOT / "curricula" / "backward_stool.yaml")
    assert isinstance(cur, BackwardSpec)
    with pytest.raises(SpecError, match="is for task 'stool', not 'kitchen'"):
        check_backward_references(cur, ROOT / "curricula" / "backward_stool.yaml", task)
