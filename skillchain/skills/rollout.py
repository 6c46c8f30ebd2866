"""One episode of a skill env: the loop that evaluations, demonstrations and DAgger share."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from skillchain.skills.actors import Actor
from skillchain.skills.env import SkillEnv


@dataclass(frozen=True)
class Transition:
    """One step of a skill env: what SB3's replay buffers store."""

    obs: Any
    next_obs: Any
    action: np.ndarray
    reward: float
    terminated: bool
    truncated: bool
    info: dict[str, Any]


@dataclass(frozen=True)
class EnvEpisode:
    """How one episode of a skill env ended."""

    success: bool
    failed: bool
    steps: int
    episode_return: float
    sim_unstable: bool = False


def rollout(
    env: SkillEnv,
    actor: Actor,
    seed: int,
    *,
    on_step: Callable[[Transition], None] | None = None,
    frames: list[np.ndarray] | None = None,
) -> EnvEpisode:
    """One episode of ``env`` from ``reset(seed=seed)``, acted by ``actor``.

    Args:
        env: The skill env.
        actor: Chooses every action (cast to the env's float32 action space, as a learner's
            would be).
        seed: The reset seed.
        on_step: Called with every transition.
        frames: Receives a rendered frame after the reset and after every step (the env needs
            a renderer).
    """
    obs, _ = env.reset(seed=seed)
    if frames is not None:
        frames.append(env.scene.render())
    done, ret, n = False, 0.0, 0
    terminated = False
    info: dict[str, Any] = {}
    while not done:
        action = np.asarray(actor(env.active_skill, env.state), dtype=np.float32)
        next_obs, reward, terminated, truncated, info = env.step(action)
        ret += float(reward)
        n += 1
        done = terminated or truncated
        if on_step is not None:
            on_step(Transition(obs, next_obs, action, float(reward), terminated, truncated, info))
        if frames is not None:
            frames.append(env.scene.render())
        obs = next_obs
    success = bool(info.get("is_success"))
    return EnvEpisode(success, terminated and not success, n, ret, bool(info.get("sim_unstable")))
