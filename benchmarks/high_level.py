"""Trained high levels (``train-task``) against the learned-skill chain executor and flat SAC.

Run: ``.venv/bin/python -m benchmarks.high_level RUN [RUN ...]`` with ``train-task`` run folders.
Each run's ``final.json`` (held-out episodes, seed 0) is compared with the chain executor
running the same actors on the same held-out seeds (computed here, cached per task in
``benchmarks/results/high_level_chain_<task>.json``). Writes ``benchmarks/results/high_level.{json,md}``.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import Any

from benchmarks.common import RESULTS, md_table, plot_task_curves, write_results
from skillchain import checkpoints
from skillchain.metrics import wilson_interval
from skillchain.tasks.algorithms import TaskRunConfig


def _chain(task: Path, actors: str, episodes: int) -> dict[str, Any]:
    """The first-available chain executor's full-task success on the held-out seeds."""
    from skillchain.graph.spec import load_task_spec
    from skillchain.seeding import Stream, seeds
    from skillchain.tasks.evaluate import evaluate_task

    cache = RESULTS / f"high_level_chain_{task.stem}_{actors}.json"
    if cache.exists():
        data: dict[str, Any] = json.loads(cache.read_text())
        if data["episodes"] == episodes:
            return data
    spec = load_task_spec(task)
    res = evaluate_task(spec, actors, seeds(Stream.HELD_OUT, 0, episodes), progress=True)  # type: ignore[arg-type]
    data = {"episodes": res.episodes, "full_success": res.chain_success, "mean_completed": res.mean_completed}
    cache.parent.mkdir(parents=True, exist_ok=True)
    cache.write_text(json.dumps(data) + "\n")
    return data


def _init(config: TaskRunConfig) -> dict[str, Any] | None:
    """The run a ``--init-from`` run started from: its actors, decisions and wall time."""
    if config.init_from is None:
        return None
    from skillchain.paths import repo_path

    source = repo_path(config.init_from)
    source = source.parent if source.suffix == ".zip" else source
    pre = TaskRunConfig.read(source)
    state = checkpoints.candidates(source / "checkpoints")[0].state
    return {
        "run": str(source),
        "actors": pre.actors,
        "steps": state["step"],
        "wall_time_s": state["wall_time_s"],
    }


def main() -> None:
    """Summarises the given runs."""
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("runs", type=Path, nargs="+", help="finished train-task runs (final.json)")
    ap.add_argument("--curves", type=Path, nargs="*", default=[], help="more runs to plot (unfinished too)")
    ap.add_argument(
        "--keep",
        action="store_true",
        help="add to the rows of high_level.json (whose run folders may be gone) instead of replacing "
        "them; the plot is left as it is",
    )
    args = ap.parse_args()
    series: list[tuple[str, list[dict[str, Any]], str | None]] = []
    for run in [*args.runs, *args.curves]:
        config = TaskRunConfig.read(run)
        rows = [json.loads(ln) for ln in (run / "eval.jsonl").read_text().splitlines() if ln]
        cur = f" + {Path(config.curriculum).stem}" if config.curriculum else ""
        series.append((f"{Path(config.task).stem} {config.algo}{cur}", rows, None))
    if not args.keep:
        plot_task_curves(series, "trained high levels", RESULTS / "high_level.png")
    results = []
    if args.keep and (RESULTS / "high_level.json").exists():
        given = {str(r) for r in args.runs}
        results = [
            r
            for r in json.loads((RESULTS / "high_level.json").read_text())["results"]
            if r["run"] not in given
        ]
    for run in args.runs:
        config = TaskRunConfig.read(run)
        final = json.loads((run / "final.json").read_text())
        state = checkpoints.candidates(run / "checkpoints")[0].state
        n = final["episodes"]
        ok = round(final["chain_success"] * n)
        entry = {
            "run": str(run),
            "task": Path(config.task).stem,
            "algo": config.algo,
            "seed": config.seed,
            "actors": config.actors if config.algo != "flat-sac" else "—",
            "curriculum": Path(config.curriculum).stem if config.curriculum else None,
            "steps": state["step"],
            "low_level_steps": state["low_level_steps"],
            "wall_time_s": state["wall_time_s"],
            "episodes": n,
            "full_success": final["chain_success"],
            "ci95": wilson_interval(ok, n),
            "mean_completed": final["mean_completed"],
            "init": _init(config),
        }
        if config.algo != "flat-sac":
            chain = _chain(Path(config.task), config.actors, n)
            entry["chain_full_success"] = chain["full_success"]
        results.append(entry)
        print(entry, flush=True)
    rows = []
    for r in results:
        chain = r.get("chain_full_success")
        ratio = f"{r['full_success'] / chain:.0%}" if chain else "—"
        rows.append(
            [
                f"`{r['task']}`",
                r["algo"] + (f" + {r['curriculum']}" if r["curriculum"] else ""),
                r["seed"],
                r["actors"],
                f"{r['steps']:,}"
                + (
                    f" (after {i['steps']:,} with {i['actors']} actors, {i['wall_time_s'] / 60:.0f} min)"
                    if (i := r.get("init"))
                    else ""
                ),
                f"{r['low_level_steps']:,}",
                f"{r['wall_time_s'] / 60:.0f} min",
                f"{r['full_success']:.0%} ({r['ci95'][0]:.0%}–{r['ci95'][1]:.0%})",
                f"{r['mean_completed']:.1f}",
                f"{chain:.0%}" if chain is not None else "—",
                ratio,
            ]
        )
    table = "## Trained high levels vs the chain executor\n\n" + md_table(
        [
            "task",
            "algorithm",
            "seed",
            "skills run by",
            "steps (decisions / control)",
            "low-level steps",
            "wall time",
            "held-out full success (95% CI)",
            "mean subtasks done",
            "chain executor, same seeds",
            "high level / chain",
        ],
        rows,
    )
    table += (
        "\nHeld-out seed stream, seed 0, each run's own final evaluation; the chain executor runs the "
        "first available subtask on the same seeds. A run started `--init-from` a run with oracle "
        "actors lists that run's decisions and wall time beside its own. The goal-only tasks, "
        "whose file order means nothing, are compared with the mask's baselines in "
        "[goal_tasks.md](goal_tasks.md); the shipped high levels on 100 episodes: "
        "[shipped_high_levels.md](shipped_high_levels.md). "
        "Validation curves: [high_level.png](high_level.png).\n"
    )
    write_results("high_level", {"results": results}, table)


if __name__ == "__main__":
    main()
