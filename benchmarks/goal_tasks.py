"""High levels that decide: the trained MaskablePPO against the baselines, on the same episodes.

Run: ``.venv/bin/python -m benchmarks.goal_tasks [--tasks kitchen_goal ...] [--episodes 100]
[--workers 2]``. Per task, on the same held-out episodes (seed stream 0):

- ``file order``: the first subtask the mask allows, in file order (``evaluate --policy
  first-valid``);
- ``random valid``: uniformly among the subtasks the mask allows (``--policy random-valid``);
- ``MaskablePPO``: the shipped high level ``tasks/policies/<task>-maskable-ppo`` (or ``--policy
  TASK=RUN``), also on a fresh stream (``--fresh-seed``, default 1) that nobody tuned on;
- ``chain executor``: for the ordered tasks, the first-available executor (``--policy skills``).

All with the shipped skills as actors. A recovery evaluation (``--disturb``, default 0.2: a
placed part knocked off or a held object pulled out of the hand, at a random decision, in that
share of the episodes) runs the trained high level and the file-order baseline again.

Each evaluation is the JSON that ``skillchain evaluate --json`` writes, kept under ``--cache``
(``runs/eval/goal_tasks/``) and computed when missing. Writes
``benchmarks/results/goal_tasks.{json,md,png}``; a run over some ``--tasks`` keeps the other
tasks' rows of the results file.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import Any

from benchmarks.common import cached_evaluation, md_table, write_results

ROOT = Path(__file__).resolve().parents[1]
RESULTS = ROOT / "benchmarks" / "results"
GOAL_TASKS = (
    "kitchen_goal",
    "table_assembly_goal",
    "free_pad_goal",
    "kitchen_faucet_goal",
    "chair_assembly_goal",
    "shelf_assembly_goal",
)
ORDERED_TASKS = ("kitchen", "table_assembly")


def _row(task: str, name: str, seed: int, data: dict[str, Any]) -> dict[str, Any]:
    return {
        "task": task,
        "policy": name,
        "seed_stream": seed,
        "episodes": data["episodes"],
        "full_success": data["full_success_rate"],
        "ci95": data["chain_ci95"],
        "mean_subtasks": data["mean_completed"],
        "subtasks": len(data["subtask_success"]),
        "mean_decisions": data.get("mean_decisions"),
        "mean_valid_actions": data.get("mean_valid_actions"),
        "min_episode_valid_actions": data.get("min_episode_valid_actions"),
        "mean_steps": data["mean_steps"],
        "recovery": data.get("recovery"),
    }


def _pct(x: float | None) -> str:
    return "—" if x is None else f"{100 * x:.0f}%"


def _plot(rows: list[dict[str, Any]], path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    main = [r for r in rows if r["seed_stream"] == 0 and r["recovery"] is None]
    tasks = list(dict.fromkeys(r["task"] for r in main))
    names = list(dict.fromkeys(r["policy"] for r in main))
    fig, ax = plt.subplots(figsize=(2.4 + 1.6 * len(tasks), 3.8))
    width = 0.8 / len(names)
    for k, name in enumerate(names):
        xs, ys, lo, hi = [], [], [], []
        for i, t in enumerate(tasks):
            r = next((r for r in main if r["task"] == t and r["policy"] == name), None)
            if r is None:
                continue
            xs.append(i + (k - (len(names) - 1) / 2) * width)
            ys.append(100 * r["full_success"])
            lo.append(100 * (r["full_success"] - r["ci95"][0]))
            hi.append(100 * (r["ci95"][1] - r["full_success"]))
        ax.bar(xs, ys, width, yerr=[lo, hi], capsize=2, label=name)
    ax.set_xticks(range(len(tasks)), [f"{t}" for t in tasks], fontsize=8)
    ax.set_ylabel("full-task success (%)")
    ax.set_ylim(0, 105)
    ax.legend(fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.1), ncol=len(names), frameon=False)
    ax.set_title("same held-out episodes (stream 0), 95% intervals", fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def _with_earlier_rows(rows: list[dict[str, Any]], tasks: list[str], episodes: int) -> list[dict[str, Any]]:
    """``rows`` plus the rows of the tasks not run now, from the results file (of the same
    episode count), in the default task order: a run over some tasks updates only theirs."""
    path = RESULTS / "goal_tasks.json"
    earlier = json.loads(path.read_text()) if path.exists() else {}
    same = earlier.get("episodes") == episodes
    kept = [r for r in earlier.get("rows", []) if same and r["task"] not in tasks]
    order = [*GOAL_TASKS, *ORDERED_TASKS]
    rank = {t: order.index(t) if t in order else len(order) for t in {r["task"] for r in rows + kept}}
    return sorted(kept + rows, key=lambda r: rank[r["task"]])  # stable: each task's rows keep their order


def main() -> None:
    """Evaluates (or reads) every policy per task and writes the comparison."""
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--tasks", nargs="+", default=[*GOAL_TASKS, *ORDERED_TASKS])
    ap.add_argument("--episodes", type=int, default=100)
    ap.add_argument("--fresh-seed", type=int, default=1, help="the fresh held-out stream of the trained HL")
    ap.add_argument("--disturb", type=float, default=0.2, help="share of episodes disturbed (0: none)")
    ap.add_argument("--policy", action="append", default=[], help="TASK=RUN: another high level")
    ap.add_argument("--cache", type=Path, default=ROOT / "runs" / "eval" / "goal_tasks")
    ap.add_argument("--workers", type=int, default=1, help="parallel workers (Ray when > 1)")
    args = ap.parse_args()
    chosen = dict(p.split("=", 1) for p in args.policy)
    rows: list[dict[str, Any]] = []
    for task in args.tasks:
        cache = args.cache / task
        hl = chosen.get(task, str(ROOT / "tasks" / "policies" / f"{task}-maskable-ppo"))
        plan: list[tuple[str, str, int, float | None]] = [
            ("file order", "first-valid", 0, None),
            ("random valid", "random-valid", 0, None),
        ]
        if Path(hl).exists():
            plan += [("MaskablePPO", hl, 0, None), ("MaskablePPO", hl, args.fresh_seed, None)]
        if task in ORDERED_TASKS:
            plan.append(("chain executor", "skills", 0, None))
        if args.disturb > 0:
            plan.append(("file order", "first-valid", 0, args.disturb))
            if Path(hl).exists():
                plan.append(("MaskablePPO", hl, 0, args.disturb))
        for name, policy, seed, disturb in plan:
            key = name.replace(" ", "_").lower() + f"_s{seed}" + (f"_d{disturb:g}" if disturb else "")
            data = cached_evaluation(
                task,
                policy,
                args.episodes,
                cache / f"{key}.json",
                workers=args.workers,
                seed=seed,
                disturb=disturb,
            )
            row = _row(task, name, seed, data)
            row["source"] = policy if policy in ("first-valid", "random-valid", "skills") else hl
            rows.append(row)
    table_rows, recovery_rows = [], []
    rows = _with_earlier_rows(rows, args.tasks, args.episodes)
    for r in rows:
        lo, hi = r["ci95"]
        if r["recovery"] is None:
            table_rows.append(
                [
                    f"`{r['task']}`",
                    r["policy"],
                    r["seed_stream"],
                    f"{_pct(r['full_success'])} ({_pct(lo)}–{_pct(hi)})",
                    f"{r['mean_subtasks']:.1f} / {r['subtasks']}",
                    "—" if r["mean_decisions"] is None else f"{r['mean_decisions']:.1f}",
                    "—"
                    if r["mean_valid_actions"] is None
                    else f"{r['mean_valid_actions']:.2f} (≥ {r['min_episode_valid_actions']:.2f})",
                ]
            )
            continue
        rec = r["recovery"]
        recovery_rows.append(
            [
                f"`{r['task']}`",
                r["policy"],
                f"{rec['disturbed']} / {r['episodes']}",
                _pct(rec["success_disturbed"]),
                _pct(rec["success_undisturbed"]),
                f"{rec['redone_and_succeeded']}",
            ]
        )
    text = "## High levels that decide, against the baselines (same held-out episodes)\n\n" + md_table(
        [
            "task",
            "policy",
            "seed stream",
            "full success (95% CI)",
            "mean subtasks done",
            "decisions / episode",
            "valid actions / decision (lowest episode)",
        ],
        table_rows,
    )
    text += (
        f"\n{args.episodes} episodes per row, the shipped skills as actors. Seed stream 0 is the "
        f"held-out stream every policy ran; stream {args.fresh_seed} is a fresh one for the trained "
        "high level. *file order*: the first subtask the mask allows; *random valid*: uniform among "
        "them. A lowest episode mean of 1.00 would say that in some episode the mask alone chose.\n"
    )
    if recovery_rows:
        text += "\n### Recovery: a disturbance at a random decision\n\n" + md_table(
            [
                "task",
                "policy",
                "disturbed episodes",
                "success, disturbed",
                "success, not disturbed",
                "redid an undone subtask and succeeded",
            ],
            recovery_rows,
        )
        text += (
            f"\nIn {args.disturb:.0%} of the episodes (drawn from the seed, the same for every "
            "policy), once, after a decision drawn from 1 … subtasks − 1 (or the first later one "
            "with something to disturb): a part a persistent subtask placed is knocked off to a free "
            "spot, or the object in the hand is pulled out and stood on the table.\n"
        )
    RESULTS.mkdir(parents=True, exist_ok=True)
    _plot(rows, RESULTS / "goal_tasks.png")
    text += "\n![success per task and policy](goal_tasks.png)\n"
    write_results("goal_tasks", {"episodes": args.episodes, "rows": rows}, text)


if __name__ == "__main__":
    main()
