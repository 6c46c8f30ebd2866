"""Whether the hand can get to what a task binds, judged at validation from the shipped
reachability map (:mod:`skillchain.sim.reachability`), without a simulator.

Every object or site a subtask binds is a *target*. A target is sampled over its placement range
(a 5 × 5 grid; through its host for ``inside:`` and ``on:`` placements, and a site at its
host's placement plus the site's offset), and a sample counts as reachable when the hand,
pointing down, reaches the whole column from just below the target's top to 10 cm above it
(where grasping, placing and the approach above happen). A drawer cabinet is reached at its
handle; its ``inside`` with the drawer pulled out as far as ``open`` pulls it. Yaw is ignored:
it turns offsets of a few centimetres.

A target with no reachable sample is an error (no run can succeed); one with some is a
warning that gives the reachable share, since a task may offer a target out of reach on purpose.
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass

import numpy as np

from skillchain.graph.spec import TaskSpec
from skillchain.sim.catalogue import FLOOR_SITE, REVOLUTE_TYPES
from skillchain.sim.kinematic import drawer_site_offsets
from skillchain.sim.reachability import ReachMap
from skillchain.sim.revolute import HINGE_TURN
from skillchain.sim.revolute import hinge_of as revolute_hinge
from skillchain.sim.revolute import site_offsets as revolute_site_offsets
from skillchain.sim.spec import ObjectSpec, SceneSpec
from skillchain.skills.open import OpenParams
from skillchain.specio import Loc

GRID = 5  # samples per placement axis
BELOW_TOP = 0.02  # the column starts this far below the target's top (a grasp's depth) …
ABOVE_TOP = 0.10  # … and ends this far above it (the approach)


@dataclass(frozen=True)
class Reachability:
    """How much of one target's placement the hand can reach.

    Attributes:
        what: The target, in words (``'bowl'``, ``site 'top/socket2'``).
        loc: The placement that decides where it stands (of the target or of its host).
        share: Reachable share of the samples.
        hint: Where the hand does reach at the target's height, in words.
    """

    what: str
    loc: Loc
    share: float
    hint: str


def _axis(lo: float, hi: float, n: int = GRID) -> np.ndarray:
    return np.linspace(lo, hi, n) if hi > lo else np.array([lo])


def _anchors(scene: SceneSpec, obj: ObjectSpec, depth: int = 0) -> list[tuple[float, float, float]]:
    """Points (x, y relative to the table centre; height above the table top) where ``obj``'s
    bottom centre may stand."""
    p = obj.placement
    n = GRID if depth == 0 else 3
    own = [(x, y) for x in _axis(*p.x, n) for y in _axis(*p.y, n)]
    if p.on_table or depth > 2:
        return [(x, y, 0.0) for x, y in own]
    out = []
    for host_name in p.on or (str(p.inside),):
        host = scene.object(host_name)
        for hx, hy, hz in _anchors(scene, host, depth + 1):
            if p.on:
                base = (hx, hy, hz + 2 * host.half_height)
            elif host.type in ("drawer_cabinet", "hinged_cabinet"):
                floor = (
                    drawer_site_offsets(host.size)["inside"]
                    if host.type == "drawer_cabinet"
                    else revolute_site_offsets(host)[FLOOR_SITE]
                )
                base = (hx + floor[0], hy + floor[1], hz + host.half_height + floor[2])
            else:  # a bowl's floor
                base = (hx, hy, hz + host.floor_thickness)
            out += [(base[0] + x, base[1] + y, base[2]) for x, y in own]
    return out


def _targets(spec: TaskSpec) -> Iterator[tuple[str, int, list[tuple[float, float, float]]]]:
    """Every bound target: its words, the index of the object whose placement decides it, and
    its sample points (x, y, height of its top above the table)."""
    scene = spec.scene
    index = {o.name: i for i, o in enumerate(scene.objects)}
    seen: set[str] = set()
    for sub in spec.subtasks:
        for name in sub.bind.values():
            if name in seen or name.split("/", 1)[0] not in index:
                continue
            seen.add(name)
            owner_name, _, site = name.partition("/")
            owner = scene.object(owner_name)
            anchors = _anchors(scene, owner)
            if owner.type == "drawer_cabinet":
                offsets = drawer_site_offsets(owner.size)
                off = offsets["inside" if site == "inside" else "handle"].copy()
                if site == "inside":  # pulled out as far as open pulls it
                    off[0] -= min(owner.drawer_travel, OpenParams().threshold)
                what = f"site {name!r}" if site else f"the handle of {name!r}"
                pts = [(x + off[0], y + off[1], z + owner.half_height + off[2]) for x, y, z in anchors]
            elif owner.type in REVOLUTE_TYPES and site in ("", "handle"):
                # The pin, along its arc from shut to as far as the skills turn it.
                hinge = revolute_hinge(owner)
                offs = [hinge.pin_at(a) for a in np.linspace(0.0, HINGE_TURN, 4)]
                what = f"the handle of {owner_name!r}"
                pts = [
                    (x + o[0], y + o[1], z + owner.half_height + o[2]) for x, y, z in anchors for o in offs
                ]
            elif owner.type in REVOLUTE_TYPES:
                off = revolute_site_offsets(owner)[site]
                what = f"site {name!r}"
                pts = [(x + off[0], y + off[1], z + owner.half_height + off[2]) for x, y, z in anchors]
            elif site.startswith("socket"):  # a table top's socket, on its upward face (a ledge over it)
                sx, sy, sz = owner.socket_site(int(site.removeprefix("socket")))
                what = f"site {name!r}"
                pts = [(x + sx, y + sy, z + owner.half_height + sz) for x, y, z in anchors]
            else:
                what = repr(name)
                pts = [(x, y, z + 2 * owner.half_height) for x, y, z in anchors]
            yield what, index[owner_name], pts


def _interval(flags: list[bool], values: np.ndarray) -> str:
    """The reachable stretch(es) of a row of samples, in words."""
    spans: list[list[float]] = []
    for k, (v, ok) in enumerate(zip(values.tolist(), flags, strict=True)):
        if ok and k > 0 and flags[k - 1]:
            spans[-1][1] = v  # the stretch goes on
        elif ok:
            spans.append([v, v])
    return " and ".join(f"[{a:+.2f}, {b:+.2f}]" for a, b in spans) or "nowhere"


def reachability(spec: TaskSpec, reach: ReachMap | None = None) -> list[Reachability]:
    """Every bound target's reachable share (see the module), in binding order.

    Args:
        spec: The task.
        reach: The map; default: the shipped one.
    """
    reach = reach or ReachMap.load()
    table = spec.scene.table

    def column_ok(x: float, y: float, top: float) -> bool:
        low = reach.to_base((x, y), max(0.0, top - BELOW_TOP), table.size, table.height)
        high = reach.to_base((x, y), top + ABOVE_TOP, table.size, table.height)
        return reach.column(low, low[2], high[2])

    out = []
    for what, i, pts in _targets(spec):
        flags = [column_ok(x, y, z) for x, y, z in pts]
        share = sum(flags) / len(flags)
        if share == 1.0:
            out.append(Reachability(what, ("scene", "objects", i, "placement"), share, ""))
            continue
        # Where the hand does reach at this height: along x through the samples' middle y.
        y_mid = float(np.median([p[1] for p in pts]))
        top = float(np.median([p[2] for p in pts]))
        xs = np.round(np.arange(-table.size[0] / 2, table.size[0] / 2 + 1e-9, 0.025), 3)
        along = _interval([column_ok(float(x), y_mid, top) for x in xs], xs)
        hint = f"at y = {y_mid:+.2f} m the hand reaches x in {along} m (relative to the table centre)"
        out.append(Reachability(what, ("scene", "objects", i, "placement"), share, hint))
    return out
