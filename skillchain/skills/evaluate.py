"""Evaluating a skill's actor (its shipped policy or its oracle) over held-out episodes."""

from __future__ import annotations

import dataclasses
import functools
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from skillchain.errors import SpecError
from skillchain.metrics import SkillEvalResult, wilson_interval
from skillchain.parallel import SERIAL, EpisodeWorker, Parallel, map_seeds
from skillchain.report import write_video
from skillchain.skills.actors import Actor, oracle_actor, policy_actor
from skillchain.skills.env import SkillEnv
from skillchain.skills.library import LIBRARY, library_actor, load_policy
from skillchain.skills.rollout import EnvEpisode, rollout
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
    parallel: Parallel = SERIAL,
    factory: Callable[[], EpisodeWorker[SkillEpisode]] | None = None,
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
        parallel: Where the episodes that are not filmed run (default: here, in ``env``).
        factory: Builds a worker that runs them elsewhere, as ``env`` and ``actor`` would (e.g.
            ``functools.partial(SkillWorker.build, spec, policy)``); needed unless ``parallel``
            is serial.
    """
    frames: list[np.ndarray] = []
    # The filmed episodes run in an env of their own with a renderer: a renderer lives through
    # every model rebuild of its env, so the other episodes must not carry one.
    filmed = min(video_episodes, len(seeds)) if video is not None else 0
    shown: list[SkillEpisode] = []
    if filmed:
        camera = SkillWorker(env.with_renderer(), actor)
        shown = [camera.run(int(s), frames) for s in seeds[:filmed]]
        camera.close()
        write_video(video, frames, fps=env.skill_spec.scene.control_freq)  # type: ignore[arg-type]
    rest = seeds[filmed:]
    if factory is None and not parallel.serial:
        raise ValueError("run_episodes on parallel workers needs a factory of SkillWorker")
    before = env.chain_failures
    here = functools.partial(SkillWorker, env, actor, owned=False)  # serially, or the driver's share
    mapped = map_seeds(
        factory or here, rest, parallel, local=here, desc=f"eval {env.skill_spec.skill}", progress=progress
    )
    # Every episode counts the chain failures before it, wherever it ran.
    env.chain_failures = before + sum(e.chain_failures for e in (*shown, *mapped.results))
    episodes = shown + mapped.results
    outcomes = [e.episode.success for e in episodes]
    k = sum(outcomes)
    return SkillEvalResult(
        skill=env.skill_spec.skill,
        policy=name,
        episodes=len(outcomes),
        successes=k,
        success_rate=k / max(1, len(outcomes)),
        ci95=wilson_interval(k, len(outcomes)),
        mean_length=float(np.mean([e.episode.steps for e in episodes])) if episodes else 0.0,
        mean_return=float(np.mean([e.episode.episode_return for e in episodes])) if episodes else 0.0,
        seed=seed,
        failures=sum(e.episode.failed for e in episodes),
        predecessor_failures=sum(e.chain_failures for e in episodes),
        sim_timestep=env.skill_spec.scene.sim_timestep,
        controller_impl=env.skill_spec.scene.controller_impl,
        episode_success=outcomes,
        sim_unstable=sum(e.episode.sim_unstable for e in episodes),
        retries=[dataclasses.asdict(r) for r in mapped.retries],
    )


@dataclass
class SkillEpisode:
    """One evaluation episode, and how many predecessor chains failed before it started."""

    episode: EnvEpisode
    chain_failures: int


class SkillWorker:
    """Runs a skill's evaluation episodes by seed in ``env`` with ``actor``.

    Args:
        env: The skill env.
        actor: Acts in every episode.
        owned: :meth:`close` closes ``env`` (False: the caller's env, left open).
    """

    def __init__(self, env: SkillEnv, actor: Actor, owned: bool = True) -> None:
        self.env, self.actor, self.owned = env, actor, owned

    @classmethod
    def build(
        cls, spec: SkillSpec, policy: str, chain_start: bool = False, off_spec: bool = False
    ) -> SkillWorker:
        """A worker with its own env and policy (one per parallel worker, built once).

        Args:
            spec: The skill spec (as evaluated: overrides applied).
            policy: ``oracle``, ``library`` or a policy folder.
            chain_start: Start from the shipped predecessors' terminal states.
            off_spec: The policy may have been trained on another spec of the skill.
        """
        env = chain_start_env(spec) if chain_start else SkillEnv(spec)
        return cls(env, skill_actor(spec, policy, env, off_spec=off_spec)[0])

    def run(self, seed: int, frames: list[np.ndarray] | None = None) -> SkillEpisode:
        """One episode from ``seed`` (filmed into ``frames`` if given)."""
        before = self.env.chain_failures
        episode = rollout(self.env, self.actor, seed, frames=frames)
        return SkillEpisode(episode, self.env.chain_failures - before)

    def close(self) -> None:
        if self.owned:
            self.env.close()


def skill_actor(spec: SkillSpec, policy: str, env: SkillEnv, *, off_spec: bool = False) -> tuple[Actor, str]:
    """The actor ``eval-skill --policy`` names, and its name for the report.

    Args:
        spec: The skill spec.
        policy: ``oracle``, ``library`` (the shipped policy) or a policy folder / zip.
        env: The env it will act in (its spaces are checked against the policy's).
        off_spec: Accept a policy trained on another spec of the skill (its spaces must match):
            how a policy does outside the distribution it was trained on.
    """
    if policy == "oracle":
        return oracle_actor, "oracle"
    folder = LIBRARY / spec.skill if policy == "library" else Path(policy)
    folder = folder.parent if folder.suffix == ".zip" else folder
    model, _card = load_policy(folder, spec, env, off_spec=off_spec)
    return policy_actor(model), str(folder) + (" (off its spec)" if off_spec else "")


def evaluate_skill(
    spec: SkillSpec,
    policy: str,
    seeds: Sequence[int],
    *,
    seed: int,
    chain_start: bool = False,
    off_spec: bool = False,
    parallel: Parallel = SERIAL,
    progress: bool = False,
    video: Path | None = None,
    video_episodes: int = 1,
) -> SkillEvalResult:
    """:func:`run_episodes` of the actor ``eval-skill --policy`` names, in its own env (and,
    in parallel, one per worker): what ``skillchain eval-skill`` runs.

    Args:
        spec: The skill spec, as evaluated (overrides applied).
        policy: ``oracle``, ``library`` or a policy folder / zip.
        seeds: Reset seeds, one per episode.
        seed: The seed of their stream (for the report).
        chain_start: Start from the shipped predecessors' terminal states.
        off_spec: Accept a policy trained on another spec of the skill (see :func:`skill_actor`).
        parallel: Where the episodes run.
        progress: Show a progress bar.
        video: Film the first ``video_episodes`` episodes into this mp4.
        video_episodes: How many.
    """
    env = chain_start_env(spec) if chain_start else SkillEnv(spec)
    try:
        act, name = skill_actor(spec, policy, env, off_spec=off_spec)
        return run_episodes(
            env,
            act,
            seeds,
            name=name,
            seed=seed,
            video=video,
            video_episodes=video_episodes,
            progress=progress,
            parallel=parallel,
            factory=functools.partial(SkillWorker.build, spec, policy, chain_start, off_spec),
        )
    finally:
        env.close()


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
    start = spec.start.model_copy(
        update={"type": "chain", "noise": 0.0, "bank": None, "bank_fraction": 1.0, "chain_fraction": 1.0}
    )
    quiet = spec.model_copy(update={"start": start})
    return SkillEnv(quiet, render=render, chain_actors=actors)
