"""Carries across standing parts: shipped furniture tasks mirrored as a user would write them.

Run: ``.venv/bin/python -m benchmarks.carry_crossing [--episodes 100] [--seed 0]
[--variants chair_mirrored ...] [--policies oracle skills] [--workers 2]``. Writes
``benchmarks/results/carry_crossing.{json,md}``.

Each variant is a shipped task with every free part's placement mirrored across the table's
x axis (y → −y), its subtasks (and so its socket order) kept: the shipped files fill the far
sockets first, so in the mirror every leg after the first two is carried across the legs
already standing in the near sockets. Each runs twice on the same held-out episodes: as
written (``carry``'s ``rise_over_parts`` on, its default: a carry whose way passes a part
standing higher than its drawn carrying height goes at ``clearance_high``), and with
``rise_over_parts: false`` on every carry (the drawn clearance always, as before the rule).
The variant files are written to ``runs/carry_crossing/`` (rerun one with ``skillchain
evaluate``). Rows of the results file that this run does not measure (other variants or
policies) are kept as they were, each dated.
"""

from __future__ import annotations

import argparse
import copy
import datetime as dt
import json
import time
from pathlib import Path
from typing import Any

import yaml

from benchmarks.common import RESULTS, md_table, write_results
from skillchain.yamlio import read_yaml

ROOT = Path(__file__).resolve().parents[1]
VARIANTS = {
    "chair_mirrored": "tasks/chair_assembly.yaml",
    "table_mirrored": "tasks/table_assembly.yaml",
    "shelf_mirrored": "tasks/shelf_assembly.yaml",
}
"""Variant name → the shipped task it mirrors."""


def mirrored(task: dict[str, Any]) -> dict[str, Any]:
    """The task with every object's placement y range mirrored (``[a, b]`` → ``[-b, -a]``);
    parts placed ``inside`` another follow it (the three tasks have no per-variant placements)."""
    out = copy.deepcopy(task)
    for obj in out["scene"]["objects"]:
        place = obj.get("placement", {})
        if "y" in place:
            lo, hi = place["y"]
            place["y"] = [-hi, -lo]
    out["name"] = f"{task['name']}_mirrored"
    return out


def without_rule(task: dict[str, Any]) -> dict[str, Any]:
    """The task with ``rise_over_parts: false`` on every carry subtask."""
    out = copy.deepcopy(task)
    for sub in out["subtasks"]:
        if sub["skill"] == "carry":
            sub["params"] = {**sub.get("params", {}), "rise_over_parts": False}
    return out


def write_variant(name: str, rule: bool, folder: Path) -> Path:
    """Writes the variant's task file (with or without the rule) and returns its path."""
    task = mirrored(read_yaml(ROOT / VARIANTS[name])[0])  # YAML 1.2: `on:` stays a key
    if not rule:
        task = without_rule(task)
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / f"{name}{'' if rule else '-no_rise'}.yaml"
    path.write_text(
        "# yaml-language-server: $schema=../../tasks/schema.json\n" + yaml.safe_dump(task, sort_keys=False)
    )
    return path


def evaluate(path: Path, policy: str, episodes: int, seed: int, workers: int) -> dict[str, Any]:
    """Full success with its interval, mean subtasks, and the subtask that stopped each failure."""
    from skillchain.metrics import wilson_interval
    from skillchain.parallel import Parallel
    from skillchain.seeding import Stream, seeds
    from skillchain.tasks.evaluate import evaluate_named

    start = time.perf_counter()
    res = evaluate_named(
        path, policy, seeds(Stream.HELD_OUT, seed, episodes), progress=True, parallel=Parallel(workers)
    )
    full = sum(all(e["done"].values()) for e in res.per_episode)
    stopped: dict[str, int] = {}
    for e in res.per_episode:
        first = next((sid for sid, done in e["done"].items() if not done), None)
        if first is not None:
            stopped[first] = stopped.get(first, 0) + 1
    lo, hi = wilson_interval(full, res.episodes)
    return {
        "episodes": res.episodes,
        "successes": full,
        "full_success": full / res.episodes,
        "ci95": [lo, hi],
        "mean_completed": res.mean_completed,
        "first_not_done": stopped,
        "wall_time_s": round(time.perf_counter() - start, 1),
    }


def main() -> None:
    """Writes the variants, evaluates them with and without the rule, writes the table."""
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--variants", nargs="+", default=list(VARIANTS), choices=list(VARIANTS))
    ap.add_argument("--policies", nargs="+", default=["oracle", "skills"], choices=["oracle", "skills"])
    ap.add_argument("--episodes", type=int, default=100)
    ap.add_argument("--seed", type=int, default=0, help="held-out seed stream")
    ap.add_argument("--workers", type=int, default=1, help="parallel workers (Ray when > 1)")
    ap.add_argument("--root", type=Path, default=ROOT / "runs" / "carry_crossing")
    args = ap.parse_args()
    rows: list[dict[str, Any]] = []
    for name in args.variants:
        for policy in args.policies:
            for rule in (False, True):
                path = write_variant(name, rule, args.root)
                r = evaluate(path, policy, args.episodes, args.seed, args.workers)
                now = dt.datetime.now(dt.UTC).strftime("%Y-%m-%d %H:%M")
                rows.append(
                    {"variant": name, "of": VARIANTS[name], "policy": policy, "rise_over_parts": rule, **r}
                    | {"seed": args.seed, "measured": now}
                )
                print(name, policy, rule, f"{r['full_success']:.0%}")
    rows = _with_kept_rows(rows, RESULTS / "carry_crossing.json")
    table = "## Carries across standing parts: shipped furniture mirrored\n\n" + md_table(
        [
            "variant (of)",
            "policy",
            "`rise_over_parts`",
            "full success (95% CI)",
            "mean subtasks",
            "failures stopped at",
            "episodes",
            "measured",
        ],
        [
            [
                f"{r['variant']} (`{r['of']}`)",
                r["policy"],
                "on" if r["rise_over_parts"] else "off",
                f"{r['full_success']:.0%} ({r['ci95'][0]:.0%}–{r['ci95'][1]:.0%})",
                f"{r['mean_completed']:.2f}",
                ", ".join(f"{k} {v}" for k, v in sorted(r["first_not_done"].items(), key=lambda kv: -kv[1]))
                or "—",
                r["episodes"],
                r["measured"],
            ]
            for r in rows
        ],
    )
    table += (
        f"\nEvery free part's placement mirrored (y → −y), the file's subtasks and socket order kept, "
        "so later carries pass the parts standing in the near sockets; held-out episodes (stream "
        f"HELD_OUT, seed {', '.join(str(s) for s in sorted({r['seed'] for r in rows}))}), the same "
        "for both settings. "
        "*off*: `rise_over_parts: false` on every carry (the drawn clearance always); *on*: the default. "
        "Variant files: `runs/carry_crossing/`.\n"
    )
    write_results(
        "carry_crossing",
        {"rows": rows},
        table,
    )
    print(table)


def _with_kept_rows(rows: list[dict[str, Any]], path: Path) -> list[dict[str, Any]]:
    """``rows`` and the rows of the results file at ``path`` that they do not re-measure
    (another variant or policy), in variant, policy, rule order."""
    if not path.exists():
        return rows
    before = json.loads(path.read_text())
    ran = {(r["variant"], r["policy"], r["rise_over_parts"]) for r in rows}
    kept = [r for r in before["rows"] if (r["variant"], r["policy"], r["rise_over_parts"]) not in ran]
    for r in kept:
        r.setdefault("measured", before["date"][:16].replace("T", " "))
        if "seed" not in r:  # written when the seed was the file's, not the row's
            r["seed"] = before["seed"]
    order = list(VARIANTS)
    return sorted(rows + kept, key=lambda r: (order.index(r["variant"]), r["policy"], r["rise_over_parts"]))


if __name__ == "__main__":
    main()
