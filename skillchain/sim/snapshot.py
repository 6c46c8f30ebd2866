"""Snapshots of the full physics and controller state, restorable bit for bit."""

from __future__ import annotations

import copy
from dataclasses import dataclass
from typing import Any

import mujoco
import numpy as np

# Everything MuJoCo integrates, plus ctrl, applied forces, weld activations and mocap poses.
_STATE_SPEC = mujoco.mjtState.mjSTATE_INTEGRATION


@dataclass(frozen=True)
class Snapshot:
    """A restorable copy of the world: MuJoCo's integration state and controller goals.

    Attributes:
        physics: ``mj_getState(..., mjSTATE_INTEGRATION)``.
        controllers: Array-valued attributes of every part controller (goals, filters).
        env_timestep: robosuite's control-step counter.
        objects: The concrete objects (variants) the model was built with, as JSON-able dicts;
            restoring into a model built otherwise rebuilds it first.
        grippers: Every gripper's commanded finger state (robosuite's ``current_action``). It
            moves 0.2 per step towards the command, so a closed hand restored without it
            restarts from wherever the env's gripper last was and opens for a few steps: 5 of
            40 table legs slipped out of the fingers on the first step after such a restore.
        flows: Every faucet flow's ``(released, clock)`` (:meth:`skillchain.sim.flow.Flow.state`):
            which particles have left the reservoir is in the model, not in MuJoCo's state.
    """

    physics: np.ndarray
    controllers: tuple[dict[str, Any], ...]
    env_timestep: int
    objects: tuple[dict[str, Any], ...] = ()
    grippers: tuple[np.ndarray, ...] = ()
    flows: tuple[tuple[int, float], ...] = ()


def _part_controllers(env: Any) -> list[Any]:
    parts: list[Any] = []
    for robot in env.robots:
        parts.extend(robot.composite_controller.part_controllers.values())
    return parts


def _grippers(env: Any) -> list[Any]:
    return [g for robot in env.robots for g in robot.gripper.values()]


def take(env: Any) -> Snapshot:
    """Copies the state of a robosuite env."""
    model, data = env.sim.model._model, env.sim.data._data
    physics = np.empty(mujoco.mj_stateSize(model, _STATE_SPEC))
    mujoco.mj_getState(model, data, physics, _STATE_SPEC)
    controllers = tuple(
        {k: copy.deepcopy(v) for k, v in vars(c).items() if isinstance(v, np.ndarray)}
        for c in _part_controllers(env)
    )
    grippers = tuple(np.array(g.current_action, dtype=float) for g in _grippers(env))
    return Snapshot(
        physics=physics, controllers=controllers, env_timestep=int(env.timestep), grippers=grippers
    )


def restore(env: Any, snap: Snapshot) -> None:
    """Puts a robosuite env back into ``snap``'s state and recomputes derived quantities."""
    model, data = env.sim.model._model, env.sim.data._data
    mujoco.mj_setState(model, data, snap.physics, _STATE_SPEC)
    mujoco.mj_forward(model, data)
    for ctrl, saved in zip(_part_controllers(env), snap.controllers, strict=True):
        for k, v in saved.items():
            setattr(ctrl, k, copy.deepcopy(v))
        # Controllers cache kinematics from the last update; refresh them from the restored sim.
        if hasattr(ctrl, "update"):
            ctrl.update(force=True)
    if snap.grippers:
        for gripper, action in zip(_grippers(env), snap.grippers, strict=True):
            gripper.current_action = np.array(action, dtype=float)
    env.timestep = snap.env_timestep
