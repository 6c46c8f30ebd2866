"""DemoSAC (SAC + Q-filtered BC on demos): trains, checkpoints its demo buffer, resumes, loads."""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml

from skillchain import checkpoints
from skillchain.skills.env import SkillEnv
from skillchain.skills.library import load_policy
from skillchain.skills.spec import load_skill_spec
from skillchain.training.demo_sac import DemoSAC
from skillchain.training.sac import load_sac
from skillchain.training.skill import train_skill


@pytest.mark.mujoco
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
    ckpt = checkpoints.candidates(run / "checkpoints")[0]
    model = load_sac(spec, ckpt.path, env)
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


@pytest.mark.mujoco
def test_critic_warmup_leaves_the_actor_alone(tiny_reach_spec: Path, tmp_path: Path) -> None:
    import torch as th
    from stable_baselines3.common.logger import configure

    spec = load_skill_spec(tiny_reach_spec)
    env = SkillEnv(spec)
    model = DemoSAC(
        "MlpPolicy", env, critic_warmup=3, q_normalize=True, learning_starts=0, device="cpu", seed=0
    )
    model.make_demo_buffer(100)
    obs, _ = env.reset(seed=0)
    for _ in range(40):  # a few transitions in both buffers
        action = env.oracle_action()
        nxt, reward, term, trunc, info = env.step(action)
        for buf in (model.replay_buffer, model.demo_buffer):
            assert buf is not None
            buf.add(obs[None], nxt[None], action[None], reward, term, [info])
        obs = nxt if not (term or trunc) else env.reset()[0]
    model.set_logger(configure(None, []))

    def snapshot() -> tuple[list[th.Tensor], list[th.Tensor]]:
        return (
            [p.detach().clone() for p in model.actor.parameters()],
            [p.detach().clone() for p in model.critic.parameters()],
        )

    actor0, critic0 = snapshot()
    ent0 = float(model.log_ent_coef.detach())  # type: ignore[union-attr]
    model.train(gradient_steps=3, batch_size=16)
    actor1, critic1 = snapshot()
    assert all(th.equal(a, b) for a, b in zip(actor0, actor1, strict=True))
    assert not all(th.equal(a, b) for a, b in zip(critic0, critic1, strict=True))
    assert float(model.log_ent_coef.detach()) == ent0  # type: ignore[union-attr]
    model.train(gradient_steps=2, batch_size=16)  # warm-up over: the actor moves now
    actor2, _ = snapshot()
    assert not all(th.equal(a, b) for a, b in zip(actor1, actor2, strict=True))
    env.close()
