"""Parallel evaluation on Ray: episodes/min at 1 and 2 workers, Ray's overhead, and a labelled
projection to more cores.

Measured in one run, on an otherwise idle machine:

- ``evaluate`` of a 20-subtask task (table_assembly) and a 7-subtask task (kitchen) with the
  shipped skills, and ``eval-skill`` of a skill from its chain start, each at 1 and 2 workers on
  the same held-out seeds (and checked to give the same result);
- the steady state (episodes/min once every worker has finished its first episode: start-up,
  scene building and policy loading excluded) and the wall time of the whole evaluation
  (start-up included). With 2 workers on this machine one is the calling process (it starts at
  once) and one is Ray's (up after Ray's start-up and its own build);
- Ray's start-up time and time per task at zero work.

The projection to 16 and 64 cores uses the measured per-episode cost and overhead:
``wall(N) = startup + build + ceil(E / N) · t_episode``; it is a model, not a measurement.

Run: ``.venv/bin/python -m benchmarks.scaling [--episodes 100]``. Writes
``benchmarks/results/scaling.{json,md,png}``.
"""

from __future__ import annotations

import argparse
import dataclasses
import functools
import json
import math
import time
from pathlib import Path
from typing import Any

from benchmarks.common import RESULTS, md_table, write_results
from skillchain.graph.spec import load_task_spec
from skillchain.parallel import Parallel, map_seeds, overhead
from skillchain.seeding import Stream, seeds
from skillchain.skills.evaluate import SkillWorker
from skillchain.skills.spec import load_skill_spec
from skillchain.tasks.evaluate import ChainWorker

PROJECTED = (16, 64)


def _factory(kind: str, name: str) -> Any:
    if kind == "evaluate":
        return functools.partial(ChainWorker.build, load_task_spec(Path(f"tasks/{name}.yaml")), "skills")
    return functools.partial(SkillWorker.build, load_skill_spec(Path(f"skills/{name}.yaml")), "library", True)


def measure(kind: str, name: str, episodes: int, workers: int) -> dict[str, Any]:
    """One evaluation's wall time, steady-state rate and results."""
    stamps: list[float] = []
    arrival_order: list[int] = []

    def arrived(i: int) -> None:
        arrival_order.append(i)
        stamps.append(time.perf_counter())

    start = time.perf_counter()
    mapped = map_seeds(
        _factory(kind, name),
        seeds(Stream.HELD_OUT, 0, episodes),
        Parallel(workers),
        desc=f"{name} ×{workers}",
        on_result=lambda i, _r: arrived(i),
    )
    wall = time.perf_counter() - start
    # Steady state: from the moment every worker has finished one episode (the driver's own
    # share starts seconds before Ray's workers are up). Stamps are in arrival order.
    firsts: dict[str, float] = {}
    for k, t in zip(arrival_order, stamps, strict=True):
        firsts.setdefault(mapped.ran_on[k] if mapped.ran_on else "here", t)
    warm = max(firsts.values())
    steady_n = len([t for t in stamps if t > warm])
    steady = 60 * steady_n / max(1e-9, stamps[-1] - warm)
    results = [dataclasses.asdict(r) if dataclasses.is_dataclass(r) else r for r in mapped.results]  # type: ignore[arg-type]
    return {
        "kind": kind,
        "name": name,
        "workers": workers,
        "episodes": episodes,
        "wall_s": wall,
        "episodes_per_min_wall": 60 * episodes / wall,
        "episodes_per_min_steady": steady,
        "first_episode_s": stamps[0] - start,
        "workers_up_s": {w: t - start for w, t in firsts.items()},
        "episodes_per_worker": {w: mapped.ran_on.count(w) for w in firsts} if mapped.ran_on else {},
        "retries": len(mapped.retries),
        "_results": results,
    }


def main() -> None:
    """Runs every evaluation at 1 and 2 workers and writes the tables and plot."""
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--episodes", type=int, default=100)
    ap.add_argument("--skill", default="carry", help="the eval-skill case (from its chain start)")
    ap.add_argument("--table-only", action="store_true", help="rewrite the table from the JSON, run nothing")
    args = ap.parse_args()
    if args.table_only:
        _write(json.loads((RESULTS / "scaling.json").read_text()))
        return
    cases = [("evaluate", "table_assembly"), ("evaluate", "kitchen"), ("eval-skill", args.skill)]
    rows: list[dict[str, Any]] = []
    for kind, name in cases:
        one = measure(kind, name, args.episodes, 1)
        two = measure(kind, name, args.episodes, 2)
        same = one.pop("_results") == two.pop("_results")
        for r in (one, two):
            r["same_as_serial"] = same
        rows += [one, two]
        print(
            name, f"{two['episodes_per_min_steady'] / one['episodes_per_min_steady']:.2f}× steady", flush=True
        )
    ray = overhead(Parallel(2))
    projection = []
    for r in rows[::2]:
        t_ep = 60 / r["episodes_per_min_steady"]
        build = r["first_episode_s"] - t_ep  # scene building and policy loading before the first
        for n in PROJECTED:
            wall = ray["startup_s"] + max(0.0, build) + math.ceil(args.episodes / n) * t_ep
            projection.append({"name": r["name"], "cores": n, "projected_wall_s": wall})
    payload = {"episodes": args.episodes, "seed_stream": "HELD_OUT seed 0", "rows": rows, "ray": ray}
    payload["projection"] = projection
    _write(payload)


def _write(payload: dict[str, Any]) -> None:
    """The table, the plot and the JSON from the measurements in ``payload``."""
    rows, ray, projection, episodes = (
        payload["rows"],
        payload["ray"],
        payload["projection"],
        payload["episodes"],
    )
    body, speed = [], {}
    for one, two in zip(rows[::2], rows[1::2], strict=True):
        s_steady = two["episodes_per_min_steady"] / one["episodes_per_min_steady"]
        s_wall = two["episodes_per_min_wall"] / one["episodes_per_min_wall"]
        speed[one["name"]] = {"steady": s_steady, "wall": s_wall}
        body.append(
            [
                f"{one['kind']} {one['name']}",
                f"{one['episodes_per_min_steady']:.1f} / {two['episodes_per_min_steady']:.1f}",
                f"**{s_steady:.2f}×**",
                f"{one['wall_s']:.0f} / {two['wall_s']:.0f}",
                f"**{s_wall:.2f}×**",
                ", ".join(f"{w} {t:.1f}" for w, t in two["workers_up_s"].items()),
                ", ".join(f"{w} {n}" for w, n in two["episodes_per_worker"].items()),
                "yes" if one["same_as_serial"] else "**no**",
            ]
        )
    payload["speedup_2_workers"] = speed
    table = "## Parallel evaluation (Ray): 1 vs 2 workers\n\n" + md_table(
        [
            "evaluation",
            "episodes/min steady (1 / 2 workers)",
            "steady speed-up",
            f"wall s, {episodes} episodes (1 / 2)",
            "wall speed-up",
            "2 workers: first result, s",
            "episodes per worker",
            "same result",
        ],
        body,
    )
    lags = []
    for two in rows[1::2]:
        up = two["workers_up_s"]
        lag = max(up.values()) - min(up.values())
        lags.append(f"{two['name']}: {lag:.1f} s, so ≥ {9 * lag:.0f} s")
    table += (
        "\nWith 2 workers here, one is this process (it starts at once) and one is Ray's (up after Ray's "
        "start-up, its imports, its scene and policies). If Ray's worker joins d seconds after the "
        "first, an evaluation of T seconds of serial work takes about (T + d) / 2, a speed-up of "
        "2T / (T + d): 1.8× needs T ≥ 9d, and somewhat more in practice, since Ray's start-up also "
        "takes CPU from the first worker. Measured d and that T: " + "; ".join(lags) + ".\n"
    )
    table += (
        f"\nRay on this machine: start-up {ray['startup_s']:.1f} s (two workers up), "
        f"{ray['per_task_ms']:.2f} ms per task at zero work.\n\n"
        "### Projection (a model from the measured per-episode cost and overhead, not a measurement)\n\n"
        + md_table(
            ["evaluation", *(f"{n} cores: wall s" for n in PROJECTED)],
            [
                [r["name"], *(f"{p['projected_wall_s']:.0f}" for p in projection if p["name"] == r["name"])]
                for r in rows[::2]
            ],
        )
    )
    _plot(rows, projection, episodes)
    write_results("scaling", payload, table)


def _plot(rows: list[dict[str, Any]], projection: list[dict[str, Any]], episodes: int) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6.4, 3.8), dpi=120)
    for one in rows[::2]:
        name = one["name"]
        measured = [r for r in rows if r["name"] == name]
        x = [r["workers"] for r in measured]
        (line,) = ax.plot(
            x, [60 * episodes / r["wall_s"] for r in measured], marker="o", label=f"{name} (measured)"
        )
        proj = [p for p in projection if p["name"] == name]
        ax.plot(
            [x[-1], *(p["cores"] for p in proj)],
            [60 * episodes / measured[-1]["wall_s"], *(60 * episodes / p["projected_wall_s"] for p in proj)],
            ls="--",
            color=line.get_color(),
            alpha=0.6,
        )
    ax.set_xscale("log", base=2)
    ax.set_yscale("log")
    ax.set_xlabel("workers (dashed: projected)")
    ax.set_ylabel(f"episodes/min, {episodes}-episode evaluation")
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(RESULTS / "scaling.png")
    plt.close(fig)


if __name__ == "__main__":
    main()
