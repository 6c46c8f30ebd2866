"""Reachability at validation: the shipped map agrees with the arm's kinematics, and a task's
targets out of reach are refused (everywhere) or warned about (partly)."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from skillchain.errors import SpecError
from skillchain.graph.reach_check import FINGER_ROOM, crowding, reachability
from skillchain.graph.spec import load_task_spec
from skillchain.sim.reachability import ReachMap, compute_map

ROOT_TASKS = Path(__file__).resolve().parents[1] / "tasks"
TASK = """\
name: reachy
scene:
  objects:
    - {name: cube, type: box, size: [0.02, 0.02, 0.02], placement: {x: XS, y: YS}}
    - {name: pad, type: box, size: [0.05, 0.05, 0.005], placement: {x: [0.0, 0.0], y: [0.15, 0.15]}}
subtasks:
  - id: reach_cube
    skill: reach
    bind: {target: cube}
  - id: grasp_cube
    skill: grasp
    bind: {object: cube}
    after: [reach_cube]
"""


def _task(tmp_path: Path, xs: str, ys: str) -> Path:
    path = tmp_path / "task.yaml"
    path.write_text(TASK.replace("XS", xs).replace("YS", ys))
    return path


def test_a_target_in_reach_passes_and_one_out_of_reach_is_refused(tmp_path: Path) -> None:
    shares = {
        r.what: r.share
        for r in reachability(load_task_spec(_task(tmp_path, "[-0.2, 0.15]", "[-0.25, 0.25]")))
    }
    assert shares == {"'cube'": 1.0}
    path = _task(tmp_path, "[0.33, 0.38]", "[-0.05, 0.05]")  # beyond the arm's reach, on the table
    with pytest.raises(SpecError) as err:
        load_task_spec(path)
    msg = str(err.value)
    line = TASK.splitlines().index(next(ln for ln in TASK.splitlines() if "name: cube" in ln)) + 1
    assert msg.startswith(f"{path}:{line}:"), msg
    assert "'cube' is out of the arm's reach" in msg and "the hand reaches x in [" in msg


def test_a_range_partly_out_of_reach_is_a_warning_with_the_share(tmp_path: Path) -> None:
    path = _task(tmp_path, "[0.0, 0.36]", "[0.0, 0.0]")
    (r,) = reachability(load_task_spec(path))
    assert 0.0 < r.share < 1.0
    done = subprocess.run(
        [sys.executable, "-m", "skillchain", "validate", str(path)],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert done.returncode == 0, done.stderr
    assert f"warning: 'cube': {r.share:.0%} of its range is within reach" in done.stdout
    assert "ok (2 subtasks" in done.stdout


def test_sites_and_drawers_are_judged_through_their_hosts() -> None:
    root = Path(__file__).resolve().parents[1]
    found = {r.what: r.share for r in reachability(load_task_spec(root / "tasks" / "kitchen.yaml"))}
    assert found["the handle of 'cabinet'"] == 1.0 and found["'cup'"] == 1.0 and found["'bowl'"] == 1.0
    table = {r.what for r in reachability(load_task_spec(root / "tasks" / "table_assembly.yaml"))}
    assert {f"site 'top/socket{k}'" for k in range(4)} <= table


@pytest.mark.mujoco
def test_the_shipped_map_agrees_with_the_arms_inverse_kinematics() -> None:
    shipped = ReachMap.load()
    xs, ys, hs = np.array([-0.4, 0.0, 0.35]), np.array([0.0, 0.3]), np.array([0.05, 0.2])
    fresh = compute_map(xs, ys, hs, progress=False)
    assert fresh.reachable[:, 0, 1].all() and not fresh.reachable[:, :, 2].any()  # centre yes, far no
    for k, z in enumerate(fresh.zs):
        for j, y in enumerate(fresh.ys):
            for i, x in enumerate(fresh.xs):
                assert shipped.reaches(np.array([x, y, z])) == fresh.reachable[k, j, i], (x, y, z)


FAUCET_TASK = """\
name: turned
scene:
  controller: OSC_POSE
  objects:
    - name: faucet
      type: faucet
      size: [0.03, 0.03, 0.28]
      placement: {x: [0.0, 0.0], y: [0.3, 0.3], yaw: [YAW, YAW]}
subtasks:
  - id: open_faucet
    skill: open_hinge
    bind: {articulated: faucet}
"""


def test_a_turned_objects_handle_is_judged_where_the_turn_puts_it(tmp_path: Path) -> None:
    def handle(yaw: float) -> list[float]:
        path = tmp_path / f"faucet_{yaw}.yaml"
        path.write_text(FAUCET_TASK.replace("YAW", str(yaw)))
        # The lever's pin, as the scene builds it, at each sample (the arc from shut to open).
        return [r.share for r in reachability(load_task_spec(path)) if r.what == "the handle of 'faucet'"]

    # At the table's far side, turned a quarter: the lever comes round to the robot's side
    # of the column (the shipped oracle opens it there); unturned it would stand past the edge.
    assert handle(1.5708) == [1.0]
    (unturned,) = handle(0.0)
    assert unturned < 1.0


def test_a_fixed_object_where_the_fingers_close_is_a_warning(tmp_path: Path) -> None:
    shipped = ROOT_TASKS / "kitchen_faucet.yaml"
    assert crowding(load_task_spec(shipped)) == []
    # The cabinet turned by ~25° brings its side to the faucet's lever (the oracle missed the
    # lever on 2 of 12 such layouts, its finger on the cabinet).
    turned = tmp_path / "turned.yaml"
    text = shipped.read_text()
    old = "placement: {x: [0.11, 0.15], y: [0.18, 0.22], yaw: [-0.1, 0.1]}"
    assert old in text
    turned.write_text(text.replace(old, "placement: {x: [0.1, 0.12], y: [0.16, 0.2], yaw: [-0.5, -0.4]}"))
    (found,) = crowding(load_task_spec(turned))
    assert (found.what, found.other) == ("the handle of 'faucet'", "cabinet")
    assert 0.0 < found.share < 1.0 and found.closest < FINGER_ROOM
    done = subprocess.run(
        [sys.executable, "-m", "skillchain", "validate", str(turned)],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert done.returncode == 0, done.stderr  # a warning: most layouts leave the fingers room
    lines = turned.read_text().splitlines()
    faucet = next(i for i, ln in enumerate(lines) if "name: faucet" in ln)
    line = next(i for i in range(faucet, len(lines)) if "placement:" in lines[i]) + 1
    assert f"{turned}:{line}:7: warning: the handle of 'faucet': 'cabinet' stands within 3 cm" in done.stdout
