"""Evaluating a task: the chain executor with oracles or shipped skills, or a trained high
level, over held-out episodes, summarised per subtask and per full chain."""

from __future__ import annotations

import dataclasses
import functools
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from skillchain.errors import SpecError
from skillchain.graph.spec import TaskSpec, load_task_spec
from skillchain.metrics import Attempt, TaskEpisode, TaskEvalResult, summarise
from skillchain.parallel import SERIAL, EpisodeWorker, Mapped, Parallel, Retry, map_seeds
from skillchain.paths import repo_path
from skillchain.registry import choice_hint
from skillchain.report import caption, outcome_colour, write_video
from skillchain.sim.spec import ControllerImpl, with_controller_impl
from skillchain.sim.world_state import WorldState
from skillchain.skills.actors import Actor
from skillchain.tasks.executor import ActorKind, ChainExecutor, task_actors
from skillchain.tasks.recovery import Disturbance
from skillchain.tasks.task_policy import (
    SCRIPTED,
    HighLevelPolicy,
    ScriptedPolicy,
    load_task_policy,
    make_env,
    run_task_episode,
)

VIDEO_SIZE = (640, 480)
"""Width and height of task videos."""
VIDEO_CAMERA = "sideview"
"""The camera of task videos: from the table's side, it sees the hand and the objects."""
HOLD_FRAMES = 10
"""Frames an attempt's outcome stays on screen (half a second at 20 Hz)."""


class Film:
    """Films an executor's episode: every frame captioned with the task, the running subtask
    and its try, and each attempt's outcome held on screen for a moment.

    Args:
        executor: The executor (built with ``render=True``) whose scene is filmed.
        frames: Receives the frames.
    """

    def __init__(self, executor: ChainExecutor, frames: list[np.ndarray]) -> None:
        self.executor, self.frames = executor, frames
        self.lines = [f"{executor.spec.name}: start"]
        self.colour = (255, 255, 255)
        self.tries: dict[str, int] = {}

    def step(self, _state: WorldState) -> None:
        """Adds a frame of the current state."""
        frame = self.executor.scene.render(*VIDEO_SIZE, camera=VIDEO_CAMERA)
        self.frames.append(caption(frame, self.lines, self.colour))

    def subtask(self, sid: str, attempt: Attempt | None) -> None:
        """Captions the subtask that starts, or holds the outcome of the attempt that ended."""
        ids = [s.id for s in self.executor.spec.subtasks]
        if attempt is None:
            self.tries[sid] = self.tries.get(sid, 0) + 1
        tries = self.tries.get(sid, 0)
        again = f" (try {tries})" if tries > 1 else ""
        self.lines = [f"{self.executor.spec.name}: subtask {ids.index(sid) + 1}/{len(ids)}", f"{sid}{again}"]
        self.colour = (255, 255, 255)
        if attempt is None:
            return
        self.lines.append(f"{attempt.outcome} after {attempt.steps} steps")
        self.colour = outcome_colour(attempt.outcome)
        for _ in range(HOLD_FRAMES):
            self.step(self.executor.scene.state)


class ChainWorker:
    """Runs a task's chain executor by seed.

    Args:
        spec: The task.
        actors: An actor per skill (see :func:`task_actors`).
    """

    def __init__(self, spec: TaskSpec, actors: Mapping[str, Actor]) -> None:
        self.executor = ChainExecutor(spec, actors)

    @classmethod
    def build(cls, spec: TaskSpec, kind: ActorKind) -> ChainWorker:
        """A worker that loads its own ``kind`` of actors (one per parallel worker, built once)."""
        return cls(spec, task_actors(spec, kind)[0])

    def run(self, seed: int) -> TaskEpisode:
        return self.executor.run(seed)

    def close(self) -> None:
        self.executor.close()


class PolicyWorker:
    """Runs a trained high level (or flat policy), or a scripted one, by seed, in an env of its
    own.

    Args:
        policy: The loaded policy, or a :class:`ScriptedPolicy`.
        controller_impl: Override the task scene's ``controller_impl``.
        disturbance: Scripted disturbances in some episodes (a recovery evaluation).
    """

    def __init__(
        self,
        policy: HighLevelPolicy,
        controller_impl: ControllerImpl | None = None,
        disturbance: Disturbance | None = None,
    ) -> None:
        self.policy = policy
        self.disturbance = disturbance
        self.env = policy_env(policy, controller_impl=controller_impl)

    @classmethod
    def build(
        cls,
        source: Path | ScriptedPolicy,
        controller_impl: ControllerImpl | None = None,
        disturbance: Disturbance | None = None,
    ) -> PolicyWorker:
        """A worker that loads the policy at ``source`` itself (one per parallel worker)."""
        policy = source if isinstance(source, ScriptedPolicy) else load_task_policy(source)
        return cls(policy, controller_impl, disturbance)

    def run(self, seed: int) -> TaskEpisode:
        return run_task_episode(self.env, self.policy, seed, disturbance=self.disturbance)

    def close(self) -> None:
        self.env.close()


def policy_env(
    policy: HighLevelPolicy, render: bool = False, controller_impl: ControllerImpl | None = None
) -> Any:
    """The env ``policy`` acts in."""
    if isinstance(policy, ScriptedPolicy):
        return policy.make_env(controller_impl, render=render)
    return make_env(policy.config, render=render, controller_impl=controller_impl)


def _episodes(
    factory: Callable[[], EpisodeWorker[TaskEpisode]],
    local: Callable[[], EpisodeWorker[TaskEpisode]],
    seeds: Sequence[int],
    filmed: Callable[[int], TaskEpisode] | None,
    film_first: int,
    parallel: Parallel,
    desc: str,
    progress: bool,
) -> tuple[list[TaskEpisode], list[Retry]]:
    """The episodes of ``seeds``: the first ``film_first`` by ``filmed`` (here, with a
    renderer), the others by workers from ``factory`` (``local`` in this process); in seed
    order."""
    shown = [filmed(int(s)) for s in seeds[:film_first]] if filmed is not None else []
    rest = seeds[len(shown) :]
    mapped = (
        map_seeds(factory, rest, parallel, local=local, desc=desc, progress=progress) if rest else Mapped([])
    )
    return shown + mapped.results, mapped.retries


def _result(spec: TaskSpec, policy: str, episodes: list[TaskEpisode], retries: list[Retry]) -> TaskEvalResult:
    result = summarise(spec.name, policy, episodes, spec.dependencies)
    return dataclasses.replace(
        result,
        controller_impl=spec.scene.controller_impl,
        retries=[dataclasses.asdict(r) for r in retries],
    )


def evaluate_task(
    spec: TaskSpec,
    actors: ActorKind,
    seeds: Sequence[int],
    *,
    video: Path | None = None,
    video_episodes: int = 1,
    progress: bool = True,
    parallel: Parallel = SERIAL,
) -> TaskEvalResult:
    """Runs the chain executor with ``actors`` for one episode per seed and summarises.

    Args:
        spec: The task.
        actors: ``oracle``, ``skills`` (the shipped library) or ``mixed``; also the report's
            policy name.
        seeds: Reset seeds, one per episode.
        video: Where to write an mp4 of the first ``video_episodes`` episodes (640×480, captioned
            with the running subtask and each attempt's outcome). They run in an executor of
            their own with a renderer, in this process (a renderer would live through every
            model rebuild of the others).
        video_episodes: How many episodes the video shows.
        progress: Show a progress bar.
        parallel: Workers to run the episodes on (default: this process).
    """
    frames: list[np.ndarray] = []
    loaded = task_actors(spec, actors)[0]  # a missing policy fails here, before any scene
    camera = ChainExecutor(spec, loaded, render=True) if video is not None else None

    def filmed(seed: int) -> TaskEpisode:
        assert camera is not None
        film = Film(camera, frames)
        return camera.run(seed, on_step=film.step, on_subtask=film.subtask)

    try:
        # In this process the loaded actors serve; each other worker loads its own.
        episodes, retries = _episodes(
            functools.partial(ChainWorker.build, spec, actors),
            functools.partial(ChainWorker, spec, loaded),
            seeds,
            filmed if camera is not None else None,
            min(video_episodes, len(seeds)) if camera is not None else 0,
            parallel,
            f"eval {spec.name}",
            progress,
        )
    finally:
        if camera is not None:
            camera.close()
    if video is not None:
        write_video(video, frames, fps=spec.scene.control_freq)
    return _result(spec, actors, episodes, retries)


def evaluate_policy(
    path: Path | ScriptedPolicy,
    seeds: Sequence[int],
    *,
    video: Path | None = None,
    progress: bool = True,
    controller_impl: ControllerImpl | None = None,
    parallel: Parallel = SERIAL,
    task: Path | None = None,
    disturbance: Disturbance | None = None,
) -> TaskEvalResult:
    """Runs a trained task policy (``train-task``) or a scripted high level for one episode
    per seed and summarises.

    Args:
        path: The policy: a run folder, a shipped ``tasks/policies/...`` folder or a model.zip,
            or a :class:`ScriptedPolicy`.
        seeds: Reset seeds, one per episode.
        video: Where to write an mp4 of the first episode (run in a separate rendering env).
        progress: Show a progress bar.
        controller_impl: Override the task scene's ``controller_impl``.
        parallel: Workers to run the episodes on (default: this process).
        task: The task file it must have been trained on, if any.
        disturbance: Scripted disturbances in some episodes (high levels only).

    Raises:
        SpecError: It was trained on another task than ``task``, or a disturbance was asked of
            a flat policy.
    """
    policy: HighLevelPolicy = path if isinstance(path, ScriptedPolicy) else load_task_policy(path)
    task_path = policy.task if isinstance(policy, ScriptedPolicy) else policy.config.task
    if task is not None and repo_path(task_path).resolve() != Path(task).resolve():
        raise SpecError(f"{path} was trained on {task_path}, not {task}")
    if disturbance is not None and not policy.high_level:
        raise SpecError("--disturb: disturbances are for high levels (a flat policy has no decisions)")
    spec = with_controller_impl(load_task_spec(repo_path(task_path)), controller_impl)
    episodes, retries = _episodes(
        functools.partial(PolicyWorker.build, path, controller_impl, disturbance),
        functools.partial(PolicyWorker, policy, controller_impl, disturbance),
        seeds,
        (lambda s: _filmed_episode(policy, s, video, controller_impl)) if video is not None else None,
        1 if video is not None else 0,
        parallel,
        f"eval {spec.name}",
        progress,
    )
    return _result(spec, policy.source, episodes, retries)


def evaluate_named(
    task: Path,
    policy: str,
    seeds: Sequence[int],
    *,
    video: Path | None = None,
    progress: bool = True,
    controller_impl: ControllerImpl | None = None,
    parallel: Parallel = SERIAL,
    actors: ActorKind = "skills",
    disturbance: Disturbance | None = None,
) -> TaskEvalResult:
    """``skillchain evaluate``'s policies by name: ``oracle`` or ``skills`` (the chain executor
    with the oracles or the shipped library), ``first-valid`` or ``random-valid`` (a scripted
    high level whose skills ``actors`` run), or a trained high level (a ``train-task`` run
    folder, a shipped ``tasks/policies/...`` folder or a model.zip). ``controller_impl``
    overrides the task scene's; ``parallel`` says where the episodes run; ``disturbance``
    disturbs some episodes of a high level.

    Raises:
        SpecError: The task file is invalid, ``policy`` is none of these, it was trained on
            another task, or a disturbance was asked of the chain executor.
    """
    spec = with_controller_impl(load_task_spec(task), controller_impl)  # a bad file fails here
    names = ["oracle", "skills", *SCRIPTED]
    if policy in ("oracle", "skills"):
        if disturbance is not None:
            raise SpecError(
                f"--disturb: the chain executor ({policy}) is not a high level; use --policy first-valid"
            )
        return evaluate_task(spec, policy, seeds, video=video, progress=progress, parallel=parallel)  # type: ignore[arg-type]
    source: Path | ScriptedPolicy
    if policy in SCRIPTED:
        source = ScriptedPolicy(policy, str(task), actors)
    else:
        source = Path(policy)
        if not source.exists():
            raise SpecError(
                f"--policy {policy!r}: not {', '.join(repr(n) for n in names)} or an existing train-task "
                "run / model.zip" + (f" ({choice_hint(policy, names)})" if "/" not in policy else "")
            )
    return evaluate_policy(
        source,
        seeds,
        video=video,
        progress=progress,
        controller_impl=controller_impl,
        parallel=parallel,
        task=task,
        disturbance=disturbance,
    )


def _filmed_episode(
    policy: HighLevelPolicy, seed: int, video: Path, controller_impl: ControllerImpl | None
) -> TaskEpisode:
    """One episode in a separate rendering env, written to ``video``."""
    camera = policy_env(policy, render=True, controller_impl=controller_impl)
    frames: list[np.ndarray] = []
    episode = run_task_episode(
        camera,
        policy,
        seed,
        on_step=lambda _s: frames.append(camera.scene.render(*VIDEO_SIZE, camera=VIDEO_CAMERA)),
    )
    write_video(video, frames, fps=camera.task.scene.control_freq)
    camera.close()
    return episode
