"""The shipped high levels (``tasks/policies/``) against the learned-skill chain executor.

Run: ``.venv/bin/python -m benchmarks.shipped_high_levels [--episodes 100] [--tasks kitchen ...]``.
For each task, the chain executor with the shipped skills (``evaluate --policy skills``) and the
shipped MaskablePPO high level (``evaluate --policy tasks/policies/<task>-maskable-ppo``) run the
same held-out episodes (seed stream 0). Each evaluation is the JSON that ``skillchain evaluate
--json`` writes, kept in ``--cache`` (``runs/eval/<task>_{chain,hl}.json``) and computed here
when missing. Writes ``benchmarks/results/shipped_high_levels.{json,md}``.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import Any

from benchmarks.common import cached_evaluation, md_table, write_results
from skillchain.metrics import wilson_interval

ROOT = Path(__file__).resolve().parents[1]


def _training(run: str) -> dict[str, Any] | None:
    """The shipped run's training budget, as ``benchmarks.high_level`` recorded it."""
    path = ROOT / "benchmarks" / "results" / "high_level.json"
    rows = json.loads(path.read_text())["results"] if path.exists() else []
    for r in rows:
        if r["run"] == run:
            return {k: r[k] for k in ("steps", "low_level_steps", "wall_time_s")}
    return None


def _training_text(t: dict[str, Any] | None) -> str:
    if t is None:
        return "—"
    return f"{t['wall_time_s'] / 60:.0f} min, {t['steps']:,} decisions ({t['low_level_steps']:,} ctrl steps)"


def main() -> None:
    """Evaluates (or reads) both policies per task and writes the comparison."""
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--tasks", nargs="+", default=["kitchen", "table_assembly"])
    ap.add_argument("--episodes", type=int, default=100)
    ap.add_argument("--cache", type=Path, default=ROOT / "runs" / "eval")
    ap.add_argument("--workers", type=int, default=1, help="parallel workers (Ray when > 1)")
    args = ap.parse_args()
    results, rows = [], []
    for task in args.tasks:
        shipped = f"tasks/policies/{task}-maskable-ppo"
        chain = cached_evaluation(
            task, "skills", args.episodes, args.cache / f"{task}_chain.json", workers=args.workers
        )
        hl = cached_evaluation(
            task, str(ROOT / shipped), args.episodes, args.cache / f"{task}_hl.json", workers=args.workers
        )
        if chain["seeds"] != hl["seeds"]:
            raise SystemExit(f"{task}: the two evaluations ran different episodes")
        done_c = [all(e["done"].values()) for e in chain["per_episode"]]
        done_h = [all(e["done"].values()) for e in hl["per_episode"]]
        both = sum(c and h for c, h in zip(done_c, done_h, strict=True))
        config = json.loads((ROOT / shipped / "config.json").read_text())
        trained = _training(json.loads((ROOT / shipped / "final.json").read_text())["policy"])
        ratio = hl["chain_success"] / chain["chain_success"] if chain["chain_success"] else float("nan")
        entry = {
            "task": task,
            "episodes": args.episodes,
            "chain_success": chain["chain_success"],
            "chain_ci95": wilson_interval(sum(done_c), len(done_c)),
            "high_level": shipped,
            "high_level_success": hl["chain_success"],
            "high_level_ci95": wilson_interval(sum(done_h), len(done_h)),
            "ratio": ratio,
            "both_succeeded": both,
            "only_chain": sum(done_c) - both,
            "only_high_level": sum(done_h) - both,
            "curriculum": config.get("curriculum"),
            "training": trained,
        }
        results.append(entry)
        lo_c, hi_c = entry["chain_ci95"]
        lo_h, hi_h = entry["high_level_ci95"]
        rows.append(
            [
                f"`{task}`",
                f"{entry['chain_success']:.0%} ({lo_c:.0%}–{hi_c:.0%})",
                f"{entry['high_level_success']:.0%} ({lo_h:.0%}–{hi_h:.0%})",
                f"**{ratio:.0%}**",
                f"{both} / {entry['only_chain']} / {entry['only_high_level']}",
                _training_text(trained)
                + (f"; `{Path(cur).stem}`" if (cur := config.get("curriculum")) else ""),
            ]
        )
    table = "## Shipped high levels vs the learned-skill chain (same held-out episodes)\n\n" + md_table(
        [
            "task",
            "chain executor (95% CI)",
            "shipped MaskablePPO (95% CI)",
            "high level / chain",
            "both / only chain / only high level",
            "training",
        ],
        rows,
    )
    table += (
        f"\n{args.episodes} held-out episodes per policy (seed stream 0), the same for both; the "
        "high levels are `tasks/policies/<task>-maskable-ppo` (target: ≥ 95% of the chain's success).\n"
    )
    write_results("shipped_high_levels", {"episodes": args.episodes, "results": results}, table)


if __name__ == "__main__":
    main()
