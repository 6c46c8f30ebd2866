"""``train_skill``: SAC on one skill env, seeded with oracle demonstrations, resumable.

Its :class:`~skillchain.training.run.Run` folder holds ``config.yaml`` (the resolved spec),
``commands.txt``, ``checkpoints/step_*/`` (model, replay buffer, RNG and counters),
``eval.jsonl`` (the learning curve), ``tb/`` (tensorboard), ``monitor.monitor.csv`` (SB3's
per-episode log), with ALP-GMM ``curriculum.yaml`` and ``curriculum.jsonl``, and at the end
``policy.zip`` + ``card.json``.
"""

from __future__ import annotations

import datetime as dt
import functools
import sys
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any, ClassVar

import gymnasium as gym
import yaml
from pydantic import ValidationError

from skillchain import seeding
from skillchain.curricula.skill_teacher import ParamCurriculum, TeacherCurriculum
from skillchain.curricula.spec import AlpGmmSpec, load_curriculum_spec
from skillchain.errors import CheckpointError, CurriculumError, SpecError
from skillchain.metrics import SkillEvalResult
from skillchain.seeding import Stream
from skillchain.skills.actors import policy_actor
from skillchain.skills.base import SKILLS
from skillchain.skills.env import SkillEnv
from skillchain.skills.evaluate import chain_start_env, run_episodes
from skillchain.skills.library import POLICY_FILE, Card, HeldOut
from skillchain.skills.spec import SkillSpec, TrainSpec, load_skill_spec
from skillchain.training.callbacks import AtomicCheckpoint, PeriodicEval, Progress, TeacherLog
from skillchain.training.run import Run
from skillchain.training.sac import load_sac, make_model, save_sac, warm_start
from skillchain.versions import package_versions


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


def _resolve(
    spec: SkillSpec, timesteps: int | None, seed: int | None, demos: int | None, n_envs: int | None = None
) -> SkillSpec:
    updates: dict[str, Any] = {}
    if timesteps is not None:
        updates["timesteps"] = timesteps
    if seed is not None:
        updates["seed"] = seed
    if demos is not None:
        updates["demos"] = demos
    if n_envs is not None:
        updates["n_envs"] = n_envs
    try:
        train = TrainSpec.model_validate({**spec.train.model_dump(), **updates})
    except ValidationError as exc:  # e.g. --n-envs 2 with HER
        raise SpecError(f"{spec.skill}: train: {exc.errors()[0]['msg']}") from None
    return spec.model_copy(update={"train": train})


def _monitored_env(spec: SkillSpec, monitor: str) -> gym.Env[Any, Any]:
    """One training env with SB3's per-episode log (top level: a subprocess builds it)."""
    from stable_baselines3.common.monitor import Monitor

    return Monitor(SkillEnv(spec), filename=monitor)


def _train_env(spec: SkillSpec, run_dir: Path, teacher: TeacherCurriculum | None) -> Any:
    """The training env: one in this process, or ``train.n_envs`` in subprocesses."""
    from stable_baselines3.common.monitor import Monitor

    k = spec.train.n_envs
    if k == 1:
        skill_env: gym.Env[Any, Any] = SkillEnv(spec)
        if teacher is not None:
            skill_env = ParamCurriculum(skill_env, teacher)  # draws each episode's parameters
        return Monitor(skill_env, filename=str(run_dir / "monitor"))
    from stable_baselines3.common.vec_env import SubprocVecEnv

    fns: list[Callable[[], gym.Env[Any, Any]]] = [
        functools.partial(_monitored_env, spec, str(run_dir / f"monitor_{i}")) for i in range(k)
    ]
    # forkserver: a fork of a process that has run torch can deadlock in its thread pools.
    return SubprocVecEnv(fns, start_method="forkserver")


def _env_rng(env: Any) -> Any:
    """The training env's generator state (one per env when vectorised)."""
    if hasattr(env, "env_method"):
        return env.env_method("get_rng_state")
    return env.unwrapped.get_rng_state()


def _set_env_rng(env: Any, state: Any) -> None:
    """Restores :func:`_env_rng`."""
    if hasattr(env, "env_method"):
        if not isinstance(state, list) or len(state) != env.num_envs:
            raise CheckpointError(
                f"the checkpoint holds generators for another number of envs than {env.num_envs}"
            )
        for i, s in enumerate(state):
            env.env_method("set_rng_state", s, indices=[i])
    else:
        env.unwrapped.set_rng_state(state)


CURRICULUM_FILE = "curriculum.yaml"
TEACHER_LOG = "curriculum.jsonl"


def _teacher(spec: SkillSpec, curriculum: Path | None) -> TeacherCurriculum | None:
    """The run's ALP-GMM teacher from ``curriculum`` (None without one). Reads only: a fresh
    run checks its curriculum before its folder is made.

    Raises:
        SpecError: The curriculum is not an ALP-GMM spec for this skill.
    """
    if curriculum is None:
        return None
    cur = load_curriculum_spec(curriculum)
    if not isinstance(cur, AlpGmmSpec):
        raise SpecError(f"{curriculum}: train-skill runs ALP-GMM curricula (type: alp_gmm), not {cur.type}")
    if spec.train.her is not None:
        raise SpecError(f"{curriculum}: a parameter curriculum cannot be combined with HER (train.her)")
    if spec.train.n_envs > 1:
        raise SpecError(
            f"{curriculum}: a parameter curriculum runs one env (its teacher sees every episode); "
            f"use --n-envs 1, not {spec.train.n_envs}"
        )
    try:
        return TeacherCurriculum(
            cur, spec.skill, spec.params, seeding.generator(Stream.CURRICULUM, spec.train.seed)
        )
    except CurriculumError as exc:
        raise SpecError(f"{curriculum}: {exc}") from None


class SkillRunConfig:
    """A skill run's config: the resolved spec, kept as ``config.yaml``.

    Args:
        spec: The resolved spec (overrides applied).
        source: The spec file it was resolved from (named in the file's header).
    """

    file_name: ClassVar[str] = "config.yaml"

    def __init__(self, spec: SkillSpec, source: str = "") -> None:
        self.spec, self.source = spec, source

    def dump(self) -> str:
        return f"# resolved from {self.source}; env hash {self.spec.env_hash()}\n" + yaml.safe_dump(
            self.spec.model_dump(mode="json"), sort_keys=False
        )

    @classmethod
    def parse(cls, path: Path) -> SkillRunConfig:
        return cls(load_skill_spec(path), str(path))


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
        policy_actor(model),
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
    n_envs: int | None = None,
    resume: bool = False,
    progress: bool = True,
    video: bool = False,
    curriculum: Path | None = None,
    command: str = "train_skill() from Python",
    force: bool = False,
) -> TrainOutcome:
    """Trains one skill with SAC and writes everything into ``run_dir``.

    Args:
        spec: The skill spec as read from ``spec_path``.
        spec_path: Where the spec came from (recorded in the card).
        run_dir: Run folder; default ``runs/skills/<skill>-s<seed>``.
        timesteps: Total env steps (overrides the spec); with ``resume`` it may extend a run.
        seed: Training seed (overrides the spec).
        demos: Oracle demonstration episodes (overrides the spec; 0 turns them off).
        n_envs: Envs collecting in parallel, in subprocesses (overrides ``train.n_envs``). The
            spec's ``sac.train_freq`` and ``sac.gradient_steps`` then count vector steps, each
            of ``n_envs`` transitions: with the defaults (1 and 1), one update per vector step.
        resume: Continue from the newest complete checkpoint in ``run_dir``.
        progress: Show a progress bar.
        video: Also render one held-out episode into ``video.mp4``.
        curriculum: An ALP-GMM spec (``curricula/*.yaml``) choosing each training episode's
            skill parameters; copied into the run, so ``resume`` needs no repeat of it.
        command: How the run was invoked (the CLI passes its command line), for the card.
        force: Take over the run folder's lock left by another host.

    Raises:
        CheckpointError: ``resume`` without a checkpoint, or a fresh start in a used folder.
        SpecError: ``n_envs`` does not fit the spec (HER, a curriculum) or the run resumed.
    """
    import torch

    if SKILLS.get(spec.skill).scripted:
        raise SpecError(
            f"{spec_path}: {spec.skill!r} is scripted (nothing to learn: its policy is its oracle); "
            f"measure it with: skillchain eval-skill {spec.skill} --policy oracle"
        )
    torch.set_num_threads(1)  # faster than 2 threads for these small networks (measured)
    hint = f"skillchain train-skill {spec.skill} --run-dir RUN"
    if resume:
        run_dir = run_dir or default_run_dir(spec, seed if seed is not None else spec.train.seed)
        run, config = Run.resume(
            run_dir,
            SkillRunConfig,
            command=command,
            hint=hint,
            kind="train-skill",
            logs=(TEACHER_LOG,),
            force=force,
        )
        if n_envs is not None and n_envs != config.spec.train.n_envs:
            raise SpecError(
                f"--n-envs {n_envs}: {run_dir} was trained with {config.spec.train.n_envs} envs, and its "
                "replay buffer holds rows of that many; resume without --n-envs"
            )
        spec = _resolve(config.spec, timesteps, None, None)
        kept = run_dir / CURRICULUM_FILE  # the run's own copy, unless another is given
        teacher = _teacher(spec, curriculum or (kept if kept.exists() else None))
    else:
        spec = _resolve(spec, timesteps, seed, demos, n_envs)
        teacher = _teacher(spec, curriculum)  # checked before the run folder exists
        run_dir = run_dir or default_run_dir(spec, spec.train.seed)
        run = Run.create(
            run_dir,
            SkillRunConfig(spec, str(spec_path)),
            command=command,
            hint=hint,
            logs=(TEACHER_LOG,),
            finished=(POLICY_FILE,),
            force=force,
        )
    t = spec.train

    if curriculum is not None and curriculum.resolve() != (run_dir / CURRICULUM_FILE).resolve():
        (run_dir / CURRICULUM_FILE).write_text(curriculum.read_text())  # so --resume needs no repeat
    train_env = _train_env(spec, run_dir, teacher)
    eval_env = SkillEnv(spec)
    if resume:
        model, ckpt = run.load(lambda c: load_sac(spec, c.path, train_env))
        _set_env_rng(train_env, ckpt.state["env_rng"])
        if teacher is not None:
            teacher.load_state_dict(ckpt.state["curriculum"])
        demo_stats = ckpt.state["demos"]
        run.say_resumed(f" of {t.timesteps}")
    else:
        model = make_model(spec, train_env, run.tensorboard_dir)
        demo_stats = warm_start(model, spec, eval_env)

    def save(step: int) -> None:
        state = {
            "env_rng": _env_rng(train_env),
            "demos": demo_stats,
            "env_hash": spec.env_hash(),
            "curriculum": teacher.state_dict() if teacher is not None else None,
        }
        run.save(step, lambda folder: save_sac(model, folder), state)

    best = run.best_model(model) if t.select == "best" else None
    evaluator = PeriodicEval(
        eval_env,
        seeding.seeds(Stream.VALIDATION, t.seed, t.eval_episodes),
        t.eval_every,
        run,
        on_result=best.offer if best is not None else None,
    )
    start = int(model.num_timesteps)
    remaining = t.timesteps - start
    callbacks = [evaluator, AtomicCheckpoint(t.checkpoint_every, save)]
    if teacher is not None:
        callbacks.append(TeacherLog(teacher, run, TEACHER_LOG))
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
    train_wall = run.clock.total()
    selected_step = None
    if best is not None and best.step is not None:
        model = type(model).load(best.path, device="cpu")  # the best validation model is shipped
        selected_step = best.step
    model.save(run_dir / POLICY_FILE)

    held_out_env = SkillEnv(spec)
    held = run_episodes(
        held_out_env,
        policy_actor(model),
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
        controller_impl=spec.scene.controller_impl,
        n_envs=t.n_envs,
        control_freq=spec.scene.control_freq,
        command=" ; ".join(run.commands()),
        run_dir=str(run_dir),
        selected_step=selected_step,
        created=dt.datetime.now(dt.UTC).isoformat(timespec="seconds"),
        versions=package_versions(),
    )
    card.write(run_dir)
    for env in (train_env, eval_env, held_out_env):
        env.close()
    run.close()
    return TrainOutcome(run_dir, int(model.num_timesteps), train_wall, held, card, run.resumed_from)
