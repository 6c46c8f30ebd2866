"""Oracle demonstrations, written into an SB3 replay buffer before training."""

from __future__ import annotations

from typing import Any

import numpy as np

from skillchain.skills.env import SkillEnv


def _batch(obs: Any) -> Any:
    if isinstance(obs, dict):
        return {k: np.asarray(v)[None] for k, v in obs.items()}
    return np.asarray(obs)[None]


def add_transition(
    buffer: Any,
    obs: Any,
    next_obs: Any,
    action: np.ndarray,
    reward: float,
    terminated: bool,
    truncated: bool,
    info: dict[str, Any],
) -> None:
    """Adds one single-env transition to an SB3 buffer.

    Time-limit ends are marked ``TimeLimit.truncated`` so SB3 still bootstraps through them.
    """
    buffer.add(
        _batch(obs),
        _batch(next_obs),
        np.asarray(action, dtype=np.float32)[None],
        np.array([reward], dtype=np.float32),
        np.array([terminated or truncated]),
        [{**info, "TimeLimit.truncated": truncated and not terminated}],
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
    transitions = successes = 0
    for _ in range(episodes):
        obs, _ = env.reset(seed=int(rng.integers(2**31)))
        done = False
        info: dict[str, Any] = {}
        while not done:
            action = env.oracle_action() + noise * rng.standard_normal(env.action_space.shape)
            action = np.clip(action, -1.0, 1.0).astype(np.float32)
            next_obs, reward, terminated, truncated, info = env.step(action)
            done = terminated or truncated
            for buffer in buffers:
                add_transition(buffer, obs, next_obs, action, float(reward), terminated, truncated, info)
            obs = next_obs
            transitions += 1
        successes += bool(info.get("is_success"))
    return {
        "episodes": float(episodes),
        "transitions": float(transitions),
        "success_rate": successes / episodes if episodes else 0.0,
    }
