"""``train-task``: the overnight runner for task-level policies.

A run lives in one :class:`~skillchain.training.run.Run` folder
(``runs/tasks/<task>-<algo>-s<seed>/`` by default):

- ``config.json``: what is trained (task, algorithm, actors, seed, budgets, hyperparameters);
- ``commands.txt``: every invocation (the first and each ``--resume``);
- ``checkpoints/step_<n>/``: model, replay buffer (off-policy algorithms), and ``state.json``
  with the env's RNG, torch's RNG, the low-level step and episode counters and the wall time so
  far — written atomically (:mod:`skillchain.checkpoints`) every ``checkpoint_minutes``, so a
  ``kill -9`` costs at most that much work, and a damaged newest checkpoint falls back to the
  previous;
- ``eval.jsonl``: a per-subtask evaluation every ``eval_every`` steps (validation seeds);
- ``curriculum.jsonl``: with ``--curriculum``, every move of the start stage (the schedule and
  its start banks are in each checkpoint);
- ``tb/``: tensorboard; ``model.zip``, ``report.md``, ``final.json`` and ``curve.png`` at the end.

Budgets: ``timesteps`` counts the algorithm's own steps (high-level decisions for PPO, in whole
rollouts of ``n_steps``; control steps for flat SAC); ``hours`` counts wall time across resumes;
``low_level_steps`` counts control steps whatever acts (a high level's skills, a flat learner),
with the backward curriculum's fast-forward steps, and stops at the first step past it.
On-policy runs checkpoint between rollouts (a partial rollout is lost on a kill, as it would be
anyway). Low-level control steps are counted for every algorithm and reported next to the
decisions. The algorithms and their default hyperparameters are
:data:`~skillchain.tasks.algorithms.ALGORITHMS`.
"""

from __future__ import annotations

import dataclasses
import functools
import json
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any, ClassVar

import gymnasium as gym
from stable_baselines3.common.callbacks import BaseCallback
from tqdm import tqdm

from skillchain.checkpoints import write_atomic
from skillchain.curricula.backward_starts import BackwardCurriculum, BackwardStarts
from skillchain.curricula.spec import BackwardSpec, load_curriculum_spec
from skillchain.errors import CheckpointError, SpecError
from skillchain.graph.spec import TaskSpec, load_task_spec
from skillchain.metrics import summarise
from skillchain.paths import repo_path
from skillchain.report import plot_task_run, subtask_table
from skillchain.seeding import Stream, generator, seeds
from skillchain.tasks.algorithms import MODEL_FILE, FlatSACParams, TaskRunConfig
from skillchain.tasks.task_policy import TaskPolicy, make_env, run_task_episodes
from skillchain.training.run import Run
from skillchain.training.sac import load_sac_as, save_sac

BANK_FILE = "curriculum_bank.npz"
DEMOS_FILE = "demos.json"
CURRICULUM_LOG = "curriculum.jsonl"
OPTIONS_FILE = "options.json"


@dataclass(frozen=True)
class RunOptions:
    """How often a run evaluates and checkpoints.

    Attributes:
        checkpoint_minutes: Wall minutes between checkpoints.
        eval_every: Algorithm steps between evaluations (default: the algorithm's
            ``default_eval_every``).
        eval_episodes: Episodes per periodic evaluation.
        final_episodes: Episodes of the final evaluation (report).
        progress: Show a progress bar.
        keep_best: Keep the model of the best validation evaluation (ties: the later) in
            ``best/`` and make it the run's final policy (PPO's last iterate can be worse).
    """

    checkpoint_minutes: float = 10.0
    eval_every: int | None = None
    eval_episodes: int = 10
    final_episodes: int = 50
    progress: bool = True
    keep_best: bool = True

    SAVED: ClassVar[tuple[str, ...]] = ("checkpoint_minutes", "eval_every", "eval_episodes", "final_episodes")
    """What a run keeps in ``options.json``, so that a resume goes on as the run began."""

    def save(self, run_dir: Path) -> None:
        """Writes :attr:`SAVED` to ``<run_dir>/options.json``."""
        write_atomic(run_dir / OPTIONS_FILE, json.dumps({k: getattr(self, k) for k in self.SAVED}) + "\n")

    def resumed(self, run_dir: Path, given: frozenset[str]) -> RunOptions:
        """These options with the run's saved ones in place of those not ``given`` (a run from
        before ``options.json`` keeps these)."""
        path = run_dir / OPTIONS_FILE
        if not path.exists():
            return self
        saved = json.loads(path.read_text())
        return dataclasses.replace(self, **{k: saved[k] for k in self.SAVED if k in saved and k not in given})


@dataclass(frozen=True)
class TaskTrainResult:
    """Outcome of a ``train-task`` run (or of the part of it this process ran)."""

    run_dir: Path
    steps: int
    low_level_steps: int
    wall_time_s: float
    resumed_from: int | None
    stopped_because: str
    final: dict[str, Any]


class LowLevelCounter(gym.Wrapper[Any, Any, Any, Any]):
    """Counts the control steps and episodes an env has run (a high-level step reports its
    skill's steps in ``info["low_level_steps"]``; a low-level step is one)."""

    def __init__(self, env: gym.Env[Any, Any]) -> None:
        super().__init__(env)
        self.low_level_steps = 0
        self.episodes = 0

    def step(self, action: Any) -> Any:
        obs, reward, terminated, truncated, info = self.env.step(action)
        self.low_level_steps += int(info.get("low_level_steps", 1))
        self.episodes += int(terminated or truncated)
        return obs, reward, terminated, truncated, info

    def counter_state(self) -> dict[str, Any]:
        """What a checkpoint keeps of it: the counts and the env's RNG."""
        rng = self.unwrapped.get_rng_state()  # type: ignore[attr-defined]
        return {"env_rng": rng, "low_level_steps": self.low_level_steps, "episodes": self.episodes}

    def load_counter_state(self, state: dict[str, Any]) -> None:
        """Restores :meth:`counter_state`."""
        self.unwrapped.set_rng_state(state["env_rng"])  # type: ignore[attr-defined]
        self.low_level_steps, self.episodes = int(state["low_level_steps"]), int(state["episodes"])


def _counted_env(config: TaskRunConfig) -> LowLevelCounter:
    """One training env of a vectorised run, built in its own process."""
    import torch as th

    th.set_num_threads(1)  # the skills' policies: one thread per env process
    return LowLevelCounter(make_env(config))


class VecCounters:
    """The counters of ``--n-envs`` training envs, each in its own process (SB3's
    ``SubprocVecEnv`` of :class:`LowLevelCounter` envs), summed.

    Args:
        venv: The vectorised env.
    """

    def __init__(self, venv: Any) -> None:
        self.venv = venv

    @property
    def low_level_steps(self) -> int:
        return int(sum(self.venv.get_attr("low_level_steps")))

    @property
    def episodes(self) -> int:
        return int(sum(self.venv.get_attr("episodes")))

    def counter_state(self) -> dict[str, Any]:
        """Each env's counts and RNG, and their sums (as a single env's checkpoint has them)."""
        per_env = self.venv.env_method("counter_state")
        return {"per_env": per_env, "low_level_steps": self.low_level_steps, "episodes": self.episodes}

    def load_counter_state(self, state: dict[str, Any]) -> None:
        """Restores :meth:`counter_state` env by env."""
        per_env = state.get("per_env")
        if per_env is None or len(per_env) != self.venv.num_envs:
            raise CheckpointError(
                f"this checkpoint was written with another --n-envs than {self.venv.num_envs}"
            )
        for i, s in enumerate(per_env):
            self.venv.env_method("load_counter_state", s, indices=[i])

    def close(self) -> None:
        self.venv.close()


def default_run_dir(config: TaskRunConfig) -> Path:
    """``runs/tasks/<task>-<algo>-s<seed>``."""
    return Path("runs") / "tasks" / f"{Path(config.task).stem}-{config.algo}-s{config.seed}"


class TaskTraining:
    """What a ``train-task`` run's callbacks share: the run folder, the config, the counters,
    the curriculum, the evaluator and why training stopped.

    Args:
        run: The run folder.
        config: What is trained.
        options: Evaluation and checkpoint cadence.
        counter: The training envs' counters (one env's, or the sum over ``--n-envs``).
        starts: The backward curriculum, or None.
        task: The task trained.
    """

    def __init__(
        self,
        run: Run,
        config: TaskRunConfig,
        options: RunOptions,
        counter: LowLevelCounter | VecCounters,
        starts: BackwardStarts | None,
        task: TaskSpec,
    ) -> None:
        self.run, self.config, self.options = run, config, options
        self.counter, self.starts, self.task = counter, starts, task
        self.eval_every = options.eval_every or config.algorithm.default_eval_every
        self.eval_env = make_env(config)
        self.eval_seeds = seeds(Stream.VALIDATION, config.seed, options.eval_episodes)
        self.best: Any = None
        self.last_success: str | None = None
        self.stopped_because: str | None = None
        self.last_checkpoint = run.clock.total()

    def evaluate(self, model: Any, logger: Any) -> dict[str, Any]:
        """Evaluates the current policy on the validation seeds; appends the row to
        ``eval.jsonl``, logs it to tensorboard and offers the model to ``best/``."""
        eps = run_task_episodes(self.eval_env, TaskPolicy(model, self.config, "training"), self.eval_seeds)
        res = summarise(Path(self.config.task).stem, self.config.algo, eps, self.eval_env.task.dependencies)
        row: dict[str, Any] = {
            "step": int(model.num_timesteps),
            "low_level_steps": self.counter.low_level_steps,
            "full_success": res.chain_success,
            "mean_completed": res.mean_completed,
            "subtasks": res.subtask_success,
            "episodes": res.episodes,
            "wall_time_s": round(self.run.clock.total(), 2),
        }
        if self.starts is not None:  # simulation spent outside the learner's own steps
            row |= {"fast_forward_steps": self.starts.fast_forward_steps, "stage": self.starts.current_stage}
        self.run.log_eval(row)
        logger.record("eval/full_success", row["full_success"])
        logger.record("eval/mean_completed", row["mean_completed"])
        logger.record("eval/low_level_steps", row["low_level_steps"])
        for sid, rate in row["subtasks"].items():
            logger.record(f"eval/subtask/{sid}", rate)
        logger.dump(row["step"])
        self.last_success = f"{row['full_success']:.0%}"
        if self.best is not None:
            self.best.offer({"step": row["step"], "success_rate": row["full_success"]})
        return row

    def spent_low_level(self) -> int:
        """Control steps the run has simulated: its envs' and the curriculum's fast-forward."""
        ff = self.starts.fast_forward_steps if self.starts is not None else 0
        return int(self.counter.low_level_steps + ff)

    def stop(self, model: Any, because: str) -> bool:
        """Stops training with a checkpoint; returns False (SB3's "stop")."""
        self.stopped_because = because
        self.save(model)
        return False

    def save(self, model: Any) -> Path:
        """Writes a checkpoint of the model, its buffer, the curriculum and every counter."""
        import torch as th

        config, scene = self.config, self.task.scene

        def write(folder: Path) -> None:
            if config.algorithm.off_policy:  # flat SAC: its buffers too, as a skill's SAC
                save_sac(model, folder)
            else:
                model.save(folder / MODEL_FILE)
            if self.starts is not None:
                self.starts.save_banks(folder / BANK_FILE, scene.content_hash())

        state = {
            **self.counter.counter_state(),
            "torch_rng": th.get_rng_state().tolist(),
            "curriculum": self.starts.state_dict() if self.starts is not None else None,
        }
        self.last_checkpoint = self.run.clock.total()
        return self.run.save(int(model.num_timesteps), write, state)


# -- callbacks (each one concern; they share a TaskTraining) ------------------------------------


class ProgressBar(BaseCallback):
    """A tqdm bar over the step budget; without one, over the low-level budget's control steps,
    or with a wall-time budget only, over its seconds (so its ETA is the budget's end); with the
    steps and the last validation success beside it."""

    def __init__(self, t: TaskTraining, start: int) -> None:
        super().__init__()
        self.t = t
        config = t.config
        self.by = "steps"
        if config.timesteps is None:
            self.by = "low_level" if config.low_level_steps is not None else "time"
        total, initial, unit = {
            "steps": (config.timesteps, start, "step"),
            "low_level": (config.low_level_steps, t.spent_low_level(), "control step"),
            "time": (round((config.hours or 0.0) * 3600), round(t.run.clock.total()), "s"),
        }[self.by]
        self.bar = tqdm(
            total=total,
            initial=initial,
            unit=unit,
            desc=f"train-task {config.algo}",
            disable=not t.options.progress,
            dynamic_ncols=True,
            mininterval=1.0,
        )

    def _now(self) -> int:
        """Where the bar should stand (in its unit)."""
        if self.by == "steps":
            return int(self.model.num_timesteps)
        if self.by == "low_level":
            return self.t.spent_low_level()
        return round(self.t.run.clock.total())

    def _on_step(self) -> bool:
        self.bar.update(max(0, self._now() - self.bar.n))
        steps, low = int(self.model.num_timesteps), self.t.counter.low_level_steps
        self.bar.set_postfix(steps=steps, low_level=low, success=self.t.last_success, refresh=False)
        return True

    def _on_training_end(self) -> None:
        self.bar.close()


class CurriculumLog(BaseCallback):
    """Logs the backward curriculum's stage to tensorboard and each stage move to
    ``curriculum.jsonl``."""

    def __init__(self, t: TaskTraining, starts: BackwardStarts) -> None:
        super().__init__()
        self.t, self.starts = t, starts
        self.logged = len(starts.events)

    def _on_step(self) -> bool:
        starts = self.starts  # the same object the curriculum wrapper reports to
        self.logger.record("curriculum/stage", starts.schedule.stage)
        self.logger.record("curriculum/fast_forward_steps", starts.fast_forward_steps)
        for event in starts.events[self.logged :]:
            row = {**event.__dict__, "step": int(self.model.num_timesteps)}
            row["to_subtask"] = starts.stage_ids[event.to_stage]
            row["low_level_steps"] = self.t.counter.low_level_steps
            self.t.run.append(CURRICULUM_LOG, row)
        self.logged = len(starts.events)
        return True


class PeriodicTaskEval(BaseCallback):
    """Evaluates at the start and every ``eval_every`` steps; stops at the target success."""

    def __init__(self, t: TaskTraining) -> None:
        super().__init__()
        self.t = t

    def _on_training_start(self) -> None:
        if self.model.num_timesteps == 0 and not self.t.run.evaluated_at(0):
            self.t.evaluate(self.model, self.logger)

    def _on_step(self) -> bool:
        t = self.t
        # With --n-envs K the step count moves by K: evaluate on crossing a multiple.
        steps = int(self.model.num_timesteps)
        crossed = steps // t.eval_every > (steps - self.training_env.num_envs) // t.eval_every
        if t.stopped_because is not None or not crossed:
            return t.stopped_because is None
        row = t.evaluate(self.model, self.logger)
        target = t.config.target_success
        if target is not None and row["full_success"] >= target:
            return t.stop(self.model, f"evaluation success {row['full_success']:.0%} ≥ target {target:.0%}")
        return True


class Budgets(BaseCallback):
    """Stops once the run's ``hours`` (across resumes) or its ``low_level_steps`` are spent:
    the training envs' control steps plus the backward curriculum's fast-forward steps
    (simulation the learner paid for)."""

    def __init__(self, t: TaskTraining) -> None:
        super().__init__()
        self.t = t

    def _on_step(self) -> bool:
        t, hours, budget = self.t, self.t.config.hours, self.t.config.low_level_steps
        if t.stopped_because is not None:
            return False
        if hours is not None and t.run.clock.total() >= hours * 3600:
            return t.stop(self.model, f"time budget of {hours} h spent")
        if budget is not None and t.spent_low_level() >= budget:
            return t.stop(self.model, f"low-level budget of {budget:,} control steps spent")
        return True


class TimedCheckpoint(BaseCallback):
    """Checkpoints every ``checkpoint_minutes``: at any step for off-policy algorithms, between
    rollouts for on-policy ones (when the model has trained on everything it collected, so a
    resumed run repeats an uninterrupted one's step counts exactly)."""

    def __init__(self, t: TaskTraining) -> None:
        super().__init__()
        self.t = t

    def _due(self) -> bool:
        t = self.t
        return t.run.clock.total() - t.last_checkpoint >= t.options.checkpoint_minutes * 60

    def _on_step(self) -> bool:
        if self.t.stopped_because is not None:
            return False
        if self.t.config.algorithm.off_policy and self._due():
            self.t.save(self.model)
        return True

    def _on_rollout_start(self) -> None:
        if not self.t.config.algorithm.off_policy and self._due():
            self.t.save(self.model)


# -- the run --------------------------------------------------------------------------------------


def _curriculum(config: TaskRunConfig, task: TaskSpec) -> BackwardStarts | None:
    """The run's backward curriculum (None without one).

    Raises:
        SpecError: A curriculum of another kind (ALP-GMM drives ``train-skill``).
    """
    if config.curriculum is None:
        return None

    spec = load_curriculum_spec(config.curriculum)
    if not isinstance(spec, BackwardSpec):
        raise SpecError(
            f"{config.curriculum}: train-task runs backward curricula (type: backward), not {spec.type}"
        )
    return BackwardStarts(spec, task, generator(Stream.CURRICULUM, config.seed))


def _learner_class(config: TaskRunConfig) -> Any:
    """The class a run's model is made and resumed with: DemoSAC for the flat baseline (its
    BC term on the demonstrations), else the algorithm's SB3 class."""
    if config.algo == "flat-sac":
        from skillchain.training.demo_sac import DemoSAC

        return DemoSAC
    return config.algorithm.sb3_class()


def _seed_demonstrations(model: Any, config: TaskRunConfig, run: Run) -> None:
    """Puts the flat baseline's oracle demonstrations (``demo_transitions``) into its replay
    buffer and its demonstration buffer, runs ``bc_steps`` of BC + TD pretraining, and writes
    what they were to ``<run>/demos.json``."""
    hp = config.hyperparameters()
    assert isinstance(hp, FlatSACParams)
    if hp.demo_transitions == 0:
        return
    from skillchain.training.flat_demos import add_task_demonstrations, demo_orders
    from skillchain.training.pretrain import pretrain_from_demos

    env = make_env(config)
    order_from = repo_path(hp.demo_order_from) if hp.demo_order_from is not None else None
    orders = demo_orders(env, order_from)
    buffers = [model.replay_buffer, model.make_demo_buffer(hp.demo_transitions)]
    stats: dict[str, Any] = add_task_demonstrations(
        env, buffers, hp.demo_transitions, orders, hp.demo_noise, generator(Stream.DEMOS, config.seed)
    )
    env.close()
    stats |= pretrain_from_demos(model, hp.bc_steps, hp.batch_size)
    stats["orders"] = len(orders)
    write_atomic(run.folder / DEMOS_FILE, json.dumps(stats, indent=2) + "\n")


def _init_weights(model: Any, source: Path, config: TaskRunConfig) -> None:
    """Starts ``model`` from the network weights of the policy at ``source`` (same task and
    algorithm; its optimiser state is not taken).

    Raises:
        SpecError: The policy is of another task or algorithm, or its networks differ.
    """
    from skillchain.tasks.task_policy import load_task_policy

    init = load_task_policy(source)
    if (
        init.config.algo != config.algo
        or repo_path(init.config.task).resolve() != repo_path(config.task).resolve()
    ):
        raise SpecError(
            f"--init-from {source}: a {init.config.algo} policy of {init.config.task}, not a {config.algo} "
            f"policy of {config.task}"
        )
    try:
        model.policy.load_state_dict(init.model.policy.state_dict())
    except RuntimeError as exc:
        raise SpecError(
            f"--init-from {source}: its networks do not fit ({str(exc).splitlines()[0]})"
        ) from None


def train_task(
    config: TaskRunConfig | None,
    run_dir: Path | None = None,
    *,
    resume: bool = False,
    options: RunOptions = RunOptions(),
    options_given: frozenset[str] | None = None,
    extend: dict[str, Any] | None = None,
    command: str = "train_task() from Python",
    force: bool = False,
) -> TaskTrainResult:
    """Trains (or resumes training) a task-level policy.

    Args:
        config: What to train; None with ``resume`` reads the run's ``config.json``.
        run_dir: The run folder (default :func:`default_run_dir`).
        resume: Continue the run in ``run_dir`` from its newest loadable checkpoint.
        options: Evaluation and checkpoint cadence (saved in ``options.json``).
        options_given: With ``resume``: the options asked for now; the others are the run's
            saved ones (None: all of ``options`` were asked for).
        extend: With ``resume``: new budgets (``timesteps``, ``hours``, ``low_level_steps``,
            ``target_success``).
        command: How the run was invoked (the CLI passes its command line).
        force: Take over the run folder's lock left by another host.

    Raises:
        SpecError: Bad budgets.
        CheckpointError: Nothing to resume from, or a fresh run into a folder that holds one.
    """
    import torch as th

    th.set_num_threads(1)  # small networks: a second thread only contends with the simulator
    hint = "skillchain train-task TASK.yaml --algo maskable-ppo --hours 1"
    if resume:
        if run_dir is None:
            raise SpecError("--resume needs the run folder: skillchain train-task --resume runs/tasks/<run>")
        run, config = Run.resume(
            run_dir,
            TaskRunConfig,
            command=command,
            hint=hint,
            kind="train-task",
            logs=(CURRICULUM_LOG,),
            force=force,
        )
        if extend:
            config = config.model_copy(update={k: v for k, v in extend.items() if v is not None})
        if options_given is not None:
            options = options.resumed(run_dir, options_given)
    assert config is not None
    if not config.has_budget():
        raise SpecError("give a budget: --timesteps N, --hours H or --low-level-steps N")
    if resume:
        run.write_config(config)  # with the extended budgets
    else:
        run_dir = run_dir or default_run_dir(config)
        run = Run.create(run_dir, config, command=command, hint=hint, logs=(CURRICULUM_LOG,), force=force)
    options.save(run.folder)
    counter: LowLevelCounter | VecCounters
    if config.n_envs > 1:
        from stable_baselines3.common.vec_env import SubprocVecEnv

        env_fns: list[Callable[[], gym.Env[Any, Any]]] = [
            functools.partial(_counted_env, config) for _ in range(config.n_envs)
        ]
        train_env: Any = SubprocVecEnv(env_fns, start_method="forkserver")
        counter, starts = VecCounters(train_env), None
        task = load_task_spec(repo_path(config.task))
    else:
        env = make_env(config)
        starts = _curriculum(config, env.task)
        counter = LowLevelCounter(env if starts is None else BackwardCurriculum(env, starts))
        train_env, task = counter, env.task
    algorithm = config.algorithm
    if resume:

        def load(ckpt: Any) -> Any:
            if algorithm.off_policy:
                return load_sac_as(_learner_class(config), ckpt.path, train_env)
            return algorithm.sb3_class().load(ckpt.path / MODEL_FILE, env=train_env, device="cpu")

        model, ckpt = run.load(load)
        counter.load_counter_state(ckpt.state)
        th.set_rng_state(th.tensor(ckpt.state["torch_rng"], dtype=th.uint8))
        if starts is not None:
            starts.load_state_dict(ckpt.state["curriculum"])
            starts.load_banks(ckpt.path / BANK_FILE, task.scene.content_hash())
        run.say_resumed()
    else:
        model = algorithm.make(
            train_env,
            config.hyperparameters(),
            seed=config.seed,
            tensorboard=run.tensorboard_dir,
            cls=_learner_class(config),
        )
        if config.init_from is not None:
            _init_weights(model, Path(config.init_from), config)
        if config.algo == "flat-sac":
            _seed_demonstrations(model, config, run)
    t = TaskTraining(run, config, options, counter, starts, task)
    t.best = run.best_model(model) if options.keep_best else None
    start = int(model.num_timesteps)
    # Without a step budget, the wall-time or the low-level budget's callback stops the run.
    total = config.timesteps if config.timesteps is not None else 10**12
    callbacks: list[BaseCallback] = [ProgressBar(t, start)]
    if starts is not None:
        callbacks.append(CurriculumLog(t, starts))
    callbacks += [PeriodicTaskEval(t), Budgets(t), TimedCheckpoint(t)]
    if start < total:
        model.learn(
            total_timesteps=total - start,
            callback=callbacks,
            reset_num_timesteps=False,
            tb_log_name="run",
            progress_bar=False,
        )
        stopped_because = t.stopped_because or "timesteps"
    else:
        stopped_because = "already at its step budget"
    t.save(model)
    trained = int(model.num_timesteps)
    selected = None
    best = t.best
    if best is not None and best.step is not None and best.step != int(model.num_timesteps):
        selected = (best.step, best.rate)
        model = algorithm.sb3_class().load(best.path, device="cpu")
    model.save(run.folder / MODEL_FILE)
    final = final_report(t, model, stopped_because, selected, trained)
    t.eval_env.close()
    low_level_steps = counter.low_level_steps  # before the envs (and their processes) close
    counter.close()
    run.close()
    return TaskTrainResult(
        run_dir=run.folder,
        steps=int(model.num_timesteps),
        low_level_steps=low_level_steps,
        wall_time_s=run.clock.total(),
        resumed_from=run.resumed_from,
        stopped_because=stopped_because,
        final=final,
    )


def final_report(
    t: TaskTraining,
    model: Any,
    stopped_because: str,
    selected: tuple[int, float] | None = None,
    trained: int | None = None,
) -> dict[str, Any]:
    """Evaluates on held-out seeds; writes ``final.json``, ``report.md`` and ``curve.png``.

    Args:
        t: The run's training state.
        model: The policy to report (the last or the best validation model).
        stopped_because: Why training stopped.
        selected: ``(step, validation success)`` when ``model`` is the best validation model.
        trained: Steps the run trained for (default: ``model``'s own count).
    """
    config, folder = t.config, t.run.folder
    eps = run_task_episodes(
        t.eval_env,
        TaskPolicy(model, config, str(folder / MODEL_FILE)),
        seeds(Stream.HELD_OUT, 0, t.options.final_episodes),
        progress=t.options.progress,
    )
    res = summarise(Path(config.task).stem, str(folder), eps, t.eval_env.task.dependencies)
    res.write_json(folder / "final.json")
    lo, hi = res.chain_ci95
    high_level = config.algorithm.high_level
    steps = trained if trained is not None else int(model.num_timesteps)
    lines = [
        f"# {res.task}: {config.algo} (seed {config.seed})",
        "",
        f"- steps: {steps:,} ({'decisions' if high_level else 'control steps'}); low-level control steps: "
        f"{t.counter.low_level_steps:,}; training episodes: {t.counter.episodes:,}",
        f"- wall time: {t.run.clock.total() / 60:.1f} min; stopped: {stopped_because}",
        f"- policy: the best validation model, step {selected[0]:,} ({selected[1]:.0%} on validation)"
        if selected
        else "- policy: the last model",
        f"- actors: {config.actors}" if high_level else "- low-level SAC (no skills)",
        f"- held-out evaluation: {res.episodes} episodes, full-task success {res.chain_success:.1%} "
        f"(95% CI {lo:.1%}–{hi:.1%}), mean subtasks completed {res.mean_completed:.2f}",
        "",
        subtask_table(res),
    ]
    (folder / "report.md").write_text("\n".join(lines) + "\n")
    plot_task_run(t.run.eval_rows(), folder / "curve.png", f"{res.task} — {config.algo}")
    out = {"full_success": res.chain_success, "ci95": res.chain_ci95, "episodes": res.episodes}
    if selected is not None:
        out["selected_step"] = selected[0]
    return out
