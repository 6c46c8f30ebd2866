"""Undoing a skill: the reset goal of reset-free training and its scripted demonstrators.

The reset policy of a reset-free pair works towards :class:`ResetGoal`, the initial-state
distribution as the features of the initial states seen at hard resets. A forward skill comes
with an oracle that demonstrates it; the reset policy gets one too (a reset oracle), so that it
can start from behaviour cloning instead of from scratch. A reset oracle maps the bound forward
skill, the state and the reset goal to an action in the forward skill's action space (the reset
policy drives the same controller).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from types import MappingProxyType

import numpy as np

from skillchain.geometry import norm
from skillchain.sim.action import ACTION_SCALE
from skillchain.sim.world_state import WorldState
from skillchain.skills.base import Skill
from skillchain.skills.open import Open, drawer_frame


def _articulations(state: WorldState) -> list[str]:
    return [j for j in sorted(state.joints) if "/" in j]  # scene objects' joints, not the robot's


def state_features(state: WorldState) -> np.ndarray:
    """What 'back to the start' compares: articulation joints, grip site, free objects."""
    joints = [state.joints[j] for j in _articulations(state)]
    objects = [state.objects[o].pos for o in sorted(state.objects)]
    return np.concatenate([np.asarray(joints, dtype=np.float64), state.eef.pos, *objects])


class ResetGoal:
    """The reset policy's task: the initial-state distribution, as the features of the initial
    states seen at hard resets.

    Distances are measured in tolerance units: each joint's difference divided by
    ``joint_tolerance``, each position's by ``tolerance``. A drawer left 5 cm open then weighs as
    much as a hand 50 cm from home, so neither the reward nor the policy's observation can
    ignore it (in metres it would be a twentieth of the hand's distance).

    Args:
        tolerance: Distance (m) from an initial state's grip site (and each object) within which
            the scene counts as reset.
        joint_tolerance: The same for the articulations' joints (m or rad): a drawer must be
            shut more precisely than the hand must be home.
        scale: Distance (tolerance units) at which the reward reaches ``-tanh(1)``.
    """

    def __init__(self, tolerance: float = 0.05, joint_tolerance: float = 0.01, scale: float = 3.0) -> None:
        self.tolerance, self.joint_tolerance, self.scale = tolerance, joint_tolerance, scale
        self.initial: list[np.ndarray] = []

    def add_initial(self, state: WorldState) -> None:
        """Records a hard reset's state as part of the distribution."""
        self.initial.append(state_features(state))

    def _units(self, state: WorldState) -> np.ndarray:
        n, size = len(_articulations(state)), len(self.initial[0])
        return np.concatenate([np.full(n, self.joint_tolerance), np.full(size - n, self.tolerance)])

    def offset(self, state: WorldState) -> np.ndarray:
        """Nearest initial state's features − this state's, in tolerance units."""
        diff = (np.asarray(self.initial) - state_features(state)) / self._units(state)
        return np.asarray(diff[int(np.argmin(np.linalg.norm(diff, axis=1)))])

    def nearest_eef(self, state: WorldState) -> np.ndarray:
        """The grip-site position of the nearest initial state with the scene's objects where
        they are now (a bolted cabinet cannot be moved to another start's pose), or of the
        nearest initial state if there is none such."""
        f = state_features(state)
        start = len(_articulations(state))
        same = [g for g in self.initial if np.allclose(g[start + 3 :], f[start + 3 :], atol=0.01)]
        nearest = min(
            same or self.initial,
            key=lambda g: float(np.linalg.norm(g[start : start + 3] - f[start : start + 3])),
        )
        return nearest[start : start + 3]

    def distance(self, state: WorldState) -> float:
        """Distance (tolerance units) to the nearest initial state."""
        return float(np.linalg.norm(self.offset(state)))

    def reward(self, state: WorldState) -> float:
        """In [-1, 0]: 0 at an initial state."""
        return self.reward_at(self.offset(state))

    def reward_at(self, offset: np.ndarray) -> float:
        """The reward of a state whose :meth:`offset` is ``offset``."""
        return -math.tanh(float(np.linalg.norm(offset)) / self.scale)

    def reached(self, state: WorldState) -> bool:
        """Whether some initial state has every joint within ``joint_tolerance`` of this
        state's, and the grip site and every object within ``tolerance``."""
        f = state_features(state)
        n = len(_articulations(state))
        diff = np.abs(np.asarray(self.initial) - f)
        joints_ok = (diff[:, :n] < self.joint_tolerance).all(axis=1)
        points = (np.asarray(self.initial)[:, n:] - f[n:]).reshape(len(self.initial), -1, 3)
        points_ok = (np.linalg.norm(points, axis=2) < self.tolerance).all(axis=1)
        return bool((joints_ok & points_ok).any())


ResetOracle = Callable[[Skill, WorldState, ResetGoal], np.ndarray]
"""Maps the bound forward skill, the state and the reset goal to an action."""

_CLOSED = 0.005  # drawer opening (m) that counts as shut for the demonstrator
_CLEAR = 0.04  # height above the handle the hand rises to before it travels home


def close_drawer(skill: Skill, state: WorldState, goal: ResetGoal) -> np.ndarray:
    """Undo ``open``: hook behind the handle, push the drawer shut, rise clear of the handle,
    then move the grip site to the nearest initial state's.

    Raises:
        TypeError: If ``skill`` is not the ``open`` skill.
    """
    if not isinstance(skill, Open):
        raise TypeError(f"close_drawer undoes the open skill, not {skill.name}")
    hook = skill.hook_point(state)
    if skill.opening(state) > _CLOSED:
        depth, lateral, dz = skill.local_offset(state)
        # Behind the bar at its height: push towards the cabinet until the fingers meet the
        # drawer's front (however far behind the bar that is) and it closes.
        if abs(lateral) < 0.03 and abs(dz) < 0.02 and depth > -0.02:
            inward, lateral_axis = drawer_frame(state, skill.cab)
            move = ACTION_SCALE * inward - lateral * lateral_axis
            move[2] = -dz
            return np.clip(move / ACTION_SCALE, -1.0, 1.0)
        return skill.approach(state)  # open's approach: above the gap, then down behind the bar
    eef = state.eef.pos
    if eef[2] < hook[2] + _CLEAR and norm((eef - hook)[:2]) < 0.06:
        return np.array([0.0, 0.0, 1.0])  # straight up: moving off sideways would catch the bar
    return np.clip((goal.nearest_eef(state) - eef) / ACTION_SCALE, -1.0, 1.0)


RESET_ORACLES: Mapping[str, ResetOracle] = MappingProxyType({"close_drawer": close_drawer})
"""The scripted reset demonstrators, by the name a reset-free spec's ``reset_oracle`` gives."""
