"""``SkillEnv``: the gymnasium env that trains one skill from its start distribution.

It is our own robosuite → gymnasium adapter: robosuite runs with ``ignore_done=True``; the
skill's ``max_steps`` gives ``truncated``; ``terminated`` is set only by the skill's success or
failure; ``reset(seed=...)`` seeds both our generator and robosuite's.
"""

from __future__ import annotations

import functools
from collections.abc import Sequence
from typing import Any, SupportsFloat

import gymnasium as gym
import numpy as np

from skillchain.errors import SimulationError, UsageError
from skillchain.paths import repo_path
from skillchain.seeding import RngCheckpoint
from skillchain.sim.scene import Scene, SceneLike
from skillchain.sim.snapshot import Snapshot
from skillchain.sim.world_state import WorldState
from skillchain.skills.actors import Actor, oracle_actor
from skillchain.skills.bank import StartBank
from skillchain.skills.base import SKILLS, GoalSkill, Skill, SkillParams, skill_observation, skill_spaces
from skillchain.skills.runner import ChainStep, run_chain
from skillchain.skills.spec import SkillSpec

_START_TRIES = 50


class SkillEnv(RngCheckpoint, gym.Env[Any, np.ndarray]):
    """Trains one skill.

    Args:
        spec: The skill spec.
        goal_obs: Dict observations (``observation``/``achieved_goal``/``desired_goal``) for
            HER; default: whether the spec enables HER.
        render: Build an offscreen renderer (for videos).
        scene: The scene to run in (default: built from the spec; a stand-in without physics,
            tests the logic fast).
    """

    metadata = {"render_modes": ["rgb_array"]}

    def __init__(
        self,
        spec: SkillSpec,
        *,
        goal_obs: bool | None = None,
        render: bool = False,
        chain_actors: Sequence[Actor] | None = None,
        scene: SceneLike | None = None,
    ) -> None:
        self.skill_spec = spec
        chain = spec.start.chain
        self._chain = [(SKILLS.get(c.skill), c.parsed_params(), c) for c in chain]
        self._chain_actors = list(chain_actors) if chain_actors is not None else [oracle_actor] * len(chain)
        if len(self._chain_actors) != len(chain):
            raise SimulationError(f"{len(chain)} chain steps but {len(self._chain_actors)} actors")
        self.chain_failures = 0
        start = spec.start
        self.bank = StartBank.load(repo_path(start.bank), spec.scene_hash()) if start.bank else None
        self.skill_cls = SKILLS.get(spec.skill)
        self.params = spec.parsed_params()
        self.goal_obs = spec.train.her is not None if goal_obs is None else goal_obs
        if self.goal_obs and not issubclass(self.skill_cls, GoalSkill):
            raise SimulationError(f"skill {spec.skill!r} has no goals; HER cannot be used")
        self.render_mode = "rgb_array" if render else None
        self.scene: SceneLike = scene if scene is not None else Scene(spec.scene, render=render)
        self._rng = np.random.default_rng()
        self.skill: Skill | None = None
        self._steps = 0
        self.observation_space, self.action_space = skill_spaces(self.skill_cls, self.goal_obs)

    def with_renderer(self) -> SkillEnv:
        """A copy of this env (same spec, goal observations and chain actors) with a renderer."""
        return SkillEnv(self.skill_spec, goal_obs=self.goal_obs, render=True, chain_actors=self._chain_actors)

    # -- gymnasium API ---------------------------------------------------------------------

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[Any, dict[str, Any]]:
        """Starts an episode from the spec's start distribution.

        Args:
            seed: Reseeds the env's generator (and through it robosuite's).
            options: ``{"snapshot": Snapshot}`` starts from that physics state instead;
                ``{"params": SkillParams}`` binds this episode's skill with those parameters
                instead of the spec's (a parameter curriculum's choice).

        Returns:
            The observation, and an info dict with the episode's ``skill`` (bindings, drawn
            parameters) and where it ``start``-ed: ``"reset"``, ``"chain"``, ``"bank"`` or
            ``"snapshot"``.
        """
        super().reset(seed=seed)
        if seed is not None:
            self._rng = np.random.default_rng(seed)
        options = options or {}
        params = options.get("params", self.params)
        if params is not self.params and self.goal_obs:
            raise UsageError("per-episode skill parameters cannot be combined with HER goal relabelling")
        if not isinstance(params, SkillParams):
            raise UsageError(f"options['params'] must be SkillParams, got {type(params).__name__}")
        for attempt in range(_START_TRIES):
            state = self.scene.reset(self._rng, reseeded=seed is not None and attempt == 0)
            source = "reset"
            if isinstance(options.get("snapshot"), Snapshot):
                state, source = self.scene.restore(options["snapshot"]), "snapshot"
            elif self.bank is not None and self._rng.random() < self.skill_spec.start.bank_fraction:
                state, source = self.scene.restore(self.bank.sample(self._rng)), "bank"
            elif self._skips_chain():
                pass  # this episode starts where the scene's reset put it
            elif not self._run_chain():
                self.chain_failures += 1
                continue
            elif self.skill_spec.start.chain:
                source = "chain"
            state = self.scene.state
            skill = self.skill_cls.for_episode(
                self.skill_spec.bind, params, self.skill_spec.max_steps, state, self._rng
            )
            if skill.can_start(state) and not skill.succeeded(state):
                break
        else:
            raise SimulationError(
                f"no start state in {_START_TRIES} tries satisfies {self.skill_spec.skill}'s initiation set"
            )
        self.skill = skill
        self._steps = 0
        return self._observe(state), {"skill": skill.describe(), "start": source}

    def step(self, action: np.ndarray) -> tuple[Any, SupportsFloat, bool, bool, dict[str, Any]]:
        skill = self._require_skill()
        state = self.scene.step(skill.command(np.asarray(action, dtype=np.float64), self.scene.state))
        self._steps += 1
        reward, terms = skill.reward(state)
        # Skill.with_outcome marks success/failure in the terms: the predicates run once a step.
        success = "success" in terms
        terminated = success or "failure" in terms
        truncated = not terminated and self._steps >= skill.max_steps
        info: dict[str, Any] = {"is_success": success, "reward_terms": terms}
        if state.sim_unstable:  # MuJoCo reset a diverged simulation: nothing after it is physics
            success = terminated = False
            truncated = True
            info.update(is_success=False, sim_unstable=True)
        return self._observe(state), float(reward), terminated, truncated, info

    def render(self) -> np.ndarray | None:
        if self.render_mode is None:
            return None
        return self.scene.render()

    def close(self) -> None:
        self.scene.close()

    # -- helpers ---------------------------------------------------------------------------

    def _skips_chain(self) -> bool:
        """Whether this episode skips the chain (``chain_fraction``; no draw when it is 1, so
        specs without it keep their streams)."""
        start = self.skill_spec.start
        return (
            start.type == "chain"
            and start.chain_fraction < 1.0
            and self._rng.random() >= start.chain_fraction
        )

    def _run_chain(self) -> bool:
        """Runs the preceding skills to success; False if one of them does not succeed."""
        chain = [
            ChainStep(
                bind=functools.partial(cls.for_episode, step.bind, params, step.max_steps),
                actor=actor,
                skip_if_succeeded=True,
            )
            for (cls, params, step), actor in zip(self._chain, self._chain_actors, strict=True)
        ]
        return run_chain(self.scene, chain, self._rng, self.skill_spec.start.noise).completed

    def _require_skill(self) -> Skill:
        if self.skill is None:
            raise UsageError("call reset() before step()")
        return self.skill

    @property
    def active_skill(self) -> Skill:
        """The skill bound for the current episode.

        Raises:
            UsageError: Before the first :meth:`reset`.
        """
        return self._require_skill()

    def _observe(self, state: WorldState) -> Any:
        return skill_observation(self._require_skill(), state, self.goal_obs)

    @property
    def state(self) -> WorldState:
        """The current WorldState."""
        return self.scene.state

    def oracle_action(self) -> np.ndarray:
        """The skill's scripted action for the current state."""
        return self._require_skill().oracle(self.scene.state).astype(np.float32)

    def compute_reward(self, achieved_goal: np.ndarray, desired_goal: np.ndarray, info: Any) -> np.ndarray:
        """Vectorised sparse goal reward, as HerReplayBuffer needs it (shape ``(B,)``)."""
        assert issubclass(self.skill_cls, GoalSkill)
        return self.skill_cls.goal_reward(achieved_goal, desired_goal, self.params)
