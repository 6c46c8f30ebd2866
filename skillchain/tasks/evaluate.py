"""Evaluating a task: the chain executor with oracles or shipped skills, or a trained high
level, over held-out episodes, summarised per subtask and per full chain."""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence
from pathlib import Path

import numpy as np
from tqdm import tqdm

from skillchain.errors import SpecError
from skillchain.graph.spec import load_task_spec
from skillchain.metrics import Attempt, TaskEpisode, TaskEvalResult, summarise
from skillchain.paths import repo_path
from skillchain.registry import choice_hint
from skillchain.report import caption, outcome_colour, write_video
from skillchain.sim.spec import ControllerImpl, with_controller_impl
from skillchain.sim.world_state import WorldState
from skillchain.tasks.executor import ChainExecutor, task_actors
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


def evaluate_task(
    executor: ChainExecutor,
    policy: str,
    seeds: Sequence[int],
    *,
    camera: ChainExecutor | None = None,
    video: Path | None = None,
    video_episodes: int = 1,
    progress: bool = True,
) -> TaskEvalResult:
    """Runs one episode per seed with ``executor`` and summarises them.

    Args:
        executor: Runs the episodes (without a renderer: every episode rebuilds the model, and a
            renderer would live through each rebuild).
        camera: The same task built with ``render=True``; runs the filmed episodes.
        policy: Name of the policy for the report.
        seeds: Reset seeds, one per episode.
        video: Where to write an mp4 of the first ``video_episodes`` episodes (640×480, captioned
            with the running subtask and each attempt's outcome).
        video_episodes: How many episodes the video shows.
        progress: Show a progress bar.
    """
    frames: list[np.ndarray] = []
    episodes = []
    for i, s in enumerate(tqdm(seeds, desc=f"eval {executor.spec.name}", disable=not progress)):
        if video is not None and camera is not None and i < video_episodes:
            film = Film(camera, frames)
            episodes.append(camera.run(int(s), on_step=film.step, on_subtask=film.subtask))
        else:
            episodes.append(executor.run(int(s)))
    if video is not None:
        write_video(video, frames, fps=executor.spec.scene.control_freq)
    result = summarise(executor.spec.name, policy, episodes, executor.spec.dependencies)
    return dataclasses.replace(result, controller_impl=executor.spec.scene.controller_impl)


def evaluate_policy(
    policy: TaskPolicy,
    seeds: Sequence[int],
    *,
    video: Path | None = None,
    progress: bool = True,
    controller_impl: ControllerImpl | None = None,
) -> TaskEvalResult:
    """Runs a trained task policy (``train-task``) for one episode per seed and summarises.

    Args:
        policy: The loaded policy (:func:`~skillchain.tasks.task_policy.load_task_policy`).
        seeds: Reset seeds, one per episode.
        video: Where to write an mp4 of the first episode (run in a separate rendering env).
        progress: Show a progress bar.
        controller_impl: Override the task scene's ``controller_impl``.
    """
    env = make_env(policy.config, controller_impl=controller_impl)
    episodes = []
    for i, s in enumerate(tqdm(seeds, desc=f"eval {env.task.name}", disable=not progress)):
        if video is not None and i == 0:
            episodes.append(_filmed_episode(policy, int(s), video, controller_impl))
        else:
            episodes.append(run_task_episode(env, policy, int(s)))
    result = summarise(env.task.name, policy.source, episodes, env.task.dependencies)
    result = dataclasses.replace(result, controller_impl=env.task.scene.controller_impl)
    env.close()
    return result


def evaluate_named(
    task: Path,
    policy: str,
    seeds: Sequence[int],
    *,
    video: Path | None = None,
    progress: bool = True,
    controller_impl: ControllerImpl | None = None,
) -> TaskEvalResult:
    """``skillchain evaluate``'s policies by name: ``oracle`` or ``skills`` (the chain executor
    with the oracles or the shipped library) or a trained high level (a ``train-task`` run
    folder, a shipped ``tasks/policies/...`` folder or a model.zip). ``controller_impl``
    overrides the task scene's.

    Raises:
        SpecError: The task file is invalid, ``policy`` is none of these, or it was trained on
            another task.
    """
    spec = with_controller_impl(load_task_spec(task), controller_impl)  # a bad file fails here
    if policy in ("oracle", "skills"):
        actors, _ = task_actors(spec, policy)  # type: ignore[arg-type]
        executor = ChainExecutor(spec, actors)
        camera = ChainExecutor(spec, actors, render=True) if video is not None else None
        try:
            return evaluate_task(executor, policy, seeds, camera=camera, video=video, progress=progress)
        finally:
            for ex in (executor, camera):
                if ex is not None:
                    ex.close()
    path = Path(policy)
    if not path.exists():
        raise SpecError(
            f"--policy {policy!r}: not 'oracle', 'skills' or an existing train-task run / model.zip"
            + (f" ({choice_hint(policy, ['oracle', 'skills'])})" if "/" not in policy else "")
        )
    trained = load_task_policy(path)
    if repo_path(trained.config.task).resolve() != Path(task).resolve():
        raise SpecError(f"{policy} was trained on {trained.config.task}, not {task}")
    return evaluate_policy(trained, seeds, video=video, progress=progress, controller_impl=controller_impl)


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
