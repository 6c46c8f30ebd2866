"""The high-level env on the stool task with oracle actors: masks, rewards, gym/SB3 interop."""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import skillchain.tasks  # registers the shipped tasks
from skillchain.errors import CheckpointError, SimulationError
from skillchain.graph.spec import load_task_spec
from skillchain.skills.actors import oracle_actor
from skillchain.tasks.executor import task_actors
from skillchain.tasks.high_level import HighLevelEnv

from .conftest import ROOT

STOOL = ROOT / "tasks" / "stool.yaml"


@pytest.fixture(scope="module")
def env() -> Iterator[HighLevelEnv]:
    # One scene for the module (compiling it is the slow part); every test resets it first.
    e = HighLevelEnv(STOOL, actors="oracle")
    yield e
    e.close()


def _expected_mask(env: HighLevelEnv, done: set[str]) -> np.ndarray:
    available = set(env.graph.available(done))
    return np.array([sid in available for sid in env.subtask_ids])


def _feature(env: HighLevelEnv, obs: np.ndarray, name: str) -> float:
    return float(obs[env.feature_names.index(name)])


@pytest.mark.mujoco
def test_registered_ids_and_check_env() -> None:
    assert set(skillchain.tasks.HL_TASK_IDS) == {
        "skillchain/KitchenHL-v0",
        "skillchain/TableAssemblyHL-v0",
        "skillchain/StoolHL-v0",
        "skillchain/DrawerToTableHL-v0",
        "skillchain/DrawerStashHL-v0",
        "skillchain/KitchenFaucetHL-v0",
        "skillchain/KitchenFaucetGoalHL-v0",
        "skillchain/KitchenGoalHL-v0",
        "skillchain/TableAssemblyGoalHL-v0",
        "skillchain/FreePadGoalHL-v0",
        "skillchain/ChairAssemblyHL-v0",
        "skillchain/ShelfAssemblyHL-v0",
        "skillchain/ChairAssemblyGoalHL-v0",
        "skillchain/ShelfAssemblyGoalHL-v0",
    }
    assert gym.spec("skillchain/StoolHL-v0").kwargs["actors"] == "skills"
    e = gym.make("skillchain/StoolHL-v0", actors="oracle")
    try:
        unwrapped = e.unwrapped
        assert isinstance(unwrapped, HighLevelEnv) and unwrapped.actor_sources["grasp"] == "oracle"
        check_env(unwrapped, skip_render_check=True)
        assert e.action_space == gym.spaces.Discrete(10)
        assert e.observation_space.shape == (len(unwrapped.feature_names),)
    finally:
        e.close()


@pytest.mark.mujoco
def test_masks_follow_the_graph_at_reset_and_after_a_subtask(env: HighLevelEnv) -> None:
    obs, info = env.reset(seed=0)
    first_level = env.graph.levels()[0]
    assert first_level == ["reach_leg0", "reach_leg1"]
    mask = env.action_masks()
    assert mask.dtype == np.bool_ and (mask == _expected_mask(env, set())).all()
    assert info["completed"] == 0 and info["total_low_level_steps"] == 0
    assert info["actors"] == dict.fromkeys(["carry", "grasp", "lift", "place", "reach"], "oracle")

    obs, reward, terminated, truncated, info = env.step(env.subtask_ids.index("reach_leg0"))
    assert info["outcome"] == "success" and info["subtasks"]["reach_leg0"] and info["completed"] == 1
    assert not (terminated or truncated)
    assert 0 < info["low_level_steps"] == info["total_low_level_steps"] <= env.graph.max_steps("reach_leg0")
    assert reward == pytest.approx(1.0 - env.step_cost * info["low_level_steps"])
    # grasp_leg0 opens up (the hand is open, so its initiation set accepts); reach_leg1 stays.
    mask = env.action_masks()
    assert (mask == _expected_mask(env, {"reach_leg0"})).all()
    assert {env.subtask_ids[i] for i in np.flatnonzero(mask)} == {"grasp_leg0", "reach_leg1"}
    assert _feature(env, obs, "done:reach_leg0") == 1.0
    assert _feature(env, obs, "tries:reach_leg0") == pytest.approx(1 / 3)  # 1 of 1 + 2 retries


@pytest.mark.mujoco
def test_an_invalid_action_costs_the_penalty_and_changes_nothing(env: HighLevelEnv) -> None:
    obs, info = env.reset(seed=1)
    eef = env.scene.state.eef.pos.copy()
    mask = env.action_masks()
    grasp = env.subtask_ids.index("grasp_leg0")  # needs reach_leg0 first
    assert not mask[grasp]
    obs2, reward, terminated, truncated, info2 = env.step(grasp)
    assert reward == env.invalid_action_penalty == -0.1
    assert info2["invalid"] and info2["outcome"] == "invalid" and info2["low_level_steps"] == 0
    assert info2["subtasks"] == info["subtasks"] and info2["total_low_level_steps"] == 0
    assert np.array_equal(obs2, obs) and np.array_equal(env.scene.state.eef.pos, eef)
    assert (env.action_masks() == mask).all() and not (terminated or truncated)
    assert env.attempts == []


def _first_valid_episode(env: HighLevelEnv, seed: int) -> tuple[float, dict[str, Any], bool, bool]:
    _, info = env.reset(seed=seed)
    ret = 0.0
    for _ in range(env.max_decisions):
        mask = env.action_masks()
        assert mask.any()  # an episode ends as soon as nothing may run
        _, reward, terminated, truncated, info = env.step(int(np.flatnonzero(mask)[0]))
        ret += float(reward)
        if terminated or truncated:
            return ret, info, terminated, truncated
    raise AssertionError("episode did not end within max_decisions")


@pytest.mark.mujoco
def test_oracle_first_valid_policy_completes_stool_with_exact_reward(env: HighLevelEnv) -> None:
    # The stool oracle chain is ~85% reliable (a leg may miss its socket), so try a few seeds;
    # the reward accounting must hold on every episode, complete or not.
    completed = 0
    for seed in range(4, 10):
        ret, info, terminated, truncated = _first_valid_episode(env, seed)
        expected = (
            info["completed"]
            + (env.completion_bonus if info["is_success"] else 0.0)
            - env.step_cost * info["total_low_level_steps"]
        )
        assert ret == pytest.approx(expected)
        assert info["total_low_level_steps"] == sum(a.steps for a in env.attempts)
        assert info["completed"] == sum(a.success for a in env.attempts)
        # Without success it ends at a dead end (terminated: nothing can change any more).
        assert terminated and not truncated and info["dead_end"] == (not info["is_success"])
        if info["is_success"]:
            completed += 1
            assert info["completed"] == 10 and all(info["subtasks"].values())
            break
    assert completed == 1


@pytest.mark.mujoco
def test_low_level_budget_truncates(env: HighLevelEnv) -> None:
    env.max_low_level_steps = 30
    try:
        ret, info, terminated, truncated = _first_valid_episode(env, seed=2)
    finally:
        env.max_low_level_steps = None
    assert truncated and not terminated and not info["dead_end"]
    assert info["total_low_level_steps"] == 30 and not info["is_success"]
    assert ret == pytest.approx(info["completed"] - env.step_cost * 30)


@pytest.mark.mujoco
def test_rng_state_round_trip(env: HighLevelEnv) -> None:
    env.reset(seed=5)
    saved = env.get_rng_state()
    obs1, _ = env.reset()
    env.set_rng_state(saved)
    obs2, _ = env.reset()
    assert np.array_equal(obs1, obs2)


def test_actor_kinds_fail_clearly_and_mix(tmp_path: Path) -> None:
    spec = load_task_spec(STOOL)
    with pytest.raises(CheckpointError, match=r"no trained policy.*actors='mixed'"):
        HighLevelEnv(spec, actors="skills", library=tmp_path)  # raises before building a scene
    (tmp_path / "reach").symlink_to(ROOT / "skills" / "library" / "reach")
    actors, sources = task_actors(spec, "mixed", tmp_path)
    assert sources == {"carry": "oracle", "grasp": "oracle", "lift": "oracle", "place": "oracle"} | {
        "reach": "policy"
    }
    assert actors["grasp"] is oracle_actor and actors["reach"] is not oracle_actor
    with pytest.raises(ValueError, match="actors must be one of"):
        task_actors(spec, "nope", tmp_path)  # type: ignore[arg-type]


class _CountInvalid(gym.Wrapper[np.ndarray, np.int64, np.ndarray, np.int64]):
    """Counts masked-out actions the learner chose."""

    def __init__(self, env: HighLevelEnv) -> None:
        super().__init__(env)
        self.invalid = 0
        self.decisions = 0

    def step(self, action: np.int64) -> tuple[np.ndarray, Any, bool, bool, dict[str, Any]]:
        out = self.env.step(action)
        self.decisions += 1
        self.invalid += int(out[4]["invalid"])
        return out


@pytest.mark.mujoco
def test_maskable_ppo_learns_a_few_steps(env: HighLevelEnv) -> None:
    from sb3_contrib import MaskablePPO
    from sb3_contrib.common.maskable.utils import get_action_masks
    from stable_baselines3.common.vec_env import DummyVecEnv

    counter = _CountInvalid(env)
    vec = DummyVecEnv([lambda: counter])
    vec.seed(0)
    vec.reset()
    masks = get_action_masks(vec)
    assert masks.shape == (1, 10) and masks.sum() == 2  # the two reach subtasks
    model = MaskablePPO("MlpPolicy", vec, n_steps=16, batch_size=8, n_epochs=1, seed=0, device="cpu")
    model.learn(total_timesteps=16)
    assert model.num_timesteps == 16 and counter.decisions >= 16
    assert counter.invalid == 0  # the policy only ever picks subtasks the mask allows


@pytest.mark.mujoco
def test_backward_curriculum_starts_late_and_records_outcomes(env: HighLevelEnv) -> None:
    from skillchain.curricula.backward_starts import BackwardCurriculum, BackwardStarts
    from skillchain.curricula.spec import BackwardSpec

    spec = BackwardSpec.model_validate(
        {
            "type": "backward",
            "task": "stool",
            "stages": ["reach_leg0", "reach_leg1"],
            "window": 1,
            "threshold": 0.5,
            "replay_fraction": 0.0,
            "bank_size": 1,
        }
    )
    starts = BackwardStarts(spec, env.task, np.random.default_rng(0))
    wrapped = BackwardCurriculum(env, starts)
    outcome = None
    for seed in range(4):  # the oracle chain sometimes fails to insert: find one that works
        obs, info = wrapped.reset(seed=seed)
        assert info["start_stage"] == 1
        leg0 = [s for s in env.subtask_ids if s.endswith("leg0")]
        assert all(info["subtasks"][s] for s in leg0)  # the prefix was fast-forwarded
        assert all(_feature(env, obs, f"done:{s}") == 1.0 for s in leg0)
        assert env.action_masks().tolist() == [s == "reach_leg1" for s in env.subtask_ids]
        done = False
        while not done:
            obs, _, term, trunc, info = wrapped.step(int(np.flatnonzero(env.action_masks())[0]))
            done = term or trunc
        outcome = info.get("curriculum_event")
        if outcome is not None:
            break
    assert outcome is not None and outcome.to_stage == 0  # a success moved the start earlier
    assert len(starts.banks[1]) == 1 and starts.fast_forward_steps > 0
    obs, info = wrapped.reset(seed=9)
    assert info["start_stage"] == 0 and not any(info["subtasks"].values())


@pytest.mark.mujoco
def test_a_prefix_that_never_completes_is_a_clear_error(env: HighLevelEnv) -> None:
    # A grasp's initiation set wants the open hand above its leg: from the scene's start it refuses.
    with pytest.raises(SimulationError, match="grasp_leg1 of 'stool' failed 2 times in a row"):
        env.reset(seed=0, options={"prefix": ["grasp_leg1"], "prefix_tries": 2})
