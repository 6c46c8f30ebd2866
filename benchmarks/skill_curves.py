"""Learning curves of all shipped skills in one plot, from their training runs' ``eval.jsonl``.

Run: ``.venv/bin/python -m benchmarks.skill_curves [RUN_DIR ...]`` (default: the run folder named
in each library card). Writes ``benchmarks/results/skill_curves.{json,md,png}``.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import Any

from benchmarks.common import RESULTS, md_table, plot_success_curves, write_results
from skillchain.skills.library import LIBRARY, list_cards

EARLIER = RESULTS / "skill_curves.json"


def _load(run: Path) -> dict[str, Any]:
    card = json.loads((run / "card.json").read_text())
    shipped = LIBRARY / card["skill"] / "card.json"
    if shipped.exists():  # the library card also holds results recorded after shipping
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
    args = ap.parse_args()
    if args.runs:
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
