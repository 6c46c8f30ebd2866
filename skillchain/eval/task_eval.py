"""Evaluating a task: success per subtask and per full chain, as a table, JSON, plot and video."""

from __future__ import annotations

import json
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from tqdm import tqdm

from skillchain.eval.stats import wilson_interval
from skillchain.sim.world_state import WorldState
from skillchain.tasks.executor import ChainExecutor, TaskEpisode


@dataclass
class TaskEvalResult:
    """Outcome of evaluating a task with one policy.

    Attributes:
        task: Task name.
        policy: ``"oracle"``, ``"skills"`` or a checkpoint path.
        episodes: Number of episodes.
        subtask_success: Per subtask, the share of episodes in which it was completed.
        chain_success: Share of episodes in which every subtask was completed.
        chain_ci95: Wilson 95% interval of ``chain_success``.
        mean_completed: Mean number of completed subtasks.
        mean_steps: Mean control steps per episode.
        seeds: The episodes' reset seeds.
        per_episode: Completion flags and attempts of every episode.
    """

    task: str
    policy: str
    episodes: int
    subtask_success: dict[str, float]
    chain_success: float
    chain_ci95: tuple[float, float]
    mean_completed: float
    mean_steps: float
    seeds: list[int] = field(default_factory=list)
    per_episode: list[dict[str, Any]] = field(default_factory=list)

    def write_json(self, path: Path) -> None:
        """Writes the result (with every episode) as JSON."""
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(json.dumps(asdict(self), indent=2) + "\n")


def summarise(task: str, policy: str, episodes: Sequence[TaskEpisode]) -> TaskEvalResult:
    """Aggregates episodes into per-subtask and full-chain success."""
    n = len(episodes)
    ids = list(episodes[0].done) if episodes else []
    chains = sum(e.success for e in episodes)
    return TaskEvalResult(
        task=task,
        policy=policy,
        episodes=n,
        subtask_success={sid: sum(e.done[sid] for e in episodes) / max(1, n) for sid in ids},
        chain_success=chains / max(1, n),
        chain_ci95=wilson_interval(chains, n),
        mean_completed=float(np.mean([e.completed for e in episodes])) if n else 0.0,
        mean_steps=float(np.mean([e.steps for e in episodes])) if n else 0.0,
        seeds=[e.seed for e in episodes],
        per_episode=[
            {"seed": e.seed, "done": e.done, "steps": e.steps, "attempts": [asdict(a) for a in e.attempts]}
            for e in episodes
        ],
    )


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
    from skillchain.skills.evaluate import write_video

    frames: list[np.ndarray] = []
    episodes = []
    for i, s in enumerate(tqdm(seeds, desc=f"eval {executor.spec.name}", disable=not progress)):
        if video is not None and camera is not None and i < video_episodes:
            episodes.append(camera.run(int(s), on_step=_film(camera, frames)))
        else:
            episodes.append(executor.run(int(s)))
    if video is not None:
        write_video(video, frames, fps=executor.spec.scene.control_freq)
    return summarise(executor.spec.name, policy, episodes)


def _film(executor: ChainExecutor, frames: list[np.ndarray]) -> Callable[[WorldState], None]:
    """A step hook that appends a frame of ``executor``'s scene to ``frames``."""

    def hook(_state: WorldState) -> None:
        frames.append(executor.scene.render())

    return hook


def plot_subtasks(results: Sequence[TaskEvalResult], path: Path) -> None:
    """A bar chart of per-subtask success (and the full chain) for one or more policies."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    ids = list(results[0].subtask_success) + ["full chain"]
    width = 0.8 / len(results)
    fig, ax = plt.subplots(figsize=(max(6.0, 0.9 * len(ids)), 3.6))
    for k, r in enumerate(results):
        vals = [*r.subtask_success.values(), r.chain_success]
        ax.bar(np.arange(len(ids)) + k * width, vals, width, label=f"{r.policy} ({r.episodes} ep)")
    ax.set_xticks(np.arange(len(ids)) + width * (len(results) - 1) / 2, ids, rotation=30, ha="right")
    ax.set_ylim(0, 1.05)
    ax.set_ylabel("episodes completed")
    ax.set_title(f"{results[0].task}: success per subtask")
    ax.legend(loc="lower left", fontsize=8)
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=120)
    plt.close(fig)
