"""The kinematic stand-in scene on its own: seeded resets (drawn as the real scene draws), the
hand and fingers, grasp → lift → carry → place with the skills' oracles, falling, snapshots
(also through a start bank), sites and the SceneLike surface. No robosuite, no MuJoCo model."""

from __future__ import annotations

import itertools
import math
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest

from skillchain.errors import SimulationError
from skillchain.graph.predicates import On
from skillchain.graph.spec import load_task_spec
from skillchain.sim.action import ACTION_SCALE
from skillchain.sim.kinematic import (
    FINGER_BODIES,
    FINGER_OPEN,
    HAND_MIN_HEIGHT,
    KinematicScene,
    drawer_site_offsets,
)
from skillchain.sim.objects import drawer_cabinet_mjcf
from skillchain.sim.snapshot import Snapshot
from skillchain.sim.spec import ObjectSpec, SceneSpec
from skillchain.sim.world_state import WorldState
from skillchain.skills.actors import oracle_actor
from skillchain.skills.bank import StartBank
from skillchain.skills.base import Skill
from skillchain.skills.carry import Carry, CarryParams
from skillchain.skills.grasp import Grasp, GraspParams
from skillchain.skills.lift import Lift, LiftParams
from skillchain.skills.place import Place, PlaceParams
from skillchain.skills.runner import run_skill
from skillchain.skills.spec import load_skill_spec

from .conftest import ROOT

CUBE = ObjectSpec(
    name="cube",
    type="box",
    size=(0.02, 0.02, 0.02),
    placement={"x": (-0.1, 0.1), "y": (-0.2, 0.0), "yaw": (0.0, 1.5)},  # type: ignore[arg-type]
)
PAD = ObjectSpec(
    name="pad",
    type="box",
    size=(0.05, 0.05, 0.01),
    placement={"x": (0.1, 0.15), "y": (0.15, 0.2)},  # type: ignore[arg-type]
)
SPEC = SceneSpec(sim_timestep=0.005, robot_init_noise=0.15, objects=(CUBE, PAD))


def _same(a: WorldState, b: WorldState) -> bool:
    """Whether two states are equal bit for bit in everything the stand-in fills."""
    arrays = [(a.eef.pos, b.eef.pos), (a.eef.quat, b.eef.quat), (a.eef_vel, b.eef_vel)]
    arrays += [(a.gripper_qpos, b.gripper_qpos)]
    for n in a.objects:
        arrays += [(a.objects[n].pos, b.objects[n].pos), (a.objects[n].quat, b.objects[n].quat)]
        arrays += [(a.object_vel[n], b.object_vel[n]), (a.extents[n], b.extents[n])]
    for g in a.particles:
        arrays.append((a.particles[g], b.particles[g]))
    return (
        a.step == b.step
        and a.objects.keys() == b.objects.keys()
        and all(np.array_equal(x, y) for x, y in arrays)
        and dict(a.finger_contacts) == dict(b.finger_contacts)
        and set(a.contacts) == set(b.contacts)
        and dict(a.joints) == dict(b.joints)
        and a.sites.keys() == b.sites.keys()
        and all(np.array_equal(a.sites[k], b.sites[k]) for k in a.sites)
    )


def _run(scene: KinematicScene, skill: Skill) -> bool:
    return run_skill(scene, skill, oracle_actor, np.random.default_rng(0)).success


def _bind(cls: type[Skill], bind: dict[str, str], params: object, state: WorldState) -> Skill:
    return cls.for_episode(bind, params, 100, state, np.random.default_rng(0))  # type: ignore[arg-type]


def test_a_seeded_reset_is_reproducible_and_draws_as_the_real_scene() -> None:
    scene = KinematicScene(SPEC)
    first = scene.reset(np.random.default_rng(3), reseeded=True)
    for _ in range(5):
        scene.step(np.array([0.3, -0.2, -0.5, 1.0]))
    again = KinematicScene(SPEC).reset(np.random.default_rng(3), reseeded=True)
    assert _same(first, scene.reset(np.random.default_rng(3), reseeded=True))
    assert _same(first, again)
    other = scene.reset(np.random.default_rng(4), reseeded=True)
    assert not np.array_equal(other.objects["cube"].pos, first.objects["cube"].pos)
    # Draw for draw as Scene.reset: robosuite's RNG seed, then per object x, y (no overlap), yaw.
    rng = np.random.default_rng(3)
    noise = np.random.default_rng(rng.integers(2**63))
    for name, obj in (("cube", CUBE), ("pad", PAD)):
        x, y = rng.uniform(*obj.placement.x), rng.uniform(*obj.placement.y)
        yaw = rng.uniform(*obj.placement.yaw)
        pose = first.objects[name]
        assert np.allclose(pose.pos, [x, y, 0.8 + obj.half_height])
        assert np.allclose(pose.quat, [math.cos(yaw / 2), 0, 0, math.sin(yaw / 2)])
    home = scene.home + 0.15 * 0.2 * noise.standard_normal(3)
    assert np.allclose(first.eef.pos, home) and first.gripper_opening == pytest.approx(2 * FINGER_OPEN)
    assert first.step == 0 and first.contacts >= {frozenset(("cube_main", "table"))}
    assert not first.pinched("cube") and first.eef.z_axis == pytest.approx([0, 0, -1])


def test_variants_are_drawn_when_the_real_scene_rebuilds() -> None:
    spec = load_skill_spec(ROOT / "skills" / "grasp.yaml").scene  # resample_every: 10
    scene = KinematicScene(spec)
    a = scene.reset(np.random.default_rng(1), reseeded=True)
    shapes = {scene.objects[0].size}
    for _ in range(9):  # resets 2-10 keep the variant
        scene.reset(np.random.default_rng(7))
        shapes.add(scene.objects[0].size)
    assert len(shapes) == 1 and np.array_equal(a.extents["cube"], scene.state.extents["cube"])
    scene.reset(np.random.default_rng(7))  # the 11th reset rebuilds
    assert scene.objects[0].size not in shapes
    assert _same(a, scene.reset(np.random.default_rng(1), reseeded=True))  # whatever came before


def test_the_hand_moves_as_commanded() -> None:
    exact = KinematicScene(SPEC, response=1.0)
    s0 = exact.reset(np.random.default_rng(0))
    s1 = exact.step(np.array([1.0, -0.5, 3.0, -1.0]))  # clipped to [-1, 1]
    assert s1.eef.pos - s0.eef.pos == pytest.approx(ACTION_SCALE * np.array([1.0, -0.5, 1.0]))
    assert s1.eef_vel == pytest.approx((s1.eef.pos - s0.eef.pos) * SPEC.control_freq)
    assert s1.step == 1 and s1.gripper_opening == pytest.approx(2 * FINGER_OPEN)
    # By default the hand covers half the step, as robosuite's OSC does in one control period.
    scene = KinematicScene(SPEC)
    s0 = scene.reset(np.random.default_rng(0))
    s1 = scene.step(np.array([0.0, 1.0, 0.0, -1.0]))
    assert s1.eef.pos - s0.eef.pos == pytest.approx([0.0, 0.5 * ACTION_SCALE, 0.0])
    for _ in range(40):  # down, past the table top: it stops above it
        state = scene.step(np.array([0.0, 0.0, -1.0, 1.0]))
    assert state.eef.pos[2] == pytest.approx(0.8 + HAND_MIN_HEIGHT) and state.eef_vel[2] == 0.0
    assert state.gripper_opening == 0.0  # closed on nothing
    with pytest.raises(SimulationError, match="length 7"):
        scene.step(np.zeros(7))  # OSC_POSITION takes 4
    pose = KinematicScene(SPEC.model_copy(update={"controller": "OSC_POSE"}))
    pose.reset(np.random.default_rng(0))
    assert pose.action_dim == 7
    a, b = pose.step(np.array([0.2, 0, 0, 1, 1, 1, -1.0])), pose.step(np.array([0.2, 0, 0, -1.0]))
    assert a.eef.quat == pytest.approx(b.eef.quat)  # the rotation is ignored


def test_grasp_lift_carry_place_with_the_oracles() -> None:
    scene = KinematicScene(SPEC)
    state = scene.reset(np.random.default_rng(2))
    start = state.objects["cube"].pos.copy()
    assert _run(scene, _bind(Grasp, {"object": "cube"}, GraspParams(depth=0.03), state))
    state = scene.state
    assert state.pinched("cube") and state.finger_contacts["cube"] == (True, True)
    assert state.gripper_opening == pytest.approx(2 * 0.02)  # fingers on the cube's faces
    assert state.contacts == {frozenset(("cube_main", f)) for f in FINGER_BODIES} | {
        frozenset(("pad_main", "table"))
    }
    offset = state.objects["cube"].pos - state.eef.pos
    lift = _bind(Lift, {"object": "cube"}, LiftParams(height=0.1), state)
    assert lift.can_start(state) and _run(scene, lift)
    state = scene.state
    assert state.objects["cube"].pos[2] >= start[2] + 0.1 - 1e-9
    assert state.objects["cube"].pos - state.eef.pos == pytest.approx(offset)  # carried rigidly
    assert state.object_vel["cube"] == pytest.approx(state.eef_vel)
    carry = _bind(Carry, {"object": "cube", "to": "pad"}, CarryParams(), state)
    assert _run(scene, carry) and scene.state.pinched("cube")
    place = _bind(Place, {"object": "cube", "on": "pad"}, PlaceParams(), scene.state)
    assert _run(scene, place)
    state = scene.state
    assert not state.pinched("cube") and On(object="cube", support="pad").evaluate(state)
    assert frozenset(("cube_main", "pad_main")) in state.contacts


def test_a_released_object_falls_to_the_table() -> None:
    scene = KinematicScene(SPEC, response=1.0)
    state = scene.reset(np.random.default_rng(5))
    cube = state.objects["cube"].pos
    while scene.state.distance(scene.state.eef.pos, cube) > 1e-9:  # to the cube's centre
        scene.step(np.append(np.clip((cube - scene.state.eef.pos) / ACTION_SCALE, -1, 1), -1.0))
    for _ in range(6):
        state = scene.step(np.array([0.0, 0.0, 0.0, 1.0]))
    assert state.pinched("cube")
    for _ in range(4):
        state = scene.step(np.array([0.0, 0.0, 1.0, 1.0]))  # 20 cm up
    z = [scene.step(np.array([0.0, 0.0, 0.0, -1.0])).objects["cube"].pos[2] for _ in range(12)]
    assert not scene.state.pinched("cube")  # let go on the first step (the fingers open 4 mm)
    assert z[0] == pytest.approx(cube[2] + 0.2 - 9.81 / SPEC.control_freq**2)  # and falling
    assert all(b <= a for a, b in itertools.pairwise(z)) and z[-1] == pytest.approx(cube[2])
    assert np.diff(z)[1] < np.diff(z)[0] < 0.0  # accelerating
    assert scene.state.object_vel["cube"] == pytest.approx(np.zeros(3))
    assert frozenset(("cube_main", "table")) in scene.state.contacts


def test_snapshot_restore_round_trips_exactly(tmp_path: Path) -> None:
    scene = KinematicScene(SPEC)
    state = scene.reset(np.random.default_rng(1))
    assert _run(scene, _bind(Grasp, {"object": "cube"}, GraspParams(), state))
    snap, held = scene.snapshot(), scene.state
    assert isinstance(snap, Snapshot) and snap.controllers == () and snap.env_timestep == held.step
    actions = [np.array([0.4, -0.3, 0.6, 1.0])] * 3 + [np.array([0.0, 0.0, 0.0, -1.0])] * 8
    first = [scene.step(a) for a in actions]
    assert not first[-1].pinched("cube")
    assert _same(scene.restore(snap), held) and _same(scene.state, held)
    assert all(_same(scene.step(a), s) for a, s in zip(actions, first, strict=True))
    # Through a start bank on disk, into a fresh scene.
    bank = tmp_path / "bank.npz"
    StartBank((snap, scene.snapshot()), "hash", "test").save(bank)
    other = KinematicScene(SPEC)
    assert _same(other.restore(StartBank.load(bank, "hash").snapshots[0]), held)
    with pytest.raises(SimulationError, match="not a kinematic snapshot"):
        other.restore(Snapshot(physics=np.zeros(272), controllers=(), env_timestep=0))


def test_restore_takes_the_snapshots_variant() -> None:
    spec = load_skill_spec(ROOT / "skills" / "grasp.yaml").scene
    scene = KinematicScene(spec)
    a = scene.reset(np.random.default_rng(1), reseeded=True)
    snap = scene.snapshot()
    variant = scene.objects
    b = scene.reset(np.random.default_rng(2), reseeded=True)
    assert scene.objects != variant and not np.array_equal(a.extents["cube"], b.extents["cube"])
    assert _same(scene.restore(snap), a) and scene.objects == variant


def test_sites_joints_particles_and_the_scene_surface() -> None:
    cabinet = ObjectSpec(
        name="cabinet",
        type="drawer_cabinet",
        size=(0.15, 0.2, 0.12),
        placement={"x": (0.1, 0.1), "y": (0.25, 0.25), "yaw": (0.3, 0.3)},  # type: ignore[arg-type]
    )
    top = ObjectSpec(name="top", type="table_top", size=(0.16, 0.12, 0.012), placement={"y": (-0.25, -0.25)})  # type: ignore[arg-type]
    bowl = ObjectSpec(
        name="bowl",
        type="bowl",
        size=(0.07, 0.03),
        placement={"x": (-0.3, -0.3), "y": (0.1, 0.1)},  # type: ignore[arg-type]
    )
    spoon = ObjectSpec(
        name="spoon",
        type="box",
        size=(0.01, 0.01, 0.02),
        placement={"inside": "cabinet", "x": (0.02, 0.02)},  # type: ignore[arg-type]
    )
    spec = SceneSpec(
        objects=(cabinet, top, bowl, spoon),
        particles=({"name": "beads", "inside": "bowl", "count": 4},),  # type: ignore[arg-type]
    )
    scene = KinematicScene(spec)
    state = scene.reset(np.random.default_rng(0))
    assert dict(state.joints) == {"cabinet/drawer": 0.0}
    sockets = {f"top/socket{i}" for i in range(4)}
    assert set(state.sites) == {"cabinet/handle", "cabinet/inside", "bowl/floor"} | sockets
    floor = state.objects["bowl"].pos + [0.0, 0.0, -0.03 + bowl.floor_thickness]
    assert state.sites["bowl/floor"] == pytest.approx(floor)
    c, s = math.cos(0.3), math.sin(0.3)
    inside = drawer_site_offsets(cabinet.size)["inside"]
    assert state.sites["cabinet/inside"] == pytest.approx(
        state.objects["cabinet"].pos + [c * inside[0], s * inside[0], inside[2]]
    )
    spoon_at = state.sites["cabinet/inside"] + [c * 0.02, s * 0.02, 0.02]
    assert state.objects["spoon"].pos == pytest.approx(spoon_at)
    for _ in range(5):  # the spoon rests on the drawer's floor, the cabinet stays put
        state = scene.step(np.array([0.0, 0.0, 0.0, -1.0]))
    assert state.objects["spoon"].pos == pytest.approx(spoon_at)
    assert frozenset(("spoon_main", "cabinet_main")) in state.contacts
    sx, sy = top.socket_offsets()[2]
    assert state.sites["top/socket2"] == pytest.approx(state.objects["top"].pos + [sx, sy, 0.012])
    beads = state.particles["beads"]
    assert beads.shape == (4, 3) and state.points_inside(beads, "bowl").all()
    assert scene.render(64, 48, "sideview").shape == (48, 64, 3)
    scene.close()
    with pytest.raises(SimulationError, match="reset"):
        _ = KinematicScene(spec).state


def test_drawer_sites_match_the_mjcf() -> None:
    size = (0.15, 0.2, 0.12)
    root = ET.fromstring(drawer_cabinet_mjcf(size, (0.5, 0.5, 0.5, 1.0), 0.2))
    drawer = root.find(".//body[@name='drawer']")
    assert drawer is not None
    body = np.array([float(v) for v in drawer.get("pos", "").split()])
    for name, offset in drawer_site_offsets(size).items():
        site = drawer.find(f"site[@name='{name}']")
        assert site is not None
        pos = body + np.array([float(v) for v in site.get("pos", "").split()])
        assert offset == pytest.approx(pos, abs=1e-4)  # the MJCF writes 5 significant digits


@pytest.mark.parametrize("kind", ["tasks", "skills"])
def test_every_shipped_scene_resets_and_steps(kind: str) -> None:
    for path in sorted((ROOT / kind).glob("*.yaml")):
        spec = (load_task_spec(path) if kind == "tasks" else load_skill_spec(path)).scene
        scene = KinematicScene(spec)
        state = scene.reset(np.random.default_rng(0), reseeded=True)
        assert set(state.objects) == {o.name for o in spec.objects}, path.name
        for name, pose in state.objects.items():  # every object stands on something
            below = pose.pos[2] - state.extents[name][2]
            assert below >= state.table_top[2] - 1e-9, (path.name, name)
        after = scene.step(np.zeros(scene.action_dim))
        assert all(np.array_equal(after.objects[n].pos, state.objects[n].pos) for n in state.objects)
