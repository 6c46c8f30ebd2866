"""Oracle demonstrations, written into an SB3 replay buffer before training."""

from __future__ import annotations

from collections.abc import Callable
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


Transition = Callable[[Any, Any, np.ndarray, float, bool, bool, dict[str, Any]], None]
"""Receives ``(obs, next_obs, action, reward, terminated, truncated, info)`` of each step."""


def rollouts(
    env: SkillEnv,
    episodes: int,
    rng: np.random.Generator,
    act: Callable[[Any], np.ndarray],
    record: Transition,
) -> tuple[int, int]:
    """Runs ``episodes`` episodes of ``act`` (observation → action), passing every step to ``record``.

    Returns:
        The number of transitions and of successful episodes.
    """
    transitions = successes = 0
    for _ in range(episodes):
        obs, _ = env.reset(seed=int(rng.integers(2**31)))
        done = False
        info: dict[str, Any] = {}
        while not done:
            action = act(obs)
            next_obs, reward, terminated, truncated, info = env.step(action)
            done = terminated or truncated
            record(obs, next_obs, action, float(reward), terminated, truncated, info)
            obs = next_obs
            transitions += 1
        successes += bool(info.get("is_success"))
    return transitions, successes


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

    def act(obs: Any) -> np.ndarray:
        action = env.oracle_action() + noise * rng.standard_normal(env.action_space.shape)
        return np.clip(action, -1.0, 1.0).astype(np.float32)

    def record(*step: Any) -> None:
        for buffer in buffers:
            add_transition(buffer, *step)

    transitions, successes = rollouts(env, episodes, rng, act, record)
    return {
        "episodes": float(episodes),
        "transitions": float(transitions),
        "success_rate": successes / episodes if episodes else 0.0,
    }
