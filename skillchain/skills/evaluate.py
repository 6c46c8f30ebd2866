"""Evaluating a skill policy (or its oracle) over held-out episodes."""

from __future__ import annotations

import json
import sys
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from tqdm import tqdm

from skillchain.eval.stats import wilson_interval
from skillchain.skills.env import SkillEnv
from skillchain.skills.spec import SkillSpec

Policy = Callable[[Any, SkillEnv], np.ndarray]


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
    episode_success: list[bool] = field(default_factory=list)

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


def sb3_policy(model: Any) -> Policy:
    """Wraps an SB3 model as a deterministic policy."""

    def act(obs: Any, env: SkillEnv) -> np.ndarray:
        action, _ = model.predict(obs, deterministic=True)
        return np.asarray(action)

    return act


def oracle_policy(obs: Any, env: SkillEnv) -> np.ndarray:
    """The skill's scripted controller."""
    return env.oracle_action()


def run_episodes(
    env: SkillEnv,
    policy: Policy,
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
        policy: Maps (observation, env) to an action.
        seeds: One reset seed per episode.
        name: Policy name for the report (``"oracle"``, a path, …).
        seed: The user-facing seed the episode seeds were derived from.
        video: Where to write an mp4 of the first ``video_episodes`` episodes.
        video_episodes: How many episodes the video shows.
        progress: Show a progress bar.
    """
    frames: list[np.ndarray] = []
    outcomes: list[bool] = []
    failures = 0
    lengths: list[int] = []
    returns: list[float] = []
    chain_failures_before = env.chain_failures
    # The filmed episodes run in an env of their own with a renderer: a renderer lives through
    # every model rebuild of its env, so the other episodes must not carry one.
    filmed = min(video_episodes, len(seeds)) if video is not None else 0
    camera_env = env.with_renderer() if filmed else None
    for i, s in enumerate(tqdm(seeds, desc=f"eval {env.skill_spec.skill}", disable=not progress)):
        run_env = camera_env if camera_env is not None and i < filmed else env
        obs, _ = run_env.reset(seed=s)
        record = run_env is camera_env
        if record:
            frames.append(run_env.scene.render())
        done, ret, n = False, 0.0, 0
        info: dict[str, Any] = {}
        while not done:
            obs, r, terminated, truncated, info = run_env.step(policy(obs, run_env))
            ret += float(r)
            n += 1
            done = terminated or truncated
            if record:
                frames.append(run_env.scene.render())
        success = bool(info.get("is_success"))
        failures += int(terminated and not success)
        outcomes.append(success)
        lengths.append(n)
        returns.append(ret)
    if camera_env is not None:
        env.chain_failures += camera_env.chain_failures
        camera_env.close()
    if video is not None:
        try:
            write_video(video, frames, fps=env.skill_spec.scene.control_freq)
        except OSError as exc:
            # ffmpeg runs as a child process; a failed spawn (e.g. ENOMEM while forking a large
            # training process) must not cost the evaluation it illustrates.
            print(f"warning: no video written to {video}: {exc}", file=sys.stderr)
    k = sum(outcomes)
    return SkillEvalResult(
        skill=env.skill_spec.skill,
        policy=name,
        episodes=len(outcomes),
        successes=k,
        success_rate=k / max(1, len(outcomes)),
        ci95=wilson_interval(k, len(outcomes)),
        mean_length=float(np.mean(lengths)) if lengths else 0.0,
        mean_return=float(np.mean(returns)) if returns else 0.0,
        seed=seed,
        failures=failures,
        predecessor_failures=env.chain_failures - chain_failures_before,
        sim_timestep=env.skill_spec.scene.sim_timestep,
        episode_success=outcomes,
    )


def chain_start_env(spec: SkillSpec, *, render: bool = False) -> SkillEnv:
    """A SkillEnv whose preceding chain is run by the library's policies, without noise.

    Its episodes start from terminal states of the predecessor skills as they are shipped, which
    is what the skill meets inside a task chain.

    Raises:
        SpecError: If the spec's start distribution has no chain.
        CheckpointError: If a predecessor has no compatible shipped policy.
    """
    from skillchain.errors import SpecError
    from skillchain.skills.library import library_actor

    if not spec.start.chain:
        raise SpecError(f"{spec.skill}: start has no chain:, so there is no chain start to evaluate")
    actors = [library_actor(step.skill) for step in spec.start.chain]
    # Always the chain (never the bank), run by the shipped policies without action noise.
    start = spec.start.model_copy(update={"type": "chain", "noise": 0.0, "bank": None, "bank_fraction": 1.0})
    quiet = spec.model_copy(update={"start": start})
    return SkillEnv(quiet, render=render, chain_actors=actors)


def write_video(path: Path, frames: list[np.ndarray], fps: float) -> None:
    """Writes RGB frames as an H.264 mp4."""
    import imageio.v2 as imageio

    path.parent.mkdir(parents=True, exist_ok=True)
    imageio.mimwrite(path, list[Any](frames), fps=fps, codec="libx264", quality=7, macro_block_size=8)
