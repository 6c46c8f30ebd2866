"""The algorithms ``train-task`` offers and a run's config (``config.json``): which algorithm,
on which task, with which actors, budgets and hyperparameters.

Kept apart from the envs and models so that the command line checks a request before it imports
a simulator or a learning library.
"""

from __future__ import annotations

import json
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any, ClassVar, Literal

from pydantic import ConfigDict, Field, ValidationError, model_validator

from skillchain.checkpoints import write_atomic
from skillchain.errors import CheckpointError
from skillchain.specio import FrozenModel

Algo = Literal["maskable-ppo", "ppo", "flat-sac"]
CONFIG_FILE = "config.json"
MODEL_FILE = "model.zip"


class PPOParams(FrozenModel):
    """PPO's hyperparameters for the high level (SB3 names). A high-level episode is ~10-40
    decisions of seconds each: small rollouts, many epochs."""

    model_config = ConfigDict(allow_inf_nan=False)

    n_steps: int = Field(64, ge=2)
    batch_size: int = Field(32, ge=1)
    n_epochs: int = Field(10, ge=1)
    learning_rate: float = Field(3e-4, gt=0)
    gamma: float = Field(0.99, gt=0, le=1)
    ent_coef: float = Field(0.01, ge=0)
    net_arch: tuple[int, ...] = (64, 64)
    completion_bonus: float | None = Field(None, ge=0)
    """The high-level env's reward for completing the task (not PPO's: passed to the env);
    None: the env's default (see :class:`~skillchain.tasks.high_level.HighLevelEnv`)."""
    step_cost: float = Field(1e-3, ge=0)
    """The high-level env's cost per low-level control step a skill used (also the env's)."""
    end_when_impossible: bool = True
    """The high-level env ends an episode once its task can no longer be completed (the env's
    ``end_when_impossible``); False trains as before 2026-12-25."""


ENV_PARAMS = ("completion_bonus", "step_cost", "end_when_impossible")
"""Hyperparameters that shape the high-level env's reward rather than the learner."""
FLAT_ENV_PARAMS = ("completion_bonus", "reward_scale")
"""Hyperparameters of the flat baseline that shape its env's reward."""


class FlatSACParams(FrozenModel):
    """SAC's hyperparameters for the flat baseline (SB3 names), its reward and its oracle
    demonstrations.

    The demonstrations are whole tasks played by the oracles in the flat env (their actions
    are the controller commands the skills' oracles give, with the hand's rotation filled in),
    seeded into the replay buffer, cloned for ``bc_steps`` before online training and kept in
    a buffer of their own for a Q-filtered BC term (``bc_weight``), as the skills are trained.
    """

    model_config = ConfigDict(allow_inf_nan=False)

    learning_starts: int = Field(1_000, ge=0)
    buffer_size: int = Field(300_000, ge=1)
    batch_size: int = Field(256, ge=1)
    gamma: float = Field(0.99, gt=0, le=1)
    net_arch: tuple[int, ...] = (256, 256)
    reward_scale: float = Field(1.0, gt=0)
    """Multiplies the flat env's reward (+1 per subtask done, the completion bonus)."""
    completion_bonus: float = Field(5.0, ge=0)
    """The flat env's reward for completing the task."""
    demo_transitions: int = Field(0, ge=0)
    """Oracle transitions collected before training (0: none, plain SAC)."""
    demo_noise: float = Field(0.1, ge=0)
    """Std of the Gaussian noise on the oracle's controller commands."""
    demo_order_from: str | None = None
    """An evaluation JSON (``skillchain evaluate --json``, e.g. a shipped high level's
    ``final.json``) whose successful episodes give the orders the demonstrations play the
    subtasks in (one drawn per demonstration); None: the task file's order."""
    bc_steps: int = Field(0, ge=0)
    """Behaviour-cloning steps on the demonstrations before online training."""
    bc_weight: float = Field(0.0, ge=0)
    """Weight of the Q-filtered BC term on the demonstrations in every actor update."""

    SB3_EXCLUDE: ClassVar[tuple[str, ...]] = (
        "reward_scale",
        "completion_bonus",
        "demo_transitions",
        "demo_noise",
        "demo_order_from",
        "bc_steps",
    )
    """Fields that are not SB3's (the env's reward, the demonstrations)."""


@dataclass(frozen=True)
class Algorithm:
    """One algorithm ``train-task`` offers: what it acts in and how it is trained.

    Attributes:
        name: Its ``--algo`` name.
        sb3_class: Imports and returns its SB3 class (imported on use: SB3 is slow to import).
        high_level: Acts in the high-level env (one action = one subtask); else in the task's
            low-level env (one action = one controller command).
        masked: Reads the high-level env's action masks.
        off_policy: Keeps a replay buffer (saved in checkpoints), and may checkpoint at any
            step; on-policy algorithms checkpoint between rollouts.
        params: Its hyperparameters, with the defaults ``train-task`` uses.
        default_eval_every: Algorithm steps between validation evaluations by default.
    """

    name: Algo
    sb3_class: Callable[[], Any]
    high_level: bool
    masked: bool
    off_policy: bool
    params: type[FrozenModel]
    default_eval_every: int

    def make(
        self, env: Any, hparams: FrozenModel, *, seed: int, tensorboard: Path | None, cls: Any = None
    ) -> Any:
        """A fresh model on ``env`` with ``hparams`` (an instance of :attr:`params`), of
        ``cls`` (a subclass of :attr:`sb3_class` that takes more keywords) or the SB3 class."""
        skip = set(ENV_PARAMS) | set(getattr(hparams, "SB3_EXCLUDE", ()))
        kwargs = {k: v for k, v in hparams.model_dump().items() if k not in skip}
        kwargs["policy_kwargs"] = {"net_arch": list(kwargs.pop("net_arch"))}
        log = str(tensorboard) if tensorboard is not None else None
        cls = cls or self.sb3_class()
        return cls("MlpPolicy", env, tensorboard_log=log, seed=seed, device="cpu", **kwargs)


def _maskable_ppo() -> Any:
    from sb3_contrib import MaskablePPO

    return MaskablePPO


def _ppo() -> Any:
    from stable_baselines3 import PPO

    return PPO


def _sac() -> Any:
    from stable_baselines3 import SAC

    return SAC


ALGORITHMS: dict[str, Algorithm] = {
    a.name: a
    for a in (
        Algorithm("maskable-ppo", _maskable_ppo, True, True, False, PPOParams, 100),
        Algorithm("ppo", _ppo, True, False, False, PPOParams, 100),
        Algorithm("flat-sac", _sac, False, False, True, FlatSACParams, 20_000),
    )
}
"""The algorithms of ``train-task``, by ``--algo`` name."""
ALGOS: tuple[str, ...] = tuple(ALGORITHMS)


class TaskRunConfig(FrozenModel):
    """What a ``train-task`` run trains; written to ``<run>/config.json`` at its start.

    Attributes:
        task: Path of the task spec.
        algo: One of :data:`ALGOS`.
        actors: Who runs the skills of a high-level action (``skills``, ``mixed``, ``oracle``).
        seed: Training seed.
        timesteps: Budget in the algorithm's steps (decisions for PPO, control steps for flat
            SAC), or None for a wall-time budget only.
        hours: Wall-time budget (across resumes), or None.
        low_level_steps: Budget in low-level control steps (the skills' steps for a high level,
            the learner's own for flat SAC), the backward curriculum's fast-forward steps
            counted in; or None. The same number makes a high level and a flat learner
            comparable.
        target_success: Stop once an evaluation's full-task success reaches this.
        curriculum: Path of a ``curricula/*.yaml`` backward curriculum, or None.
        hparams: Hyperparameters that differ from the algorithm's defaults
            (:attr:`Algorithm.params`).
        controller_impl: Who computed the arm's control when the run was created (runs from
            before the fast controller: robosuite's).
        n_envs: Training envs, each in its own process (SB3's ``SubprocVecEnv``); PPO's
            ``n_steps`` is per env, so a rollout is ``n_envs × n_steps`` decisions.
        init_from: The policy (a ``train-task`` run folder or model.zip) whose network weights
            the run starts from, e.g. a high level trained with oracle actors; None: random.
    """

    file_name: ClassVar[str] = CONFIG_FILE

    task: str
    algo: Algo
    actors: str
    seed: int
    timesteps: int | None
    hours: float | None
    target_success: float | None
    low_level_steps: int | None = Field(None, ge=1)
    curriculum: str | None = None
    hparams: dict[str, Any] = Field(default_factory=dict)
    controller_impl: str = "robosuite"
    n_envs: int = Field(1, ge=1)
    init_from: str | None = None

    @model_validator(mode="after")
    def _check_n_envs(self) -> TaskRunConfig:
        if self.n_envs > 1 and self.curriculum is not None:
            raise ValueError("--n-envs > 1 with --curriculum: the backward curriculum runs in one env")
        if self.n_envs > 1 and self.algorithm.off_policy:
            raise ValueError(
                f"--n-envs > 1 is for the on-policy algorithms (ppo, maskable-ppo), not {self.algo}"
            )
        return self

    def has_budget(self) -> bool:
        """Whether any budget is set (``timesteps``, ``hours`` or ``low_level_steps``)."""
        return any(b is not None for b in (self.timesteps, self.hours, self.low_level_steps))

    @property
    def algorithm(self) -> Algorithm:
        """The algorithm's entry in :data:`ALGORITHMS`."""
        return ALGORITHMS[self.algo]

    def hyperparameters(self) -> FrozenModel:
        """The algorithm's hyperparameters: its defaults with :attr:`hparams` applied."""
        return self.algorithm.params.model_validate(self.hparams)

    def dump(self) -> str:
        """``config.json``'s text."""
        return json.dumps(self.model_dump(mode="json"), indent=2) + "\n"

    def write(self, run_dir: Path) -> None:
        """Writes ``config.json`` into ``run_dir`` (atomically)."""
        write_atomic(run_dir / CONFIG_FILE, self.dump())

    @classmethod
    def parse(cls, path: Path) -> TaskRunConfig:
        """Reads a ``config.json``.

        Raises:
            CheckpointError: If it is unreadable.
        """
        try:
            return cls.model_validate(json.loads(path.read_text()))
        except (ValueError, ValidationError) as exc:
            raise CheckpointError(f"{path}: unreadable run config ({str(exc).splitlines()[0]})") from None

    @classmethod
    def read(cls, run_dir: Path) -> TaskRunConfig:
        """Reads ``<run_dir>/config.json``.

        Raises:
            CheckpointError: If the folder is not a ``train-task`` run.
        """
        path = run_dir / CONFIG_FILE
        if not path.exists():
            raise CheckpointError(
                f"{run_dir} is not a train-task run (no {CONFIG_FILE}); start one with: "
                "skillchain train-task TASK.yaml --algo maskable-ppo --hours 1"
            )
        return cls.parse(path)
