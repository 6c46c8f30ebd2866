"""Every spec model takes finite numbers only and ordered ranges (a ``Range`` field, or a
``*_low``/``*_high``, ``*_min``/``*_max`` pair), by default from the base model; the error
names the file, the line and the key (no simulator)."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

from skillchain.errors import SpecError
from skillchain.graph.spec import load_task_spec
from skillchain.skills.spec import load_skill_spec
from skillchain.specio import FrozenModel, Range

from .conftest import line_of

ROOT = Path(__file__).resolve().parents[1]
KITCHEN = (ROOT / "tasks" / "kitchen.yaml").read_text()


def _task(tmp_path: Path, old: str, new: str) -> Path:
    assert old in KITCHEN
    path = tmp_path / "kitchen.yaml"
    path.write_text(KITCHEN.replace(old, new, 1))
    return path


@pytest.mark.parametrize(
    ("old", "new", "needle", "message"),
    [
        ("size: [0.03, 0.045]", "size: [.nan, 0.045]", ".nan", "size.0: Input should be a finite number"),
        ("density: 450.0", "density: .inf", ".inf", "density: Input should be a finite number"),
        (
            "x: [0.08, 0.12]",
            "x: [0.12, 0.08]",
            "x: [0.12, 0.08]",
            "placement.x: low must be <= high, got [0.12, 0.08]",
        ),
    ],
)
def test_task_numbers(tmp_path: Path, old: str, new: str, needle: str, message: str) -> None:
    path = _task(tmp_path, old, new)
    with pytest.raises(SpecError) as exc:
        load_task_spec(path)
    line = str(exc.value)
    assert line.startswith(f"{path}:{line_of(path, needle)}:"), line
    assert message in line, line


def test_a_non_finite_learning_rate_is_refused(tmp_path: Path) -> None:
    path = tmp_path / "reach.yaml"
    path.write_text((ROOT / "skills" / "reach.yaml").read_text().replace("gamma: 0.95", "gamma: .nan", 1))
    with pytest.raises(SpecError, match=rf"{path}:{line_of(path, '.nan')}:\d+: train.sac.gamma: .*finite"):
        load_skill_spec(path)


class _Example(FrozenModel):
    span: Range | None = None
    size_low: tuple[float, float] = (0.0, 0.0)
    size_high: tuple[float, float] = (1.0, 1.0)
    k_min: int = 1
    k_max: int = 2


def test_the_base_model_orders_ranges_by_type_and_by_name() -> None:
    _Example(span=(0.0, 0.0), size_low=(0.5, 1.0), size_high=(0.5, 1.0), k_min=2, k_max=2)
    for bad in ({"span": (1.0, 0.0)}, {"size_low": (0.0, 2.0)}, {"k_min": 3}):
        with pytest.raises(ValueError, match="must be <="):
            _Example.model_validate(bad)
    with pytest.raises(ValueError, match="finite"):
        _Example.model_validate({"span": (0.0, float("inf"))})


def test_validate_prints_one_line_and_exits_2(tmp_path: Path) -> None:
    path = _task(tmp_path, "density: 450.0", "density: .nan")
    res = subprocess.run(
        [sys.executable, "-m", "skillchain", "validate", str(path)],
        cwd=tmp_path,
        capture_output=True,
        text=True,
    )
    assert res.returncode == 2 and "Traceback" not in res.stderr
    assert len(res.stderr.strip().splitlines()) == 1 and "finite number" in res.stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == [
        "kitchen.yaml"
    ]  # nothing written (no MUJOCO_LOG.TXT)
