"""Evaluating a skill's actor (its shipped policy or its oracle) over held-out episodes."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np
from tqdm import tqdm

from skillchain.errors import SpecError
from skillchain.metrics import SkillEvalResult, wilson_interval
from skillchain.report import write_video
from skillchain.skills.actors import Actor
from skillchain.skills.env import SkillEnv
from skillchain.skills.library import library_actor
from skillchain.skills.rollout import rollout
from skillchain.skills.spec import SkillSpec


def run_episodes(
    env: SkillEnv,
    actor: Actor,
    seeds: Sequence[int],
    *,
    name: str,
    seed: int,
    video: Path | None = None,
    video_episodes: int = 1,
    progress: bool = False,
) -> SkillEvalResult:
    """Runs one episode per seed and collects success statistics.

    Args:
        env: The skill env (no renderer needed: filmed episodes run in a copy that has one).
        actor: Acts in every episode.
        seeds: One reset seed per episode.
        name: Actor name for the report (``"oracle"``, a path, …).
        seed: The user-facing seed the episode seeds were derived from.
        video: Where to write an mp4 of the first ``video_episodes`` episodes.
        video_episodes: How many episodes the video shows.
        progress: Show a progress bar.
    """
    frames: list[np.ndarray] = []
    episodes = []
    chain_failures_before = env.chain_failures
    # The filmed episodes run in an env of their own with a renderer: a renderer lives through
    # every model rebuild of its env, so the other episodes must not carry one.
    filmed = min(video_episodes, len(seeds)) if video is not None else 0
    camera_env = env.with_renderer() if filmed else None
    for i, s in enumerate(tqdm(seeds, desc=f"eval {env.skill_spec.skill}", disable=not progress)):
        if camera_env is not None and i < filmed:
            episodes.append(rollout(camera_env, actor, s, frames=frames))
        else:
            episodes.append(rollout(env, actor, s))
    if camera_env is not None:
        env.chain_failures += camera_env.chain_failures
        camera_env.close()
    if video is not None:
        write_video(video, frames, fps=env.skill_spec.scene.control_freq)
    outcomes = [e.success for e in episodes]
    k = sum(outcomes)
    return SkillEvalResult(
        skill=env.skill_spec.skill,
        policy=name,
        episodes=len(outcomes),
        successes=k,
        success_rate=k / max(1, len(outcomes)),
        ci95=wilson_interval(k, len(outcomes)),
        mean_length=float(np.mean([e.steps for e in episodes])) if episodes else 0.0,
        mean_return=float(np.mean([e.episode_return for e in episodes])) if episodes else 0.0,
        seed=seed,
        failures=sum(e.failed for e in episodes),
        predecessor_failures=env.chain_failures - chain_failures_before,
        sim_timestep=env.skill_spec.scene.sim_timestep,
        controller_impl=env.skill_spec.scene.controller_impl,
        episode_success=outcomes,
        sim_unstable=sum(e.sim_unstable for e in episodes),
    )


def chain_start_env(spec: SkillSpec, *, render: bool = False) -> SkillEnv:
    """A SkillEnv whose preceding chain is run by the library's policies, without noise.

    Its episodes start from terminal states of the predecessor skills as they are shipped, which
    is what the skill meets inside a task chain.

    Raises:
        SpecError: If the spec's start distribution has no chain.
        CheckpointError: If a predecessor has no compatible shipped policy.
    """
    if not spec.start.chain:
        raise SpecError(f"{spec.skill}: start has no chain:, so there is no chain start to evaluate")
    actors = [library_actor(step.skill) for step in spec.start.chain]
    # Always the chain (never the bank), run by the shipped policies without action noise.
    start = spec.start.model_copy(update={"type": "chain", "noise": 0.0, "bank": None, "bank_fraction": 1.0})
    quiet = spec.model_copy(update={"start": start})
    return SkillEnv(quiet, render=render, chain_actors=actors)
