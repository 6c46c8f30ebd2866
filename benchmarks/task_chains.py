"""Per-subtask and full-chain success of every shipped task, run by the oracle executor (and
by the learned skills with ``--policy skills``).

Run: ``.venv/bin/python -m benchmarks.task_chains [--episodes 20] [--policy oracle]
[--workers 2] [--no-params]`` (``--workers``: each task's episodes on that many workers, with
Ray). Writes ``benchmarks/results/task_chains_<policy>.{json,md}`` and one bar chart per task.
``--no-params`` runs every task with each subtask's ``params`` removed (the skills' defaults
everywhere; success predicates kept): the proof that defaults work without a task's tuning. It
writes ``task_chains_<policy>_no_params.{json,md}``.
``--merge`` joins in a results file written elsewhere (e.g. on another machine).
"""

from __future__ import annotations

import argparse
import json
import time
from dataclasses import asdict
from pathlib import Path

from benchmarks.common import RESULTS, md_table, write_results
from skillchain.graph.spec import TaskSpec, load_task_spec
from skillchain.parallel import Parallel
from skillchain.report import plot_subtasks
from skillchain.seeding import Stream, seeds
from skillchain.tasks.evaluate import evaluate_task


def without_params(spec: TaskSpec) -> TaskSpec:
    """The task with every subtask's ``params`` removed: each skill at its defaults."""
    return spec.model_copy(update={"subtasks": [s.model_copy(update={"params": {}}) for s in spec.subtasks]})


def main() -> None:
    """Evaluates each task and writes the tables."""
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--episodes", type=int, default=20)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--policy", choices=["oracle", "skills"], default="oracle")
    ap.add_argument("--workers", type=int, default=1, help="parallel workers (Ray when > 1)")
    ap.add_argument(
        "--tasks",
        nargs="*",
        default=["kitchen", "table_assembly", "stool", "drawer_to_table", "drawer_stash"],
    )
    ap.add_argument("--no-params", action="store_true", help="remove every subtask's params (skill defaults)")
    ap.add_argument(
        "--merge",
        type=Path,
        nargs="*",
        default=[],
        help="run nothing: take the --tasks' results from these task_chains_<policy>.json files "
        "(a run split across processes or worktrees) and rewrite the table",
    )
    args = ap.parse_args()
    label = f"{args.policy}_no_params" if args.no_params else args.policy
    results = []
    for other in args.merge:
        results += [r for r in json.loads(other.read_text())["results"] if r["task"] in args.tasks]
    for name in [] if args.merge else args.tasks:
        spec = load_task_spec(Path("tasks") / f"{name}.yaml")
        if args.no_params:
            spec = without_params(spec)
        start = time.perf_counter()
        res = evaluate_task(
            spec,
            args.policy,
            seeds(Stream.HELD_OUT, args.seed, args.episodes),
            parallel=Parallel(args.workers),
        )
        wall = time.perf_counter() - start
        plot_subtasks([res], RESULTS / f"task_{name}_{label}.png")
        out = asdict(res)
        out.pop("per_episode")
        results.append({**out, "wall_time_s": round(wall, 1)})
        print(name, f"{res.chain_success:.0%}", flush=True)
    # Tasks not rerun keep their earlier results (one table per policy).
    earlier = RESULTS / f"task_chains_{label}.json"
    if earlier.exists():
        fresh = {r["task"] for r in results}
        results = [r for r in json.loads(earlier.read_text())["results"] if r["task"] not in fresh] + results
    rows = []
    for r in results:
        worst = min(r["subtask_success"], key=r["subtask_success"].__getitem__)
        lo, hi = r["chain_ci95"]
        rows.append(
            [
                f"`{r['task']}`",
                len(r["subtask_success"]),
                f"{r['chain_success']:.0%} ({lo:.0%}–{hi:.0%})",
                f"{r['mean_completed']:.1f}",
                f"{worst} {r['subtask_success'][worst]:.0%}",
                f"{r['mean_steps']:.0f}",
                r["episodes"],
            ]
        )
    how = " with every subtask's `params` removed" if args.no_params else ""
    table = f"## Task chains run by the {args.policy} executor{how}\n\n" + md_table(
        [
            "task",
            "subtasks",
            "full chain (95% CI)",
            "mean completed",
            "weakest subtask",
            "mean steps",
            "episodes",
        ],
        rows,
    )
    table += (
        f"\nHeld-out seed stream, seed {args.seed}; each subtask retried up to twice. Per-subtask bars: "
        + ", ".join(f"`task_{r['task']}_{label}.png`" for r in results)
        + ".\n"
    )
    write_results(
        f"task_chains_{label}",
        {
            # each result also records its own episodes (merged ones may differ)
            "episodes": max(r["episodes"] for r in results) if args.merge else args.episodes,
            "seed": args.seed,
            "policy": args.policy,
            "no_params": args.no_params,
            "results": results,
        },
        table,
    )


if __name__ == "__main__":
    main()
