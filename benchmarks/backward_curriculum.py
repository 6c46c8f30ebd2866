"""Backward curriculum vs none: low-level steps until the high level reaches a success level.

Run: ``.venv/bin/python -m benchmarks.backward_curriculum [--seeds 0 1 2] [--timesteps 1920]
[--workers 2]``. Each (condition, seed) is one ``train-task --algo maskable-ppo --actors oracle``
run, all of them a ``skillchain sweep`` (``--workers`` at a time, on Ray) in
``runs/bench/backward/curriculum=<none|curriculum>-s<seed>`` (resumed if interrupted, skipped
if finished); the
high level picks subtasks, the skills' oracles run them, so the comparison isolates what the
curriculum does to the high level's learning. Steps to the level count the learner's own
control steps and, separately, the fast-forward steps spent building curriculum starts.
Writes ``benchmarks/results/backward_curriculum.{json,md}`` and a PNG of the curves.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import Any

from benchmarks.common import RESULTS, md_table, plot_task_curves, repo_relative, sweep, write_results

ROOT = Path(__file__).resolve().parents[1]


def _steps_to(rows: list[dict[str, Any]], level: float) -> tuple[int | None, int | None]:
    """Learner and fast-forward control steps at the first evaluation reaching ``level``."""
    for r in rows:
        if r["full_success"] >= level:
            return int(r["low_level_steps"]), int(r.get("fast_forward_steps", 0))
    return None, None


def _summary(results: list[dict[str, Any]], level: float, timesteps: int) -> str:
    """Seed-paired comparison: who reaches the level, and in how many steps when both do."""
    by = {(r["condition"], r["seed"]): r for r in results}
    seeds = sorted({r["seed"] for r in results})

    # Learner steps to the level; a run that never gets there counts as infinitely slow.
    def steps(c: str, s: int) -> float:
        n = by[(c, s)]["steps_to_level"]
        return float("inf") if n is None else float(n)

    reached = {c: sum(steps(c, s) < float("inf") for s in seeds) for c in ("backward", "none")}
    text = (
        f"\nReached {level:.0%} validation success within {timesteps} decisions: backward curriculum "
        f"on **{reached['backward']} of {len(seeds)}** seeds, no curriculum on "
        f"**{reached['none']} of {len(seeds)}**."
    )

    first = {
        "backward": sum(steps("backward", s) < steps("none", s) for s in seeds),
        "none": sum(steps("none", s) < steps("backward", s) for s in seeds),
    }
    text += (
        f" Seed by seed, the curriculum's learner got there in fewer steps on **{first['backward']}**, "
        f"no curriculum on **{first['none']}** (a run that never gets there counts as slower)."
    )
    medians = {c: sorted(steps(c, s) for s in seeds)[len(seeds) // 2] for c in ("backward", "none")}
    shown = {c: f"{m:,.0f}" if m != float("inf") else "not reached" for c, m in medians.items()}
    text += f" Median learner steps to the level: backward {shown['backward']}, none {shown['none']}."

    def mean(c: str, key: str) -> float:
        return sum(by[(c, s)][key] for s in seeds) / len(seeds)

    text += (
        f" Mean validation success over the run (all {len(results[0]['curve'])} evaluations): "
        f"backward {mean('backward', 'mean_validation'):.0%}, none {mean('none', 'mean_validation'):.0%}; "
        f"held-out full-task success: backward {mean('backward', 'final_success'):.0%}, "
        f"none {mean('none', 'final_success'):.0%}."
    )
    return text + (
        " The curriculum's fast-forward steps (oracles playing the subtasks before each start) are "
        "simulation the learner does not act in; they are listed separately.\n"
    )


def compare(
    task: Path,
    curriculum: Path,
    seeds: list[int],
    *,
    timesteps: int,
    level: float,
    out: Path,
    eval_every: int = 256,
    eval_episodes: int = 20,
    final_episodes: int = 50,
    workers: int = 1,
    address: str | None = None,
) -> list[dict[str, Any]]:
    """Trains every (condition, seed) of one task as a sweep in ``out`` and returns one result
    per run: steps to ``level`` (learner and fast-forward), the curve and the held-out success."""
    rel = {c: repo_relative(c) if c else None for c in (None, curriculum)}
    runs = sweep(
        out.name,
        "train-task",
        {
            "task": repo_relative(task),
            "algo": "maskable-ppo",
            "actors": "oracle",
            "timesteps": timesteps,
            "checkpoint_minutes": 5.0,
            "eval_every": eval_every,
            "eval_episodes": eval_episodes,
            "final_episodes": final_episodes,
        },
        {"curriculum": list(rel.values())},
        seeds,
        root=out.parent,
        workers=workers,
        address=address,
    )
    results = []
    for seed in seeds:
        for cur in (None, curriculum):
            run_dir = next(r.folder for r in runs if r.seed == seed and r.point["curriculum"] == rel[cur])
            rows = [json.loads(ln) for ln in (run_dir / "eval.jsonl").read_text().splitlines() if ln]
            final = json.loads((run_dir / "final.json").read_text())
            learner, ff = _steps_to(rows, level)
            results.append(
                {
                    "condition": "backward" if cur else "none",
                    "seed": seed,
                    "steps_to_level": learner,
                    "fast_forward_steps_to_level": ff,
                    # Sample efficiency over the whole run: the mean of the validation curve.
                    "mean_validation": sum(r["full_success"] for r in rows) / len(rows),
                    "final_success": final["chain_success"],
                    "final_episodes": final["episodes"],
                    "curve": rows,
                    "run_dir": str(run_dir),
                }
            )
            print(results[-1]["condition"], seed, learner, ff, final["chain_success"], flush=True)
    return results


def comparison_table(
    results: list[dict[str, Any]],
    *,
    level: float,
    timesteps: int,
    headline: str,
    cost: str,
) -> str:
    """The seed-by-seed table of :func:`compare`'s results, with the paired summary and the
    run's ``cost`` line under it."""
    table_rows = []
    for r in results:
        reached = r["steps_to_level"] is not None
        total = r["steps_to_level"] + r["fast_forward_steps_to_level"] if reached else None
        table_rows.append(
            [
                r["condition"],
                r["seed"],
                f"{r['steps_to_level']:,}" if reached else f"not within {timesteps} decisions",
                f"{r['fast_forward_steps_to_level']:,}" if reached else "—",
                f"{total:,}" if total is not None else "—",
                f"{r['mean_validation']:.0%}",
                f"{r['final_success']:.0%} ({r['final_episodes']} ep)",
            ]
        )
    table = f"{headline}\n\n" + md_table(
        [
            "curriculum",
            "seed",
            f"learner control steps to {level:.0%} validation success",
            "fast-forward steps",
            "total",
            "mean validation success over the run",
            "held-out full-task success",
        ],
        table_rows,
    )
    return table + _summary(results, level, timesteps) + f"\n{cost}\n"


def main() -> None:
    """Runs every (condition, seed) and writes the comparison."""
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--task", type=Path, default=ROOT / "tasks" / "table_assembly.yaml")
    ap.add_argument(
        "--curriculum", type=Path, default=ROOT / "curricula" / "backward_table_assembly_fast.yaml"
    )
    ap.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2])
    ap.add_argument("--timesteps", type=int, default=1280, help="high-level decisions per run")
    ap.add_argument("--level", type=float, default=0.4, help="validation full-task success to reach")
    ap.add_argument("--out", type=Path, default=ROOT / "runs" / "bench" / "backward")
    ap.add_argument("--eval-episodes", type=int, default=20, help="validation episodes per evaluation")
    ap.add_argument("--final-episodes", type=int, default=50, help="held-out episodes per final policy")
    ap.add_argument("--note", default="", help="a caveat about these runs, printed under the table")
    ap.add_argument("--workers", type=int, default=1, help="training runs at a time (Ray)")
    ap.add_argument("--address", help="a Ray cluster to run them on")
    args = ap.parse_args()
    results = compare(
        args.task,
        args.curriculum,
        args.seeds,
        timesteps=args.timesteps,
        level=args.level,
        out=args.out,
        eval_episodes=args.eval_episodes,
        final_episodes=args.final_episodes,
        workers=args.workers,
        address=args.address,
    )
    table = comparison_table(
        results,
        level=args.level,
        timesteps=args.timesteps,
        headline=f"## Backward curriculum vs none on `{args.task.stem}` (MaskablePPO, oracle skills)",
        cost=(
            f"{args.timesteps} high-level decisions per run; validation every 256 decisions on "
            f"{args.eval_episodes} episodes; held-out {args.final_episodes} episodes. "
            f"Curriculum: `{args.curriculum.relative_to(ROOT)}`."
        ),
    )
    if args.note:
        table += f"\nNote: {args.note}\n"
    colors = {"none": "tab:gray", "backward": "tab:blue"}
    plot_task_curves(
        [(f"{r['condition']} s{r['seed']}", r["curve"], colors[r["condition"]]) for r in results],
        f"{args.task.stem}: backward curriculum vs none",
        RESULTS / "backward_curriculum.png",
    )
    write_results(
        "backward_curriculum",
        {
            "task": args.task.stem,
            "level": args.level,
            "timesteps": args.timesteps,
            "note": args.note,
            "results": results,
        },
        table,
    )


if __name__ == "__main__":
    main()
