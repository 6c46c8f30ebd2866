"""Scenes with every catalogue object compile, stand still, read back, and step warning-free."""

from __future__ import annotations

import math

import numpy as np
import pytest

from skillchain.sim.scene import Scene
from skillchain.sim.spec import SceneSpec

from .conftest import ROOT

pytestmark = pytest.mark.mujoco

KITCHENISH = {
    "sim_timestep": 0.005,
    "controller": "OSC_POSE",
    "objects": [
        {
            "name": "cabinet",
            "type": "drawer_cabinet",
            "size": [0.12, 0.12, 0.07],
            "placement": {"x": [0.1, 0.15], "y": [0.1, 0.15], "yaw": [-0.2, 0.2]},
        },
        {
            "name": "cup",
            "type": "cup",
            "size": [0.03, 0.045],
            "placement": {"x": [-0.1, 0.0], "y": [-0.25, -0.15]},
        },
        {
            "name": "bowl",
            "type": "bowl",
            "size": [0.08, 0.03],
            "placement": {"x": [-0.15, 0.0], "y": [-0.05, 0.0]},
        },
    ],
    "particles": [{"name": "beads", "inside": "cup", "count": 10, "radius": 0.005}],
}


def test_catalogue_scene_settles_without_warnings() -> None:
    scene = Scene(SceneSpec.model_validate(KITCHENISH))
    try:
        state = scene.reset(np.random.default_rng(0), reseeded=True)
        for _ in range(40):
            state = scene.step(np.array([0.0, 0.0, 0.0, -1.0]))
        data = scene.env.sim.data._data
        assert all(w.number == 0 for w in data.warning), [w.number for w in data.warning]
        # containers stand on their floors, the drawer stays shut, beads stay in the cup
        assert state.objects["cup"].pos[2] == pytest.approx(0.8 + 0.045, abs=0.002)
        assert state.objects["bowl"].pos[2] == pytest.approx(0.8 + 0.03, abs=0.002)
        assert state.joints["cabinet/drawer"] == pytest.approx(0.0, abs=1e-3)
        beads = state.particles["beads"]
        assert beads.shape == (10, 3)
        assert np.all(np.hypot(*(beads[:, :2] - state.objects["cup"].pos[:2]).T) < 0.03)
        assert set(state.sites) == {"cabinet/handle", "cabinet/inside", "cup/floor", "bowl/floor"}
        spec = SceneSpec.model_validate(KITCHENISH)
        for name in ("cup", "bowl"):  # a container's floor site: the middle of its floor's top
            o = next(o for o in spec.objects if o.name == name)
            floor = state.objects[name].pos + [0.0, 0.0, -o.half_height + o.floor_thickness]
            assert state.sites[f"{name}/floor"] == pytest.approx(floor, abs=1e-6)
    finally:
        scene.close()


def test_pose_controller_without_rotation_moves_exactly_like_position_control() -> None:
    actions = np.random.default_rng(1).uniform(-1, 1, (40, 4))
    paths = []
    for controller in ("OSC_POSITION", "OSC_POSE"):
        spec = SceneSpec.model_validate(
            {
                "sim_timestep": 0.005,
                "controller": controller,
                "objects": [{"name": "cube", "type": "box", "size": [0.02, 0.02, 0.02]}],
            }
        )
        scene = Scene(spec)
        scene.reset(np.random.default_rng(0), reseeded=True)
        paths.append(np.array([scene.step(a).eef.pos for a in actions]))
        scene.close()
    # Skills trained under OSC_POSITION therefore run unchanged in a scene that pours.
    assert np.array_equal(paths[0], paths[1])


def _hand_tilt_deg(state) -> float:  # type: ignore[no-untyped-def]
    return float(np.degrees(np.arccos(np.clip(-state.eef.z_axis[2], -1.0, 1.0))))


def _hand_yaw_deg(state) -> float:  # type: ignore[no-untyped-def]
    x_axis = state.eef.x_axis
    return math.degrees(math.atan2(x_axis[1], x_axis[0]))


def _yaw_diff(a: float, b: float) -> float:
    return (a - b + 180.0) % 360.0 - 180.0


def test_hold_upright_turns_the_hand_back_to_pointing_down() -> None:
    spec = SceneSpec.model_validate(
        {
            "sim_timestep": 0.005,
            "controller": "OSC_POSE",
            "hold_upright": True,
            "objects": [{"name": "cube", "type": "box", "size": [0.02, 0.02, 0.02]}],
        }
    )
    scene = Scene(spec)
    try:
        scene.reset(np.random.default_rng(0), reseeded=True)
        home = _hand_yaw_deg(scene.state)
        for _ in range(10):  # tip and turn the hand with explicit rotations (these are not held)
            state = scene.step(np.array([0.0, 0.0, 0.0, 0.4, 0.0, 0.8, 1.0]))
        assert _hand_tilt_deg(state) > 15.0
        assert abs(_yaw_diff(_hand_yaw_deg(state), home)) > 20.0
        for a in np.random.default_rng(1).uniform(-1, 1, (30, 4)):  # position-only moves
            state = scene.step(a)
        assert _hand_tilt_deg(state) < 5.0  # from over 15°
        assert abs(_yaw_diff(_hand_yaw_deg(state), home)) < 5.0  # back to the yaw it started with
    finally:
        scene.close()
    with pytest.raises(ValueError, match="OSC_POSE"):
        SceneSpec.model_validate({"hold_upright": True})


def test_assets_folder_is_generated_and_compiles(tmp_path) -> None:  # type: ignore[no-untyped-def]
    import mujoco

    from skillchain.sim import assets

    for folder in assets.write(tmp_path):
        shipped = ROOT / "assets" / folder.name
        # In sync with the generator (python -m skillchain.sim.assets regenerates it) ...
        assert (shipped / "model.xml").read_text() == (folder / "model.xml").read_text(), folder.name
        assert (shipped / "README.md").exists()
        # ... and loadable by plain MuJoCo, without skillchain.
        model = mujoco.MjModel.from_xml_path(str(shipped / "model.xml"))
        data = mujoco.MjData(model)
        mujoco.mj_step(model, data)
        assert model.ngeom > 0 and all(w.number == 0 for w in data.warning)


FURNITURE = {
    "sim_timestep": 0.005,
    "objects": [
        {
            "name": "top",
            "type": "table_top",
            "size": [0.15, 0.12, 0.012],
            "density": 600,
            "placement": {"x": [0.05, 0.05], "y": [0.1, 0.1]},
        },
        {
            "name": "leg0",
            "type": "cylinder",
            "size": [0.015, 0.07],
            "placement": {"x": [-0.15, -0.1], "y": [-0.25, -0.15]},
        },
    ],
    "connections": [{"part": "leg0", "to": "top", "socket": 0}],
}


def _leg_at_socket(tilt_deg: float) -> tuple[Scene, object]:
    import math

    scene = Scene(SceneSpec.model_validate(FURNITURE))
    state = scene.reset(np.random.default_rng(0), reseeded=True)
    t = math.radians(tilt_deg)
    quat = [math.cos(t / 2), math.sin(t / 2), 0.0, 0.0]
    above = state.sites["top/socket0"] + np.array([0.004, 0.0, 0.072])
    scene.env.sim.data.set_joint_qpos("leg0_joint0", np.concatenate([above, quat]))
    scene.env.sim.forward()
    for _ in range(20):
        state = scene.step(np.array([0.0, 0.0, 0.0, -1.0]))
    return scene, state


def test_a_leg_set_into_its_socket_is_welded_and_restores() -> None:
    scene, state = _leg_at_socket(0.0)
    try:
        assert frozenset(("leg0", "top")) in state.connections  # type: ignore[attr-defined]
        leg = state.objects["leg0"].pos  # type: ignore[attr-defined]
        socket = state.sites["top/socket0"]  # type: ignore[attr-defined]
        assert np.allclose(leg[:2], socket[:2], atol=0.003)  # the weld pulls it onto the socket
        snap = scene.snapshot()
        assert scene.restore(snap).connections == state.connections  # type: ignore[attr-defined]
    finally:
        scene.close()


def test_a_leaning_leg_is_not_connected() -> None:
    scene, state = _leg_at_socket(25.0)
    try:
        assert not state.connections  # type: ignore[attr-defined]
    finally:
        scene.close()


def test_a_cylinder_gets_torsional_friction_unless_its_spec_says_otherwise(tmp_path) -> None:  # type: ignore[no-untyped-def]
    from skillchain.sim.catalogue import CYLINDER_TORSIONAL_FRICTION
    from skillchain.sim.objects import object_model
    from skillchain.sim.spec import ObjectSpec

    def collision(**fields: object) -> list[tuple[str | None, str | None]]:
        spec = ObjectSpec.model_validate({"name": "part", **fields})
        geoms = object_model(spec, tmp_path).get_obj().iter("geom")
        return [(g.get("condim"), g.get("friction")) for g in geoms if g.get("group") == "0"]

    # A pinched cylinder touches the pads along two lines: torsional friction, or it pivots.
    cylinder = collision(type="cylinder", size=[0.03, 0.05])
    assert cylinder and all(c == ("4", f"1 {CYLINDER_TORSIONAL_FRICTION} 0.0001") for c in cylinder)
    assert all(
        c == ("4", "1 0.01 0.0001")
        for c in collision(type="cylinder", size=[0.03, 0.05], torsional_friction=0.01)
    )
    off = collision(type="cylinder", size=[0.03, 0.05], torsional_friction=0.0)
    box = collision(type="box", size=[0.02, 0.02, 0.02])
    assert all(c[0] != "4" for c in off + box)  # turned off; a box's faces hold by themselves
