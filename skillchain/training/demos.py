"""Oracle demonstrations, written into an SB3 replay buffer before training."""

from __future__ import annotations

from typing import Any

import numpy as np

from skillchain.sim.world_state import WorldState
from skillchain.skills.base import Skill
from skillchain.skills.env import SkillEnv
from skillchain.skills.rollout import Transition, rollout


def _stack(values: list[Any]) -> Any:
    if isinstance(values[0], dict):
        return {k: np.stack([np.asarray(v[k]) for v in values]) for k in values[0]}
    return np.stack([np.asarray(v) for v in values])


def _write_row(buffer: Any, row: list[tuple[Transition, np.ndarray | None]]) -> None:
    """One ``buffer.add`` of len(row) transitions, one per env column.

    Time-limit ends are marked ``TimeLimit.truncated`` so SB3 still bootstraps through them.
    """
    steps = [s for s, _ in row]
    buffer.add(
        _stack([s.obs for s in steps]),
        _stack([s.next_obs for s in steps]),
        np.stack([np.asarray(s.action if a is None else a, dtype=np.float32) for s, a in row]),
        np.array([s.reward for s in steps], dtype=np.float32),
        np.array([s.terminated or s.truncated for s in steps]),
        [{**s.info, "TimeLimit.truncated": s.truncated and not s.terminated} for s in steps],
    )


class BufferWriter:
    """Adds single transitions (demonstrations, DAgger's) to an SB3 buffer.

    A buffer of ``n_envs`` K > 1 (vectorised training) stores rows of K transitions; the
    writer fills each row with K consecutive transitions, so the demonstrations keep the
    share of the samples they have with one env (one copy each, not one per column).
    :meth:`flush` completes a last, partial row by repeating its own transitions.

    Args:
        buffer: An SB3 ``ReplayBuffer`` (or ``HerReplayBuffer`` with one env).
    """

    def __init__(self, buffer: Any) -> None:
        self.buffer = buffer
        self.width = int(getattr(buffer, "n_envs", 1))
        self.row: list[tuple[Transition, np.ndarray | None]] = []

    def add(self, step: Transition, action: np.ndarray | None = None) -> None:
        """Adds ``step`` (with ``action`` in place of the executed one, e.g. an oracle's label)."""
        self.row.append((step, action))
        if len(self.row) == self.width:
            _write_row(self.buffer, self.row)
            self.row = []

    def flush(self) -> None:
        """Writes a partial last row, padded with its own transitions."""
        if self.row:
            _write_row(self.buffer, [self.row[k % len(self.row)] for k in range(self.width)])
            self.row = []


def add_demonstrations(
    env: SkillEnv, buffers: list[Any], episodes: int, noise: float, rng: np.random.Generator
) -> dict[str, float]:
    """Runs the noisy oracle for ``episodes`` episodes and adds every transition to the buffers.

    Args:
        env: A skill env (not the training env, so its episode stream is untouched).
        buffers: SB3 ``ReplayBuffer`` / ``HerReplayBuffer`` objects (see :class:`BufferWriter`).
        episodes: Number of demonstration episodes.
        noise: Std of Gaussian noise added to the oracle's actions.
        rng: Source of the episode seeds and the action noise.

    Returns:
        ``{"episodes", "transitions", "success_rate"}`` of the demonstrations.
    """

    def noisy_oracle(skill: Skill, state: WorldState) -> np.ndarray:
        # The oracle's action as the float32 a policy would emit, then the noise.
        action = skill.oracle(state).astype(np.float32) + noise * rng.standard_normal(env.action_space.shape)
        return np.clip(action, -1.0, 1.0).astype(np.float32)

    writers = [BufferWriter(b) for b in buffers]

    def record(step: Transition) -> None:
        for writer in writers:
            writer.add(step)

    runs = [rollout(env, noisy_oracle, int(rng.integers(2**31)), on_step=record) for _ in range(episodes)]
    for writer in writers:
        writer.flush()
    return {
        "episodes": float(episodes),
        "transitions": float(sum(r.steps for r in runs)),
        "success_rate": sum(r.success for r in runs) / episodes if episodes else 0.0,
    }
