"""The reset-free run: a :class:`ResetFreeTrainer` with a run folder, checkpoints and resume.

``skillchain train-skill open --curriculum curricula/reset_free_open.yaml`` lands here. The run
folder holds ``config.json`` (what was asked), ``eval.jsonl`` (one row per evaluation of the
forward policy: success, env steps, hard resets, aborts; also in ``tb/`` as
``curriculum/…``), ``checkpoints/step_<n>/`` (both policies, their replay buffers, the scene's
physics, every generator and counter; written atomically at the boundary between a reset and
the next forward episode) and, at the end, ``forward.zip`` (the final forward model, or with
``select: best`` the one with the best validation success; the final one is also kept as
``forward_final.zip``), ``reset.zip`` and ``final.json``.
"""

from __future__ import annotations

import json
import shutil
import sys
from dataclasses import asdict
from pathlib import Path
from typing import Any

from tqdm import tqdm

from skillchain import checkpoints
from skillchain.curricula.reset_free import Counters, Mode, ResetFreeTrainer
from skillchain.curricula.spec import ResetFreeSpec
from skillchain.errors import CheckpointError
from skillchain.skills.spec import SkillSpec

CONFIG_FILE = "config.json"
EVAL_FILE = "eval.jsonl"
FINAL_FILE = "final.json"
TB_KEYS = (
    "success_rate",
    "hard_resets",
    "aborts",
    "forward_episodes",
    "forward_successes",
    "reset_attempts",
    "reset_successes",
)
"""Evaluation-row fields logged to tensorboard as ``curriculum/<key>``."""


def train_reset_free(
    skill_spec: SkillSpec,
    spec: ResetFreeSpec | None,
    run_dir: Path,
    *,
    steps: int,
    mode: Mode = "reset_free",
    seed: int = 0,
    demos: int = 30,
    resume: bool = False,
    checkpoint_every: int = 2_500,
    eval_every: int = 2_500,
    eval_episodes: int = 10,
    progress: bool = True,
) -> Counters:
    """Trains (or continues) a reset-free or episodic run of ``spec``'s forward skill.

    Args:
        skill_spec: The forward skill's spec.
        spec: The reset-free settings (None with ``resume``: the run's own, kept in its
            ``config.json``).
        run_dir: The run folder.
        steps: Env-step budget of the whole run; with ``resume`` it may extend it.
        mode: ``reset_free`` or ``episodic`` (the baseline).
        seed: Seed of the scene, the policies and the exploration (a resume keeps the run's).
        demos: Oracle demonstration episodes of the forward skill (not counted in ``steps``).
        resume: Continue from the newest loadable checkpoint in ``run_dir``.
        checkpoint_every: Env steps between checkpoints.
        eval_every: Env steps between evaluations of the forward policy.
        eval_episodes: Validation episodes per evaluation.
        progress: Show a progress bar over env steps.

    Returns:
        The run's counters, with its evaluation curve.

    Raises:
        CheckpointError: ``resume`` with nothing to resume, or a fresh start in a used folder.
    """
    import torch
    from stable_baselines3.common.logger import configure

    torch.set_num_threads(1)  # small networks: one thread is faster (measured for SAC skills)
    root = run_dir / "checkpoints"
    hint = f"skillchain train-skill {skill_spec.skill} --curriculum CURRICULUM --run-dir {run_dir}"
    if resume:
        config = _read_config(run_dir, hint)
        seed, mode = int(config["seed"]), config["mode"]
        spec = ResetFreeSpec.model_validate(config["spec"])
        trainer = ResetFreeTrainer(skill_spec, spec, mode, seed, demos=0, reset_demos=0)

        def load(ckpt: checkpoints.Checkpoint) -> None:
            trainer.load(ckpt.path, ckpt.state)

        _, ckpt = checkpoints.load_newest(root, load, hint)
        checkpoints.truncate_log(run_dir / EVAL_FILE, ckpt.step)
        print(f"resuming {run_dir} from env step {ckpt.step} of {steps}", file=sys.stderr)
    else:
        if spec is None:
            raise CheckpointError(f"{run_dir}: a new reset-free run needs its curriculum spec")
        if checkpoints.candidates(root):
            raise CheckpointError(
                f"{run_dir} already holds a run; continue it with --resume or pick another --run-dir"
            )
        run_dir.mkdir(parents=True, exist_ok=True)
        (run_dir / EVAL_FILE).unlink(missing_ok=True)
        shutil.rmtree(run_dir / "best", ignore_errors=True)  # a best model of an earlier run
        config = {"mode": mode, "seed": seed, "demos": demos, "spec": spec.model_dump(mode="json")}
        (run_dir / CONFIG_FILE).write_text(json.dumps(config, indent=2) + "\n")
        trainer = ResetFreeTrainer(skill_spec, spec, mode, seed, demos=demos)

    # `select: best` (in the forward skill's train settings or the spec's forward_train) ships
    # the forward model with the best validation success, as train-skill does.
    resumed_from = trainer.counters.env_steps if resume else None
    best = (
        checkpoints.BestModel(run_dir / "best", trainer.fwd_model, resumed_from)
        if trainer.train_spec.select == "best"
        else None
    )
    tb = configure(str(run_dir / "tb"), ["tensorboard"])

    def on_eval(row: dict[str, Any]) -> None:
        # The pair's decisions and their outcome, as the other curricula log theirs.
        for key in TB_KEYS:
            tb.record(f"curriculum/{key}", row[key])
        tb.dump(int(row["step"]))
        if best is not None:
            best.offer(row)

    last = [trainer.counters.env_steps]
    bar = tqdm(total=steps, initial=trainer.counters.env_steps, unit="step", disable=not progress)

    def boundary(t: ResetFreeTrainer) -> None:
        bar.update(t.counters.env_steps - bar.n)
        bar.set_postfix(hard_resets=t.counters.hard_resets, success=_last_success(t))
        if t.counters.env_steps - last[0] >= checkpoint_every:
            checkpoints.save(root, t.counters.env_steps, t.write_files, t.state_dict())
            last[0] = t.counters.env_steps

    counters = trainer.run(
        steps,
        eval_every,
        eval_episodes,
        run_dir / EVAL_FILE,
        on_boundary=boundary,
        on_eval=on_eval,
    )
    bar.close()
    tb.close()
    checkpoints.save(root, counters.env_steps, trainer.write_files, trainer.state_dict())
    trainer.fwd_model.save(run_dir / "forward_final.zip")
    shipped, step, rate = (
        run_dir / "forward_final.zip",
        counters.env_steps,
        counters.curve[-1]["success_rate"],
    )
    if best is not None and best.step is not None:
        shipped, step, rate = best.path, best.step, best.rate
    shutil.copyfile(shipped, run_dir / "forward.zip")
    trainer.rst_model.save(run_dir / "reset.zip")
    final = {k: v for k, v in asdict(counters).items() if k != "curve"} | {
        "mode": mode,
        "seed": seed,
        "success_rate": counters.curve[-1]["success_rate"],
        "q_min": trainer.q_min,
        "select": trainer.train_spec.select,
        "selected_step": step,
        "selected_success_rate": rate,
    }
    (run_dir / FINAL_FILE).write_text(json.dumps(final, indent=2) + "\n")
    return counters


def is_reset_free_run(run_dir: Path) -> bool:
    """Whether ``run_dir`` holds a reset-free run (its ``config.json``)."""
    try:
        return "mode" in json.loads((run_dir / CONFIG_FILE).read_text())
    except (OSError, ValueError):
        return False


def _read_config(run_dir: Path, hint: str) -> dict[str, Any]:
    try:
        return dict(json.loads((run_dir / CONFIG_FILE).read_text()))
    except (OSError, ValueError) as exc:
        raise CheckpointError(
            f"--resume: {run_dir / CONFIG_FILE} unreadable ({exc}); start with: {hint}"
        ) from None


def _last_success(trainer: ResetFreeTrainer) -> str:
    curve = trainer.counters.curve
    return f"{curve[-1]['success_rate']:.0%}" if curve else "-"
