"""Running skills in a scene: one bound skill to termination (the loop every executor, the
high-level env and the skill env share), and chains of skills played in order."""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from skillchain.sim.scene import SceneLike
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
    unstable: bool = False
    """The simulation diverged (MuJoCo reset it) and ended the run."""


def run_skill(
    scene: SceneLike,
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
        state = scene.step(skill.command(action, state))
        if on_step is not None:
            on_step(state)
        if state.sim_unstable:  # a diverged simulation ends the run as a failure
            return SkillRun(state, False, True, n, unstable=True)
        if skill.succeeded(state):
            return SkillRun(state, True, False, n)
        if skill.failed(state):
            return SkillRun(state, False, True, n)
    return SkillRun(state, False, False, skill.max_steps)


@dataclass(frozen=True)
class ChainStep:
    """One step of a chain of skills played in order.

    Attributes:
        bind: Binds the step's skill in the state it starts from (drawing its per-episode
            parameters from the chain's generator).
        actor: Who acts.
        tries: Runs allowed before the chain fails at this step.
        done: Whether a run left the step done (default: the skill succeeded).
        skip_if_succeeded: A skill whose success already holds when bound is not run.
    """

    bind: Callable[[WorldState, np.random.Generator], Skill]
    actor: Actor
    tries: int = 1
    done: Callable[[WorldState, Skill, SkillRun], bool] | None = None
    skip_if_succeeded: bool = False


@dataclass(frozen=True)
class ChainRun:
    """How a chain played by :func:`run_chain` ended."""

    completed: bool
    steps: int


def run_chain(
    scene: SceneLike, chain: Sequence[ChainStep], rng: np.random.Generator, noise: float = 0.0
) -> ChainRun:
    """Plays ``chain`` in order from the scene's current state; stops at the first step that
    cannot start or is not done within its tries. The skill env's chain starts and the high
    level's prefixes (a backward curriculum's fast-forward) are played here.

    Args:
        scene: The scene.
        chain: The steps.
        rng: Source of the bindings' parameters and of the action noise.
        noise: Std of Gaussian noise added to each action.
    """
    steps = 0
    for step in chain:
        done = False
        for _ in range(step.tries):
            state = scene.state
            skill = step.bind(state, rng)
            if not skill.can_start(state):
                break
            if step.skip_if_succeeded and skill.succeeded(state):
                done = True
                break
            run = run_skill(scene, skill, step.actor, rng, noise)
            steps += run.steps
            if (step.done or _skill_succeeded)(run.state, skill, run):
                done = True
                break
        if not done:
            return ChainRun(False, steps)
    return ChainRun(True, steps)


def _skill_succeeded(_state: WorldState, _skill: Skill, run: SkillRun) -> bool:
    return run.success
