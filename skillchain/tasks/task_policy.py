"""Trained task-level policies: building the env an algorithm acts in
(:mod:`~skillchain.tasks.algorithms`), loading a run's policy back, shipping it, and running it
for whole episodes.

``maskable-ppo`` and ``ppo`` act in :class:`~skillchain.tasks.high_level.HighLevelEnv` (one
action = one subtask run to its skill's termination); ``flat-sac`` acts in the task's low-level
:class:`~skillchain.tasks.env.TaskEnv` (one action = one controller command), the ablation
without the hierarchy.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from skillchain import checkpoints
from skillchain.acting_model import load_acting_model
from skillchain.errors import CheckpointError
from skillchain.graph.spec import load_task_spec
from skillchain.metrics import TaskEpisode
from skillchain.paths import REPO, TASKS_DIR, repo_path
from skillchain.sim.spec import ControllerImpl, with_controller_impl
from skillchain.sim.world_state import WorldState
from skillchain.tasks.algorithms import ENV_PARAMS, FLAT_ENV_PARAMS, MODEL_FILE, TaskRunConfig
from skillchain.tasks.env import TaskEnv
from skillchain.tasks.high_level import HighLevelEnv
from skillchain.tasks.recovery import Disturbance


def make_env(
    config: TaskRunConfig, render: bool = False, controller_impl: ControllerImpl | None = None
) -> Any:
    """The env ``config.algo`` acts in (not yet wrapped).

    Args:
        config: The run's config.
        render: Build an offscreen renderer.
        controller_impl: Override the task scene's ``controller_impl``.
    """
    path = repo_path(config.task)  # shipped configs name the task relative to the repository
    task = with_controller_impl(load_task_spec(path), controller_impl) if controller_impl else path
    if not config.algorithm.high_level:
        hp = config.hyperparameters().model_dump()
        return TaskEnv(task, render=render, **{k: hp[k] for k in FLAT_ENV_PARAMS})

    hp = config.hyperparameters().model_dump()
    reward = {k: hp[k] for k in ENV_PARAMS if hp.get(k) is not None}
    return HighLevelEnv(task, actors=config.actors, render=render, **reward)  # type: ignore[arg-type]


@dataclass
class TaskPolicy:
    """A trained task policy and how to act with it.

    Attributes:
        model: Anything with SB3's ``predict``: the algorithm in training, or an
            :class:`~skillchain.acting_model.ActingModel` read back from a run.
        config: The run it comes from.
        source: Path it was loaded from (for reports).
    """

    model: Any
    config: TaskRunConfig
    source: str

    @property
    def high_level(self) -> bool:
        """Whether it acts in :class:`HighLevelEnv` (else in the flat :class:`TaskEnv`)."""
        return bool(self.config.algorithm.high_level)

    def begin(self, seed: int) -> None:
        """Called at every episode's start (a trained policy is deterministic: nothing to do)."""

    def act(self, env: Any, obs: np.ndarray) -> Any:
        """The deterministic action for ``obs`` (masked for MaskablePPO)."""
        if self.config.algorithm.masked:
            action, _ = self.model.predict(obs, action_masks=env.action_masks(), deterministic=True)
        else:
            action, _ = self.model.predict(obs, deterministic=True)
        return action


SCRIPTED: tuple[str, ...] = ("first-valid", "random-valid")
"""The high levels that need no training (``evaluate --policy``), the baselines of a trained one."""
_RANDOM_KEY = 0x52414E44  # mixed into the episode seed: the random policy's own stream


@dataclass
class ScriptedPolicy:
    """A high level without training, acting in :class:`HighLevelEnv` by its mask.

    ``first-valid`` runs the first subtask the mask allows, in file order (what the chain
    executor does, without spending tries on subtasks that cannot start); ``random-valid``
    draws uniformly among them, from a generator seeded by the episode's seed (so serial and
    parallel evaluations agree).

    Attributes:
        name: One of :data:`SCRIPTED`.
        task: The task's path.
        actors: Who runs a chosen skill (``skills``, ``mixed``, ``oracle``).
    """

    name: str
    task: str
    actors: str = "skills"

    def __post_init__(self) -> None:
        if self.name not in SCRIPTED:
            raise ValueError(f"scripted policy {self.name!r}: one of {list(SCRIPTED)}")
        self._rng = np.random.default_rng()

    @property
    def source(self) -> str:
        return f"{self.name} ({self.actors})"

    @property
    def high_level(self) -> bool:
        return True

    def begin(self, seed: int) -> None:
        """Reseeds ``random-valid``'s generator from the episode's seed."""
        self._rng = np.random.default_rng([seed, _RANDOM_KEY])

    def act(self, env: Any, obs: np.ndarray) -> int:
        """The first valid action, or a uniformly drawn one (0 when none is valid: the env
        ends such an episode as a dead end before asking)."""
        valid = np.flatnonzero(env.action_masks())
        if not valid.size:
            return 0
        return int(valid[0] if self.name == "first-valid" else self._rng.choice(valid))

    def make_env(self, controller_impl: ControllerImpl | None = None, render: bool = False) -> HighLevelEnv:
        """The env it acts in."""
        path = repo_path(self.task)
        task = with_controller_impl(load_task_spec(path), controller_impl) if controller_impl else path
        return HighLevelEnv(task, actors=self.actors, render=render)  # type: ignore[arg-type]


HighLevelPolicy = TaskPolicy | ScriptedPolicy


def load_task_policy(path: Path) -> TaskPolicy:
    """Loads the policy of a ``train-task`` run: ``path`` is the run folder (its final
    ``model.zip``, else its newest checkpoint) or a ``model.zip`` inside one.

    Raises:
        CheckpointError: Nothing loadable there.
    """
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
                return TaskPolicy(load_acting_model(z), config, str(z))
            except Exception as exc:  # a damaged zip: try the next one
                errors.append(f"{z}: {exc}")
    detail = f" ({'; '.join(errors)})" if errors else ""
    raise CheckpointError(f"no loadable task policy under {run_dir}{detail}")


def ship_task_policy(run_dir: Path, dest_root: Path | None = None) -> Path:
    """Installs a finished ``train-task`` run into ``tasks/policies/<task>-<algo>/``: its
    ``model.zip``, ``config.json`` (task path made repository-relative), ``report.md``,
    ``final.json`` and ``curve.png``. A run started ``--init-from`` another takes that run's
    ``config.json``, ``report.md``, ``commands.txt`` and ``eval.jsonl`` along into ``init/`` (its
    ``init_from`` then names that folder), so the shipped policy says how all of it was trained.

    Raises:
        CheckpointError: The run has not finished (no final model or report).
    """
    import shutil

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

    init_from = relative(config.init_from)
    if config.init_from is not None:
        source = Path(config.init_from)
        source = source.parent if source.suffix == ".zip" else source
        init = dest / "init"
        init.mkdir(exist_ok=True)
        for name in ("report.md", "commands.txt", "eval.jsonl", "final.json"):
            if (source / name).exists():
                shutil.copy2(source / name, init / name)
        pre = TaskRunConfig.read(source)
        pre.model_copy(update={"task": relative(pre.task), "curriculum": relative(pre.curriculum)}).write(
            init
        )
        init_from = str((init).relative_to(REPO)) if init.is_relative_to(REPO) else str(init)
    config.model_copy(
        update={
            "task": relative(config.task),
            "curriculum": relative(config.curriculum),
            "init_from": init_from,
        }
    ).write(dest)
    return dest


def run_task_episode(
    env: Any,
    policy: HighLevelPolicy,
    seed: int,
    on_step: Callable[[WorldState], None] | None = None,
    disturbance: Disturbance | None = None,
) -> TaskEpisode:
    """One episode of ``policy`` in ``env`` (made by :func:`make_env`), as the executors
    report theirs: completion flags, the skill runs (high level only) and control steps; for a
    high level also the number of valid actions at each decision.

    Args:
        env: The policy's env.
        policy: The policy.
        seed: Reset seed.
        on_step: Called with every low-level state (e.g. to film the episode).
        disturbance: A scripted disturbance to apply in some episodes (high level only).
    """
    flat = not policy.high_level
    if not flat:
        env.on_step = on_step
    policy.begin(seed)
    obs, info = env.reset(seed=seed)
    plan = None if disturbance is None or flat else disturbance.plan(seed, len(env.subtask_ids))
    steps, valid, record = 0, [], None
    while True:
        if not flat:
            valid.append(int(env.action_masks().sum()))
        obs, _, terminated, truncated, info = env.step(policy.act(env, obs))
        steps += 1
        if flat and on_step is not None:
            on_step(env.scene.state)
        if terminated or truncated:
            break
        if plan is not None and record is None and steps >= plan.after_decision:
            hit = env.disturb(plan.rng)
            if hit is not None:
                obs, record = hit[0], {"applied": True, "decision": steps, **hit[1]}
                if not env.action_masks().any():  # nothing left that may run: a dead end
                    info = env.info_now()
                    break
    if not flat:
        env.on_step = None
    goal_met = info.get("goal_met")  # only a task with a goal predicate has it
    if flat:
        return TaskEpisode(seed=seed, done=dict(info["subtasks"]), steps=steps, goal_met=goal_met)
    if record is not None:
        record["redone"] = [sid for sid in record["undone"] if info["subtasks"][sid]]
    elif plan is not None:
        record = {"applied": False}  # drawn, but nothing was ever placed or held
    return TaskEpisode(
        seed=seed,
        done=dict(info["subtasks"]),
        attempts=list(env.attempts),
        steps=int(info["total_low_level_steps"]),
        goal_met=goal_met,
        valid_actions=valid,
        disturbance=record,
    )


def run_task_episodes(
    env: Any, policy: HighLevelPolicy, seeds: Sequence[int], progress: bool = False
) -> list[TaskEpisode]:
    """:func:`run_task_episode` per seed."""
    from tqdm import tqdm

    return [run_task_episode(env, policy, int(s)) for s in tqdm(seeds, desc="eval", disable=not progress)]
