"""Evaluating a task: the chain executor with oracles or shipped skills, or a trained high
level, over held-out episodes, summarised per subtask and per full chain."""

from __future__ import annotations

import dataclasses
import functools
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path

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
from skillchain.tasks.task_policy import TaskPolicy, load_task_policy, make_env, run_task_episode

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
    """Runs a trained high level (or flat policy) by seed, in an env of its own.

    Args:
        policy: The loaded policy.
        controller_impl: Override the task scene's ``controller_impl``.
    """

    def __init__(self, policy: TaskPolicy, controller_impl: ControllerImpl | None = None) -> None:
        self.policy = policy
        self.env = make_env(policy.config, controller_impl=controller_impl)

    @classmethod
    def build(cls, path: Path, controller_impl: ControllerImpl | None = None) -> PolicyWorker:
        """A worker that loads the policy at ``path`` itself (one per parallel worker)."""
        return cls(load_task_policy(path), controller_impl)

    def run(self, seed: int) -> TaskEpisode:
        return run_task_episode(self.env, self.policy, seed)

    def close(self) -> None:
        self.env.close()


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
    path: Path,
    seeds: Sequence[int],
    *,
    video: Path | None = None,
    progress: bool = True,
    controller_impl: ControllerImpl | None = None,
    parallel: Parallel = SERIAL,
    task: Path | None = None,
) -> TaskEvalResult:
    """Runs a trained task policy (``train-task``) for one episode per seed and summarises.

    Args:
        path: The policy: a run folder, a shipped ``tasks/policies/...`` folder or a model.zip.
        seeds: Reset seeds, one per episode.
        video: Where to write an mp4 of the first episode (run in a separate rendering env).
        progress: Show a progress bar.
        controller_impl: Override the task scene's ``controller_impl``.
        parallel: Workers to run the episodes on (default: this process).
        task: The task file it must have been trained on, if any.

    Raises:
        SpecError: It was trained on another task than ``task``.
    """
    policy = load_task_policy(path)
    if task is not None and repo_path(policy.config.task).resolve() != Path(task).resolve():
        raise SpecError(f"{path} was trained on {policy.config.task}, not {task}")
    spec = with_controller_impl(load_task_spec(repo_path(policy.config.task)), controller_impl)
    episodes, retries = _episodes(
        functools.partial(PolicyWorker.build, path, controller_impl),
        functools.partial(PolicyWorker, policy, controller_impl),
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
) -> TaskEvalResult:
    """``skillchain evaluate``'s policies by name: ``oracle`` or ``skills`` (the chain executor
    with the oracles or the shipped library) or a trained high level (a ``train-task`` run
    folder, a shipped ``tasks/policies/...`` folder or a model.zip). ``controller_impl``
    overrides the task scene's; ``parallel`` says where the episodes run.

    Raises:
        SpecError: The task file is invalid, ``policy`` is none of these, or it was trained on
            another task.
    """
    spec = with_controller_impl(load_task_spec(task), controller_impl)  # a bad file fails here
    if policy in ("oracle", "skills"):
        return evaluate_task(spec, policy, seeds, video=video, progress=progress, parallel=parallel)  # type: ignore[arg-type]
    path = Path(policy)
    if not path.exists():
        raise SpecError(
            f"--policy {policy!r}: not 'oracle', 'skills' or an existing train-task run / model.zip"
            + (f" ({choice_hint(policy, ['oracle', 'skills'])})" if "/" not in policy else "")
        )
    return evaluate_policy(
        path,
        seeds,
        video=video,
        progress=progress,
        controller_impl=controller_impl,
        parallel=parallel,
        task=task,
    )


def _filmed_episode(
    policy: TaskPolicy, seed: int, video: Path, controller_impl: ControllerImpl | None
) -> TaskEpisode:
    """One episode in a separate rendering env, written to ``video``."""
    camera = make_env(policy.config, render=True, controller_impl=controller_impl)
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
