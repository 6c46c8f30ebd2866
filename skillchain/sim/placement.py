"""Where a reset puts the objects that stand on the table: drawn from their placement ranges,
in declaration order, without overlapping the fixed objects or those placed before them. The
real scene and its kinematic stand-in place objects with these very draws."""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from skillchain.errors import CrowdedPlacementError
from skillchain.sim.spec import ObjectSpec

PLACEMENT_TRIES = 200
"""Draws per object before its placement ranges are declared too crowded."""
CLEARANCE = 0.005
"""Gap (m) kept between the horizontal radii of two objects."""


def draw_table_placements(
    objects: Sequence[ObjectSpec], rng: np.random.Generator
) -> dict[str, tuple[float, float, float]]:
    """``x, y`` (table frame, m) and ``yaw`` (rad) of every object that stands on the table by
    its placement ranges: neither fixed nor placed inside or on another object.

    Raises:
        CrowdedPlacementError: If an object finds no free place in :data:`PLACEMENT_TRIES` draws.
    """
    placed: list[tuple[float, float, float]] = []
    owners: list[str] = []  # whose footprint each circle is
    for o in objects:
        if o.fixed and o.pose:
            circles = footprint_at(o, *o.pose)
            placed += circles
            owners += [o.name] * len(circles)
    out: dict[str, tuple[float, float, float]] = {}
    for obj in objects:
        if obj.fixed or not obj.placement.on_table:
            continue
        p = obj.placement
        spot = free_spot(p.x, p.y, p.yaw, obj.horizontal_radius, placed, rng)
        if spot is None:
            raise CrowdedPlacementError(_crowded(obj, placed, owners, out), obj.name)
        placed.append((spot[0], spot[1], obj.horizontal_radius))
        owners.append(obj.name)
        out[obj.name] = spot
    return out


def _crowded(
    obj: ObjectSpec,
    placed: Sequence[tuple[float, float, float]],
    owners: Sequence[str],
    drawn: dict[str, tuple[float, float, float]],
) -> str:
    """Why ``obj`` found no spot: the objects whose footprints reach into its ranges, and what
    the user can change."""
    p, r = obj.placement, obj.horizontal_radius
    blockers: list[str] = []
    for (cx, cy, cr), name in zip(placed, owners, strict=True):
        # The nearest point of the ranges' rectangle to the circle's centre.
        nx, ny = min(max(cx, p.x[0]), p.x[1]), min(max(cy, p.y[0]), p.y[1])
        if math.hypot(cx - nx, cy - ny) <= r + cr + CLEARANCE and name not in blockers:
            blockers.append(name)
    where = f"x {list(p.x)}, y {list(p.y)} (its footprint radius {r:.3f} m)"
    if not blockers:
        return f"could not place object {obj.name!r} in {PLACEMENT_TRIES} draws of {where}; widen its ranges"
    earlier = [b for b in blockers if b in drawn]
    fix = "move it or them, or widen its ranges"
    if earlier:  # drawn before it this reset: declared first, it would be placed first
        names = ", ".join(repr(b) for b in earlier)
        fix += f", or declare it before {names} (objects are placed in file order)"
    return (
        f"could not place object {obj.name!r} in {PLACEMENT_TRIES} draws of {where}: every spot was "
        f"within {CLEARANCE * 100:.1f} cm of {', '.join(repr(b) for b in blockers)}; {fix}"
    )


def footprint_at(obj: ObjectSpec, x: float, y: float, yaw: float) -> list[tuple[float, float, float]]:
    """Object ``obj``'s footprint circles ``(x, y, radius)`` on the table, standing at ``x, y``
    (table frame) turned by ``yaw``."""
    c, s = math.cos(yaw), math.sin(yaw)
    return [(x + c * dx - s * dy, y + s * dx + c * dy, r) for dx, dy, r in obj.footprint()]


def free_spot(
    xs: tuple[float, float],
    ys: tuple[float, float],
    yaws: tuple[float, float],
    radius: float,
    placed: Sequence[tuple[float, float, float]],
    rng: np.random.Generator,
) -> tuple[float, float, float] | None:
    """``x, y`` drawn uniformly in the ranges until a footprint of ``radius`` keeps
    :data:`CLEARANCE` from every ``(x, y, radius)`` in ``placed``, then a yaw; None after
    :data:`PLACEMENT_TRIES` draws."""
    for _ in range(PLACEMENT_TRIES):
        x, y = float(rng.uniform(*xs)), float(rng.uniform(*ys))
        if all(math.hypot(x - px, y - py) > radius + pr + CLEARANCE for px, py, pr in placed):
            return x, y, float(rng.uniform(*yaws))
    return None


def draw_on_box(
    obj: ObjectSpec, hosts: Sequence[str], rng: np.random.Generator
) -> tuple[str, float, float, float]:
    """Which of ``hosts`` (``obj``'s ``placement.on``) it stands on, and its offset ``dx, dy``
    from the middle of that top (in the host's frame) and its yaw relative to the host. One
    host draws no index, so a single ``on:`` costs the same draws as ``inside:``."""
    host = hosts[int(rng.integers(len(hosts)))] if len(hosts) > 1 else hosts[0]
    p = obj.placement
    return host, float(rng.uniform(*p.x)), float(rng.uniform(*p.y)), float(rng.uniform(*p.yaw))


def crowded_layouts(
    objects: Sequence[ObjectSpec], layouts: int, rng: np.random.Generator
) -> dict[str, tuple[int, str]]:
    """Draws ``layouts`` resets' placements (no physics) and counts, per object, the resets that
    found it no free spot. Each reset draws the objects' variants and the bolted ones' poses
    first, as a rebuild of the model does.

    Args:
        objects: The scene's objects.
        layouts: Resets to draw.
        rng: The draws' generator.

    Returns:
        Per object that failed at least once: how many resets, and the first failure's reason.
    """
    failed: dict[str, tuple[int, str]] = {}
    for _ in range(layouts):
        try:
            draw_table_placements([o.sample(rng) for o in objects], rng)
        except CrowdedPlacementError as exc:
            n, why = failed.get(exc.object, (0, str(exc)))
            failed[exc.object] = (n + 1, why)
    return failed
