"""Learning curves of all shipped skills in one plot, from their training runs' ``eval.jsonl``.

Run: ``.venv/bin/python -m benchmarks.skill_curves [RUN_DIR ...]`` (default: the run folder named
in each library card). Writes ``benchmarks/results/skill_curves.{json,md,png}``.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import Any

from benchmarks.common import RESULTS, md_table, write_results
from skillchain.skills.library import LIBRARY, list_cards


def _load(run: Path) -> dict[str, Any]:
    card = json.loads((run / "card.json").read_text())
    shipped = LIBRARY / card["skill"] / "card.json"
    if shipped.exists():  # the library card also holds results recorded after shipping
        card = json.loads(shipped.read_text())
    curve = [json.loads(ln) for ln in (run / "eval.jsonl").read_text().splitlines() if ln]
    return {"skill": card["skill"], "run": str(run), "curve": curve, "card": card}


def main() -> None:
    """Collects the curves and writes the plot, the data and a table."""
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("runs", type=Path, nargs="*")
    args = ap.parse_args()
    runs = args.runs or [Path(c.run_dir) for c in list_cards() if c.run_dir]
    data = [_load(r) for r in runs]

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6.4, 3.8), dpi=120)
    rows = []
    for d in data:
        xs = [p["step"] for p in d["curve"]]
        ax.plot(xs, [p["success_rate"] for p in d["curve"]], marker="o", ms=3, label=d["skill"])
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
    ax.set_xlabel("env steps")
    ax.set_ylabel("validation success (20 episodes)")
    ax.set_ylim(-0.02, 1.02)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    ax.set_title("skill library: SAC learning curves (step 0 = after the demo warm-start)")
    fig.tight_layout()
    RESULTS.mkdir(parents=True, exist_ok=True)
    fig.savefig(RESULTS / "skill_curves.png")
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
