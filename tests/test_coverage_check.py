"""Coverage at validation: a bolted object turned past what its skill's policy trained on, or
of a type it never trained on, is named (no MuJoCo)."""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest

from skillchain.cli.task_commands import uncovered_warnings
from skillchain.graph.coverage_check import OutsideArea, Uncovered, uncovered, words
from skillchain.graph.spec import load_task_spec
from skillchain.skills.describe import describe_skill
from skillchain.specio import read_yaml

from .conftest import ROOT

TASKS = ROOT / "tasks"


def _copy_with(tmp_path: Path, task: str, old: str, new: str) -> Path:
    """``tasks/<task>`` with line text ``old`` (which must be there) replaced by ``new``."""
    text = (TASKS / task).read_text()
    assert old in text
    path = tmp_path / f"changed_{task}"
    path.write_text(text.replace(old, new))
    return path


def _warnings(path: Path) -> list[str]:
    """What validate and evaluate print for the task at ``path``."""
    return uncovered_warnings(path, load_task_spec(path), read_yaml(path)[1])


DRAWER = "placement: {x: [0.08, 0.12], y: [-0.12, -0.08], yaw: [-0.1, 0.1]}"
TURNED_DRAWER = "placement: {x: [0.06, 0.1], y: [-0.16, -0.12], yaw: [0.35, 0.45]}"


@pytest.mark.parametrize("task", sorted(p.name for p in TASKS.glob("*.yaml")))
def test_the_shipped_tasks_ask_their_policies_only_for_what_they_trained_on(task: str) -> None:
    assert uncovered(load_task_spec(TASKS / task)) == []


def test_a_drawer_cabinet_turned_past_the_trained_range_is_named_for_each_skill_on_it(tmp_path: Path) -> None:
    path = _copy_with(tmp_path, "drawer_stash.yaml", DRAWER, TURNED_DRAWER)
    found = uncovered(load_task_spec(path))
    assert [(u.subtask, u.skill, u.obj) for u in found] == [
        ("open_drawer", "open", "cabinet"),
        ("close_drawer", "close", "cabinet"),
    ]
    assert found[0].asked == (0.35, 0.45) and found[0].trained == ((-0.25, 0.25),)
    assert found[0].loc == ("scene", "objects", 0, "placement")
    said = words(found[0])
    assert "within [-0.25, +0.25] rad; 'cabinet' turns [+0.35, +0.45] rad" in said
    assert "skills/open.yaml: placement.yaw" in said
    # Within the trained range (and its slack), nothing is said.
    inside = _copy_with(
        tmp_path,
        "drawer_stash.yaml",
        DRAWER,
        "placement: {x: [0.08, 0.12], y: [-0.12, -0.08], yaw: [-0.28, 0.28]}",
    )
    assert uncovered(load_task_spec(inside)) == []


def test_a_type_its_skill_never_trained_on_is_named(tmp_path: Path) -> None:
    # A skills folder whose open_hinge trained on doors only (its faucet variant taken out).
    skills = tmp_path / "skills"
    shutil.copytree(ROOT / "skills", skills, ignore=shutil.ignore_patterns("library", "banks"))
    spec = (skills / "open_hinge.yaml").read_text()
    start, end = spec.index("        # The faucet further back"), spec.index("train:")
    (skills / "open_hinge.yaml").write_text(spec[:start] + spec[end:])
    found = [
        u
        for u in uncovered(load_task_spec(TASKS / "kitchen_faucet.yaml"), skills)
        if isinstance(u, Uncovered) and u.obj == "faucet"
    ]
    assert [(u.subtask, u.trained, u.trained_types) for u in found] == [
        ("open_faucet", (), ("hinged_cabinet",))
    ]
    assert "trained on hinged_cabinet in this role, not on 'faucet''s type" in words(found[0])


def test_validate_and_evaluate_say_it_at_the_objects_placement_line(tmp_path: Path) -> None:
    path = _copy_with(tmp_path, "drawer_stash.yaml", DRAWER, TURNED_DRAWER)
    line = next(i for i, ln in enumerate(path.read_text().splitlines(), 1) if "yaw: [0.35, 0.45]" in ln)
    said = _warnings(path)
    assert len(said) == 2
    assert all(s.startswith(f"{path}:{line}:7: warning: subtask '") for s in said)
    assert _warnings(TASKS / "drawer_stash.yaml") == []


def test_a_bowl_to_pour_into_outside_pours_area_is_named(tmp_path: Path) -> None:
    path = _copy_with(
        tmp_path,
        "kitchen.yaml",
        "placement: {x: [-0.22, -0.16], y: [0.11, 0.18]}",
        "placement: {x: [-0.24, -0.16], y: [-0.05, 0.02]}",
    )
    (found,) = uncovered(load_task_spec(path))
    assert isinstance(found, OutsideArea)
    assert (found.subtask, found.skill, found.role, found.obj) == ("pour_beads", "pour", "into", "bowl")
    assert found.trained == (((-0.25, -0.15), (0.05, 0.2)),)
    said = words(found)
    assert "x [-0.25, -0.15], y [+0.05, +0.20] m" in said and "'bowl' stands at x [-0.24, -0.16]" in said
    # Skills show says where too.
    (into,) = [r for r in describe_skill("pour")["roles"] if r["role"] == "into"]
    assert into["area"] == [{"x": [-0.25, -0.15], "y": [0.05, 0.2]}]
