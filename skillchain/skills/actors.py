"""Who acts in a skill: one protocol for the scripted oracle and for a trained policy.

An :class:`Actor` maps a bound skill and the current :class:`~skillchain.sim.world_state.WorldState`
to an action in the skill's action space. Executors, the high-level env, the skill env's chain
starts, evaluations, demonstrations and DAgger all take one. A trained policy sees the skill's
own observation of the state (:func:`~skillchain.skills.base.skill_observation`), exactly what
its skill env gave it in training.
"""

from __future__ import annotations

from typing import Any, Protocol

import gymnasium as gym
import numpy as np

from skillchain.sim.world_state import WorldState
from skillchain.skills.base import Skill, skill_observation


class Actor(Protocol):
    """Chooses the action of a bound skill in a state."""

    def __call__(self, skill: Skill, state: WorldState) -> np.ndarray:
        """The action, in ``skill``'s action space ([-1, 1] per dimension)."""
        ...


def oracle_actor(skill: Skill, state: WorldState) -> np.ndarray:
    """The skill's scripted controller."""
    return skill.oracle(state)


def policy_actor(model: Any, goal_obs: bool | None = None) -> Actor:
    """A trained SB3 policy (anything with ``predict``) as a deterministic actor.

    Args:
        model: The policy.
        goal_obs: Whether it reads HER's dict observations; default: whether its observation
            space is a ``Dict``.
    """
    goal = isinstance(model.observation_space, gym.spaces.Dict) if goal_obs is None else goal_obs

    def act(skill: Skill, state: WorldState) -> np.ndarray:
        action, _ = model.predict(skill_observation(skill, state, goal), deterministic=True)
        return np.asarray(action, dtype=np.float64)

    return act
