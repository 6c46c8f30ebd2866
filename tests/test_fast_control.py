"""``controller_impl: fast`` computes robosuite's control law: torques on recorded states of
every shipped scene, whole rollouts in each controller mode, the gripper, and snapshots."""

from __future__ import annotations

from collections.abc import Iterator

import mujoco
import numpy as np
import pytest

from skillchain.graph.spec import load_task_spec
from skillchain.sim.fast_control import FastControl
from skillchain.sim.scene import Scene
from skillchain.sim.spec import SceneSpec
from skillchain.skills.spec import load_skill_spec

from .conftest import ROOT

pytestmark = pytest.mark.mujoco

SKILLS = ("reach", "grasp", "lift", "carry", "place", "open", "pour")
TASKS = ("kitchen", "table_assembly")


def _scene_spec(name: str) -> SceneSpec:
    if name in SKILLS:
        return load_skill_spec(ROOT / "skills" / f"{name}.yaml").scene
    return load_task_spec(ROOT / "tasks" / f"{name}.yaml").scene


def _with(spec: SceneSpec, impl: str) -> SceneSpec:
    return spec.model_copy(update={"controller_impl": impl})


def _actions(n: int, rng: np.random.Generator) -> Iterator[np.ndarray]:
    """Random hand moves, the gripper switching every few steps (``[dx, dy, dz, grip]``)."""
    grip = 1.0
    for i in range(n):
        if i % 7 == 0:
            grip = -grip
        yield np.concatenate([rng.uniform(-1, 1, 3), [grip]])


@pytest.fixture
def scene_pair(request: pytest.FixtureRequest) -> Iterator[tuple[Scene, Scene]]:
    spec = _scene_spec(request.param)
    pair = (Scene(_with(spec, "robosuite")), Scene(_with(spec, "fast")))
    yield pair
    for scene in pair:
        scene.close()


@pytest.mark.parametrize("name", SKILLS + TASKS)
def test_torques_equal_robosuites_on_recorded_states(name: str) -> None:
    scene = Scene(_with(_scene_spec(name), "robosuite"))
    try:
        rng = np.random.default_rng(1)
        scene.reset(rng, reseeded=True)
        control = FastControl(scene.env)
        worst = 0.0
        for i, action in enumerate(_actions(24, rng)):
            scene.step(action)
            if i % 3 == 0:
                ours, theirs = control.against_robosuite()
                worst = max(worst, float(np.max(np.abs(ours - theirs)) / np.max(np.abs(theirs))))
        assert worst < 1e-9
    finally:
        scene.close()


def test_mass_block_is_read_from_the_sparse_matrix() -> None:
    scene = Scene(_with(_scene_spec("kitchen"), "fast"))
    try:
        scene.reset(np.random.default_rng(0), reseeded=True)
        model, data = scene.env.sim.model._model, scene.env.sim.data._data
        full = np.zeros((model.nv, model.nv))
        mujoco.mj_fullM(model, full, data.qM)
        control = FastControl(scene.env)
        dofs = control._dofs
        assert np.array_equal(data.qM[control._mass_idx], full[np.ix_(dofs, dofs)])
    finally:
        scene.close()


def _rollout(scene: Scene, seed: int, actions: list[np.ndarray]) -> tuple[np.ndarray, np.ndarray]:
    """Joint positions and actuator commands after each step, from a seeded reset."""
    scene.reset(np.random.default_rng(seed), reseeded=True)
    qpos, ctrl = [], []
    for a in actions:
        scene.step(a)
        qpos.append(scene.env.sim.data.qpos.copy())
        ctrl.append(scene.env.sim.data.ctrl.copy())
    return np.array(qpos), np.array(ctrl)


@pytest.mark.parametrize("scene_pair", ["reach", "place"], indirect=True, ids=["OSC_POSITION", "OSC_POSE"])
def test_rollouts_agree_in_each_controller_mode(scene_pair: tuple[Scene, Scene]) -> None:
    slow, fast = scene_pair
    assert slow._control is None and fast._control is not None  # robosuite's stays selectable
    actions = list(_actions(30, np.random.default_rng(2)))
    q_slow, c_slow = _rollout(slow, 5, actions)
    q_fast, c_fast = _rollout(fast, 5, actions)
    # From the first step after the reset on (robosuite's controller then still uses the
    # kinematics cached at the reset; ours does the same).
    assert np.max(np.abs(q_fast - q_slow)) < 1e-9
    assert np.max(np.abs(c_fast - c_slow)) < 1e-7


@pytest.mark.parametrize("scene_pair", ["reach"], indirect=True)
def test_gripper_opens_and_closes_as_robosuites(scene_pair: tuple[Scene, Scene]) -> None:
    slow, fast = scene_pair
    grip = [1.0] * 8 + [-1.0] * 8 + [0.0] * 3 + [1.0] * 3
    actions = [np.array([0.0, 0.0, 0.0, g]) for g in grip]
    fingers = slow.env.robots[0]._ref_actuators_indexes_dict["right_gripper"]
    q_slow, c_slow = _rollout(slow, 0, actions)
    q_fast, c_fast = _rollout(fast, 0, actions)
    assert np.array_equal(c_fast[:, fingers], c_slow[:, fingers])
    span = np.ptp(c_slow[:, fingers], axis=0)
    assert np.all(span > 0.03)  # the commands went from open to closed and back
    assert np.max(np.abs(q_fast - q_slow)) < 1e-9


def _after(scene: Scene, actions: list[np.ndarray]) -> np.ndarray:
    out = []
    for a in actions:
        scene.step(a)
        out.append(scene.env.sim.data.qpos.copy())
    return np.array(out)


@pytest.mark.parametrize("scene_pair", ["grasp"], indirect=True)
def test_snapshot_holds_the_controllers_state(scene_pair: tuple[Scene, Scene]) -> None:
    slow, fast = scene_pair
    rng = np.random.default_rng(3)
    fast.reset(rng, reseeded=True)
    actions = list(_actions(20, rng))
    _after(fast, actions[:6])
    snap = fast.snapshot()
    arm = fast.env.robots[0].composite_controller.part_controllers["right"]
    assert np.array_equal(snap.controllers[0]["goal_pos"], arm.goal_pos)
    assert np.array_equal(snap.controllers[0]["goal_ori"], arm.goal_ori)
    assert np.array_equal(snap.grippers[0], fast.env.robots[0].gripper["right"].current_action)
    fast.restore(snap)
    first = _after(fast, actions[6:])
    fast.restore(snap)
    assert np.array_equal(_after(fast, actions[6:]), first)
    # A snapshot goes across implementations: robosuite's controller goes on from it the same.
    slow.restore(snap)
    assert np.max(np.abs(_after(slow, actions[6:]) - first)) < 1e-9
