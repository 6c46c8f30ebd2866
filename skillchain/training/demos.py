"""Oracle demonstrations, written into an SB3 replay buffer before training."""

from __future__ import annotations

from typing import Any

import numpy as np

from skillchain.sim.world_state import WorldState
from skillchain.skills.base import Skill
from skillchain.skills.env import SkillEnv
from skillchain.skills.rollout import Transition, rollout


def _batch(obs: Any) -> Any:
    if isinstance(obs, dict):
        return {k: np.asarray(v)[None] for k, v in obs.items()}
    return np.asarray(obs)[None]


def add_transition(buffer: Any, step: Transition, action: np.ndarray | None = None) -> None:
    """Adds one single-env transition to an SB3 buffer (with ``action`` in place of the
    executed one, e.g. an oracle's label).

    Time-limit ends are marked ``TimeLimit.truncated`` so SB3 still bootstraps through them.
    """
    buffer.add(
        _batch(step.obs),
        _batch(step.next_obs),
        np.asarray(step.action if action is None else action, dtype=np.float32)[None],
        np.array([step.reward], dtype=np.float32),
        np.array([step.terminated or step.truncated]),
        [{**step.info, "TimeLimit.truncated": step.truncated and not step.terminated}],
    )


def add_demonstrations(
    env: SkillEnv, buffers: list[Any], episodes: int, noise: float, rng: np.random.Generator
) -> dict[str, float]:
    """Runs the noisy oracle for ``episodes`` episodes and adds every transition to the buffers.

    Args:
        env: A skill env (not the training env, so its episode stream is untouched).
        buffers: SB3 ``ReplayBuffer`` / ``HerReplayBuffer`` objects with one env each.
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

    def record(step: Transition) -> None:
        for buffer in buffers:
            add_transition(buffer, step)

    runs = [rollout(env, noisy_oracle, int(rng.integers(2**31)), on_step=record) for _ in range(episodes)]
    return {
        "episodes": float(episodes),
        "transitions": float(sum(r.steps for r in runs)),
        "success_rate": sum(r.success for r in runs) / episodes if episodes else 0.0,
    }
