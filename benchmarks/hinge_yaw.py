"""How far ``open_hinge`` holds when its door or faucet is turned beyond the yaw it trained on.

``open_hinge`` is trained on doors turned within ±0.30 rad and faucets within ±0.25 rad
(``skills/open_hinge.yaml``). A task's coverage check warns when a graph turns one further; this
measures what then happens. For each kind (a ``hinged_cabinet``'s door, a ``faucet``'s lever)
and each band of yaw, the skill env of ``skills/open_hinge.yaml`` with only that kind, turned
within the band (its other placement ranges and its sizes as trained), runs held-out episodes
with the oracle and with the shipped policy (off its spec: the yaw is outside its training).
The trained band is measured as well, as the reference.

Run: ``.venv/bin/python -m benchmarks.hinge_yaw [--episodes 16] [--workers 1]``. Writes
``benchmarks/results/hinge_yaw.{json,md,png}``.
"""

from __future__ import annotations

import argparse
import copy
from pathlib import Path
from typing import Any

from benchmarks.common import RESULTS, md_table, write_results
from skillchain.parallel import Parallel
from skillchain.seeding import Stream, seeds
from skillchain.skills.evaluate import evaluate_skill
from skillchain.skills.spec import SkillSpec
from skillchain.specio import read_yaml

SPEC = Path("skills/open_hinge.yaml")
BANDS = ((-1.6, -1.0), (-1.0, -0.6), (-0.6, -0.3), (-0.3, 0.3), (0.3, 0.6), (0.6, 1.0), (1.0, 1.6))
"""Bands of yaw (rad) the object is drawn within; (-0.3, 0.3) is (about) the trained one."""
KINDS = ("hinged_cabinet", "faucet")
ACTORS = ("oracle", "library")


def turned_spec(base: dict[str, Any], kind: str, yaw: tuple[float, float]) -> SkillSpec:
    """The skill spec ``base`` (a parsed ``open_hinge.yaml``) with only the variant of ``kind``,
    turned within ``yaw``: that variant's sizes and placement ranges, the yaw replaced.

    Raises:
        KeyError: ``base`` has no variant of ``kind``.
    """
    data = copy.deepcopy(base)
    obj = data["scene"]["objects"][0]
    variant = next((v for v in obj["variants"] if v["type"] == kind), None)
    if variant is None:
        raise KeyError(f"{SPEC} has no variant of type {kind!r}")
    placement = dict(variant.pop("placement", obj["placement"]))
    placement["yaw"] = list(yaw)
    obj.update(type=kind, placement=placement, variants=[variant])
    return SkillSpec.model_validate(data)


def measure(
    kind: str, yaw: tuple[float, float], actor: str, episodes: int, parallel: Parallel
) -> dict[str, Any]:
    """One cell: ``actor``'s held-out success on ``kind`` turned within ``yaw``."""
    base, _ = read_yaml(SPEC)
    spec = turned_spec(base, kind, yaw)
    result = evaluate_skill(
        spec,
        actor,
        seeds(Stream.HELD_OUT, 0, episodes),
        seed=0,
        off_spec=actor == "library",
        parallel=parallel,
        progress=False,
    )
    return {
        "kind": kind,
        "yaw": list(yaw),
        "actor": actor,
        "episodes": result.episodes,
        "successes": result.successes,
        "success_rate": result.success_rate,
        "ci95": list(result.ci95),
        "sim_unstable": result.sim_unstable,
    }


def table(cells: list[dict[str, Any]]) -> str:
    """The markdown: one row per (kind, actor), one column per band."""
    header = ["object", "run by", *(f"{a:+.1f}…{b:+.1f}" for a, b in BANDS)]
    rows = []
    for kind in KINDS:
        for actor in ACTORS:
            row: list[Any] = [f"`{kind}`", "oracle" if actor == "oracle" else "shipped policy"]
            for band in BANDS:
                c = next(
                    c for c in cells if c["kind"] == kind and c["actor"] == actor and tuple(c["yaw"]) == band
                )
                rate = f"{c['success_rate']:.0%}"
                row.append(f"**{rate}**" if band == (-0.3, 0.3) else rate)
            rows.append(row)
    n = cells[0]["episodes"]
    return (
        "## open_hinge with its object turned (yaw, rad)\n\n"
        + md_table(header, rows)
        + f"\n\n{n} held-out episodes per cell (stream 0), the skill env of `{SPEC}` with one kind "
        "of object turned within the band. Trained: doors within ±0.30 rad, faucets ±0.25 (bold: "
        "that band). Outside it the oracle fails too; in the episodes traced, the turned object put "
        "its pin where the arm does not reach down to it with the hand pointing down (the hand stops "
        "2-4 cm short), or the swinging door ran its pin out of the hand's push. "
        "Plot: [hinge_yaw.png](hinge_yaw.png).\n"
    )


def plot(cells: list[dict[str, Any]], path: Path) -> None:
    """Success against yaw, one panel per kind, a line per actor with its 95% interval."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, len(KINDS), figsize=(10, 3.6), sharey=True, layout="constrained")
    for ax, kind in zip(axes, KINDS, strict=True):
        ax.axvspan(-0.3, 0.3, color="grey", alpha=0.15, label="trained")
        for actor in ACTORS:
            mine = [c for c in cells if c["kind"] == kind and c["actor"] == actor]
            x = [sum(c["yaw"]) / 2 for c in mine]
            y = [c["success_rate"] for c in mine]
            lo = [c["success_rate"] - c["ci95"][0] for c in mine]
            hi = [c["ci95"][1] - c["success_rate"] for c in mine]
            ax.errorbar(
                x, y, yerr=[lo, hi], marker="o", capsize=3, label=actor if actor == "oracle" else "shipped"
            )
        ax.set_title(f"open_hinge on a turned {kind}", fontsize=10)
        ax.set_xlabel("yaw (rad, band centre)")
        ax.set_ylim(-0.05, 1.05)
        ax.legend(fontsize=8)
    axes[0].set_ylabel("success")
    fig.savefig(path, dpi=100)
    plt.close(fig)


def main() -> None:
    """Runs every (kind, band, actor) cell and writes the table and plot."""
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--episodes", type=int, default=16)
    ap.add_argument("--workers", type=int, default=1, help="parallel workers (Ray when > 1)")
    args = ap.parse_args()
    parallel = Parallel(args.workers)
    cells = []
    for kind in KINDS:
        for band in BANDS:
            for actor in ACTORS:
                cells.append(measure(kind, band, actor, args.episodes, parallel))
                c = cells[-1]
                print(kind, band, actor, f"{c['success_rate']:.0%}", flush=True)
    plot(cells, RESULTS / "hinge_yaw.png")
    payload = {
        "spec": str(SPEC),
        "seed": 0,
        "seed_stream": "HELD_OUT",
        "episodes": args.episodes,
        "cells": cells,
    }
    write_results("hinge_yaw", payload, table(cells))


if __name__ == "__main__":
    main()
