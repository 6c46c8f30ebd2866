"""Evaluating a task: success per subtask and per full chain, as a table, JSON, plot and video."""

from __future__ import annotations

import json
from collections.abc import Callable, Mapping, Sequence
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from tqdm import tqdm

from skillchain.eval.stats import wilson_interval
from skillchain.graph.spec import TaskSpec
from skillchain.sim.world_state import WorldState
from skillchain.tasks.executor import ChainExecutor, TaskEpisode
from skillchain.tasks.task_policy import TaskPolicy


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
        full_success_rate: ``chain_success`` (the name the JSON report promises).
        subtasks: Per subtask, in declaration order: ``id``, ``reached`` (share of episodes in
            which every subtask it depends on was completed, so it could start), ``succeeded``
            (share completed), ``conditional`` (succeeded / reached) and ``cumulative`` (share
            of episodes in which it and every subtask declared before it were completed).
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
    full_success_rate: float = 0.0
    subtasks: list[dict[str, Any]] = field(default_factory=list)
    seeds: list[int] = field(default_factory=list)
    per_episode: list[dict[str, Any]] = field(default_factory=list)

    def write_json(self, path: Path) -> None:
        """Writes the result (with every episode) as JSON."""
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(json.dumps(asdict(self), indent=2) + "\n")


def subtask_rows(
    episodes: Sequence[TaskEpisode], after: Mapping[str, Sequence[str]] | None = None
) -> list[dict[str, Any]]:
    """Reached / succeeded / conditional / cumulative per subtask (see :class:`TaskEvalResult`).

    Args:
        episodes: The episodes.
        after: Each subtask's dependencies; without them a subtask counts as reached when it
            was attempted.
    """
    n = max(1, len(episodes))
    ids = list(episodes[0].done) if episodes else []
    rows = []
    for k, sid in enumerate(ids):
        if after is not None:
            reached = sum(all(e.done[d] for d in after[sid]) for e in episodes)
        else:
            reached = sum(any(a.subtask == sid for a in e.attempts) or e.done[sid] for e in episodes)
        succeeded = sum(e.done[sid] for e in episodes)
        cumulative = sum(all(e.done[i] for i in ids[: k + 1]) for e in episodes)
        rows.append(
            {
                "id": sid,
                "reached": reached / n,
                "succeeded": succeeded / n,
                "conditional": succeeded / reached if reached else 0.0,
                "cumulative": cumulative / n,
            }
        )
    return rows


def subtask_table(res: TaskEvalResult) -> str:
    """A markdown table of :attr:`TaskEvalResult.subtasks` and the full task's success."""
    lines = [
        "| subtask | reached | succeeded | success when reached | cumulative |",
        "|---|---|---|---|---|",
    ]
    for r in res.subtasks:
        rates = " | ".join(f"{r[k]:.1%}" for k in ("reached", "succeeded", "conditional", "cumulative"))
        lines.append(f"| `{r['id']}` | {rates} |")
    lo, hi = res.chain_ci95
    lines.append(f"| **full task** | | {res.chain_success:.1%} (95% CI {lo:.1%}–{hi:.1%}) | | |")
    return "\n".join(lines) + "\n"


def summarise(
    task: str,
    policy: str,
    episodes: Sequence[TaskEpisode],
    after: Mapping[str, Sequence[str]] | None = None,
) -> TaskEvalResult:
    """Aggregates episodes into per-subtask and full-chain success.

    Args:
        task: Task name.
        policy: Policy name.
        episodes: The episodes.
        after: Each subtask's dependencies (see :func:`subtask_rows`).
    """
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
        full_success_rate=chains / max(1, n),
        subtasks=subtask_rows(episodes, after),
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
    return summarise(executor.spec.name, policy, episodes, dependencies(executor.spec))


def dependencies(spec: TaskSpec) -> dict[str, tuple[str, ...]]:
    """Each subtask's ``after`` list."""
    return {s.id: tuple(s.after) for s in spec.subtasks}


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
    from skillchain.tasks.task_policy import make_env, run_episode

    env = make_env(policy.config)
    episodes = []
    for i, s in enumerate(tqdm(seeds, desc=f"eval {env.task.name}", disable=not progress)):
        if video is not None and i == 0:
            episodes.append(_filmed_episode(policy, int(s), video))
        else:
            episodes.append(run_episode(policy, env, int(s)))
    result = summarise(env.task.name, policy.source, episodes, dependencies(env.task))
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
    from skillchain.errors import SpecError
    from skillchain.graph.spec import load_task_spec
    from skillchain.paths import repo_path
    from skillchain.tasks.executor import make_actors
    from skillchain.tasks.task_policy import load_task_policy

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
    from skillchain.skills.evaluate import write_video
    from skillchain.tasks.task_policy import make_env, run_episode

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
