"""ALP-GMM driving a skill's training: each episode's skill parameters come from the teacher.

:class:`ParamCurriculum` wraps a skill env (any gymnasium env whose ``reset`` takes
``options={"params": SkillParams}``, as :class:`~skillchain.skills.env.SkillEnv` does): it asks
the teacher for the parameters of every episode it starts and reports every episode it ends
(success and return), so the teacher sees exactly the episodes the learner trained on, in
order, without reading the algorithm's locals. The env knows nothing of curricula.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any, SupportsFloat

import gymnasium as gym
import numpy as np

from skillchain.curricula.alp_gmm import ALPGMMTeacher
from skillchain.curricula.spec import AlpGmmSpec
from skillchain.errors import CurriculumError, UsageError
from skillchain.skills.base import SKILLS, SkillParams


class TeacherCurriculum:
    """An ALP-GMM teacher over a skill's parameters.

    Args:
        spec: The curriculum (``type: alp_gmm`` with ``skill.*`` dimensions).
        skill: The skill being trained (must be ``spec.skill``).
        base_params: The skill's parameters from its spec (the teacher overrides some).
        rng: The teacher's generator.

    Raises:
        CurriculumError: The spec is for another skill or has non-skill dimensions.
    """

    def __init__(
        self, spec: AlpGmmSpec, skill: str, base_params: Mapping[str, Any], rng: np.random.Generator
    ) -> None:
        if spec.skill != skill:
            raise CurriculumError(f"the curriculum varies skill {spec.skill!r}'s parameters, not {skill!r}'s")
        if any(p.skill_field is None for p in spec.params):
            raise CurriculumError("train-skill's ALP-GMM varies skill.* parameters only")
        self.spec = spec
        self.params_model = SKILLS.get(skill).params_model
        self.base = dict(base_params)
        self.teacher: ALPGMMTeacher = spec.teacher(rng)
        self.episodes = 0
        self.last_alp = 0.0

    def next_params(self) -> tuple[np.ndarray, SkillParams]:
        """The next episode's task vector and the skill parameters it stands for."""
        task = self.teacher.sample_task()
        return task, self.params_model.model_validate(self.spec.skill_params(task, self.base))

    def record(self, task: np.ndarray, success: bool, episode_return: float) -> None:
        """Gives the teacher an ended episode's outcome."""
        self.last_alp = self.teacher.update(task, self.spec.teacher_reward(success, episode_return))
        self.episodes += 1

    def stats(self) -> dict[str, float]:
        """Numbers worth logging: episodes, mixture size, mean ALP and task of the last rows."""
        gmm = self.teacher.gmm
        out = {
            "episodes": float(self.episodes),
            "components": float(gmm.n_components if gmm is not None else 0),
            "last_alp": self.last_alp,
        }
        recent = self.teacher.tasks[-self.spec.fit_rate :]  # raw units already
        if len(recent):
            mean = recent.mean(axis=0)
            out |= {f"task_mean/{n}": float(v) for n, v in zip(self.spec.names, mean, strict=True)}
            out["alp_mean"] = float(self.teacher.alps[-self.spec.fit_rate :].mean())
        return out

    def state_dict(self) -> dict[str, Any]:
        """JSON-able state for checkpoints."""
        return {"teacher": self.teacher.state_dict(), "episodes": self.episodes}

    def load_state_dict(self, state: Mapping[str, Any]) -> None:
        """Restores :meth:`state_dict`'s output."""
        self.teacher.load_state_dict(state["teacher"])
        self.episodes = int(state["episodes"])


class ParamCurriculum(gym.Wrapper[Any, Any, Any, Any]):
    """Draws each episode's skill parameters from a teacher and reports each ended episode.

    The parameters reach the env through ``reset(options={"params": …})``; the ended episode's
    task vector (named) is added to the last step's ``info["task"]``.

    Args:
        env: A skill env.
        teacher: The teacher.

    Raises:
        UsageError: If the env relabels goals (HER): its rewards assume one parameter set.
    """

    def __init__(self, env: gym.Env[Any, Any], teacher: TeacherCurriculum) -> None:
        super().__init__(env)
        if getattr(env.unwrapped, "goal_obs", False):
            raise UsageError("a parameter curriculum cannot be combined with HER goal relabelling")
        self.teacher = teacher
        self._task: np.ndarray | None = None
        self._return = 0.0

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[Any, dict[str, Any]]:
        self._task, params = self.teacher.next_params()
        self._return = 0.0
        return self.env.reset(seed=seed, options={**(options or {}), "params": params})

    def step(self, action: Any) -> tuple[Any, SupportsFloat, bool, bool, dict[str, Any]]:
        obs, reward, terminated, truncated, info = self.env.step(action)
        self._return += float(reward)
        if self._task is not None and (terminated or truncated):
            self.teacher.record(self._task, bool(info.get("is_success")), self._return)
            info["task"] = self.teacher.spec.named(self._task)
            self._task = None
        return obs, reward, terminated, truncated, info
