"""Scripted reset demonstrators for reset-free training (the reset policy's oracle).

A forward skill comes with an oracle that demonstrates it; the reset policy of a reset-free pair
gets one too, so that it can start from behaviour cloning instead of from scratch. A reset
oracle maps the bound forward skill, the state and the reset goal to an action in the forward
skill's action space (the reset policy drives the same controller).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from types import MappingProxyType
from typing import TYPE_CHECKING

import numpy as np

from skillchain.geometry import norm
from skillchain.sim.action import ACTION_SCALE
from skillchain.sim.world_state import WorldState
from skillchain.skills.base import Skill

if TYPE_CHECKING:
    from skillchain.curricula.reset_free import ResetGoal

ResetOracle = Callable[[Skill, WorldState, "ResetGoal"], np.ndarray]

_CLOSED = 0.005  # drawer opening (m) that counts as shut for the demonstrator
_CLEAR = 0.04  # height above the handle the hand rises to before it travels home


def close_drawer(skill: Skill, state: WorldState, goal: ResetGoal) -> np.ndarray:
    """Undo ``open``: hook behind the handle, push the drawer shut, rise clear of the handle,
    then move the grip site to the nearest initial state's.

    Raises:
        TypeError: If ``skill`` is not the ``open`` skill.
    """
    from skillchain.skills.open import Open, drawer_frame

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
        return skill.oracle(state)  # open's approach: above the gap, then down behind the bar
    eef = state.eef.pos
    if eef[2] < hook[2] + _CLEAR and norm((eef - hook)[:2]) < 0.06:
        return np.array([0.0, 0.0, 1.0])  # straight up: moving off sideways would catch the bar
    return np.clip((goal.nearest_eef(state) - eef) / ACTION_SCALE, -1.0, 1.0)


RESET_ORACLES: Mapping[str, ResetOracle] = MappingProxyType({"close_drawer": close_drawer})
"""The scripted reset demonstrators, by the name a reset-free spec's ``reset_oracle`` gives."""
