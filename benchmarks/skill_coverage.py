"""Where the shipped pick-and-place skills hold: success per object kind x target kind, and over
the table's area.

Each skill's held-out episodes (the card's: held-out stream, seed 0) are split by what they drew:
the bound object's kind (box, cup-like cylinder, table leg, cup), the target's kind (pad, block,
bowl) and where on the table the object stood and the target lay (a grid over the
pick-and-place area, x -0.20..0.15 m, y -0.25..0.25 m of the table centre). The seeds are the
cards' held-out seeds, so the totals match the cards' numbers to an episode or so (the card's
evaluation ran in the training process).

Run: ``.venv/bin/python -m benchmarks.skill_coverage [--episodes 200] [--skills carry place]
[--policy library|oracle] [--workers 2]``. Writes ``benchmarks/results/skill_coverage.{json,md}``
and ``skill_coverage.png`` (success per grid cell, one row of panels per skill); with
``--skills`` the other skills' earlier results are kept. ``--seed N`` (N > 0) draws a fresh
stream of held-out seeds and writes ``skill_coverage_seedN.{json,md,png}`` beside them.
"""

from __future__ import annotations

import argparse
import functools
import json
from collections import defaultdict
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from benchmarks.common import RESULTS, md_table, write_results
from skillchain.metrics import wilson_interval
from skillchain.parallel import Parallel, map_seeds
from skillchain.seeding import Stream, seeds
from skillchain.sim.scene import Scene
from skillchain.sim.spec import ObjectSpec
from skillchain.skills.evaluate import SkillWorker
from skillchain.skills.rollout import Transition, rollout
from skillchain.skills.spec import load_skill_spec

SKILLS = ("reach", "grasp", "lift", "carry", "place")
AREA = ((-0.20, 0.15), (-0.25, 0.25))
"""The pick-and-place area (x, y), m from the table centre, that the skills are trained over."""
GRID = (4, 5)
"""Cells of the area's grid (along x, along y)."""
TARGET_ROLES = ("to", "on")


def kind(obj: ObjectSpec, role: str) -> str:
    """What an object drawn for a role is, in the words of the catalogue's uses (by size where
    one type serves twice: a box is a pad, a block or a small box to pick; a cylinder a table
    leg or a cup-like solid)."""
    s = obj.size
    if obj.type == "box":
        if role in TARGET_ROLES:
            return "pad" if s[2] <= 0.0101 else "block"
        return "box"
    if obj.type == "cylinder":
        return "leg" if s[0] <= 0.02 and s[1] >= 0.06 else "cylinder"
    return obj.type


@dataclass
class Drawn:
    """One episode: whether it succeeded, and what and where it drew."""

    success: bool
    kinds: dict[str, str]
    xy: dict[str, list[float]]


class CoverageWorker(SkillWorker):
    """A :class:`SkillWorker` that also reports each episode's bound objects and their start."""

    def run_drawn(self, seed: int) -> Drawn:
        first: dict[str, Any] = {}

        def on_step(_: Transition) -> None:
            if not first:  # one control step after the reset: where the episode started
                first["state"] = self.env.state

        episode = rollout(self.env, self.actor, seed, on_step=on_step)
        state = first["state"]
        scene = self.env.scene
        assert isinstance(scene, Scene)  # the physics scene (variants are drawn when it is built)
        built = {o.name: o for o in scene.objects}
        kinds, xy = {}, {}
        for role, name in self.env.active_skill.bindings.items():
            if "/" in name:  # a site (a socket, a drawer's inside)
                kinds[role] = name.split("/", 1)[1].rstrip("0123456789")
                continue
            kinds[role] = kind(built[name], role)
            xy[role] = [round(float(v), 4) for v in (state.objects[name].pos - state.table_top)[:2]]
        return Drawn(episode.success, kinds, xy)


class _Runner:
    """The :func:`~skillchain.parallel.map_seeds` worker protocol around a CoverageWorker."""

    def __init__(self, skill: str, policy: str) -> None:
        spec = load_skill_spec(Path("skills") / f"{skill}.yaml")
        base = SkillWorker.build(spec, policy)
        self.worker = CoverageWorker(base.env, base.actor)

    def run(self, seed: int) -> Drawn:
        return self.worker.run_drawn(seed)

    def close(self) -> None:
        self.worker.close()


def _cell(xy: list[float]) -> tuple[int, int] | None:
    """The grid cell of a point in the area (None outside it)."""
    (x0, x1), (y0, y1) = AREA
    i = int((xy[0] - x0) / (x1 - x0) * GRID[0])
    j = int((xy[1] - y0) / (y1 - y0) * GRID[1])
    if not (0 <= i < GRID[0] and 0 <= j < GRID[1]):
        return None
    return i, j


def _rate(k: int, n: int) -> dict[str, Any]:
    lo, hi = wilson_interval(k, n)
    return {"episodes": n, "successes": k, "success_rate": k / n if n else 0.0, "ci95": [lo, hi]}


def summarise(skill: str, episodes: list[Drawn]) -> dict[str, Any]:
    """Success overall, per (object kind, target kind) and per grid cell of each role's start."""
    by_kind: dict[str, list[bool]] = defaultdict(list)
    grids: dict[str, list[list[list[int]]]] = {}
    for e in episodes:
        key = " / ".join(f"{r}: {k}" for r, k in sorted(e.kinds.items()))
        by_kind[key].append(e.success)
        for role, xy in e.xy.items():
            grid = grids.setdefault(role, [[[0, 0] for _ in range(GRID[1])] for _ in range(GRID[0])])
            cell = _cell(xy)
            if cell is not None:
                grid[cell[0]][cell[1]][0] += int(e.success)
                grid[cell[0]][cell[1]][1] += 1
    total = sum(e.success for e in episodes)
    return {
        "skill": skill,
        **_rate(total, len(episodes)),
        "by_kind": {k: _rate(sum(v), len(v)) for k, v in sorted(by_kind.items())},
        "grid": grids,
        "per_episode": [{"success": e.success, "kinds": e.kinds, "xy": e.xy} for e in episodes],
    }


def plot(results: list[dict[str, Any]], path: Path) -> None:
    """Success per grid cell: one row per skill, one panel per bound role."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    roles = max(len(r["grid"]) for r in results)
    fig, axes = plt.subplots(
        len(results), roles, figsize=(3.6 * roles, 3.0 * len(results)), squeeze=False, layout="constrained"
    )
    (x0, x1), (y0, y1) = AREA
    for row, r in zip(axes, results, strict=True):
        for ax, (role, grid) in zip(row, sorted(r["grid"].items()), strict=False):
            g = np.array(grid, dtype=float)
            rate = np.where(g[:, :, 1] > 0, g[:, :, 0] / np.maximum(g[:, :, 1], 1), np.nan)
            # x (away from the robot) up the page, y across: the robot looks at the table from below
            im = ax.imshow(
                rate[::-1], vmin=0.5, vmax=1.0, cmap="RdYlGn", extent=(y0, y1, x0, x1), aspect="auto"
            )
            for i in range(GRID[0]):
                for j in range(GRID[1]):
                    n = int(g[i, j, 1])
                    if n:
                        cx = x0 + (i + 0.5) * (x1 - x0) / GRID[0]
                        cy = y0 + (j + 0.5) * (y1 - y0) / GRID[1]
                        ax.text(cy, cx, f"{rate[i, j]:.0%}\n{n}", ha="center", va="center", fontsize=7)
            what = "the target" if role in TARGET_ROLES else f"the {role}"
            ax.set_title(f"{r['skill']}: success by where {what} stood", fontsize=9)
            ax.set_xlabel("y (m)")
            ax.set_ylabel("x (m)")
        for ax in row[len(r["grid"]) :]:
            ax.axis("off")
    fig.colorbar(im, ax=axes, shrink=0.6, label="success")
    fig.savefig(path, dpi=110)
    plt.close(fig)


AREA_SKILLS = ("reach", "grasp", "lift", "carry", "place", "pour", "open", "close")


def training_areas() -> dict[str, dict[str, list[list[float]]]]:
    """Per skill, the placement range (x, y) of every object of its training scene that is drawn
    on the table, from its spec: where the skill was trained to work."""
    areas: dict[str, dict[str, list[list[float]]]] = {}
    for skill in AREA_SKILLS:
        spec = load_skill_spec(Path("skills") / f"{skill}.yaml")
        role = {name: r for r, name in spec.bind.items()}  # labelled by the role it is bound to
        for o in spec.scene.objects:
            p = o.placement
            if p.on_table:
                areas.setdefault(skill, {})[f"{role.get(o.name, o.name)} ({o.name})"] = [list(p.x), list(p.y)]
    return areas


def plot_areas(areas: dict[str, dict[str, list[list[float]]]], path: Path) -> None:
    """Each skill's training placements as rectangles on the table, one panel per skill."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.patches import Rectangle

    fig, axes = plt.subplots(2, 4, figsize=(13, 6.2), layout="constrained", sharex=True, sharey=True)
    colours = ("tab:red", "tab:blue", "tab:green")
    for ax, (skill, objs) in zip(axes.flat, areas.items(), strict=False):
        (x0, x1), (y0, y1) = AREA
        ax.add_patch(Rectangle((y0, x0), y1 - y0, x1 - x0, fill=False, ls="--", color="grey"))
        for c, (name, ((ax0, ax1), (ay0, ay1))) in zip(colours, objs.items(), strict=False):
            ax.add_patch(Rectangle((ay0, ax0), ay1 - ay0, ax1 - ax0, alpha=0.3, color=c, label=name))
        ax.set_xlim(-0.3, 0.3)
        ax.set_ylim(-0.3, 0.25)
        ax.set_title(skill, fontsize=10)
        ax.legend(fontsize=7, loc="upper right")  # the far edge: every area lies lower
        ax.set_xlabel("y (m)")
        ax.set_ylabel("x (m, away from the robot)")
    fig.suptitle(
        "Where each skill is trained (its scene's placement ranges; dashed: the pick-and-place area)"
    )
    fig.savefig(path, dpi=100)
    plt.close(fig)


def table(results: list[dict[str, Any]], policy: str, seed: int = 0, name: str = "skill_coverage") -> str:
    """The markdown: per skill, the total and each kind pairing."""
    rows = []
    for r in results:
        lo, hi = r["ci95"]
        rows.append(
            [f"`{r['skill']}`", "**all**", r["episodes"], f"**{r['success_rate']:.1%}** ({lo:.0%}–{hi:.0%})"]
        )
        for k, v in r["by_kind"].items():
            lo, hi = v["ci95"]
            rows.append(["", k, v["episodes"], f"{v['success_rate']:.1%} ({lo:.0%}–{hi:.0%})"])
    head = md_table(["skill", "drawn", "episodes", "success (95% CI)"], rows)
    return (
        head
        + "\n\nHeld-out episodes of each skill's own env ("
        + ("stream 0, the card's" if seed == 0 else f"seed {seed} of the held-out stream, not the card's")
        + "), run by "
        + ("the shipped policy" if policy == "library" else policy)
        + "; kinds by size where a type serves twice (a box target 1 cm thick or less is a pad, "
        "thicker a block; a cylinder of radius <= 2 cm and half height >= 6 cm a table leg). "
        "Success per cell of the area, by where each role started: "
        f"[{name}.png]({name}.png); where each skill is trained, pour and the "
        "drawer skills on smaller areas: [skill_areas.png](skill_areas.png).\n"
    )


def main() -> None:
    """Runs each skill's held-out episodes and writes the coverage tables and plot."""
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--episodes", type=int, default=200)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--skills", nargs="+", default=list(SKILLS), choices=SKILLS)
    ap.add_argument("--policy", default="library", help="'library' (the shipped policy) or 'oracle'")
    ap.add_argument("--workers", type=int, default=1, help="parallel workers (Ray when > 1)")
    args = ap.parse_args()
    # Stream 0 is the cards' held-out stream; any other is a fresh one, written beside it.
    name = "skill_coverage" if args.seed == 0 else f"skill_coverage_seed{args.seed}"
    earlier = RESULTS / f"{name}.json"
    kept: dict[str, dict[str, Any]] = {}
    if earlier.exists() and set(args.skills) != set(SKILLS):
        kept = {r["skill"]: r for r in json.loads(earlier.read_text())["results"]}
    parallel = Parallel(args.workers)
    for skill in args.skills:
        factory = functools.partial(_Runner, skill, args.policy)
        mapped = map_seeds(factory, seeds(Stream.HELD_OUT, args.seed, args.episodes), parallel, desc=skill)
        kept[skill] = summarise(skill, list(mapped.results))
        print(skill, f"{kept[skill]['success_rate']:.1%}", flush=True)
    results = [kept[s] for s in SKILLS if s in kept]
    plot(results, RESULTS / f"{name}.png")
    areas = training_areas()
    plot_areas(areas, RESULTS / "skill_areas.png")
    payload = {
        "benchmark": "skill_coverage",
        "policy": args.policy,
        "seed": args.seed,
        "seed_stream": "HELD_OUT",
        "episodes": args.episodes,
        "area": AREA,
        "grid": GRID,
        "training_areas": areas,
        "results": results,
    }
    title = "Where the skills hold: success by object kind x target kind"
    if args.seed:
        title += f" (a fresh held-out stream, seed {args.seed})"
    write_results(name, payload, f"## {title}\n\n" + table(results, args.policy, args.seed, name))


if __name__ == "__main__":
    main()
