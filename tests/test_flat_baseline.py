"""The flat baseline's fair chance: the high level's observation plus the arm's joints, starts
late in the task (a backward curriculum), oracle demonstrations of whole tasks, a reward scale."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from stable_baselines3.common.buffers import ReplayBuffer

from skillchain import checkpoints
from skillchain.tasks.algorithms import ALGORITHMS, FlatSACParams
from skillchain.tasks.env import TaskEnv
from skillchain.tasks.high_level import HighLevelEnv
from skillchain.training.flat_demos import add_task_demonstrations, demo_orders

REPO = Path(__file__).resolve().parents[1]
STOOL = REPO / "tasks" / "stool.yaml"


def test_the_flat_baselines_own_fields_are_not_passed_to_sb3() -> None:
    import gymnasium as gym

    from skillchain.training.demo_sac import DemoSAC

    hp = FlatSACParams(reward_scale=3.0, demo_transitions=10, bc_steps=2, bc_weight=0.5, buffer_size=100)
    env = gym.make("Pendulum-v1")
    model = ALGORITHMS["flat-sac"].make(env, hp, seed=0, tensorboard=None, cls=DemoSAC)
    assert model.bc_weight == 0.5 and model.buffer_size == 100
    env.close()


@pytest.mark.mujoco
def test_the_flat_env_sees_what_the_high_level_sees_and_the_arm_joints() -> None:
    flat, high = TaskEnv(STOOL), HighLevelEnv(STOOL, actors="oracle")
    obs, _ = flat.reset(seed=3)
    seen, _ = high.reset(seed=3)
    arm = [n for n in flat.scene.state.joints if "/" not in n]
    assert len(arm) == 7  # the Panda's
    n_tries = len(high.subtask_ids)
    assert obs.shape == (len(seen) - n_tries + len(arm),)
    np.testing.assert_allclose(obs[: len(seen) - n_tries], seen[:-n_tries], atol=1e-6)
    np.testing.assert_allclose(obs[-len(arm) :], [flat.scene.state.joints[j] for j in arm], atol=1e-6)
    flat.close()
    high.close()


@pytest.mark.mujoco
def test_a_flat_episode_starts_after_a_prefix_played_by_the_oracles() -> None:
    env = TaskEnv(STOOL, reward_scale=2.0)
    first = env.graph.ids[:2]  # reach and grasp the first leg
    _, info = env.reset(seed=1, options={"prefix": first, "prefix_tries": 3})
    assert info["fast_forward_steps"] > 0 and info["start"].done == frozenset(first)
    assert [sid for sid, d in info["subtasks"].items() if d] == list(first)
    _, info2 = env.reset(options={"start": info["start"]})
    assert info2["completed"] == 2 and "fast_forward_steps" not in info2
    env.close()


@pytest.mark.mujoco
def test_oracle_demonstrations_fill_the_buffers_with_full_controller_actions() -> None:
    env = TaskEnv(STOOL)
    buffer = ReplayBuffer(500, env.observation_space, env.action_space, handle_timeout_termination=True)
    stats = add_task_demonstrations(env, [buffer], 150, demo_orders(env, None), 0.1, np.random.default_rng(0))
    assert stats["transitions"] == 150 and buffer.size() == 150
    actions = buffer.actions[:150, 0]
    assert actions.shape[1] == env.action_space.shape[0] and np.abs(actions).max() <= 1.0
    assert np.abs(buffer.rewards[:150]).max() <= 1.0  # +1 per subtask done (scale 1), no bonus yet
    assert buffer.rewards[:150].sum() >= 1  # the oracles get the first leg at least reached
    env.close()


@pytest.mark.mujoco
def test_flat_sac_with_demonstrations_and_a_backward_curriculum_resumes(tmp_path: Path) -> None:
    hp = tmp_path / "flat.yaml"
    hp.write_text(
        "demo_transitions: 120\nbc_steps: 5\nbc_weight: 1.0\nlearning_starts: 40\nbatch_size: 32\n"
        "reward_scale: 2.0\n"
    )
    spec = tmp_path / "bw.yaml"
    spec.write_text(
        "type: backward\ntask: stool\nstages: [reach_leg0, insert_leg1]\n"
        "window: 2\nthreshold: 0.5\nreplay_fraction: 0.0\nbank_size: 2\n"
    )
    run = tmp_path / "flat"
    cli = [sys.executable, "-m", "skillchain", "train-task"]
    common = ["--eval-episodes", "1", "--final-episodes", "1", "--no-progress"]
    common += ["--checkpoint-minutes", "0.005"]
    flat = ["--algo", "flat-sac", "--timesteps", "100", "--eval-every", "100", "--hparams", str(hp)]
    first = subprocess.run(
        [*cli, str(STOOL), *flat, "--curriculum", str(spec), "--run-dir", str(run), *common],
        cwd=REPO,
        capture_output=True,
        text=True,
    )
    assert first.returncode == 0, first.stderr
    demos = json.loads((run / "demos.json").read_text())
    assert demos["transitions"] == 120 and demos["episodes"] >= 1
    ckpt = checkpoints.candidates(run / "checkpoints")[0]
    assert (ckpt.path / "demo_buffer.pkl").exists()
    assert ckpt.state["curriculum"]["fast_forward_steps"] > 0  # it started past reach_leg0 … grasp_leg1
    more = subprocess.run(
        [*cli, "--resume", str(run), "--timesteps", "160", *common], cwd=REPO, capture_output=True, text=True
    )
    assert more.returncode == 0, more.stderr
    assert checkpoints.candidates(run / "checkpoints")[0].step >= 160
    assert json.loads((run / "demos.json").read_text()) == demos  # not collected again
