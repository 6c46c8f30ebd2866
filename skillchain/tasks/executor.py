"""Executors: run a task's skill graph with oracles or with the shipped skill policies.

An executor repeatedly picks the first available subtask of the DAG (in file order) with
tries left, runs its skill to its termination or its step budget when it may start (its
initiation set and ``requires`` accept the state; otherwise the try is spent), and marks the
subtask done when its success predicate holds. A subtask that fails is tried again, up to its
``retries``; when no available subtask has tries left, the episode ends. Done-ness follows
:meth:`~skillchain.graph.graph.TaskGraph.refresh` (persistent subtasks are re-checked after
every attempt), and a goal predicate is evaluated on the state.
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Literal

import numpy as np

from skillchain.errors import CheckpointError, UsageError
from skillchain.graph.graph import TaskGraph
from skillchain.graph.spec import TaskSpec
from skillchain.metrics import Attempt, Outcome, TaskEpisode
from skillchain.paths import SKILLS_DIR
from skillchain.sim.scene import Scene, SceneLike
from skillchain.sim.world_state import WorldState
from skillchain.skills.actors import Actor, oracle_actor
from skillchain.skills.base import SKILLS, Skill
from skillchain.skills.library import LIBRARY, POLICY_FILE, library_actor
from skillchain.skills.runner import run_skill

ActorKind = Literal["oracle", "skills", "mixed"]
"""Who runs a task's skills (see :func:`task_actors`)."""
ACTOR_KINDS: tuple[str, ...] = ("oracle", "skills", "mixed")
"""The values of :data:`ActorKind`."""


def task_actors(
    spec: TaskSpec, kind: ActorKind, library: Path = LIBRARY
) -> tuple[dict[str, Actor], dict[str, str]]:
    """An actor per skill the task uses, and where each comes from (``"policy"``/``"oracle"``,
    or ``"scripted"`` for a skill with nothing to learn).

    Args:
        spec: The task.
        kind: ``oracle``: every skill's scripted controller; ``skills``: the shipped policies
            (all must exist); ``mixed``: the shipped policy where ``<library>/<skill>/policy.zip``
            exists, the oracle otherwise.
        library: The skill library.

    Raises:
        CheckpointError: For ``skills``, when a shipped policy is missing or does not match its
            spec; for ``mixed``, when a policy exists but does not match its spec (a missing one
            falls back to the oracle, a stale one is an error, never silently replaced).
        UsageError: An unknown ``kind``.
    """
    names = sorted({s.skill for s in spec.subtasks})
    if kind == "oracle":
        return {n: oracle_actor for n in names}, dict.fromkeys(names, "oracle")
    if kind == "skills":
        try:
            origin = {n: "scripted" if SKILLS.get(n).scripted else "policy" for n in names}
            return {n: library_actor(n, library) for n in names}, origin
        except CheckpointError as exc:
            raise CheckpointError(
                f"{exc} (task {spec.name!r}; actors='mixed' runs the oracle where no policy is shipped)"
            ) from exc
    if kind != "mixed":
        raise UsageError(f"actors must be one of 'oracle', 'skills', 'mixed'; got {kind!r}")
    actors: dict[str, Actor] = {}
    sources: dict[str, str] = {}
    for n in names:
        has_policy = (library / n / POLICY_FILE).exists()
        actors[n] = library_actor(n, library) if has_policy else oracle_actor
        sources[n] = "scripted" if SKILLS.get(n).scripted else "policy" if has_policy else "oracle"
    return actors, sources


def attempt_subtask(
    scene: SceneLike,
    graph: TaskGraph,
    sid: str,
    skill: Skill,
    actor: Actor,
    rng: np.random.Generator,
    on_step: Callable[[WorldState], None] | None = None,
) -> Attempt:
    """Runs subtask ``sid``'s bound skill to its termination and classifies the attempt by the
    subtask's own success predicate (the executor's and the high level's one way to run a
    subtask)."""
    run = run_skill(scene, skill, actor, rng, on_step=on_step)
    ok = not run.unstable and graph.succeeded(sid, run.state, skill)
    return Attempt(sid, ok, Outcome.of_run(ok, run.success, run.failed, run.unstable), run.steps)


class ChainExecutor:
    """Runs a task graph in its scene with the given actors.

    Args:
        spec: The task.
        actors: An actor per skill name (see :func:`task_actors`).
        render: Build an offscreen renderer (for videos).
        scene: The scene to run in (default: built from the spec; a stand-in without physics,
            tests the logic fast).
        skills_dir: Where ``<skill>.yaml`` give subtasks their default step budgets.
    """

    def __init__(
        self,
        spec: TaskSpec,
        actors: Mapping[str, Actor],
        *,
        render: bool = False,
        scene: SceneLike | None = None,
        skills_dir: Path = SKILLS_DIR,
    ) -> None:
        self.spec = spec
        self.graph = TaskGraph(spec, skills_dir)
        self.actors = dict(actors)
        self.scene: SceneLike = scene if scene is not None else Scene(spec.scene, render=render)
        self._params = {s.id: s.parsed_params() for s in spec.subtasks}

    def run(
        self,
        seed: int,
        on_step: Callable[[WorldState], None] | None = None,
        on_subtask: Callable[[str, Attempt | None], None] | None = None,
    ) -> TaskEpisode:
        """Runs one episode from the scene's start distribution seeded with ``seed``.

        Args:
            seed: The reset seed.
            on_step: Called with the reset state and every later state (e.g. to film).
            on_subtask: Called with a subtask's id and None when its skill starts, and with its
                :class:`~skillchain.metrics.Attempt` when the attempt ended.
        """
        rng = np.random.default_rng(seed)
        state = self.scene.reset(rng, reseeded=True)
        if on_step is not None:
            on_step(state)
        done, _ = self.graph.refresh(set(), state)
        tries: Counter[str] = Counter()
        episode = TaskEpisode(seed=seed, done=self.graph.flags(done))
        while not self.graph.is_complete(done, state):
            picked = self._pick(done, tries, state, rng)
            if picked is None:
                break
            sid, skill = picked
            tries[sid] += 1
            if not (skill.can_start(state) and self.graph.requirements_hold(sid, state)):
                attempt = Attempt(sid, False, Outcome.CANNOT_START, 0)
            else:
                if on_subtask is not None:
                    on_subtask(sid, None)
                actor = self.actors[skill.name]
                attempt = attempt_subtask(self.scene, self.graph, sid, skill, actor, rng, on_step)
                state = self.scene.state
            episode.attempts.append(attempt)
            if on_subtask is not None:
                on_subtask(sid, attempt)
            episode.steps += attempt.steps
            if attempt.success:
                done.add(sid)
            ran = sid if attempt.outcome != Outcome.CANNOT_START else None  # the hand moved
            done, _ = self.graph.refresh(done, state, ran=ran)
        episode.done = self.graph.flags(done)
        if self.graph.goal_predicate is not None:
            episode.goal_met = self.graph.is_complete(done, state)
        return episode

    def _pick(
        self, done: set[str], tries: Counter[str], state: WorldState, rng: np.random.Generator
    ) -> tuple[str, Skill] | None:
        """The first available subtask with tries left, bound for this state."""
        for sid in self.graph.available(done):
            sub = self.graph.subtask(sid)
            if tries[sid] > sub.retries:
                continue
            cls = SKILLS.get(sub.skill)
            skill = cls.for_episode(sub.bind, self._params[sid], self.graph.max_steps(sid), state, rng)
            return sid, skill
        return None

    def close(self) -> None:
        """Frees the scene."""
        self.scene.close()
