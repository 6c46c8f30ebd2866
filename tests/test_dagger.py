"""DAgger: the replay buffer gets what was executed, the BC buffer the oracle's labels."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pytest
import yaml

from skillchain.errors import SpecError
from skillchain.skills.env import SkillEnv
from skillchain.skills.spec import load_skill_spec
from skillchain.training.dagger import dagger_round
from skillchain.training.demo_sac import DemoSAC
from skillchain.training.skill import train_skill


class _ConstantPolicy:
    """Stands in for a model: always the same action, with the real model's buffers."""

    def __init__(self, model: DemoSAC, action: np.ndarray) -> None:
        self.replay_buffer = model.replay_buffer
        self.demo_buffer = model.demo_buffer
        self.action = action.astype(np.float32)

    def predict(self, obs: Any, deterministic: bool = True) -> tuple[np.ndarray, None]:
        return self.action, None


@pytest.mark.mujoco
def test_a_round_executes_the_policy_and_stores_the_oracles_labels(tiny_reach_spec: Path) -> None:
    spec = load_skill_spec(tiny_reach_spec)
    env = SkillEnv(spec)
    model = DemoSAC("MlpPolicy", env, learning_starts=0, device="cpu", seed=0)
    labels = model.make_demo_buffer(500)
    still = np.zeros(env.action_space.shape, dtype=np.float32)
    stats = dagger_round(_ConstantPolicy(model, still), env, 2, np.random.default_rng(0))

    n = int(stats["transitions"])
    assert n == model.replay_buffer.size() == labels.size() > 0
    assert stats["success_rate"] == 0.0  # a hand that never moves reaches nothing
    executed = model.replay_buffer.actions[:n, 0]
    labelled = labels.actions[:n, 0]
    assert np.all(executed == 0.0)
    assert np.abs(labelled).max() > 0.1  # the oracle asked to move
    assert stats["disagreement"] == pytest.approx(float(np.linalg.norm(labelled, axis=1).mean()), rel=1e-4)
    # Both buffers hold the same states: only the action differs.
    np.testing.assert_array_equal(model.replay_buffer.observations[:n], labels.observations[:n])
    np.testing.assert_array_equal(model.replay_buffer.rewards[:n], labels.rewards[:n])
    env.close()


@pytest.mark.mujoco
def test_each_label_is_the_oracles_action_in_the_state_the_policy_acted_in(tiny_reach_spec: Path) -> None:
    spec = load_skill_spec(tiny_reach_spec)
    env = SkillEnv(spec)
    model = DemoSAC("MlpPolicy", env, learning_starts=0, device="cpu", seed=0)
    labels = model.make_demo_buffer(500)
    push = np.full(env.action_space.shape, 0.4, dtype=np.float32)  # the hand moves every step
    dagger_round(_ConstantPolicy(model, push), env, 1, np.random.default_rng(0))

    env.reset(seed=int(np.random.default_rng(0).integers(2**31)))  # the same episode again
    expected = []
    for _ in range(labels.size()):
        expected.append(env.oracle_action())
        env.step(push)
    np.testing.assert_allclose(labels.actions[: labels.size(), 0], np.array(expected), atol=1e-6)
    env.close()


@pytest.mark.mujoco
def test_train_skill_records_dagger_in_the_card(tiny_reach_spec: Path, tmp_path: Path) -> None:
    data = yaml.safe_load(tiny_reach_spec.read_text())
    data["train"].update(
        bc_weight=1.0, bc_steps=10, dagger_rounds=2, dagger_episodes=1, dagger_bc_steps=5, timesteps=100
    )
    path = tmp_path / "reach_dagger.yaml"
    path.write_text(yaml.safe_dump(data))
    spec = load_skill_spec(path)
    res = train_skill(spec, path, tmp_path / "run", progress=False)
    card = res.card
    assert card.dagger_success is not None and len(card.dagger_success) == 2
    assert card.dagger_transitions > 0
    model = DemoSAC.load(tmp_path / "run" / "checkpoints" / "step_0000000100" / "model.zip", device="cpu")
    assert model.num_timesteps == 100
    from stable_baselines3.common.save_util import load_from_pkl

    demo = load_from_pkl(tmp_path / "run" / "checkpoints" / "step_0000000100" / "demo_buffer.pkl")
    assert demo.size() == card.demo_transitions + card.dagger_transitions


def test_dagger_needs_a_bc_buffer(tiny_reach_spec: Path, tmp_path: Path) -> None:
    data = yaml.safe_load(tiny_reach_spec.read_text())
    data["train"].update(dagger_rounds=1)
    path = tmp_path / "bad.yaml"
    path.write_text(yaml.safe_dump(data))
    with pytest.raises(SpecError, match="dagger_rounds > 0 needs bc_weight > 0"):
        load_skill_spec(path)
