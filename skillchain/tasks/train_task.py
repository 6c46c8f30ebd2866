"""``train-task``: the overnight runner for task-level policies.

A run lives in one folder (``runs/tasks/<task>-<algo>-s<seed>/`` by default):

- ``config.json``: what is trained (task, algorithm, actors, seed, budgets);
- ``checkpoints/step_<n>/``: model, replay buffer (flat SAC), and ``state.json`` with the env's
  RNG, torch's RNG, the low-level step and episode counters and the wall time so far — written
  atomically (:mod:`skillchain.checkpoints`) every ``checkpoint_minutes``, so a ``kill -9``
  costs at most that much work, and a damaged newest checkpoint falls back to the previous;
- ``eval.jsonl``: a per-subtask evaluation every ``eval_every`` steps (validation seeds);
- ``curriculum.jsonl``: with ``--curriculum``, every move of the start stage (the schedule and
  its start banks are in each checkpoint);
- ``tb/``: tensorboard; ``model.zip``, ``report.md``, ``final.json`` and ``curve.png`` at the end.

Budgets: ``timesteps`` counts the algorithm's own steps (high-level decisions for PPO, in whole
rollouts of 64; control steps for flat SAC); ``hours`` counts wall time across resumes. PPO runs
checkpoint between rollouts (a partial rollout is lost on a kill, as it would be anyway).
Low-level control steps are counted for every algorithm and reported next to the decisions.
"""

from __future__ import annotations

import json
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import gymnasium as gym
from stable_baselines3.common.callbacks import BaseCallback
from tqdm import tqdm

from skillchain import checkpoints
from skillchain.curricula.backward_starts import BackwardStarts
from skillchain.errors import SpecError
from skillchain.seeding import Stream, generator, seeds
from skillchain.skills.callbacks import WallClock
from skillchain.specio import spec_hash
from skillchain.tasks.task_policy import (
    MODEL_FILE,
    TaskPolicy,
    TaskRunConfig,
    algo_class,
    make_env,
    run_episodes,
)

BANK_FILE = "curriculum_bank.npz"


@dataclass(frozen=True)
class RunOptions:
    """How often a run evaluates and checkpoints.

    Attributes:
        checkpoint_minutes: Wall minutes between checkpoints.
        eval_every: Algorithm steps between evaluations (default: 100 decisions for the high
            level, 20,000 control steps for flat SAC).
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


def default_run_dir(config: TaskRunConfig) -> Path:
    """``runs/tasks/<task>-<algo>-s<seed>``."""
    return Path("runs") / "tasks" / f"{Path(config.task).stem}-{config.algo}-s{config.seed}"


def _make_model(config: TaskRunConfig, env: Any, run_dir: Path) -> Any:
    cls = algo_class(config.algo)
    common: dict[str, Any] = {"tensorboard_log": str(run_dir / "tb"), "seed": config.seed, "device": "cpu"}
    if config.algo == "flat-sac":
        return cls(
            "MlpPolicy",
            env,
            learning_starts=1_000,
            buffer_size=300_000,
            batch_size=256,
            gamma=0.99,
            policy_kwargs={"net_arch": [256, 256]},
            **common,
        )
    # A high-level episode is ~10-40 decisions of seconds each: small rollouts, many epochs.
    return cls(
        "MlpPolicy",
        env,
        n_steps=64,
        batch_size=32,
        n_epochs=10,
        learning_rate=3e-4,
        gamma=0.99,
        ent_coef=0.01,
        policy_kwargs={"net_arch": [64, 64]},
        **common,
    )


class TaskEvaluator:
    """Per-subtask evaluation of the current policy on fixed validation seeds."""

    def __init__(self, config: TaskRunConfig, episodes: int, log_file: Path) -> None:
        self.config = config
        self.env = make_env(config)
        self.seeds = seeds(Stream.VALIDATION, config.seed, episodes)
        self.log_file = log_file

    def evaluate(
        self, model: Any, step: int, low_level_steps: int, wall_time_s: float, **extra: Any
    ) -> dict[str, Any]:
        """Runs the episodes, appends a row to ``eval.jsonl`` (with ``extra`` fields) and returns it."""
        from skillchain.eval.task_eval import dependencies, summarise

        eps = run_episodes(TaskPolicy(model, self.config, "training"), self.env, self.seeds)
        res = summarise(Path(self.config.task).stem, self.config.algo, eps, dependencies(self.env.task))
        row = {
            "step": step,
            "low_level_steps": low_level_steps,
            "full_success": res.chain_success,
            "mean_completed": res.mean_completed,
            "subtasks": res.subtask_success,
            "episodes": res.episodes,
            "wall_time_s": round(wall_time_s, 2),
            **extra,
        }
        with open(self.log_file, "a") as f:
            f.write(json.dumps(row) + "\n")
        return row

    def close(self) -> None:
        """Frees the evaluation env."""
        self.env.close()


class TaskRunCallback(BaseCallback):
    """Progress bar, wall-time budget, periodic evaluation, target stop and time-based
    checkpoints of a ``train-task`` run."""

    def __init__(
        self,
        run: _Run,
        total: int | None,
        start: int,
    ) -> None:
        super().__init__()
        self.run = run
        # A step budget: the bar counts steps. A wall-time budget only: it counts seconds (so
        # its ETA is the budget's end) and shows the steps beside it.
        self.by_time = total is None and run.config.hours is not None
        hours = run.config.hours or 0.0
        self.bar = tqdm(
            total=round(hours * 3600) if self.by_time else total,
            initial=round(run.clock.total()) if self.by_time else start,
            unit="s" if self.by_time else "step",
            desc=f"train-task {run.config.algo}",
            disable=not run.options.progress,
            dynamic_ncols=True,
            mininterval=1.0,
        )
        self.last_checkpoint = run.clock.total()
        self.stopped_because = "timesteps"
        self.logged_events = len(run.starts.events) if run.starts is not None else 0

    def _on_training_start(self) -> None:
        if self.model.num_timesteps == 0 and not self.run.evaluated_at(0):
            self.run.evaluate(self.model, self.logger)

    def _on_step(self) -> bool:
        run, step = self.run, int(self.model.num_timesteps)
        if self.by_time:
            self.bar.update(max(0, round(run.clock.total()) - self.bar.n))
        else:
            self.bar.update(1)
        self._log_curriculum()
        self.bar.set_postfix(
            steps=step, low_level=run.counter.low_level_steps, success=run.last_success, refresh=False
        )
        if step % run.eval_every == 0:
            row = run.evaluate(self.model, self.logger)
            target = run.config.target_success
            if target is not None and row["full_success"] >= target:
                self.stopped_because = f"evaluation success {row['full_success']:.0%} ≥ target {target:.0%}"
                run.save(self.model)
                return False
        if run.config.hours is not None and run.clock.total() >= run.config.hours * 3600:
            self.stopped_because = f"time budget of {run.config.hours} h spent"
            run.save(self.model)
            return False
        if run.config.algo == "flat-sac":
            self._checkpoint_if_due()  # off-policy: any step will do
        return True

    def _log_curriculum(self) -> None:
        starts = self.run.starts  # the same object the env hook reports to (in-process env)
        if starts is None:
            return
        self.logger.record("curriculum/stage", starts.schedule.stage)
        self.logger.record("curriculum/fast_forward_steps", starts.fast_forward_steps)
        for event in starts.events[self.logged_events :]:
            row = {**event.__dict__, "step": int(self.model.num_timesteps)}
            row["to_subtask"] = starts.stage_ids[event.to_stage]
            row["low_level_steps"] = self.run.counter.low_level_steps
            with open(self.run.run_dir / "curriculum.jsonl", "a") as f:
                f.write(json.dumps(row) + "\n")
        self.logged_events = len(starts.events)

    def _on_rollout_start(self) -> None:
        # On-policy: checkpoint between rollouts, when the model has trained on everything it
        # collected, so a resumed run repeats an uninterrupted one's step counts exactly.
        if self.run.config.algo != "flat-sac":
            self._checkpoint_if_due()

    def _checkpoint_if_due(self) -> None:
        if self.run.clock.total() - self.last_checkpoint >= self.run.options.checkpoint_minutes * 60:
            self.run.save(self.model)
            self.last_checkpoint = self.run.clock.total()

    def _on_training_end(self) -> None:
        self.bar.close()


class _Run:
    """State shared by the runner and its callback."""

    def __init__(
        self,
        config: TaskRunConfig,
        options: RunOptions,
        run_dir: Path,
        counter: LowLevelCounter,
        clock: WallClock,
        starts: BackwardStarts | None,
        best: checkpoints.BestModel | None = None,
    ) -> None:
        self.config, self.options, self.run_dir = config, options, run_dir
        self.counter, self.clock, self.starts, self.best = counter, clock, starts, best
        default_every = 20_000 if config.algo == "flat-sac" else 100
        self.eval_every = options.eval_every or default_every
        self.evaluator = TaskEvaluator(config, options.eval_episodes, run_dir / "eval.jsonl")
        self.last_success: str | None = None

    def evaluated_at(self, step: int) -> bool:
        path = self.run_dir / "eval.jsonl"
        return path.exists() and any(
            json.loads(ln)["step"] == step for ln in path.read_text().splitlines() if ln
        )

    def evaluate(self, model: Any, logger: Any) -> dict[str, Any]:
        extra = {}
        if self.starts is not None:  # simulation spent outside the learner's own steps
            extra = {"fast_forward_steps": self.starts.fast_forward_steps, "stage": self.starts.current_stage}
        row = self.evaluator.evaluate(
            model, int(model.num_timesteps), self.counter.low_level_steps, self.clock.total(), **extra
        )
        logger.record("eval/full_success", row["full_success"])
        logger.record("eval/mean_completed", row["mean_completed"])
        logger.record("eval/low_level_steps", row["low_level_steps"])
        for sid, rate in row["subtasks"].items():
            logger.record(f"eval/subtask/{sid}", rate)
        logger.dump(int(model.num_timesteps))
        self.last_success = f"{row['full_success']:.0%}"
        if self.best is not None:
            self.best.offer({"step": row["step"], "success_rate": row["full_success"]})
        return row

    def save(self, model: Any) -> Path:
        import torch as th

        step = int(model.num_timesteps)

        def write(folder: Path) -> None:
            model.save(folder / MODEL_FILE)
            if self.config.algo == "flat-sac":
                model.save_replay_buffer(folder / "replay_buffer.pkl")
            if self.starts is not None:
                self.starts.save_banks(folder / BANK_FILE, spec_hash(self.counter.unwrapped.task.scene))  # type: ignore[attr-defined]

        state = {
            "env_rng": self.counter.unwrapped.get_rng_state(),  # type: ignore[attr-defined]
            "torch_rng": th.get_rng_state().tolist(),
            "low_level_steps": self.counter.low_level_steps,
            "episodes": self.counter.episodes,
            "wall_time_s": self.clock.total(),
            "curriculum": self.starts.state_dict() if self.starts is not None else None,
        }
        return checkpoints.save(self.run_dir / "checkpoints", step, write, state)


def _load(config: TaskRunConfig, run_dir: Path, env: Any) -> tuple[Any, checkpoints.Checkpoint]:
    """The newest checkpoint that loads cleanly (older ones if the newest is damaged)."""

    def load(ckpt: checkpoints.Checkpoint) -> Any:
        model = algo_class(config.algo).load(ckpt.path / MODEL_FILE, env=env, device="cpu")
        if config.algo == "flat-sac":
            model.load_replay_buffer(ckpt.path / "replay_buffer.pkl")
        return model

    hint = f"skillchain train-task {config.task} --algo {config.algo}"
    return checkpoints.load_newest(run_dir / "checkpoints", load, hint)


def _curriculum(config: TaskRunConfig, env: Any) -> BackwardStarts | None:
    """The run's backward curriculum, installed into the training env (None without one).

    Raises:
        SpecError: A curriculum of another kind (ALP-GMM drives ``train-skill``).
    """
    if config.curriculum is None:
        return None
    from skillchain.curricula.spec import BackwardSpec, load_curriculum_spec
    from skillchain.paths import LIBRARY
    from skillchain.tasks.high_level import high_level_actors

    spec = load_curriculum_spec(config.curriculum)
    if not isinstance(spec, BackwardSpec):
        raise SpecError(
            f"{config.curriculum}: train-task runs backward curricula (type: backward), not {spec.type}"
        )
    if config.algo == "flat-sac":
        raise SpecError("--curriculum: the backward curriculum starts high-level episodes; use a PPO algo")
    starts = BackwardStarts(spec, env.task, generator(Stream.CURRICULUM, config.seed))
    actors, _ = high_level_actors(env.task, spec.source, LIBRARY)
    env.set_curriculum(starts, actors)
    return starts


def train_task(
    config: TaskRunConfig | None,
    run_dir: Path | None = None,
    *,
    resume: bool = False,
    options: RunOptions = RunOptions(),
    extend: dict[str, Any] | None = None,
) -> TaskTrainResult:
    """Trains (or resumes training) a task-level policy.

    Args:
        config: What to train; None with ``resume`` reads the run's ``config.json``.
        run_dir: The run folder (default :func:`default_run_dir`).
        resume: Continue the run in ``run_dir`` from its newest loadable checkpoint.
        options: Evaluation and checkpoint cadence.
        extend: With ``resume``: new budgets (``timesteps``, ``hours``, ``target_success``).

    Raises:
        SpecError: Bad budgets, or a fresh run into a folder that already holds one.
        CheckpointError: Nothing to resume from.
    """
    import torch as th

    th.set_num_threads(1)  # small networks: a second thread only contends with the simulator
    if resume:
        if run_dir is None:
            raise SpecError("--resume needs the run folder: skillchain train-task --resume runs/tasks/<run>")
        config = TaskRunConfig.read(run_dir)
        if extend:
            config = TaskRunConfig(
                **{**config.__dict__, **{k: v for k, v in extend.items() if v is not None}}
            )
    assert config is not None
    if config.timesteps is None and config.hours is None:
        raise SpecError("give a budget: --timesteps N or --hours H")
    run_dir = run_dir or default_run_dir(config)
    if not resume and checkpoints.candidates(run_dir / "checkpoints"):
        raise SpecError(
            f"{run_dir} already holds a run; continue it with --resume {run_dir}, or pick --run-dir"
        )
    config.write(run_dir)

    counter = LowLevelCounter(make_env(config))
    starts = _curriculum(config, counter.unwrapped)
    resumed_from: int | None = None
    if resume:
        model, ckpt = _load(config, run_dir, counter)
        resumed_from = ckpt.step
        counter.unwrapped.set_rng_state(ckpt.state["env_rng"])  # type: ignore[attr-defined]
        th.set_rng_state(th.tensor(ckpt.state["torch_rng"], dtype=th.uint8))
        counter.low_level_steps = int(ckpt.state["low_level_steps"])
        counter.episodes = int(ckpt.state["episodes"])
        clock = WallClock(float(ckpt.state["wall_time_s"]))
        if starts is not None:
            starts.load_state_dict(ckpt.state["curriculum"])
            starts.load_banks(ckpt.path / BANK_FILE, spec_hash(counter.unwrapped.task.scene))  # type: ignore[attr-defined]
        checkpoints.truncate_log(run_dir / "eval.jsonl", ckpt.step)
        checkpoints.truncate_log(run_dir / "curriculum.jsonl", ckpt.step)
        print(f"resuming {run_dir} from step {ckpt.step}", file=sys.stderr)
    else:
        model = _make_model(config, counter, run_dir)
        clock = WallClock()
    best = checkpoints.BestModel(run_dir / "best", model, resumed_from) if options.keep_best else None
    run = _Run(config, options, run_dir, counter, clock, starts, best)
    start = int(model.num_timesteps)
    total = config.timesteps if config.timesteps is not None else 10**12  # wall time decides
    callback = TaskRunCallback(run, config.timesteps, start)
    if start < total:
        model.learn(
            total_timesteps=total - start,
            callback=callback,
            reset_num_timesteps=False,
            tb_log_name="run",
            progress_bar=False,
        )
    else:
        callback.stopped_because = "already at its step budget"
    run.save(model)
    trained = int(model.num_timesteps)
    selected = None
    if best is not None and best.step is not None and best.step != int(model.num_timesteps):
        selected = (best.step, best.rate)
        model = algo_class(config.algo).load(best.path, device="cpu")
    model.save(run_dir / MODEL_FILE)
    final = final_report(run, model, callback.stopped_because, selected, trained)
    run.evaluator.close()
    counter.close()
    return TaskTrainResult(
        run_dir=run_dir,
        steps=int(model.num_timesteps),
        low_level_steps=counter.low_level_steps,
        wall_time_s=clock.total(),
        resumed_from=resumed_from,
        stopped_because=callback.stopped_because,
        final=final,
    )


def final_report(
    run: _Run,
    model: Any,
    stopped_because: str,
    selected: tuple[int, float] | None = None,
    trained: int | None = None,
) -> dict[str, Any]:
    """Evaluates on held-out seeds; writes ``final.json``, ``report.md`` and ``curve.png``.

    Args:
        run: The run.
        model: The policy to report (the last or the best validation model).
        stopped_because: Why training stopped.
        selected: ``(step, validation success)`` when ``model`` is the best validation model.
        trained: Steps the run trained for (default: ``model``'s own count).
    """
    from skillchain.eval.task_eval import dependencies, subtask_table, summarise

    config = run.config
    eps = run_episodes(
        TaskPolicy(model, config, str(run.run_dir / MODEL_FILE)),
        run.evaluator.env,
        seeds(Stream.HELD_OUT, 0, run.options.final_episodes),
        progress=run.options.progress,
    )
    res = summarise(Path(config.task).stem, str(run.run_dir), eps, dependencies(run.evaluator.env.task))
    res.write_json(run.run_dir / "final.json")
    lo, hi = res.chain_ci95
    unit = "control steps" if config.algo == "flat-sac" else "decisions"
    steps = trained if trained is not None else int(model.num_timesteps)
    lines = [
        f"# {res.task}: {config.algo} (seed {config.seed})",
        "",
        f"- steps: {steps:,} ({unit}); low-level control steps: "
        f"{run.counter.low_level_steps:,}; training episodes: {run.counter.episodes:,}",
        f"- wall time: {run.clock.total() / 60:.1f} min; stopped: {stopped_because}",
        f"- policy: the best validation model, step {selected[0]:,} ({selected[1]:.0%} on validation)"
        if selected
        else "- policy: the last model",
        f"- actors: {config.actors}" if config.algo != "flat-sac" else "- low-level SAC (no skills)",
        f"- held-out evaluation: {res.episodes} episodes, full-task success {res.chain_success:.1%} "
        f"(95% CI {lo:.1%}–{hi:.1%}), mean subtasks completed {res.mean_completed:.2f}",
        "",
        subtask_table(res),
    ]
    (run.run_dir / "report.md").write_text("\n".join(lines) + "\n")
    plot_curve(run.run_dir / "eval.jsonl", run.run_dir / "curve.png", f"{res.task} — {config.algo}")
    out = {"full_success": res.chain_success, "ci95": res.chain_ci95, "episodes": res.episodes}
    if selected is not None:
        out["selected_step"] = selected[0]
    return out


def plot_curve(eval_log: Path, path: Path, title: str) -> None:
    """Full-task success and mean subtasks completed vs low-level steps, from ``eval.jsonl``."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    rows = [json.loads(ln) for ln in eval_log.read_text().splitlines() if ln] if eval_log.exists() else []
    fig, ax = plt.subplots(figsize=(6.0, 3.6))
    if rows:
        x = [r["low_level_steps"] for r in rows]
        ax.plot(x, [r["full_success"] for r in rows], marker="o", label="full task")
        n = max(1, len(rows[0]["subtasks"]))
        ax.plot(x, [r["mean_completed"] / n for r in rows], marker=".", label="subtasks completed (share)")
    ax.set_xlabel("low-level control steps")
    ax.set_ylabel("validation episodes")
    ax.set_ylim(0, 1.05)
    ax.set_title(title)
    ax.legend(loc="lower right", fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
