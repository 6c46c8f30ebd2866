"""Whether the hand can get to what a task binds, judged at validation from the shipped
reachability map (:mod:`skillchain.sim.reachability`), without a simulator.

Every object or site a subtask binds is a *target*. A target is sampled over its placement range
(a 5 × 5 grid; through its host for ``inside:`` and ``on:`` placements, and a site at its
host's placement plus the site's offset), and a sample counts as reachable when the hand,
pointing down, reaches the whole column from just below the target's top to 10 cm above it
(where grasping, placing and the approach above happen). A drawer cabinet is reached at its
handle; its ``inside`` with the drawer pulled out as far as ``open`` pulls it. A placement's
yaw range is sampled too (its ends and middle): it turns a site's or a handle's offset, and what
stands inside or on the object, about the object's centre.

A target with no reachable sample is an error (no run can succeed); one with some is a
warning that gives the reachable share, since a task may offer a target out of reach on purpose.
A fixed object standing where the fingers close on a target (:func:`crowding`) is a warning too.
"""

from __future__ import annotations

import math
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
YAWS = 3  # samples of a placement's yaw range (its ends and middle)
BELOW_TOP = 0.02  # the column starts this far below the target's top (a grasp's depth) …
ABOVE_TOP = 0.10  # … and ends this far above it (the approach)
FINGER_ROOM = 0.03
"""Room (m) the fingers need round a target, clear of a fixed object standing higher than the
grasp: a faucet's lever 2.0-2.3 cm from a turned cabinet's side was missed (the finger rested on
the cabinet), at 2.7 cm and more it was opened."""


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


def _turned(yaw: float, dx: float, dy: float) -> tuple[float, float]:
    """Offset ``(dx, dy)`` of an object's frame, turned by its ``yaw`` into the table's."""
    c, s = math.cos(yaw), math.sin(yaw)
    return c * dx - s * dy, s * dx + c * dy


def _anchors(scene: SceneSpec, obj: ObjectSpec, depth: int = 0) -> list[tuple[float, float, float, float]]:
    """Poses ``(x, y, z, yaw)`` where ``obj``'s bottom centre may stand: x, y relative to the
    table centre, z its height above the table top, yaw its turn in the table's frame."""
    p = obj.placement
    n = GRID if depth == 0 else 3
    own = [(x, y, yaw) for x in _axis(*p.x, n) for y in _axis(*p.y, n) for yaw in _axis(*p.yaw, YAWS)]
    if p.on_table or depth > 2:
        return [(x, y, 0.0, yaw) for x, y, yaw in own]
    out = []
    for host_name in p.on or (str(p.inside),):
        host = scene.object(host_name)
        for hx, hy, hz, hyaw in _anchors(scene, host, depth + 1):
            if p.on:
                base = (0.0, 0.0, hz + 2 * host.half_height)
            elif host.type in ("drawer_cabinet", "hinged_cabinet"):
                floor = (
                    drawer_site_offsets(host.size)["inside"]
                    if host.type == "drawer_cabinet"
                    else revolute_site_offsets(host)[FLOOR_SITE]
                )
                base = (floor[0], floor[1], hz + host.half_height + floor[2])
            else:  # a bowl's floor
                base = (0.0, 0.0, hz + host.floor_thickness)
            for x, y, yaw in own:  # its range is in the host's frame
                dx, dy = _turned(hyaw, base[0] + x, base[1] + y)
                out.append((hx + dx, hy + dy, base[2], hyaw + yaw))
    return out


def _at(
    anchors: list[tuple[float, float, float, float]], offsets: list[np.ndarray], lift: float
) -> list[tuple[float, float, float]]:
    """Each offset (in the object's frame, from its centre ``lift`` over its bottom) at each
    anchor: points ``(x, y, height above the table)``."""
    out = []
    for x, y, z, yaw in anchors:
        for o in offsets:
            dx, dy = _turned(yaw, float(o[0]), float(o[1]))
            out.append((x + dx, y + dy, z + lift + float(o[2])))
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
                pts = _at(anchors, [off], owner.half_height)
            elif owner.type in REVOLUTE_TYPES and site in ("", "handle"):
                # The pin, along its arc from shut to as far as the skills turn it.
                hinge = revolute_hinge(owner)
                what = f"the handle of {owner_name!r}"
                pts = _at(
                    anchors, [hinge.pin_at(a) for a in np.linspace(0.0, HINGE_TURN, 4)], owner.half_height
                )
            elif owner.type in REVOLUTE_TYPES:
                what = f"site {name!r}"
                pts = _at(anchors, [revolute_site_offsets(owner)[site]], owner.half_height)
            elif site.startswith("socket"):  # a table top's socket, on its upward face (a ledge over it)
                what = f"site {name!r}"
                pts = _at(
                    anchors,
                    [np.asarray(owner.socket_site(int(site.removeprefix("socket"))))],
                    owner.half_height,
                )
            else:
                what = repr(name)
                pts = _at(anchors, [np.zeros(3)], 2 * owner.half_height)
            yield what, index[owner_name], pts


def _interval(flags: list[bool], values: np.ndarray) -> str:
    """The reachable stretch(es) of a row of samples, in words."""
    spans: list[list[float]] = []
    for k, (v, ok) in enumerate(zip(values.tolist(), flags, strict=True)):
        if ok and k > 0 and flags[k - 1]:
            spans[-1][1] = v  # the stretch goes on
        elif ok:
            spans.append([v, v])
    return " and ".join(f"[{a:+.2f}, {b:+.2f}]" for a, b in spans)


@dataclass(frozen=True)
class Crowding:
    """A fixed object standing where the fingers close on a target, in some layouts.

    Attributes:
        what: The target, in words.
        other: The fixed object in the way.
        loc: The target's placement (of it or of its host).
        share: Share of (target sample, object sample) pairs with the object within
            :data:`FINGER_ROOM` of the target and higher than the grasp.
        closest: The least distance found (m).
    """

    what: str
    other: str
    loc: Loc
    share: float
    closest: float


def _hosts(scene: SceneSpec, obj: ObjectSpec) -> set[str]:
    """``obj`` and every object it stands in or on, up its chain of hosts."""
    out, todo = {obj.name}, [obj]
    while todo:
        p = todo.pop().placement
        for host in p.on or ((str(p.inside),) if p.inside else ()):
            if host not in out:
                out.add(host)
                todo.append(scene.object(host))
    return out


def _box_distance(
    x: float, y: float, anchor: tuple[float, float, float, float], half: tuple[float, ...]
) -> float:
    """Horizontal distance from ``(x, y)`` to an object's box footprint standing at ``anchor``."""
    ax, ay, _, yaw = anchor
    lx, ly = _turned(-yaw, x - ax, y - ay)
    return math.hypot(max(abs(lx) - half[0], 0.0), max(abs(ly) - half[1], 0.0))


def crowding(spec: TaskSpec) -> list[Crowding]:
    """Every bound target with a fixed object (not its own or its host) within
    :data:`FINGER_ROOM` of it, higher than the grasp, in some sampled layouts.

    Args:
        spec: The task.
    """
    scene = spec.scene
    fixed = [(o, _anchors(scene, o)) for o in scene.objects if o.fixed]
    out = []
    for what, i, pts in _targets(spec):
        mine = _hosts(scene, scene.objects[i])  # i: the target's owner
        for other, anchors in fixed:
            if other.name in mine:
                continue
            half = other.half_extents
            hits, closest = 0, math.inf
            for x, y, z in pts:
                for anchor in anchors:
                    d = _box_distance(x, y, anchor, half)
                    if anchor[2] + 2 * half[2] > z - BELOW_TOP:  # it stands higher than the grasp
                        closest = min(closest, d)
                        hits += d < FINGER_ROOM
            if hits:
                out.append(Crowding(what, other.name, ("scene", "objects", i, "placement"),
                                    hits / (len(pts) * len(anchors)), closest))  # fmt: skip
    return out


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
        hint = (
            f"at y = {y_mid:+.2f} m the hand reaches x in {along} m (relative to the table centre)"
            if along
            else f"at y = {y_mid:+.2f} m the hand reaches no x at this height (the table's y runs "
            f"{-table.size[1] / 2:+.2f} to {table.size[1] / 2:+.2f} m)"
        )
        out.append(Reachability(what, ("scene", "objects", i, "placement"), share, hint))
    return out
