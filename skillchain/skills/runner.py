"""Running a bound skill to termination in a scene: the loop every executor, the high-level
env and the skill env's chain starts share."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from skillchain.sim.scene import Scene
from skillchain.sim.world_state import WorldState
from skillchain.skills.actors import Actor
from skillchain.skills.base import Skill


@dataclass(frozen=True)
class SkillRun:
    """How a skill execution ended."""

    state: WorldState
    success: bool
    failed: bool
    steps: int


def run_skill(
    scene: Scene,
    skill: Skill,
    actor: Actor,
    rng: np.random.Generator,
    noise: float = 0.0,
    on_step: Callable[[WorldState], None] | None = None,
) -> SkillRun:
    """Runs ``skill`` from the scene's current state until it terminates or hits ``max_steps``.

    Args:
        scene: The scene (its current state is the start).
        skill: The bound skill.
        actor: Chooses actions.
        rng: Source of the action noise.
        noise: Std of Gaussian noise added to each action (clipped to [-1, 1]).
        on_step: Called with every new state (e.g. to record video frames).
    """
    state = scene.state
    for n in range(1, skill.max_steps + 1):
        action = actor(skill, state)
        if noise > 0:
            action = np.clip(action + noise * rng.standard_normal(action.shape), -1.0, 1.0)
        state = scene.step(skill.to_controller(action))
        if on_step is not None:
            on_step(state)
        if skill.succeeded(state):
            return SkillRun(state, True, False, n)
        if skill.failed(state):
            return SkillRun(state, False, True, n)
    return SkillRun(state, False, False, skill.max_steps)
