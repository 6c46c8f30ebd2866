"""Playing a prefix of a task (its first subtasks, in a given order) to reach a later start.

A backward curriculum starts an episode late in a task: the subtasks before its stage are
played by oracles or learned skills from a fresh reset, and the learner takes over where they
leave the scene. The high-level env and the flat task env both start episodes this way, and
the flat learner's oracle demonstrations are whole tasks played the same way.
"""

from __future__ import annotations

import functools
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from skillchain.errors import SimulationError
from skillchain.graph.graph import TaskGraph
from skillchain.graph.spec import TaskSpec
from skillchain.sim.scene import SceneLike
from skillchain.sim.world_state import WorldState
from skillchain.skills.actors import Actor
from skillchain.skills.base import SKILLS, Skill
from skillchain.skills.runner import ChainRun, ChainStep, SkillRun, run_chain
from skillchain.tasks.executor import ActorKind, task_actors
from skillchain.tasks.start import TaskStart


@dataclass(frozen=True)
class Begun:
    """Where an episode begins: its first state, the subtasks done there, the start it was
    restored from (None: a fresh reset) and the control steps a prefix took to reach it."""

    state: WorldState
    done: set[str]
    start: TaskStart | None
    played: int


class PrefixPlayer:
    """Plays subtasks of one task in order on a scene, with each subtask's retries.

    Args:
        task: The task.
        graph: Its graph (success predicates).
        params: Each subtask's parsed ``params``.
        library: The skill library the ``skills`` and ``mixed`` actors come from.
        default: The actors used when a caller names no kind (the env's own), or None.
    """

    def __init__(
        self,
        task: TaskSpec,
        graph: TaskGraph,
        params: Mapping[str, Any],
        library: Path,
        default: Mapping[str, Actor] | None = None,
    ) -> None:
        self.task, self.graph, self.params, self.library = task, graph, params, library
        self.default = default
        self._actors: dict[str, dict[str, Actor]] = {}  # by actor kind, built on first use

    def actors_of(self, kind: ActorKind | None) -> Mapping[str, Actor]:
        """The actors of ``kind`` (None: the default ones, else the oracles), built once per
        kind. A curriculum asks for them up front, so a missing policy fails at once.

        Raises:
            CheckpointError: A shipped policy of ``kind`` is missing or stale.
        """
        if kind is None:
            if self.default is not None:
                return self.default
            kind = "oracle"
        if kind not in self._actors:
            self._actors[kind] = task_actors(self.task, kind, self.library)[0]
        return self._actors[kind]

    def chain_step(self, sid: str, actors: Mapping[str, Actor]) -> ChainStep:
        """Subtask ``sid`` as a step of a chain: done when its success predicate holds."""
        sub = self.graph.subtask(sid)

        def done(state: WorldState, skill: Skill, _run: SkillRun) -> bool:
            return self.graph.succeeded(sid, state, skill)

        cls = SKILLS.get(sub.skill)
        bind = functools.partial(cls.for_episode, sub.bind, self.params[sid], self.graph.max_steps(sid))
        return ChainStep(bind=bind, actor=actors[sub.skill], tries=1 + sub.retries, done=done)

    def run(
        self, scene: SceneLike, order: Sequence[str], actors: Mapping[str, Actor], rng: np.random.Generator
    ) -> ChainRun:
        """Plays ``order`` from the scene's current state (see :func:`run_chain`)."""
        return run_chain(scene, [self.chain_step(sid, actors) for sid in order], rng)

    def fast_forward(
        self, scene: SceneLike, prefix: tuple[str, ...], actors: Mapping[str, Actor], rng: np.random.Generator
    ) -> tuple[TaskStart | None, int]:
        """Plays ``prefix`` in order from a fresh reset of ``scene``.

        Returns:
            The start reached (None if a subtask of the prefix was not done) and the control
            steps it took.
        """
        scene.reset(rng, reseeded=False)
        played = self.run(scene, prefix, actors, rng)
        if not played.completed:
            return None, played.steps
        return TaskStart(scene.snapshot(), frozenset(prefix)), played.steps

    def play(
        self,
        scene: SceneLike,
        prefix: tuple[str, ...],
        kind: ActorKind | None,
        tries: int,
        rng: np.random.Generator,
    ) -> tuple[TaskStart, int]:
        """Plays ``prefix`` from fresh resets until one attempt completes it (at most ``tries``).

        Returns:
            The start it reached and the control steps every attempt took together.

        Raises:
            SimulationError: No attempt completed it.
        """
        actors, steps = self.actors_of(kind), 0
        for _ in range(tries):
            start, used = self.fast_forward(scene, prefix, actors, rng)
            steps += used
            if start is not None:
                return start, steps
        raise SimulationError(
            f"playing the subtasks {', '.join(prefix)} of {self.task.name!r} failed {tries} times in a "
            f"row (actors: {kind or 'the env default'}); check that the task's oracle chain succeeds"
        )

    def begin(
        self, scene: SceneLike, options: Mapping[str, Any], rng: np.random.Generator, reseeded: bool
    ) -> Begun:
        """Starts an episode as a task env's reset ``options`` ask: from a ``start``
        (:class:`TaskStart`), after a ``prefix`` played by ``prefix_actors`` in up to
        ``prefix_tries`` attempts, or from a fresh reset (``reseeded``: the env's generator
        was just reseeded).

        Raises:
            SimulationError: No attempt at the prefix completed it.
        """
        start: TaskStart | None = options.get("start")
        prefix = options.get("prefix")
        played = 0
        if start is None and prefix is not None:
            start, played = self.play(
                scene, tuple(prefix), options.get("prefix_actors"), int(options.get("prefix_tries", 1)), rng
            )
        if start is None:
            state = scene.reset(rng, reseeded=reseeded)
            done, _ = self.graph.refresh(set(), state)
        else:
            state = scene.restore(start.snapshot)
            done, _ = self.graph.refresh(set(start.done), state)
        return Begun(state, done, start, played)
