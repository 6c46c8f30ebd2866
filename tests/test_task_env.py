"""The task env: registered with gymnasium, passes check_env, reports subtasks in info."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import skillchain.tasks  # registers the shipped tasks

pytestmark = pytest.mark.mujoco


@pytest.mark.parametrize("env_id", skillchain.tasks.TASK_IDS)
def test_every_task_is_registered_and_passes_check_env(env_id: str) -> None:
    env = gym.make(env_id)
    try:
        check_env(env.unwrapped, skip_render_check=True)
        obs, info = env.reset(seed=0)
        assert env.observation_space.contains(obs)
        assert list(info["subtasks"]) == [s.id for s in env.unwrapped.task.subtasks]  # type: ignore[attr-defined]
        assert info["completed"] == 0 and not info["is_success"]
        _, reward, terminated, truncated, info = env.step(np.zeros(env.action_space.shape, dtype=np.float32))
        assert reward == 0.0 and not terminated and not truncated
        assert set(skillchain.tasks.TASK_IDS) >= {"skillchain/Kitchen-v0", "skillchain/TableAssembly-v0"}
    finally:
        env.close()


def test_completing_a_subtask_pays_one() -> None:
    env = gym.make("skillchain/Kitchen-v0").unwrapped
    try:
        env.reset(seed=3)
        # Drive the open skill's oracle through the low-level env until the drawer is out.
        skill = env._bound["open_drawer"]  # type: ignore[attr-defined]
        total = 0.0
        for _ in range(100):
            a = skill.to_controller(skill.oracle(env.scene.state))  # type: ignore[attr-defined]
            _, r, _, _, info = env.step(a)
            total += float(r)
            if info["subtasks"]["open_drawer"]:
                break
        assert info["subtasks"]["open_drawer"] and info["completed"] == 1 and total == 1.0
    finally:
        env.close()
