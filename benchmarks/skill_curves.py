"""Learning curves of all shipped skills in one plot, from their training runs' ``eval.jsonl``.

Run: ``.venv/bin/python -m benchmarks.skill_curves [RUN_DIR ...]`` (default: the run folder named
in each library card), or ``--train [--seeds 0 1] [--workers 2]``: train every library skill
from its spec again, as a ``skillchain sweep`` (``runs/bench/skill_curves/skill=<name>-s<seed>``,
resumable, ``--workers`` runs at a time on Ray), and plot those runs. Writes
``benchmarks/results/skill_curves.{json,md,png}``.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import Any

from benchmarks.common import RESULTS, md_table, plot_success_curves, sweep, write_results
from skillchain.skills.library import LIBRARY, list_cards

EARLIER = RESULTS / "skill_curves.json"
ROOT = Path(__file__).resolve().parents[1]


def _load(run: Path, shipped_card: bool = True) -> dict[str, Any]:
    card = json.loads((run / "card.json").read_text())
    shipped = LIBRARY / card["skill"] / "card.json"
    if shipped_card and shipped.exists():  # the library card also holds results recorded after shipping
        card = json.loads(shipped.read_text())
    curve = [json.loads(ln) for ln in (run / "eval.jsonl").read_text().splitlines() if ln]
    return {"skill": card["skill"], "run": str(run), "curve": curve, "card": card}


def _current(skill: str, run_dir: str | None, kept: dict[str, dict[str, Any]]) -> dict[str, Any]:
    """A library skill's curve: from its run folder, or (runs are not kept across machines) the
    curve recorded earlier (``kept``), with the library card's current results."""
    if run_dir and (Path(run_dir) / "eval.jsonl").exists():
        return _load(Path(run_dir))
    if skill not in kept:
        raise SystemExit(f"{skill}: no run folder ({run_dir}) and no earlier curve in {EARLIER}")
    card = json.loads((LIBRARY / skill / "card.json").read_text())
    return {**kept[skill], "card": card}


def main() -> None:
    """Collects the curves and writes the plot, the data and a table."""
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("runs", type=Path, nargs="*")
    ap.add_argument("--train", action="store_true", help="train every library skill again (a sweep)")
    ap.add_argument("--seeds", type=int, nargs="+", default=[0], help="with --train")
    ap.add_argument("--workers", type=int, default=1, help="with --train: runs at a time (Ray)")
    ap.add_argument("--address", help="with --train: a Ray cluster to run them on")
    ap.add_argument(
        "--out", type=Path, default=Path(__file__).resolve().parents[1] / "runs" / "bench" / "skill_curves"
    )
    args = ap.parse_args()
    if args.train:
        skills = [card.skill for card in list_cards()]
        runs = sweep(
            args.out.name,
            "train-skill",
            {},
            {"skill": skills},
            args.seeds,
            root=args.out.parent,
            workers=args.workers,
            address=args.address,
        )
        data = [_load(r.folder, shipped_card=False) for r in runs]
        if len(args.seeds) > 1:
            for d, r in zip(data, runs, strict=True):
                d["skill"] = f"{d['skill']} s{r.seed}"
    elif args.runs:
        data = [_load(r) for r in args.runs]
    else:
        kept = {r["skill"]: r for r in json.loads(EARLIER.read_text())["runs"]} if EARLIER.exists() else {}
        data = [_current(card.skill, card.run_dir, kept) for card in list_cards()]

    rows = []
    for d in data:
        c = d["card"]
        h, cs = c["held_out"], c.get("chain_start")
        rows.append(
            [
                d["skill"],
                c["algorithm"],
                c["demo_transitions"],
                c["env_steps"],
                f"{c['wall_time_s'] / 60:.1f}",
                f"{h['success_rate']:.1%}",
                h["episodes"],
                f"{cs['success_rate']:.1%}" if cs else "—",
            ]
        )
    plot_success_curves(
        [(d["skill"], d["curve"]) for d in data],
        "skill library: SAC learning curves (step 0 = after the demo warm-start)",
        RESULTS / "skill_curves.png",
    )
    table = "## Skill learning curves\n\n" + md_table(
        [
            "skill",
            "algorithm",
            "demo transitions",
            "env steps",
            "wall min",
            "held-out success",
            "held-out episodes",
            "chain-start success",
        ],
        rows,
    )
    table += "\n![curves](skill_curves.png)\n"
    write_results("skill_curves", {"runs": data}, table)


if __name__ == "__main__":
    main()
