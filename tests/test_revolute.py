"""Revolute articulations (a hinged cabinet, a faucet) and faucet water: the geometry and the
spec rules without MuJoCo, then the compiled assets, their joint limits, and the flow."""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import mujoco
import numpy as np
import pytest
from pydantic import ValidationError

from skillchain.errors import SpecError
from skillchain.graph.predicates import Filled, JointBelow
from skillchain.graph.spec import load_task_spec
from skillchain.sim.kinematic import KinematicScene
from skillchain.sim.revolute import (
    DOOR_RANGE,
    VALVE_RANGE,
    door_hinge,
    faucet_mjcf,
    hinged_cabinet_mjcf,
    site_offsets,
)
from skillchain.sim.spec import ObjectSpec, SceneSpec
from skillchain.sim.world_state import FILL_PACKING, WorldState
from skillchain.skills.fill import Fill, FillParams, under_a_spout

from .conftest import make_state

CABINET = {
    "name": "cabinet",
    "type": "hinged_cabinet",
    "size": [0.1, 0.12, 0.06],
    "placement": {"x": [0.1, 0.1], "y": [-0.15, -0.15]},
}
CUP_INSIDE = {
    "name": "cup",
    "type": "cup",
    "size": [0.03, 0.045],
    "placement": {"inside": "cabinet", "y": [0.04, 0.04]},
}
FAUCET = {
    "name": "faucet",
    "type": "faucet",
    "size": [0.03, 0.03, 0.25],
    "placement": {"x": [0.28, 0.28], "y": [0.15, 0.15]},
}
COUNTER = {
    "name": "counter",
    "type": "box",
    "size": [0.06, 0.06, 0.005],
    "placement": {"x": [0.102, 0.102], "y": [0.15, 0.15]},
}
MUG = {"name": "mug", "type": "cup", "size": [0.03, 0.045], "placement": {"on": "counter"}}
WATER = {"name": "water", "source": "faucet", "count": 12, "radius": 0.008, "rate": 10.0}


def _scene(**extra: object) -> SceneSpec:
    return SceneSpec.model_validate(
        {
            "sim_timestep": 0.005,
            "controller": "OSC_POSE",
            "objects": [CABINET, CUP_INSIDE, FAUCET, COUNTER, MUG],
            "particles": [WATER],
            **extra,
        }
    )


# -- without MuJoCo ------------------------------------------------------------------------------


def test_the_door_pin_moves_on_its_arc_towards_the_robot() -> None:
    hinge = door_hinge((0.1, 0.12, 0.06), 0.1)
    shut, open_ = hinge.pin_at(0.0), hinge.pin_at(1.2)
    assert np.allclose(shut, hinge.pin)
    # Same radius and height; opening swings the pin towards -x (the robot).
    assert math.hypot(*(open_ - hinge.axis)[:2]) == pytest.approx(hinge.radius)
    assert open_[2] == shut[2] and open_[0] < shut[0] - 0.1


def test_water_needs_a_faucet_and_a_rate_the_control_steps_can_give() -> None:
    with pytest.raises(ValidationError, match="must name a faucet"):
        SceneSpec.model_validate({"objects": [COUNTER, MUG], "particles": [{**WATER, "source": "mug"}]})
    with pytest.raises(ValidationError, match="at most one particle leaves the spout per control step"):
        _scene(particles=[{**WATER, "rate": 40.0}])
    with pytest.raises(ValidationError, match="one of the two"):
        SceneSpec.model_validate(
            {"objects": [COUNTER, MUG, FAUCET], "particles": [{**WATER, "inside": "mug"}]}
        )


def test_too_tall_for_the_door_is_an_error() -> None:
    with pytest.raises(ValidationError, match="jam the door"):
        SceneSpec.model_validate({"objects": [CABINET, {**CUP_INSIDE, "size": [0.03, 0.06]}]})


def test_filled_counts_particle_volume_against_the_containers() -> None:
    cup = ObjectSpec.model_validate(MUG)
    ball = 4.0 / 3.0 * math.pi * 0.008**3
    brim = FILL_PACKING * cup.inner_volume / ball  # balls that fill it to the brim
    inside = (0.0, 0.0, 0.8 + 0.02)
    n = math.ceil(0.8 * brim)
    base = make_state(
        objects={"mug": (0.0, 0.0, 0.8 + 0.045)},
        extents={"mug": (0.03, 0.03, 0.045)},
        particles={"water": np.array([inside] * n + [(0.3, 0.0, 0.81)] * 5)},
    )
    state = dataclasses.replace(base, volumes={"mug": cup.inner_volume}, particle_volumes={"water": ball})
    assert state.fill("mug") == pytest.approx(n * ball / (FILL_PACKING * cup.inner_volume))
    assert Filled(container="mug", fraction=0.8).evaluate(state)
    assert Filled(container="mug", fraction=0.8, group="water").evaluate(state)
    assert not Filled(container="mug", fraction=min(1.0, (n + 1) / brim)).evaluate(state)
    assert JointBelow(joint="faucet/valve", value=0.1).evaluate(
        dataclasses.replace(state, joints={"faucet/valve": 0.05})
    )


def test_fill_starts_only_under_a_spout() -> None:
    def state(cup_x: float) -> WorldState:
        return make_state(
            objects={"mug": (cup_x, 0.0, 0.845)},
            extents={"mug": (0.03, 0.03, 0.045)},
            sites={"faucet/spout": (0.0, 0.0, 1.3), "faucet/handle": (0.1, 0.0, 0.9)},
        )

    assert under_a_spout(state(0.02), "mug") and not under_a_spout(state(0.05), "mug")
    fill = Fill({"container": "mug"}, FillParams(), 60)
    assert fill.can_start(dataclasses.replace(state(0.02), volumes={"mug": 1e-4}))
    assert not fill.can_start(dataclasses.replace(state(0.05), volumes={"mug": 1e-4}))


TASK = """\
name: t
scene:
  sim_timestep: 0.005
  controller: OSC_POSE
  objects:
    - name: faucet
      type: faucet
      size: [0.03, 0.03, 0.25]
      placement: {x: [0.28, 0.28], y: [0.15, 0.15]}
    - {name: counter, type: box, size: [0.06, 0.06, 0.005], placement: {x: [0.102, 0.102], y: [0.15, 0.15]}}
    - {name: mug, type: cup, size: [0.03, 0.045], placement: {on: counter}}
  particles:
    - {name: water, source: faucet, count: 12, radius: 0.008}  # fills the mug to 32% of its brim
subtasks:
  - id: fill
    skill: reach
    bind: {target: mug}
    success: {type: filled, container: mug, fraction: 0.3}
  - id: shut
    skill: reach
    bind: {target: mug}
    success: {type: joint_below, joint: faucet/valve, value: 0.1}
"""


def _line(text: str, needle: str) -> int:
    return next(i for i, ln in enumerate(text.splitlines(), 1) if needle in ln)


def _error(tmp_path: Path, text: str) -> str:
    path = tmp_path / "t.yaml"
    path.write_text(text)
    with pytest.raises(SpecError) as exc:
        load_task_spec(path)
    return str(exc.value)


def test_a_task_reads_the_faucet_and_its_water(tmp_path: Path) -> None:
    path = tmp_path / "t.yaml"
    path.write_text(TASK)
    spec = load_task_spec(path)
    assert isinstance(spec.subtask("fill").success, Filled)


def test_filled_on_what_is_no_container_is_a_spec_error(tmp_path: Path) -> None:
    text = TASK.replace("container: mug", "container: counter")
    msg = _error(tmp_path, text)
    assert msg.startswith(f"{tmp_path / 't.yaml'}:{_line(text, 'container: counter')}:")
    assert "'counter' is a box, not a container that particles fill: name a cup or bowl" in msg


def test_a_misspelt_revolute_joint_suggests_the_right_one(tmp_path: Path) -> None:
    text = TASK.replace("joint: faucet/valve", "joint: faucet/valv")
    msg = _error(tmp_path, text)
    assert msg.startswith(f"{tmp_path / 't.yaml'}:{_line(text, 'faucet/valv')}:")
    assert "unknown joint 'faucet/valv'; did you mean 'faucet/valve'?" in msg


def test_the_kinematic_stand_in_has_the_sites_and_its_water_never_flows() -> None:
    scene = KinematicScene(_scene())
    state = scene.reset(np.random.default_rng(0))
    assert np.allclose(state.particles["water"], state.objects["faucet"].pos)  # in the column
    assert state.joints["cabinet/door"] == 0.0 and state.joints["faucet/valve"] == 0.0
    assert {"cabinet/handle", "cabinet/hinge", "cabinet/floor", "faucet/spout"} <= set(state.sites)


# -- with MuJoCo ---------------------------------------------------------------------------------


@pytest.mark.mujoco
def test_the_assets_compile_alone_with_their_joint_limits() -> None:
    door = mujoco.MjModel.from_xml_string(hinged_cabinet_mjcf((0.1, 0.12, 0.06), (0.5, 0.4, 0.3, 1.0), 0.1))
    lever = mujoco.MjModel.from_xml_string(faucet_mjcf((0.03, 0.03, 0.25), (0.7, 0.7, 0.75, 1.0), 0.16))
    for model, name, top in ((door, "door", DOOR_RANGE), (lever, "valve", VALVE_RANGE)):
        j = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, name)
        assert model.jnt_type[j] == mujoco.mjtJoint.mjJNT_HINGE and model.jnt_limited[j]
        assert tuple(model.jnt_range[j]) == pytest.approx((0.0, top))


@pytest.fixture(scope="module")
def scene():  # type: ignore[no-untyped-def]
    from skillchain.sim.scene import Scene

    built = Scene(_scene())
    yield built
    built.close()


def _drive(scene, joint: str, angle: float, steps: int) -> list:  # type: ignore[no-untyped-def]
    """Holds ``joint`` at ``angle`` (set each step, at rest) for ``steps`` control steps."""
    adr = scene.env.sim.model.get_joint_qpos_addr(joint)
    dof = scene.env.sim.model.get_joint_qvel_addr(joint)
    data = scene.env.sim.data._data
    states = []
    for _ in range(steps):
        data.qpos[adr], data.qvel[dof] = angle, 0.0
        states.append(scene.step(np.zeros(4)))
    return states


@pytest.mark.mujoco
def test_the_scene_reads_its_sites_where_the_geometry_says(scene) -> None:  # type: ignore[no-untyped-def]
    state = scene.reset(np.random.default_rng(0))
    for obj in ("cabinet", "faucet"):
        spec = next(o for o in scene.objects if o.name == obj)
        centre = state.objects[obj].pos
        for site, offset in site_offsets(spec).items():
            assert state.sites[f"{obj}/{site}"] == pytest.approx(centre + offset, abs=1e-6), site
    assert state.joints["cabinet/door"] == pytest.approx(0.0) and state.joints[
        "faucet/valve"
    ] == pytest.approx(0.0)
    # The cup stands on the cabinet's floor, under its front opening.
    assert state.objects["cup"].pos[2] == pytest.approx(state.sites["cabinet/floor"][2] + 0.045, abs=0.003)


@pytest.mark.mujoco
def test_the_door_hides_the_cup_from_above_until_it_is_open(scene) -> None:  # type: ignore[no-untyped-def]
    """A ray straight down onto the cup's rim hits the door's flap while the door is shut and
    the cup once the door is open 1.2 rad."""
    scene.reset(np.random.default_rng(0))
    model, data = scene.env.sim.model._model, scene.env.sim.data._data
    cup_body = scene.env.sim.model.body_name2id(scene.body_name("cup"))

    def hit() -> int:
        rim = scene.state.objects["cup"].pos + np.array([0.0, 0.025, 0.0])
        geom = np.zeros(1, dtype=np.int32)
        mujoco.mj_ray(
            model, data, rim + np.array([0.0, 0.0, 0.5]), np.array([0.0, 0.0, -1.0]), None, 1, -1, geom
        )
        return int(model.geom_bodyid[geom[0]])

    assert hit() != cup_body
    _drive(scene, "cabinet_door", 1.2, 5)
    assert hit() == cup_body


@pytest.mark.mujoco
def test_joints_stop_at_their_limits_and_stay_where_left(scene) -> None:  # type: ignore[no-untyped-def]
    scene.reset(np.random.default_rng(0))
    _drive(scene, "faucet_valve", 0.9, 1)
    for _ in range(20):
        state = scene.step(np.zeros(4))
    assert state.joints["faucet/valve"] == pytest.approx(0.9, abs=0.01)  # friction holds it
    data = scene.env.sim.data._data
    dof = scene.env.sim.model.get_joint_qvel_addr("cabinet_door")
    data.qvel[dof] = 30.0  # flung open
    for _ in range(20):
        state = scene.step(np.zeros(4))
    assert state.joints["cabinet/door"] <= DOOR_RANGE + 0.02
    assert all(w.number == 0 for w in data.warning)


@pytest.mark.mujoco
def test_the_valve_starts_and_stops_the_flow_into_the_cup_below(scene) -> None:  # type: ignore[no-untyped-def]
    state = scene.reset(np.random.default_rng(0))
    flow = scene._flows[0]
    for _ in range(10):
        state = scene.step(np.zeros(4))
    assert flow.released == 0  # shut: nothing flows, the reservoir's balls touch nothing
    opened = _drive(scene, "faucet_valve", 1.0, 12)
    assert flow.released == 6  # 10 per second, one at once, one per 2 control steps
    snap = scene.snapshot()
    later = _drive(scene, "faucet_valve", 1.0, 20)[-1]
    assert flow.released == 12  # the reservoir is empty
    _drive(scene, "faucet_valve", 0.0, 1)
    for _ in range(30):
        state = scene.step(np.zeros(4))
    assert flow.released == 12
    in_mug = int(state.points_inside(state.particles["water"], "mug").sum())
    assert in_mug >= 11  # they land in the mug under the spout, none through its walls
    assert state.lost("water") == 12 - in_mug  # what the mug holds is not lost
    assert state.fill("mug") == pytest.approx(
        in_mug * 4 / 3 * math.pi * 0.008**3 / (FILL_PACKING * ObjectSpec.model_validate(MUG).inner_volume)
    )
    assert all(w.number == 0 for w in scene.env.sim.data._data.warning)
    # A snapshot taken mid-flow restores the reservoir too: the same particles follow.
    restored = scene.restore(snap)
    assert flow.released == 6 and opened[-1].step == restored.step
    again = _drive(scene, "faucet_valve", 1.0, 20)[-1]
    assert np.allclose(again.particles["water"], later.particles["water"])


@pytest.mark.mujoco
def test_water_that_lands_on_the_table_is_lost_for_good(scene) -> None:  # type: ignore[no-untyped-def]
    state = scene.reset(np.random.default_rng(0))
    assert not state.particles_grounded["water"].any()  # parked in the reservoir: touching nothing
    scene.move_object("mug", -0.15, -0.2, 0.0)  # nothing under the spout
    _drive(scene, "faucet_valve", 1.0, 30)
    for _ in range(40):
        state = scene.step(np.zeros(4))
    assert scene._flows[0].released == 12
    assert state.lost("water") == 12  # on the counter, the table or the floor
    assert not Filled(container="mug", fraction=0.1).possible(state)
