"""Evaluating a task: the chain executor with oracles or shipped skills, or a trained high
level, over held-out episodes, summarised per subtask and per full chain."""

from __future__ import annotations

from collections.abc import Callable, Sequence
from pathlib import Path

import numpy as np
from tqdm import tqdm

from skillchain.errors import SpecError
from skillchain.graph.spec import load_task_spec
from skillchain.metrics import TaskEpisode, TaskEvalResult, summarise
from skillchain.paths import repo_path
from skillchain.report import write_video
from skillchain.sim.world_state import WorldState
from skillchain.tasks.executor import ChainExecutor, make_actors
from skillchain.tasks.task_policy import TaskPolicy, load_task_policy, make_env, run_episode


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
        video: Where to write an mp4 of the first ``video_episodes`` episodes.
        video_episodes: How many episodes the video shows.
        progress: Show a progress bar.
    """
    frames: list[np.ndarray] = []
    episodes = []
    for i, s in enumerate(tqdm(seeds, desc=f"eval {executor.spec.name}", disable=not progress)):
        if video is not None and camera is not None and i < video_episodes:
            episodes.append(camera.run(int(s), on_step=_film(camera, frames)))
        else:
            episodes.append(executor.run(int(s)))
    if video is not None:
        write_video(video, frames, fps=executor.spec.scene.control_freq)
    return summarise(executor.spec.name, policy, episodes, executor.spec.dependencies)


def evaluate_policy(
    policy: TaskPolicy,
    seeds: Sequence[int],
    *,
    video: Path | None = None,
    progress: bool = True,
) -> TaskEvalResult:
    """Runs a trained task policy (``train-task``) for one episode per seed and summarises.

    Args:
        policy: The loaded policy (:func:`~skillchain.tasks.task_policy.load_task_policy`).
        seeds: Reset seeds, one per episode.
        video: Where to write an mp4 of the first episode (run in a separate rendering env).
        progress: Show a progress bar.
    """
    env = make_env(policy.config)
    episodes = []
    for i, s in enumerate(tqdm(seeds, desc=f"eval {env.task.name}", disable=not progress)):
        if video is not None and i == 0:
            episodes.append(_filmed_episode(policy, int(s), video))
        else:
            episodes.append(run_episode(policy, env, int(s)))
    result = summarise(env.task.name, policy.source, episodes, env.task.dependencies)
    env.close()
    return result


def evaluate_named(
    task: Path,
    policy: str,
    seeds: Sequence[int],
    *,
    video: Path | None = None,
    progress: bool = True,
) -> TaskEvalResult:
    """``skillchain evaluate``'s policies by name: ``oracle`` or ``skills`` (the chain executor
    with the oracles or the shipped library) or a trained high level (a ``train-task`` run
    folder, a shipped ``tasks/policies/...`` folder or a model.zip).

    Raises:
        SpecError: The task file is invalid, ``policy`` is none of these, or it was trained on
            another task.
    """
    spec = load_task_spec(task)  # a bad task file fails here, whichever the policy
    if policy in ("oracle", "skills"):
        actors = make_actors(spec, policy)  # type: ignore[arg-type]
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
        )
    trained = load_task_policy(path)
    if repo_path(trained.config.task).resolve() != Path(task).resolve():
        raise SpecError(f"{policy} was trained on {trained.config.task}, not {task}")
    return evaluate_policy(trained, seeds, video=video, progress=progress)


def _filmed_episode(policy: TaskPolicy, seed: int, video: Path) -> TaskEpisode:
    """One episode in a separate rendering env, written to ``video``."""
    camera = make_env(policy.config, render=True)
    frames: list[np.ndarray] = []
    episode = run_episode(policy, camera, seed, on_step=lambda _s: frames.append(camera.scene.render()))
    write_video(video, frames, fps=camera.task.scene.control_freq)
    camera.close()
    return episode


def _film(executor: ChainExecutor, frames: list[np.ndarray]) -> Callable[[WorldState], None]:
    """A step hook that appends a frame of ``executor``'s scene to ``frames``."""

    def hook(_state: WorldState) -> None:
        frames.append(executor.scene.render())

    return hook
