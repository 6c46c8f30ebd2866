"""MuJoCo tests of the gymnasium adapter, snapshots and the reach oracle."""

from __future__ import annotations

import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

from skillchain.skills.env import SkillEnv
from skillchain.skills.spec import load_skill_spec

from .conftest import ROOT

pytestmark = pytest.mark.mujoco


@pytest.fixture(scope="module")
def env() -> SkillEnv:
    e = SkillEnv(load_skill_spec(ROOT / "skills" / "reach.yaml"))
    yield e
    e.close()


def test_check_env(env: SkillEnv) -> None:
    check_env(env, skip_render_check=True)


def test_goal_env_passes_check_env() -> None:
    e = SkillEnv(load_skill_spec(ROOT / "skills" / "reach.yaml"), goal_obs=True)
    check_env(e, skip_render_check=True)
    obs, _ = e.reset(seed=3)
    r = e.compute_reward(obs["desired_goal"][None], obs["desired_goal"][None], [{}])
    assert r.shape == (1,) and r[0] == 0.0
    e.close()


def test_same_seed_same_start(env: SkillEnv) -> None:
    a, _ = env.reset(seed=11)
    b, _ = env.reset(seed=11)
    c, _ = env.reset(seed=12)
    np.testing.assert_array_equal(a, b)
    assert not np.allclose(a, c)


def test_time_limit_truncates_and_never_terminates(env: SkillEnv) -> None:
    env.reset(seed=5)
    for step in range(env.skill_spec.max_steps):
        _, _, terminated, truncated, info = env.step(np.zeros(3, dtype=np.float32))
        assert not terminated
        assert truncated == (step == env.skill_spec.max_steps - 1)
    assert info["is_success"] is False and "distance" in info["reward_terms"]


def test_success_terminates_with_bonus(env: SkillEnv) -> None:
    env.reset(seed=7)
    for _ in range(env.skill_spec.max_steps):
        _, reward, terminated, truncated, info = env.step(env.oracle_action())
        if terminated or truncated:
            break
    assert terminated and info["is_success"] and reward > 5


def test_snapshot_restore_gives_identical_next_step(env: SkillEnv) -> None:
    env.reset(seed=21)
    rng = np.random.default_rng(0)
    for _ in range(5):
        env.step(rng.uniform(-1, 1, 3).astype(np.float32))
    snap = env.scene.snapshot()
    action = np.array([0.5, -0.3, 0.2], dtype=np.float32)
    first = [env.step(action)[0] for _ in range(3)]
    for _ in range(7):
        env.step(rng.uniform(-1, 1, 3).astype(np.float32))  # wander off
    env.scene.restore(snap)
    again = [env.step(action)[0] for _ in range(3)]
    for x, y in zip(first, again, strict=True):
        np.testing.assert_array_equal(x, y)


def test_reach_oracle_solves_90_percent_of_20_seeds(env: SkillEnv) -> None:
    # 98% of 100 held-out episodes; what it misses are timeouts at the far corners (y = ±0.25 m)
    # from a hand starting 0.4 m up (seeds 1011 and 1012 here).
    wins = 0
    for seed in range(20):
        env.reset(seed=1000 + seed)
        for _ in range(env.skill_spec.max_steps):
            _, _, terminated, truncated, info = env.step(env.oracle_action())
            if terminated or truncated:
                break
        wins += bool(info["is_success"])
    assert wins >= 18


def test_seeded_reset_fixes_object_variant_whatever_came_before() -> None:
    e = SkillEnv(load_skill_spec(ROOT / "skills" / "lift.yaml"))
    a, _ = e.reset(seed=3)
    first = e.scene.objects[0]
    for s in (4, 5):
        e.reset(seed=s)
    b, _ = e.reset(seed=3)
    assert e.scene.objects[0] == first
    np.testing.assert_allclose(a, b, atol=1e-6)
    e.close()


def test_snapshot_restores_object_variant() -> None:
    e = SkillEnv(load_skill_spec(ROOT / "skills" / "grasp.yaml"))
    e.reset(seed=1)
    snap, variant = e.scene.snapshot(), e.scene.objects[0]
    e.reset(seed=2)
    assert e.scene.objects[0] != variant
    e.scene.restore(snap)
    assert e.scene.objects[0] == variant
    e.close()


def test_snapshot_restores_the_grippers_commanded_state() -> None:
    # robosuite moves a gripper's command 0.2 per step: restored without it, a closed hand
    # would reopen for a few steps (and drop what it held).
    e = SkillEnv(load_skill_spec(ROOT / "skills" / "grasp.yaml"))
    e.reset(seed=1)
    close = np.array([0.0, 0.0, 0.0, 1.0], dtype=np.float32)
    for _ in range(6):
        e.step(close)
    snap = e.scene.snapshot()

    def fingers() -> list[np.ndarray]:
        out = []
        for _ in range(3):
            e.step(close)
            out.append(e.state.gripper_qpos.copy())
        return out

    live = fingers()
    e.reset(seed=2)  # another episode: its gripper command starts from zero
    e.scene.restore(snap)
    for x, y in zip(live, fingers(), strict=True):
        np.testing.assert_allclose(x, y, atol=1e-5)
    e.close()
