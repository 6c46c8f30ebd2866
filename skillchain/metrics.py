"""Outcomes and metrics: how an attempt ended, what an episode did, and their summaries.

Pure data and arithmetic (no simulator, no plotting), at the bottom of the package so that
executors, envs, trainers and reports all share one vocabulary: an :class:`Outcome` per skill
run, an :class:`Attempt` per subtask run, a :class:`TaskEpisode` per episode, and the summaries
:class:`TaskEvalResult` and :class:`SkillEvalResult` with Wilson intervals.
"""

from __future__ import annotations

import enum
import json
import math
from collections.abc import Mapping, Sequence
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np


def wilson_interval(successes: int, n: int, z: float = 1.959964) -> tuple[float, float]:
    """Wilson score interval for a binomial proportion (95% by default).

    Args:
        successes: Number of successes.
        n: Number of trials.
        z: Normal quantile of the confidence level.

    Returns:
        ``(low, high)``; ``(0.0, 1.0)`` when ``n`` is 0.
    """
    if n <= 0:
        return 0.0, 1.0
    if not 0 <= successes <= n:
        raise ValueError(f"successes must be in [0, {n}], got {successes}")
    p = successes / n
    denom = 1 + z * z / n
    centre = (p + z * z / (2 * n)) / denom
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / denom
    return max(0.0, centre - half), min(1.0, centre + half)


class Outcome(enum.StrEnum):
    """How one run of a subtask's skill ended (its JSON form is the value)."""

    SUCCESS = "success"
    """The subtask's success predicate held when the skill stopped."""
    FAILURE = "failure"
    """The skill's failure predicate ended it."""
    TIMEOUT = "timeout"
    """Its step budget ran out."""
    UNMET = "unmet"
    """The skill succeeded but the subtask's own predicate does not hold."""
    CANNOT_START = "cannot_start"
    """Its initiation set refused the state."""
    INVALID = "invalid"
    """A high level chose a subtask its mask did not allow; nothing ran."""
    SIM_UNSTABLE = "sim_unstable"
    """The simulation diverged during the run (MuJoCo reset it)."""

    @classmethod
    def of_run(
        cls, subtask_done: bool, skill_succeeded: bool, skill_failed: bool, unstable: bool = False
    ) -> Outcome:
        """The outcome of a skill run that started (the one place attempts are classified)."""
        if unstable:
            return cls.SIM_UNSTABLE
        if subtask_done:
            return cls.SUCCESS
        if skill_succeeded:
            return cls.UNMET
        return cls.FAILURE if skill_failed else cls.TIMEOUT


@dataclass(frozen=True)
class Attempt:
    """One run of one subtask's skill.

    Attributes:
        subtask: Subtask id.
        success: Whether the subtask's success predicate held when the skill stopped.
        outcome: How it ended.
        steps: Control steps used.
    """

    subtask: str
    success: bool
    outcome: Outcome
    steps: int


@dataclass
class TaskEpisode:
    """How one episode of a task went.

    Attributes:
        seed: The episode's reset seed.
        done: Completion flag per subtask, in declaration order.
        attempts: Every skill run, in order.
        steps: Control steps of the whole episode.
        goal_met: Whether the task's goal predicate held at the end (None: the task has none,
            and success is every subtask done).
        valid_actions: A high level's number of valid actions at each decision (None for the
            executors and flat policies).
        disturbance: In a recovery evaluation, what was disturbed in this episode (``applied``,
            ``decision``, ``kind``, ``object``, ``undone``, ``redone``); None if it was not drawn.
    """

    seed: int
    done: dict[str, bool]
    attempts: list[Attempt] = field(default_factory=list)
    steps: int = 0
    goal_met: bool | None = None
    valid_actions: list[int] | None = None
    disturbance: dict[str, Any] | None = None

    @property
    def decisions(self) -> int | None:
        """A high level's decisions in this episode (None for the executors)."""
        return None if self.valid_actions is None else len(self.valid_actions)

    @property
    def completed(self) -> int:
        """Number of subtasks completed."""
        return sum(self.done.values())

    @property
    def success(self) -> bool:
        """Whether the goal predicate held at the end, or (without one) every subtask was
        completed."""
        return self.goal_met if self.goal_met is not None else all(self.done.values())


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
        controller_impl: Who computed the arm's control (``fast`` or ``robosuite``).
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
    controller_impl: str = ""
    retries: list[dict[str, Any]] = field(default_factory=list)
    """Episodes whose worker died and that ran again on another (``seed``, ``error``)."""
    mean_decisions: float | None = None
    """A high level's mean decisions per episode (None for the executors)."""
    mean_valid_actions: float | None = None
    """A high level's mean number of valid actions per decision, over every decision."""
    min_episode_valid_actions: float | None = None
    """The lowest per-episode mean of valid actions per decision: 1.0 means that in some
    episode the mask left a single choice at every decision (it rebuilt the chain)."""
    recovery: dict[str, Any] | None = None
    """With disturbances (:func:`recovery_summary`): success with and without, and redone."""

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
        per_episode=[_episode_record(e) for e in episodes],
        **_decision_stats(episodes),
    )


def _decision_stats(episodes: Sequence[TaskEpisode]) -> dict[str, Any]:
    """Decisions and valid actions of a high level's episodes (nothing for the executors)."""
    counts = [e.valid_actions for e in episodes if e.valid_actions]
    if not counts or len(counts) != len(episodes):
        return {}
    out: dict[str, Any] = {
        "mean_decisions": float(np.mean([len(c) for c in counts])),
        "mean_valid_actions": float(np.mean([v for c in counts for v in c])),
        "min_episode_valid_actions": float(min(np.mean(c) for c in counts)),
    }
    if any(e.disturbance is not None for e in episodes):
        out["recovery"] = recovery_summary(episodes)
    return out


def recovery_summary(episodes: Sequence[TaskEpisode]) -> dict[str, Any]:
    """Success with and without a disturbance (applied ones only), with Wilson intervals,
    and how many disturbed episodes redid an undone subtask and still succeeded."""
    hit = [e for e in episodes if e.disturbance is not None and e.disturbance.get("applied")]
    calm = [e for e in episodes if e.disturbance is None or not e.disturbance.get("applied")]
    ok_hit, ok_calm = sum(e.success for e in hit), sum(e.success for e in calm)
    redone = sum(bool(e.disturbance and e.disturbance.get("redone")) and e.success for e in hit)
    return {
        "drawn": sum(e.disturbance is not None for e in episodes),
        "disturbed": len(hit),
        "undone_something": sum(bool(e.disturbance and e.disturbance.get("undone")) for e in hit),
        "success_disturbed": ok_hit / len(hit) if hit else None,
        "success_disturbed_ci95": wilson_interval(ok_hit, len(hit)) if hit else None,
        "success_undisturbed": ok_calm / len(calm) if calm else None,
        "success_undisturbed_ci95": wilson_interval(ok_calm, len(calm)) if calm else None,
        "redone_and_succeeded": redone,
    }


def _episode_record(e: TaskEpisode) -> dict[str, Any]:
    """One episode in an evaluation's JSON (``goal_met`` only for a task with a goal predicate)."""
    out: dict[str, Any] = {"seed": e.seed, "done": e.done, "steps": e.steps}
    out["attempts"] = [asdict(a) for a in e.attempts]
    if e.goal_met is not None:
        out["goal_met"] = e.goal_met
    if e.valid_actions is not None:
        out["valid_actions"] = e.valid_actions
    if e.disturbance is not None:
        out["disturbance"] = e.disturbance
    return out


@dataclass
class SkillEvalResult:
    """Outcome of evaluating one skill."""

    skill: str
    policy: str
    episodes: int
    successes: int
    success_rate: float
    ci95: tuple[float, float]
    mean_length: float
    mean_return: float
    seed: int
    failures: int = 0
    predecessor_failures: int = 0
    sim_timestep: float = 0.0
    controller_impl: str = ""
    """Who computed the arm's control (``fast`` or ``robosuite``; see ``SceneSpec``)."""
    retries: list[dict[str, Any]] = field(default_factory=list)
    """Episodes whose worker died and that ran again on another (``seed``, ``error``)."""
    mean_decisions: float | None = None
    """A high level's mean decisions per episode (None for the executors)."""
    mean_valid_actions: float | None = None
    """A high level's mean number of valid actions per decision, over every decision."""
    min_episode_valid_actions: float | None = None
    """The lowest per-episode mean of valid actions per decision: 1.0 means that in some
    episode the mask left a single choice at every decision (it rebuilt the chain)."""
    recovery: dict[str, Any] | None = None
    """With disturbances (:func:`recovery_summary`): success with and without, and redone."""
    episode_success: list[bool] = field(default_factory=list)
    sim_unstable: int = 0
    """Episodes a diverged simulation ended (counted as failures of the skill)."""

    def to_json(self, path: Path) -> None:
        """Writes the result as JSON (creating parent folders)."""
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(json.dumps(asdict(self), indent=2) + "\n")

    def summary(self) -> str:
        """One line: rate, interval, counts."""
        lo, hi = self.ci95
        return (
            f"{self.skill} [{self.policy}]: success {self.success_rate:.1%} "
            f"(95% CI {lo:.1%}–{hi:.1%}), {self.successes}/{self.episodes} episodes, "
            f"mean length {self.mean_length:.1f} steps"
        )
