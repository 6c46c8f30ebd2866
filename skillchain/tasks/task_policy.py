"""Trained task-level policies: the algorithms ``train-task`` offers, building their envs,
loading a run's policy back, and running it for whole episodes.

``maskable-ppo`` and ``ppo`` act in :class:`~skillchain.tasks.high_level.HighLevelEnv` (one
action = one subtask run to its skill's termination); ``flat-sac`` acts in the task's low-level
:class:`~skillchain.tasks.env.TaskEnv` (one action = one controller command), the ablation
without the hierarchy.
"""

from __future__ import annotations

import json
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal

import numpy as np

from skillchain.errors import CheckpointError
from skillchain.sim.world_state import WorldState
from skillchain.tasks.executor import TaskEpisode

Algo = Literal["maskable-ppo", "ppo", "flat-sac"]
ALGOS: tuple[Algo, ...] = ("maskable-ppo", "ppo", "flat-sac")
CONFIG_FILE = "config.json"
MODEL_FILE = "model.zip"


@dataclass(frozen=True)
class TaskRunConfig:
    """What a ``train-task`` run trains; written to ``<run>/config.json`` at its start.

    Attributes:
        task: Path of the task spec.
        algo: One of :data:`ALGOS`.
        actors: Who runs the skills of a high-level action (``skills``, ``mixed``, ``oracle``).
        seed: Training seed.
        timesteps: Budget in the algorithm's steps (decisions for PPO, control steps for flat
            SAC), or None for a wall-time budget only.
        hours: Wall-time budget (across resumes), or None.
        target_success: Stop once an evaluation's full-task success reaches this.
        curriculum: Path of a ``curricula/*.yaml`` backward curriculum, or None.
    """

    task: str
    algo: Algo
    actors: str
    seed: int
    timesteps: int | None
    hours: float | None
    target_success: float | None
    curriculum: str | None = None

    def write(self, run_dir: Path) -> None:
        """Writes the config (atomically)."""
        run_dir.mkdir(parents=True, exist_ok=True)
        tmp = run_dir / (CONFIG_FILE + ".tmp")
        tmp.write_text(json.dumps(self.__dict__, indent=2) + "\n")
        tmp.replace(run_dir / CONFIG_FILE)

    @classmethod
    def read(cls, run_dir: Path) -> TaskRunConfig:
        """Reads ``<run_dir>/config.json``.

        Raises:
            CheckpointError: If the folder is not a ``train-task`` run.
        """
        path = run_dir / CONFIG_FILE
        try:
            return cls(**json.loads(path.read_text()))
        except FileNotFoundError:
            raise CheckpointError(
                f"{run_dir} is not a train-task run (no {CONFIG_FILE}); start one with: "
                "skillchain train-task TASK.yaml --algo maskable-ppo --hours 1"
            ) from None
        except (ValueError, TypeError) as exc:
            raise CheckpointError(f"{path}: unreadable run config ({exc})") from None


def make_env(config: TaskRunConfig, render: bool = False) -> Any:
    """The env ``config.algo`` acts in (not yet wrapped)."""
    from skillchain.paths import repo_path

    task = repo_path(config.task)  # shipped configs name the task relative to the repository
    if config.algo == "flat-sac":
        from skillchain.tasks.env import TaskEnv

        return TaskEnv(task, render=render)
    from skillchain.tasks.high_level import HighLevelEnv

    return HighLevelEnv(task, actors=config.actors, render=render)  # type: ignore[arg-type]


def algo_class(algo: Algo) -> Any:
    """The SB3 class of ``algo``."""
    if algo == "maskable-ppo":
        from sb3_contrib import MaskablePPO

        return MaskablePPO
    if algo == "ppo":
        from stable_baselines3 import PPO

        return PPO
    from stable_baselines3 import SAC

    return SAC


@dataclass
class TaskPolicy:
    """A trained task policy and how to act with it.

    Attributes:
        model: The SB3 model.
        config: The run it comes from.
        source: Path it was loaded from (for reports).
    """

    model: Any
    config: TaskRunConfig
    source: str

    def act(self, env: Any, obs: np.ndarray) -> Any:
        """The deterministic action for ``obs`` (masked for MaskablePPO)."""
        if self.config.algo == "maskable-ppo":
            action, _ = self.model.predict(obs, action_masks=env.action_masks(), deterministic=True)
        else:
            action, _ = self.model.predict(obs, deterministic=True)
        return action


def load_task_policy(path: Path) -> TaskPolicy:
    """Loads the policy of a ``train-task`` run: ``path`` is the run folder (its final
    ``model.zip``, else its newest checkpoint) or a ``model.zip`` inside one.

    Raises:
        CheckpointError: Nothing loadable there.
    """
    from skillchain import checkpoints

    run_dir = path.parent if path.suffix == ".zip" else path
    if run_dir.name.startswith("step_"):  # a checkpoint folder's model
        run_dir = run_dir.parent.parent
    config = TaskRunConfig.read(run_dir)
    if path.suffix == ".zip":
        zips = [path]
    else:
        zips = [run_dir / MODEL_FILE] + [
            c.path / MODEL_FILE for c in checkpoints.candidates(run_dir / "checkpoints")
        ]
    errors = []
    for z in zips:
        if z.exists():
            try:
                return TaskPolicy(algo_class(config.algo).load(z, device="cpu"), config, str(z))
            except Exception as exc:  # a damaged zip: try the next one
                errors.append(f"{z}: {exc}")
    detail = f" ({'; '.join(errors)})" if errors else ""
    raise CheckpointError(f"no loadable task policy under {run_dir}{detail}")


def ship_task_policy(run_dir: Path, dest_root: Path | None = None) -> Path:
    """Installs a finished ``train-task`` run into ``tasks/policies/<task>-<algo>/``: its
    ``model.zip``, ``config.json`` (task path made repository-relative), ``report.md``,
    ``final.json`` and ``curve.png``.

    Raises:
        CheckpointError: The run has not finished (no final model or report).
    """
    import shutil

    from skillchain.paths import REPO, TASKS_DIR

    config = TaskRunConfig.read(run_dir)
    missing = [f for f in (MODEL_FILE, "final.json", "report.md") if not (run_dir / f).exists()]
    if missing:
        raise CheckpointError(f"{run_dir} has not finished (missing {', '.join(missing)}); resume it first")
    dest = (dest_root or TASKS_DIR / "policies") / f"{Path(config.task).stem}-{config.algo}"
    dest.mkdir(parents=True, exist_ok=True)
    for name in (MODEL_FILE, "final.json", "report.md", "curve.png"):
        if (run_dir / name).exists():
            shutil.copy2(run_dir / name, dest / name)

    def relative(path: str | None) -> str | None:
        if path is None or not Path(path).is_absolute() or not Path(path).is_relative_to(REPO):
            return path
        return str(Path(path).relative_to(REPO))

    TaskRunConfig(
        **{**config.__dict__, "task": relative(config.task), "curriculum": relative(config.curriculum)}
    ).write(dest)
    return dest


def run_episode(
    policy: TaskPolicy, env: Any, seed: int, on_step: Callable[[WorldState], None] | None = None
) -> TaskEpisode:
    """One episode of ``policy`` in ``env`` (made by :func:`make_env`), as the executors
    report theirs: completion flags, the skill runs (high level only) and control steps.

    Args:
        policy: The policy.
        env: Its env.
        seed: Reset seed.
        on_step: Called with every low-level state (e.g. to film the episode).
    """
    flat = policy.config.algo == "flat-sac"
    if not flat:
        env.on_step = on_step
    obs, info = env.reset(seed=seed)
    steps = 0
    while True:
        obs, _, terminated, truncated, info = env.step(policy.act(env, obs))
        steps += 1
        if flat and on_step is not None:
            on_step(env.scene.state)
        if terminated or truncated:
            break
    if not flat:
        env.on_step = None
    if policy.config.algo == "flat-sac":
        return TaskEpisode(seed=seed, done=dict(info["subtasks"]), steps=steps)
    return TaskEpisode(
        seed=seed,
        done=dict(info["subtasks"]),
        attempts=list(env.attempts),
        steps=int(info["total_low_level_steps"]),
    )


def run_episodes(
    policy: TaskPolicy, env: Any, seeds: Sequence[int], progress: bool = False
) -> list[TaskEpisode]:
    """:func:`run_episode` per seed."""
    from tqdm import tqdm

    return [run_episode(policy, env, int(s)) for s in tqdm(seeds, desc="eval", disable=not progress)]
