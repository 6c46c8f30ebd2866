"""The skill SAC: built from a skill spec's ``train`` settings, warm-started from the oracle,
saved into and loaded from a checkpoint folder."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from stable_baselines3.common.save_util import load_from_pkl, save_to_pkl

from skillchain import seeding
from skillchain.seeding import Stream
from skillchain.skills.env import SkillEnv
from skillchain.skills.spec import SkillSpec
from skillchain.training.dagger import run_dagger
from skillchain.training.demo_sac import DemoSAC
from skillchain.training.demos import add_demonstrations
from skillchain.training.pretrain import pretrain_from_demos


def make_model(spec: SkillSpec, env: Any, tensorboard: Path | None = None) -> Any:
    """The SAC (DemoSAC with ``train.bc_weight``, HER with ``train.her``) that ``spec.train``
    describes, on ``env``'s spaces, seeded with ``train.seed``; logs to ``tensorboard``."""
    from stable_baselines3 import SAC, HerReplayBuffer

    t = spec.train
    kwargs: dict[str, Any] = {}
    if t.her is not None:
        kwargs["replay_buffer_class"] = HerReplayBuffer
        kwargs["replay_buffer_kwargs"] = {
            "n_sampled_goal": t.her.n_sampled_goal,
            "goal_selection_strategy": t.her.goal_selection_strategy,
        }
    if t.bc_weight > 0:
        kwargs.update(bc_weight=t.bc_weight, critic_warmup=t.critic_warmup, q_normalize=t.q_normalize)
    cls = DemoSAC if t.bc_weight > 0 else SAC
    return cls(
        "MultiInputPolicy" if t.her is not None else "MlpPolicy",
        env,
        learning_rate=t.sac.learning_rate,
        buffer_size=t.sac.buffer_size,
        batch_size=t.sac.batch_size,
        gamma=t.sac.gamma,
        tau=t.sac.tau,
        learning_starts=t.sac.learning_starts,
        train_freq=t.sac.train_freq,
        gradient_steps=t.sac.gradient_steps,
        ent_coef=t.sac.ent_coef,
        policy_kwargs={"net_arch": list(t.sac.net_arch)},
        tensorboard_log=str(tensorboard) if tensorboard is not None else None,
        seed=t.seed,
        device="cpu",
        verbose=0,
        **kwargs,
    )


def warm_start(model: Any, spec: SkillSpec, env: SkillEnv) -> dict[str, Any]:
    """Puts ``train.demos`` noisy oracle episodes, run in ``env``, into the model's replay
    buffer (and DemoSAC's demo buffer), runs ``train.bc_steps`` of BC + TD pretraining, then
    ``train.dagger_rounds`` DAgger rounds (see :mod:`skillchain.training.dagger`).

    Returns:
        The demonstrations' and the pretraining's statistics; with DAgger also
        ``dagger_transitions`` and ``dagger`` (per round: the clone's success and losses).
    """
    t = spec.train
    buffers = [model.replay_buffer]
    if isinstance(model, DemoSAC):
        labelled = t.dagger_rounds * t.dagger_episodes
        buffers.append(model.make_demo_buffer(max(1, (t.demos + labelled) * spec.max_steps)))
    rng = seeding.generator(Stream.DEMOS, t.seed)
    stats: dict[str, Any] = add_demonstrations(env, buffers, t.demos, t.demo_noise, rng)
    stats |= pretrain_from_demos(model, t.bc_steps, t.sac.batch_size)
    if t.dagger_rounds > 0:
        rounds = run_dagger(
            model,
            env,
            rounds=t.dagger_rounds,
            episodes=t.dagger_episodes,
            bc_steps=t.dagger_bc_steps,
            batch_size=t.sac.batch_size,
            rng=rng,  # drawn after the demos: runs without DAgger see the same demos as before
        )
        stats |= {"dagger_transitions": sum(r["transitions"] for r in rounds), "dagger": rounds}
    return stats


def sac_class(spec: SkillSpec) -> Any:
    """DemoSAC with ``train.bc_weight``, else SB3's SAC."""
    from stable_baselines3 import SAC

    return DemoSAC if spec.train.bc_weight > 0 else SAC


def save_sac(model: Any, folder: Path) -> None:
    """Writes a SAC checkpoint: the model, its replay buffer and DemoSAC's demonstrations."""
    model.save(folder / "model.zip")
    model.save_replay_buffer(folder / "replay_buffer.pkl")
    if isinstance(model, DemoSAC):
        save_to_pkl(folder / "demo_buffer.pkl", model.demo_buffer)


def load_sac(spec: SkillSpec, folder: Path, env: Any) -> Any:
    """Reads what :func:`save_sac` wrote, for ``env``."""
    return load_sac_as(sac_class(spec), folder, env)


def load_sac_as(cls: Any, folder: Path, env: Any) -> Any:
    """Reads what :func:`save_sac` wrote into a model of ``cls`` (SAC or DemoSAC), for ``env``."""
    model = cls.load(folder / "model.zip", env=env, device="cpu")
    model.load_replay_buffer(folder / "replay_buffer.pkl")
    if isinstance(model, DemoSAC):
        model.demo_buffer = load_from_pkl(folder / "demo_buffer.pkl")
    return model
