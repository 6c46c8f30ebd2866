"""Learning speed on the goal-only tasks: the backward curriculum vs none, seed by seed.

Run: ``.venv/bin/python -m benchmarks.backward_goal [--tasks table_assembly_goal free_pad_goal]
[--seeds 0 1 2 3 4] [--workers 2]``. For each task, each (condition, seed) is one ``train-task
--algo maskable-ppo --actors oracle`` run, all of a task's runs one ``skillchain sweep`` in
``runs/bench/backward_goal_<task>/`` (resumed if interrupted, skipped if finished). The
curriculum is ``curricula/backward_<task>.yaml``: a goal-only task's file order means nothing,
so its stages come from the order recorded in the successes of the shipped high level's
held-out evaluation (``order_from``), never from a hand-written list.

Speed is the control steps until validation full-task success first reaches ``--level`` (80%):
the learner's own steps, and the fast-forward steps the curriculum spent playing the subtasks
before its starts, shown apart and added up. A run that never gets there counts as slower.
Writes ``benchmarks/results/backward_goal.{json,md,png}`` (a panel per task); a run over some
``--tasks`` keeps the other tasks' results in the file, and one over some ``--seeds`` a task's
other seeds.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

from benchmarks.backward_curriculum import compare, comparison_table
from benchmarks.common import RESULTS, write_results

ROOT = Path(__file__).resolve().parents[1]
HEADLINE = "# Learning speed on the goal tasks: backward curriculum vs none\n"

# Decisions per run and validation cadence, per task: about twice the decisions the shipped high
# level's oracle phase (or run) needed to pass the level; kitchen_goal's, whose decisions cost
# the most, about as many (its oracle phase was at 95% at its first evaluation, 1,000).
BUDGETS: dict[str, tuple[int, int]] = {
    "table_assembly_goal": (2048, 256),
    "free_pad_goal": (1024, 128),
    "kitchen_goal": (1024, 256),
}


def _total(r: dict[str, Any]) -> float:
    """Learner plus fast-forward steps to the level; infinite if it was not reached."""
    if r["steps_to_level"] is None:
        return float("inf")
    return float(r["steps_to_level"] + r["fast_forward_steps_to_level"])


def _verdict(results: list[dict[str, Any]]) -> str:
    """Seed-paired counts on total steps (fast-forward counted in)."""
    by = {(r["condition"], r["seed"]): r for r in results}
    seeds = sorted({r["seed"] for r in results})
    wins = {
        c: sum(_total(by[(c, s)]) < _total(by[(o, s)]) for s in seeds)
        for c, o in (("backward", "none"), ("none", "backward"))
    }
    return (
        f"Counting the fast-forward steps in, the curriculum reached the level in fewer steps on "
        f"**{wins['backward']} of {len(seeds)}** seeds, no curriculum on **{wins['none']}**."
    )


def _plot(per_task: dict[str, list[dict[str, Any]]], level: float, path: Path) -> None:
    """Validation success vs learner + fast-forward steps, one line per run, a panel per task."""
    fig, axes = plt.subplots(1, len(per_task), figsize=(5.5 * len(per_task), 4.0), squeeze=False)
    colors = {"none": "tab:gray", "backward": "tab:blue"}
    for ax, (task, results) in zip(axes[0], per_task.items(), strict=True):
        for r in results:
            xs = [c["low_level_steps"] + c.get("fast_forward_steps", 0) for c in r["curve"]]
            ys = [c["full_success"] for c in r["curve"]]
            label = r["condition"] if r["seed"] == results[0]["seed"] else None
            ax.plot(xs, ys, color=colors[r["condition"]], alpha=0.8, marker=".", label=label)
        ax.axhline(level, color="k", lw=0.8, ls=":")
        ax.set_title(task)
        ax.set_xlabel("control steps (learner + fast-forward)")
        ax.set_ylim(-0.02, 1.02)
        ax.legend(loc="lower right")
    axes[0][0].set_ylabel("validation full-task success")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def _table(task: str, results: list[dict[str, Any]], args: argparse.Namespace) -> str:
    """The markdown of one task's comparison, with its seed-paired verdict."""
    timesteps, every = BUDGETS[task]
    table = comparison_table(
        results,
        level=args.level,
        timesteps=timesteps,
        headline=f"## `{task}` (MaskablePPO, oracle skills)",
        cost=(
            f"{timesteps} high-level decisions per run; validation every {every} decisions on "
            f"{args.eval_episodes} episodes; held-out {args.final_episodes} episodes. "
            f"Curriculum: `curricula/backward_{task}.yaml`."
        ),
    )
    return table + "\n" + _verdict(results) + "\n"


def main() -> None:
    """Runs every task's sweep and writes the comparison."""
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--tasks", nargs="+", default=list(BUDGETS), choices=list(BUDGETS))
    ap.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2, 3, 4])
    ap.add_argument("--level", type=float, default=0.8, help="validation full-task success to reach")
    ap.add_argument("--eval-episodes", type=int, default=20, help="validation episodes per evaluation")
    ap.add_argument("--final-episodes", type=int, default=50, help="held-out episodes per final policy")
    ap.add_argument("--workers", type=int, default=1, help="training runs at a time (Ray)")
    ap.add_argument("--address", help="a Ray cluster to run them on")
    args = ap.parse_args()
    per_task: dict[str, list[dict[str, Any]]] = {}
    tables: dict[str, str] = {}
    for task in args.tasks:
        timesteps, every = BUDGETS[task]
        curriculum = ROOT / "curricula" / f"backward_{task}.yaml"
        results = compare(
            ROOT / "tasks" / f"{task}.yaml",
            curriculum,
            args.seeds,
            timesteps=timesteps,
            level=args.level,
            out=ROOT / "runs" / "bench" / f"backward_goal_{task}",
            eval_every=every,
            eval_episodes=args.eval_episodes,
            final_episodes=args.final_episodes,
            workers=args.workers,
            address=args.address,
        )
        per_task[task] = results
        tables[task] = _table(task, results, args)
    # A run over some --tasks keeps the other tasks' results (at the same level) from the file.
    path = RESULTS / "backward_goal.json"
    earlier = json.loads(path.read_text()) if path.exists() else {}
    if earlier.get("level") == args.level:
        for task, results in earlier.get("tasks", {}).items():
            if task not in per_task and task in earlier.get("tables", {}):
                per_task[task] = results
                tables[task] = earlier["tables"][task]
            elif task in per_task:
                # A run over some --seeds keeps the task's other seeds (the same budget).
                kept = [r for r in results if r["seed"] not in args.seeds]
                if kept:
                    per_task[task] = sorted(kept + per_task[task], key=lambda r: (r["seed"], r["condition"]))
                    tables[task] = _table(task, per_task[task], args)
    order = {t: k for k, t in enumerate(BUDGETS)}
    per_task = dict(sorted(per_task.items(), key=lambda kv: order.get(kv[0], len(order))))
    _plot(per_task, args.level, RESULTS / "backward_goal.png")
    write_results(
        "backward_goal",
        {"level": args.level, "tasks": per_task, "tables": tables},
        "\n".join([HEADLINE, *(tables[t] for t in per_task)]),
    )


if __name__ == "__main__":
    main()
