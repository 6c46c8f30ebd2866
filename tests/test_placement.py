"""Placement on the table: a crowded layout names what is in the way and how to fix it, and
``validate`` finds it in drawn layouts before a run fails on it; every shipped task validates."""

from __future__ import annotations

import io
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import yaml

from skillchain.cli import main
from skillchain.errors import CrowdedPlacementError
from skillchain.graph.spec import load_task_spec
from skillchain.sim.kinematic import KinematicScene
from skillchain.sim.placement import crowded_layouts, draw_table_placements
from skillchain.sim.spec import SceneSpec

from .conftest import ROOT

CUP_YAML = """\
    - name: cup
      type: cup
      size: [0.03, 0.045]
      placement: {x: [-0.12, -0.05], y: [0.1, 0.2]}
"""
# A pad that must stand at one spot (under a spout, say), which the cup's range reaches into.
PAD_YAML = """\
    - name: pad
      type: box
      size: [0.06, 0.06, 0.005]
      placement: {x: [0.022, 0.022], y: [0.15, 0.15]}
"""


def _scene(*objects: str) -> SceneSpec:
    return SceneSpec.model_validate(yaml.safe_load("objects:\n" + "".join(objects)))


def test_a_crowded_object_names_what_is_in_its_way_and_the_order_that_frees_it() -> None:
    scene = _scene(CUP_YAML, PAD_YAML)
    rng = np.random.default_rng(0)
    with pytest.raises(CrowdedPlacementError) as exc:
        for _ in range(50):
            draw_table_placements(scene.objects, rng)
    assert exc.value.object == "pad"
    message = str(exc.value)
    assert "'pad'" in message and "x [0.022, 0.022], y [0.15, 0.15]" in message
    assert "within 0.5 cm of 'cup'" in message
    assert "declare it before 'cup'" in message  # the cup was drawn first, this reset


def test_drawn_layouts_count_the_failures_and_the_suggested_order_has_none() -> None:
    failed = crowded_layouts(_scene(CUP_YAML, PAD_YAML).objects, 200, np.random.default_rng(0))
    assert set(failed) == {"pad"}
    n, why = failed["pad"]
    assert 0 < n < 200 and "'cup'" in why  # some cups stand clear of the pad's spot
    # Placed first, the pad is where it must be, and the cup draws round it.
    assert crowded_layouts(_scene(PAD_YAML, CUP_YAML).objects, 200, np.random.default_rng(0)) == {}


def _validate(monkeypatch: pytest.MonkeyPatch, path: Path) -> subprocess.CompletedProcess[str]:
    err, out = io.StringIO(), io.StringIO()
    monkeypatch.setattr(sys, "argv", ["skillchain", "validate", str(path)])
    monkeypatch.setattr(sys, "stderr", err)
    monkeypatch.setattr(sys, "stdout", out)
    with pytest.raises(SystemExit) as exc:
        main()
    code = exc.value.code if isinstance(exc.value.code, int) else 1
    return subprocess.CompletedProcess(["validate"], code, out.getvalue(), err.getvalue())


TASK = """\
name: crowded
scene:
  objects:
{objects}subtasks:
  - id: reach_cup
    skill: reach
    bind: {{target: cup}}
"""


def test_validate_finds_a_crowded_table_at_the_objects_placement_line(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    crowded = tmp_path / "crowded.yaml"
    crowded.write_text(TASK.format(objects=CUP_YAML + PAD_YAML))
    res = _validate(monkeypatch, crowded)
    assert res.returncode == 2
    line = crowded.read_text().splitlines().index(PAD_YAML.splitlines()[-1]) + 1
    assert f"{crowded}:{line}:" in res.stderr
    assert "of 200 drawn layouts fail: could not place object 'pad'" in res.stderr
    assert "declare it before 'cup'" in res.stderr
    # The fix it names works.
    reordered = tmp_path / "reordered.yaml"
    reordered.write_text(TASK.format(objects=PAD_YAML + CUP_YAML))
    assert _validate(monkeypatch, reordered).returncode == 0


@pytest.mark.parametrize("task", sorted(p.name for p in (ROOT / "tasks").glob("*.yaml")))
def test_every_shipped_task_validates(task: str, monkeypatch: pytest.MonkeyPatch) -> None:
    res = _validate(monkeypatch, ROOT / "tasks" / task)
    assert res.returncode == 0, res.stderr
    assert ": ok (" in res.stdout


def test_the_kinematic_stand_in_measures_how_full_a_cup_is() -> None:
    # The water waits in the faucet's column at a reset: the cup under the spout is empty.
    spec = load_task_spec(ROOT / "tasks" / "kitchen_faucet.yaml")
    state = KinematicScene(spec.scene).reset(np.random.default_rng(0), reseeded=True)
    assert state.fill("cup") == 0.0
    assert state.fill("cup", "water") == 0.0


def test_drawn_layouts_place_round_a_bolted_object_drawn_from_its_own_ranges() -> None:
    cabinet = """\
    - name: cabinet
      type: drawer_cabinet
      size: [0.12, 0.12, 0.07]
      placement: {x: [0.08, 0.12], y: [-0.12, -0.08], yaw: [-0.1, 0.1]}
"""
    on_it = CUP_YAML.replace("{x: [-0.12, -0.05], y: [0.1, 0.2]}", "{x: [0.09, 0.11], y: [-0.11, -0.09]}")
    failed = crowded_layouts(_scene(cabinet, on_it).objects, 50, np.random.default_rng(0))
    assert failed["cup"][0] == 50 and "within 0.5 cm of 'cabinet'" in failed["cup"][1]
    assert "declare it before" not in failed["cup"][1]  # a bolted object is always there first
    assert crowded_layouts(_scene(cabinet, CUP_YAML).objects, 50, np.random.default_rng(0)) == {}
