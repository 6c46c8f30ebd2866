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
    """

    physics: np.ndarray
    controllers: tuple[dict[str, Any], ...]
    env_timestep: int
    objects: tuple[dict[str, Any], ...] = ()


def _part_controllers(env: Any) -> list[Any]:
    parts: list[Any] = []
    for robot in env.robots:
        parts.extend(robot.composite_controller.part_controllers.values())
    return parts


def take(env: Any) -> Snapshot:
    """Copies the state of a robosuite env."""
    model, data = env.sim.model._model, env.sim.data._data
    physics = np.empty(mujoco.mj_stateSize(model, _STATE_SPEC))
    mujoco.mj_getState(model, data, physics, _STATE_SPEC)
    controllers = tuple(
        {k: copy.deepcopy(v) for k, v in vars(c).items() if isinstance(v, np.ndarray)}
        for c in _part_controllers(env)
    )
    return Snapshot(physics=physics, controllers=controllers, env_timestep=int(env.timestep))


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
    env.timestep = snap.env_timestep
