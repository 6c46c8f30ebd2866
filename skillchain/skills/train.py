"""``train_skill``: SAC on one skill env, seeded with oracle demonstrations, resumable.

A run folder holds everything the run produces: ``config.yaml`` (the resolved spec),
``checkpoints/step_*/`` (model, replay buffer, RNG and counters), ``eval.jsonl`` (the learning
curve), ``tb/`` (tensorboard), ``monitor.csv``, and at the end ``policy.zip`` + ``card.json``.
"""

from __future__ import annotations

import datetime as dt
import json
import shlex
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import yaml
from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.save_util import load_from_pkl, save_to_pkl

from skillchain import checkpoints, seeding
from skillchain.curricula.skill_teacher import TeacherCurriculum
from skillchain.errors import CheckpointError, CurriculumError, SpecError
from skillchain.seeding import Stream
from skillchain.skills.callbacks import AtomicCheckpoint, PeriodicEval, Progress, WallClock
from skillchain.skills.dagger import run_dagger
from skillchain.skills.demo_sac import DemoSAC
from skillchain.skills.demos import add_demonstrations
from skillchain.skills.env import SkillEnv
from skillchain.skills.evaluate import SkillEvalResult, chain_start_env, run_episodes, sb3_policy
from skillchain.skills.library import POLICY_FILE, Card, HeldOut
from skillchain.skills.pretrain import pretrain_from_demos
from skillchain.skills.spec import SkillSpec, TrainSpec, load_skill_spec
from skillchain.versions import package_versions

CONFIG_FILE = "config.yaml"


@dataclass
class TrainOutcome:
    """What a finished training run produced."""

    run_dir: Path
    env_steps: int
    wall_time_s: float
    held_out: SkillEvalResult
    card: Card
    resumed_from: int | None


def default_run_dir(spec: SkillSpec, seed: int) -> Path:
    """``runs/skills/<skill>-s<seed>``."""
    return Path("runs") / "skills" / f"{spec.skill}-s{seed}"


def _resolve(spec: SkillSpec, timesteps: int | None, seed: int | None, demos: int | None) -> SkillSpec:
    updates: dict[str, Any] = {}
    if timesteps is not None:
        updates["timesteps"] = timesteps
    if seed is not None:
        updates["seed"] = seed
    if demos is not None:
        updates["demos"] = demos
    train = TrainSpec.model_validate({**spec.train.model_dump(), **updates})
    return spec.model_copy(update={"train": train})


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
    ``train.dagger_rounds`` DAgger rounds (see :mod:`skillchain.skills.dagger`).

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


CURRICULUM_FILE = "curriculum.yaml"


def _teacher(
    spec: SkillSpec, run_dir: Path, curriculum: Path | None, resume: bool
) -> TeacherCurriculum | None:
    """The run's ALP-GMM teacher (its spec is kept in the run folder for resumes), or None.

    Raises:
        SpecError: The curriculum is not an ALP-GMM spec for this skill.
    """
    from skillchain.curricula.spec import AlpGmmSpec, load_curriculum_spec

    kept = run_dir / CURRICULUM_FILE
    if curriculum is None and resume and kept.exists():
        curriculum = kept
    if curriculum is None:
        return None
    cur = load_curriculum_spec(curriculum)
    if not isinstance(cur, AlpGmmSpec):
        raise SpecError(f"{curriculum}: train-skill runs ALP-GMM curricula (type: alp_gmm), not {cur.type}")
    if spec.train.her is not None:
        raise SpecError(f"{curriculum}: a parameter curriculum cannot be combined with HER (train.her)")
    try:
        teacher = TeacherCurriculum(
            cur, spec.skill, spec.params, seeding.generator(Stream.CURRICULUM, spec.train.seed)
        )
    except CurriculumError as exc:
        raise SpecError(f"{curriculum}: {exc}") from None
    if curriculum != kept:
        kept.write_text(Path(curriculum).read_text())
    return teacher


class TeacherLog(BaseCallback):
    """Logs the teacher under ``curriculum/*`` and appends a row to ``curriculum.jsonl`` at
    every mixture refit (what the teacher believes, as the run goes)."""

    def __init__(self, teacher: TeacherCurriculum, path: Path) -> None:
        super().__init__()
        self.teacher, self.path = teacher, path
        self.fits = teacher.teacher.n_updates // teacher.spec.fit_rate

    def _on_step(self) -> bool:
        fits = self.teacher.teacher.n_updates // self.teacher.spec.fit_rate
        if fits != self.fits:
            self.fits = fits
            stats = self.teacher.stats()
            for k, v in stats.items():
                self.logger.record(f"curriculum/{k}", v)
            gmm = self.teacher.teacher.gmm
            row: dict[str, Any] = {"step": int(self.model.num_timesteps), **stats}
            if gmm is not None:
                row["alp_means"] = gmm.alp_means.tolist()
                row["means"] = [self.teacher.teacher.to_raw(m[:-1]).tolist() for m in gmm.means]
            with open(self.path, "a") as f:
                f.write(json.dumps(row) + "\n")
        return True


def _load_checkpoint(run_dir: Path, env: Any, spec: SkillSpec) -> tuple[Any, checkpoints.Checkpoint]:
    """Loads the newest checkpoint that loads cleanly, falling back to older ones."""
    from stable_baselines3 import SAC

    cls = DemoSAC if spec.train.bc_weight > 0 else SAC

    def load(ckpt: checkpoints.Checkpoint) -> Any:
        model = cls.load(ckpt.path / "model.zip", env=env, device="cpu")
        model.load_replay_buffer(ckpt.path / "replay_buffer.pkl")
        if isinstance(model, DemoSAC):
            model.demo_buffer = load_from_pkl(ckpt.path / "demo_buffer.pkl")
        return model

    hint = f"skillchain train-skill {spec.skill} --run-dir {run_dir}"
    return checkpoints.load_newest(run_dir / "checkpoints", load, hint)


def _open_run(
    spec: SkillSpec,
    spec_path: Path,
    run_dir: Path | None,
    timesteps: int | None,
    seed: int | None,
    demos: int | None,
    resume: bool,
) -> tuple[SkillSpec, Path]:
    """The run's resolved spec and folder: read back on resume, written on a fresh start."""
    if resume:
        if run_dir is None:
            run_dir = default_run_dir(spec, seed if seed is not None else spec.train.seed)
        if not (run_dir / CONFIG_FILE).exists():
            raise CheckpointError(
                f"--resume: {run_dir} holds no run; start it with: skillchain train-skill {spec.skill}"
            )
        spec = _resolve(load_skill_spec(run_dir / CONFIG_FILE), timesteps, None, None)
    else:
        spec = _resolve(spec, timesteps, seed, demos)
        run_dir = run_dir or default_run_dir(spec, spec.train.seed)
        if checkpoints.candidates(run_dir / "checkpoints") or (run_dir / POLICY_FILE).exists():
            raise CheckpointError(
                f"{run_dir} already holds a run; continue it with --resume or pick another --run-dir"
            )
        run_dir.mkdir(parents=True, exist_ok=True)
        (run_dir / "eval.jsonl").unlink(missing_ok=True)
        (run_dir / "commands.txt").unlink(missing_ok=True)
        (run_dir / CONFIG_FILE).write_text(
            f"# resolved from {spec_path}; env hash {spec.env_hash()}\n"
            + yaml.safe_dump(spec.model_dump(mode="json"), sort_keys=False)
        )
    return spec, run_dir


def _chain_start(spec: SkillSpec, model: Any, progress: bool) -> HeldOut | None:
    """Held-out success from the shipped predecessors' terminal states (None without them)."""
    if not spec.start.chain:
        return None
    try:
        env = chain_start_env(spec)
    except CheckpointError as exc:
        print(f"no chain-start evaluation: {exc}", file=sys.stderr)
        return None
    t = spec.train
    res = run_episodes(
        env,
        sb3_policy(model),
        seeding.seeds(Stream.HELD_OUT, t.seed, t.final_eval_episodes),
        name="chain start",
        seed=t.seed,
        progress=progress,
    )
    env.close()
    return HeldOut.from_result(res, "HELD_OUT, predecessors from skills/library")


def train_skill(
    spec: SkillSpec,
    spec_path: Path,
    run_dir: Path | None = None,
    *,
    timesteps: int | None = None,
    seed: int | None = None,
    demos: int | None = None,
    resume: bool = False,
    progress: bool = True,
    video: bool = False,
    curriculum: Path | None = None,
) -> TrainOutcome:
    """Trains one skill with SAC and writes everything into ``run_dir``.

    Args:
        spec: The skill spec as read from ``spec_path``.
        spec_path: Where the spec came from (recorded in the card).
        run_dir: Run folder; default ``runs/skills/<skill>-s<seed>``.
        timesteps: Total env steps (overrides the spec); with ``resume`` it may extend a run.
        seed: Training seed (overrides the spec).
        demos: Oracle demonstration episodes (overrides the spec; 0 turns them off).
        resume: Continue from the newest complete checkpoint in ``run_dir``.
        progress: Show a progress bar.
        video: Also render one held-out episode into ``video.mp4``.
        curriculum: An ALP-GMM spec (``curricula/*.yaml``) choosing each training episode's
            skill parameters; copied into the run, so ``resume`` needs no repeat of it.

    Raises:
        CheckpointError: ``resume`` without a checkpoint, or a fresh start in a used folder.
    """
    import torch
    from stable_baselines3.common.monitor import Monitor

    torch.set_num_threads(1)  # faster than 2 threads for these small networks (measured)
    # The console script, or ``python -m skillchain``.
    cli = sys.argv[0].endswith(("skillchain", "skillchain/__main__.py"))
    command = shlex.join(["skillchain", *sys.argv[1:]]) if cli else ""
    spec, run_dir = _open_run(spec, spec_path, run_dir, timesteps, seed, demos, resume)
    t = spec.train
    # Every invocation of the run (the first and each --resume) is recorded for the card.
    with open(run_dir / "commands.txt", "a") as f:
        f.write((command or "train_skill() from Python") + "\n")

    train_env = Monitor(SkillEnv(spec), filename=str(run_dir / "monitor"))
    eval_env = SkillEnv(spec)
    teacher = _teacher(spec, run_dir, curriculum, resume)
    resumed_from: int | None = None
    if resume:
        model, ckpt = _load_checkpoint(run_dir, train_env, spec)
        resumed_from = ckpt.step
        train_env.unwrapped.set_rng_state(ckpt.state["env_rng"])  # type: ignore[attr-defined]
        if teacher is not None:
            teacher.load_state_dict(ckpt.state["curriculum"])
        clock = WallClock(ckpt.state["wall_time_s"])
        demo_stats = ckpt.state["demos"]
        checkpoints.truncate_log(run_dir / "eval.jsonl", ckpt.step)
        print(f"resuming {run_dir} from step {ckpt.step} of {t.timesteps}", file=sys.stderr)
    else:
        model = make_model(spec, train_env, run_dir / "tb")
        clock = WallClock()
        demo_stats = warm_start(model, spec, eval_env)

    def save(step: int) -> None:
        def write(folder: Path) -> None:
            model.save(folder / "model.zip")
            model.save_replay_buffer(folder / "replay_buffer.pkl")
            if isinstance(model, DemoSAC):
                save_to_pkl(folder / "demo_buffer.pkl", model.demo_buffer)

        state = {
            "wall_time_s": clock.total(),
            "env_rng": train_env.unwrapped.get_rng_state(),  # type: ignore[attr-defined]
            "demos": demo_stats,
            "env_hash": spec.env_hash(),
            "curriculum": teacher.state_dict() if teacher is not None else None,
        }
        checkpoints.save(run_dir / "checkpoints", step, write, state)

    best = checkpoints.BestModel(run_dir / "best", model, resumed_from) if t.select == "best" else None
    evaluator = PeriodicEval(
        eval_env,
        seeding.seeds(Stream.VALIDATION, t.seed, t.eval_episodes),
        t.eval_every,
        run_dir / "eval.jsonl",
        clock,
        on_result=best.offer if best is not None else None,
    )
    start = int(model.num_timesteps)
    remaining = t.timesteps - start
    callbacks = [evaluator, AtomicCheckpoint(t.checkpoint_every, save)]
    if teacher is not None:
        model.get_env().env_method("set_curriculum", teacher)  # the env hook draws and reports
        callbacks.append(TeacherLog(teacher, run_dir / "curriculum.jsonl"))
    if remaining > 0:
        bar = Progress(t.timesteps, start, evaluator, progress)
        model.learn(
            remaining,
            callback=[*callbacks, bar],
            reset_num_timesteps=not resume,
            tb_log_name="sac",
        )
        if model.num_timesteps % t.checkpoint_every:
            save(int(model.num_timesteps))
    train_wall = clock.total()
    selected_step = None
    if best is not None and best.step is not None:
        model = type(model).load(best.path, device="cpu")  # the best validation model is shipped
        selected_step = best.step
    model.save(run_dir / POLICY_FILE)

    held_out_env = SkillEnv(spec)
    held = run_episodes(
        held_out_env,
        sb3_policy(model),
        seeding.seeds(Stream.HELD_OUT, t.seed, t.final_eval_episodes),
        name=str(run_dir / POLICY_FILE),
        seed=t.seed,
        video=run_dir / "video.mp4" if video else None,
        progress=progress,
    )
    chain_start = _chain_start(spec, model, progress)
    card = Card(
        skill=spec.skill,
        spec_path=str(spec_path),
        spec_hash=spec.env_hash(),
        observation_space=repr(eval_env.observation_space),
        action_space=repr(eval_env.action_space),
        algorithm="SAC+HER" if t.her else ("SAC+Q-filtered BC" if t.bc_weight > 0 else "SAC"),
        env_steps=int(model.num_timesteps),
        demo_transitions=int(demo_stats["transitions"]),
        dagger_transitions=int(demo_stats.get("dagger_transitions", 0)),
        dagger_success=[r["success_rate"] for r in demo_stats.get("dagger", [])] or None,
        wall_time_s=round(train_wall, 1),
        seed=t.seed,
        held_out=HeldOut.from_result(held),
        chain_start=chain_start,
        sim_timestep=spec.scene.sim_timestep,
        control_freq=spec.scene.control_freq,
        command=" ; ".join((run_dir / "commands.txt").read_text().splitlines()),
        run_dir=str(run_dir),
        selected_step=selected_step,
        created=dt.datetime.now(dt.UTC).isoformat(timespec="seconds"),
        versions=package_versions(),
    )
    card.write(run_dir)
    for env in (train_env, eval_env, held_out_env):
        env.close()
    return TrainOutcome(run_dir, int(model.num_timesteps), train_wall, held, card, resumed_from)
