"""Reach learning curves (success vs env steps) with and without oracle demonstrations.

Each configuration is a normal ``train_skill`` run (resumable: rerunning continues unfinished
runs). Run: ``.venv/bin/python -m benchmarks.reach_learning_curve [--timesteps N] [--seeds 0 1]``.
Writes ``benchmarks/results/reach_learning_curve.{json,md,png}``.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import Any

from benchmarks.common import RESULTS, md_table, plot_success_curves, write_results
from skillchain import checkpoints
from skillchain.skills.spec import load_skill_spec
from skillchain.training.skill import train_skill

SPEC = Path("skills/reach.yaml")


def _curve(run: Path) -> list[dict[str, Any]]:
    return [json.loads(ln) for ln in (run / "eval.jsonl").read_text().splitlines() if ln]


def _run(demos: int, seed: int, timesteps: int, root: Path) -> dict[str, Any]:
    spec = load_skill_spec(SPEC)
    run = root / f"reach-demos{demos}-s{seed}"
    card = run / "card.json"
    if not card.exists():
        resume = bool(checkpoints.candidates(run / "checkpoints"))
        train_skill(spec, SPEC, run, timesteps=timesteps, seed=seed, demos=demos, resume=resume)
    c = json.loads(card.read_text())
    return {
        "demos": demos,
        "seed": seed,
        "run": str(run),
        "curve": _curve(run),
        "held_out": c["held_out"],
        "wall_time_s": c["wall_time_s"],
        "env_steps": c["env_steps"],
    }


def _first_step_at(curve: list[dict[str, Any]], level: float) -> int | None:
    return next((r["step"] for r in curve if r["success_rate"] >= level), None)


def main() -> None:
    """Trains (or resumes) both configurations and writes the curves."""
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--timesteps", type=int, default=30_000)
    ap.add_argument("--seeds", type=int, nargs="+", default=[0])
    ap.add_argument("--demos", type=int, default=load_skill_spec(SPEC).train.demos)
    ap.add_argument("--root", type=Path, default=Path("runs/bench"))
    args = ap.parse_args()
    runs = [_run(d, s, args.timesteps, args.root) for d in (args.demos, 0) for s in args.seeds]
    rows = []
    for r in runs:
        h = r["held_out"]
        rows.append(
            [
                r["demos"],
                r["seed"],
                _first_step_at(r["curve"], 0.5) or "—",
                _first_step_at(r["curve"], 0.9) or "—",
                f"{h['success_rate']:.1%}",
                h["episodes"],
                r["env_steps"],
                f"{r['wall_time_s'] / 60:.1f}",
            ]
        )
    table = "## reach learning curve\n\n" + md_table(
        [
            "oracle demos",
            "seed",
            "steps to 50%",
            "steps to 90%",
            "held-out success",
            "held-out episodes",
            "env steps",
            "wall min",
        ],
        rows,
    )
    table += "\nValidation: 20 fixed episodes every 2,500 steps. ![curve](reach_learning_curve.png)\n"
    write_results("reach_learning_curve", {"runs": runs}, table)
    labels = [f"{r['demos']} oracle demos" if r["demos"] else "no demos" for r in runs]
    plot_success_curves(
        [(f"{lab}, seed {r['seed']}", r["curve"]) for lab, r in zip(labels, runs, strict=True)],
        "reach: SAC learning curve",
        RESULTS / "reach_learning_curve.png",
    )


if __name__ == "__main__":
    main()
