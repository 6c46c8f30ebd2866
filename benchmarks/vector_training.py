"""Wall time to a fixed validation success, training with 1 and 2 envs (``--n-envs``).

Two cases, each run at ``--n-envs 1`` and ``--n-envs 2`` with the same seed, one after the other
on an otherwise idle machine (the 2-env run uses both cores):

- ``train-skill reach`` (SAC with 30 oracle demos): the spec's ``train_freq``/``gradient_steps``
  (1/1) count vector steps, so 2 envs make one update per 2 transitions;
- the same with ``gradient_steps: 2`` at 2 envs (one update per transition, as with 1 env; the
  1-env row is the same run as above);
- ``train-task table_assembly`` (MaskablePPO, oracle skills): ``n_steps`` per env.

Reported: the wall time and steps of the first validation evaluation at or above the target,
the throughput (steps per wall second over the run), and the final held-out success. One seed
per condition: the time to a level is a single draw, not a mean.

Run: ``.venv/bin/python -m benchmarks.vector_training``. Each run is an ordinary run folder
under ``runs/bench/vector_training/`` (a finished one is read, not rerun; an unfinished one
resumes). Writes ``benchmarks/results/vector_training.{json,md}``.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import yaml

from benchmarks.common import md_table, write_results
from skillchain import checkpoints

ROOT = Path(__file__).resolve().parents[1]


@dataclass(frozen=True)
class Case:
    """One training command, its validation metric and the level it must reach."""

    name: str
    argv: tuple[str, ...]
    metric: str
    target: float
    result: str

    folder_name: str = ""
    spec_updates: tuple[tuple[str, int], ...] = ()
    """``train.sac`` settings of the 2-env run (written into a copy of the skill's spec)."""

    def command(self, n_envs: int, folder: Path) -> list[str]:
        """The CLI line that runs (or resumes) this case with ``n_envs`` envs in ``folder``."""
        argv = list(self.argv)
        if self.spec_updates and n_envs > 1:
            argv[1] = str(_spec_copy(argv[1], dict(self.spec_updates), folder))
        if checkpoints.candidates(folder / "checkpoints"):
            if argv[0] == "train-task":
                return ["train-task", "--resume", str(folder), "--no-progress"]
            return [*argv, "--run-dir", str(folder), "--resume", "--no-progress"]
        return [*argv, "--n-envs", str(n_envs), "--run-dir", str(folder), "--no-progress"]

    def folder(self, out: Path, n_envs: int) -> Path:
        """The run folder of this case at ``n_envs`` (the 1-env run of a variant is shared)."""
        base = f"{self.argv[0]}-{self.argv[1].split('/')[-1].removesuffix('.yaml')}"
        return out / (f"{base}{self.folder_name if n_envs > 1 else ''}-n{n_envs}")


def _spec_copy(skill: str, sac: dict[str, int], folder: Path) -> Path:
    """``skills/<skill>.yaml`` with ``train.sac`` updated, next to the run folder."""
    data = yaml.safe_load((ROOT / "skills" / f"{skill}.yaml").read_text())
    data["train"]["sac"].update(sac)
    path = folder.parent / f"{folder.name}.spec.yaml"
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    return path


CASES = (
    Case(
        "train-skill reach",
        ("train-skill", "reach", "--seed", "0", "--timesteps", "20000"),
        "success_rate",
        0.9,
        "card.json",
    ),
    Case(
        "train-skill reach, gradient_steps 2 at 2 envs",
        ("train-skill", "reach", "--seed", "0", "--timesteps", "20000"),
        "success_rate",
        0.9,
        "card.json",
        folder_name="-gs2",
        spec_updates=(("gradient_steps", 2),),
    ),
    Case(
        "train-task table_assembly (maskable-ppo, oracle skills)",
        (
            "train-task",
            "tasks/table_assembly.yaml",
            "--algo",
            "maskable-ppo",
            "--actors",
            "oracle",
            "--seed",
            "4",
            "--timesteps",
            "2560",
            "--eval-every",
            "256",
            "--eval-episodes",
            "20",
            "--final-episodes",
            "50",
            "--target-success",
            "0.4",
        ),
        "full_success",
        0.4,
        "final.json",
    ),
)


def _reached(rows: list[dict[str, Any]], metric: str, target: float) -> dict[str, Any] | None:
    return next((r for r in rows if r["step"] > 0 and r[metric] >= target), None)


def _held_out(case: Case, folder: Path) -> float:
    data = json.loads((folder / case.result).read_text())
    if case.result == "card.json":
        return float(data["held_out"]["success_rate"])
    return float(data["full_success_rate"])


def measure(case: Case, n_envs: int, out: Path) -> dict[str, Any]:
    """Runs (or finishes) one case at ``n_envs`` and reads its curve."""
    folder = case.folder(out, n_envs)
    if not (folder / case.result).exists():
        folder.parent.mkdir(parents=True, exist_ok=True)
        argv = case.command(n_envs, folder)
        print("$ skillchain", " ".join(argv), flush=True)
        subprocess.run([sys.executable, "-m", "skillchain", *argv], cwd=ROOT, check=True)
    rows = [json.loads(ln) for ln in (folder / "eval.jsonl").read_text().splitlines()]
    hit = _reached(rows, case.metric, case.target)
    last = rows[-1]
    return {
        "case": case.name,
        "n_envs": n_envs,
        "run_dir": str(folder.relative_to(ROOT) if folder.is_relative_to(ROOT) else folder),
        "target": case.target,
        "reached_step": hit["step"] if hit else None,
        "reached_wall_s": hit["wall_time_s"] if hit else None,
        "steps": last["step"],
        "wall_s": last["wall_time_s"],
        "steps_per_s": last["step"] / max(1e-9, last["wall_time_s"]),
        "held_out": _held_out(case, folder),
        "curve": [
            {"step": r["step"], "value": r[case.metric], "wall_time_s": r["wall_time_s"]} for r in rows
        ],
    }


def main() -> None:
    """Runs every case at 1 and 2 envs and writes the table."""
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--out", type=Path, default=ROOT / "runs" / "bench" / "vector_training")
    ap.add_argument(
        "--cases", nargs="+", type=int, default=list(range(len(CASES))), help="indices into CASES"
    )
    args = ap.parse_args()
    rows = [measure(CASES[i], n, args.out) for i in args.cases for n in (1, 2)]
    body = []
    for one, two in zip(rows[::2], rows[1::2], strict=True):
        for r in (one, two):
            ratio = (
                f"{one['reached_wall_s'] / r['reached_wall_s']:.2f}×"
                if r["reached_wall_s"] and one["reached_wall_s"]
                else "—"
            )
            body.append(
                [
                    r["case"],
                    str(r["n_envs"]),
                    f"{r['target']:.0%}",
                    f"{r['reached_step']:,}" if r["reached_step"] else "not reached",
                    f"{r['reached_wall_s']:.0f}" if r["reached_wall_s"] else "—",
                    ratio,
                    f"{r['steps_per_s']:.1f}",
                    f"{r['held_out']:.1%}",
                ]
            )
    table = "## Training with 1 and 2 envs: wall time to a validation level\n\n" + md_table(
        [
            "run",
            "n_envs",
            "validation level",
            "steps to it",
            "wall s to it",
            "speed-up to it",
            "steps/s (whole run)",
            "held-out success",
        ],
        body,
    )
    table += (
        "\nOne seed per row, run one after another on this machine (nothing else running). "
        "Steps are env steps for the skill and decisions for the task. With 2 envs the skill's SAC "
        "makes one update per 2 transitions (`train_freq`/`gradient_steps` count vector steps; "
        "docs/training.md).\n"
        "\nOn this 2-core machine the learner (SAC's gradient updates, PPO's epochs, the validation "
        "evaluations: all in the calling process) shares the cores with the env processes. SAC's "
        "updates are most of a skill run's time (`train_speed`), so one update per 2 transitions "
        "raises the steps/s and lowers what each step teaches; one update per transition "
        "(`gradient_steps: 2`) keeps the steps/s where they were. PPO with `n_steps` per env makes "
        "half as many policy updates per decision at 2 envs. More envs pay off where collection, "
        "not learning, is the cost, and with cores to spare.\n"
    )
    write_results("vector_training", {"rows": rows}, table)


if __name__ == "__main__":
    main()
