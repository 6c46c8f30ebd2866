"""Per-subtask and full-chain success of every shipped task, run by the oracle executor (and
by the learned skills with ``--policy skills``).

Run: ``.venv/bin/python -m benchmarks.task_chains [--episodes 20] [--policy oracle]``.
Writes ``benchmarks/results/task_chains_<policy>.{json,md}`` and one bar chart per task.
"""

from __future__ import annotations

import argparse
import time
from dataclasses import asdict
from pathlib import Path

from benchmarks.common import RESULTS, md_table, write_results
from skillchain.eval.task_eval import evaluate_task, plot_subtasks
from skillchain.graph.spec import load_task_spec
from skillchain.seeding import Stream, seeds
from skillchain.tasks.executor import ChainExecutor, make_actors


def main() -> None:
    """Evaluates each task and writes the tables."""
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--episodes", type=int, default=20)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--policy", choices=["oracle", "skills"], default="oracle")
    ap.add_argument("--tasks", nargs="*", default=["kitchen", "table_assembly", "stool", "drawer_to_table"])
    args = ap.parse_args()
    rows, results = [], []
    for name in args.tasks:
        spec = load_task_spec(Path("tasks") / f"{name}.yaml")
        executor = ChainExecutor(spec, make_actors(spec, args.policy))
        start = time.perf_counter()
        res = evaluate_task(executor, args.policy, seeds(Stream.HELD_OUT, args.seed, args.episodes))
        wall = time.perf_counter() - start
        executor.close()
        plot_subtasks([res], RESULTS / f"task_{name}_{args.policy}.png")
        out = asdict(res)
        out.pop("per_episode")
        results.append({**out, "wall_time_s": round(wall, 1)})
        worst = min(res.subtask_success, key=res.subtask_success.__getitem__)
        lo, hi = res.chain_ci95
        rows.append(
            [
                f"`{name}`",
                len(res.subtask_success),
                f"{res.chain_success:.0%} ({lo:.0%}–{hi:.0%})",
                f"{res.mean_completed:.1f}",
                f"{worst} {res.subtask_success[worst]:.0%}",
                f"{res.mean_steps:.0f}",
                res.episodes,
            ]
        )
        print(rows[-1], flush=True)
    table = f"## Task chains run by the {args.policy} executor\n\n" + md_table(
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
        + ", ".join(f"`task_{n}_{args.policy}.png`" for n in args.tasks)
        + ".\n"
    )
    write_results(
        f"task_chains_{args.policy}",
        {"episodes": args.episodes, "seed": args.seed, "policy": args.policy, "results": results},
        table,
    )


if __name__ == "__main__":
    main()
