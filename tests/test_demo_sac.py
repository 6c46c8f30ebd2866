"""DemoSAC (SAC + Q-filtered BC on demos): trains, checkpoints its demo buffer, resumes, loads."""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml

from skillchain.skills.demo_sac import DemoSAC
from skillchain.skills.env import SkillEnv
from skillchain.skills.library import load_policy
from skillchain.skills.spec import load_skill_spec
from skillchain.skills.train import _load_checkpoint, train_skill

pytestmark = pytest.mark.mujoco


def test_demo_sac_run_resume_and_load(tiny_reach_spec: Path, tmp_path: Path) -> None:
    data = yaml.safe_load(tiny_reach_spec.read_text())
    data["train"].update(bc_weight=1.0, bc_steps=20, timesteps=200, checkpoint_every=100)
    path = tmp_path / "reach_bc.yaml"
    path.write_text(yaml.safe_dump(data))
    spec = load_skill_spec(path)
    run = tmp_path / "run"
    res = train_skill(spec, path, run, progress=False)
    assert res.card.algorithm == "SAC+Q-filtered BC"
    assert (run / "checkpoints" / "step_0000000200" / "demo_buffer.pkl").exists()

    env = SkillEnv(spec)
    model, ckpt = _load_checkpoint(run, env, spec)
    assert isinstance(model, DemoSAC) and ckpt.step == 200
    assert model.demo_buffer is not None and model.demo_buffer.size() == res.card.demo_transitions

    more = train_skill(spec, path, run, timesteps=300, resume=True, progress=False)
    assert more.resumed_from == 200 and more.env_steps == 300
    policy, _ = load_policy(run, spec, env)  # a DemoSAC zip loads as a plain SAC policy
    obs, _ = env.reset(seed=0)
    assert env.action_space.shape == policy.predict(obs, deterministic=True)[0].shape
    env.close()


def test_bc_weight_needs_demos(tiny_reach_spec: Path, tmp_path: Path) -> None:
    from skillchain.errors import SpecError

    data = yaml.safe_load(tiny_reach_spec.read_text())
    data["train"].update(bc_weight=1.0, demos=0)
    path = tmp_path / "bad.yaml"
    path.write_text(yaml.safe_dump(data))
    with pytest.raises(SpecError, match="bc_weight > 0 needs demos"):
        load_skill_spec(path)
