"""The object catalogue: from an :class:`ObjectSpec` to the robosuite model that simulates it.

Primitives (box, cylinder, ball) are robosuite's generated objects. Containers (``cup``,
``bowl``) are one rigid body of box walls around a disc floor, so a gripper pinches the outer
wall and particles stay inside. The ``drawer_cabinet`` is an articulated, fixed asset written as
MJCF by :func:`drawer_cabinet_mjcf` (``assets/drawer_cabinet/`` holds the default one); the
``hinged_cabinet`` and the ``faucet`` by :mod:`skillchain.sim.revolute`.
"""

from __future__ import annotations

import math
import tempfile
from pathlib import Path
from typing import Any

import numpy as np

from skillchain.errors import SimulationError
from skillchain.sim.catalogue import (
    DRAWER_BOX_PANEL,
    DRAWER_JOINT,
    DRAWER_PANEL,
    FLOOR_SITE,
    drawer_centre_z,
    drawer_half_extents,
)
from skillchain.sim.furniture import Piece, pegged_box_pieces, rack_mjcf, table_top_pieces
from skillchain.sim.mjcf import GEOM, INDENT, box, fixed_asset, shades
from skillchain.sim.revolute import faucet_mjcf, hinged_cabinet_mjcf
from skillchain.sim.spec import ObjectSpec, ParticlesSpec

CONTAINER_WALLS = 16  # box geoms around a container's circumference
# The handle bar stands far off the drawer front: the Panda hand is 6 cm deep and 21 cm wide,
# so with its fingers hooked behind the bar it must stay clear of the cabinet's top panel even
# when the cabinet is turned.
HANDLE_REACH = 0.075  # distance of the handle bar's axis from the drawer front (m)
HANDLE_RADIUS = 0.007  # radius of the handle bar (m)


def object_model(spec: ObjectSpec, workdir: Path) -> Any:
    """The robosuite model of one concrete object.

    Args:
        spec: A concrete object (variants already drawn).
        workdir: Where generated MJCF files may be written (kept until the scene closes).
    """
    from robosuite.models.objects import BallObject, BoxObject, CylinderObject, MujocoXMLObject

    if spec.type == "box" and spec.pegs:
        return _pegged_box(spec)
    if spec.type in ("box", "cylinder", "ball"):
        cls = {"box": BoxObject, "cylinder": CylinderObject, "ball": BallObject}[spec.type]
        model = cls(name=spec.name, size=list(spec.size), rgba=list(spec.rgba), density=spec.density)
        if spec.torsion > 0.0:
            for geom in model.get_obj().iter("geom"):
                if geom.get("group") == "0":  # collision geoms only
                    geom.set("condim", "4")
                    geom.set("friction", f"1 {spec.torsion} 0.0001")
        return model
    if spec.type in ("cup", "bowl"):
        return _container(spec)
    if spec.type == "table_top":
        return _table_top(spec)
    path = workdir / f"{spec.name}.xml"
    path.write_text(articulated_mjcf(spec))
    return MujocoXMLObject(str(path), name=spec.name, joints=None, obj_type="all")


def articulated_mjcf(spec: ObjectSpec) -> str:
    """MJCF of a fixed object of the catalogue (a cabinet, a faucet, a rack)."""
    if spec.type == "drawer_cabinet":
        return drawer_cabinet_mjcf(spec.size, spec.rgba, spec.drawer_travel)
    if spec.type == "hinged_cabinet":
        return hinged_cabinet_mjcf(spec.size, spec.rgba, spec.door_opening)
    if spec.type == "faucet":
        return faucet_mjcf(spec.size, spec.rgba, spec.spout_reach)
    if spec.type == "rack":
        return rack_mjcf(spec.size, spec.rgba)
    raise SimulationError(f"object {spec.name!r}: no model for type {spec.type!r}")


def _container(spec: ObjectSpec) -> Any:
    """An open-top cylinder of ``CONTAINER_WALLS`` box walls on a disc floor (one body)."""
    from robosuite.models.objects import CompositeObject

    radius, half_h = spec.size[0], spec.size[1]
    wall = spec.wall
    n = CONTAINER_WALLS
    half_w = radius * math.sin(math.pi / n) * 1.05  # a little overlap closes the seams
    ring = radius - wall / 2
    geoms: dict[str, list[Any]] = {k: [] for k in ("types", "sizes", "locations", "quats", "names")}

    def add(
        kind: str, size: tuple[float, ...], loc: tuple[float, ...], quat: tuple[float, ...], name: str
    ) -> None:
        for key, value in zip(geoms, (kind, size, loc, quat, name), strict=True):
            geoms[key].append(value)

    floor = spec.floor_thickness
    add("cylinder", (radius, floor / 2), (0.0, 0.0, -half_h + floor / 2), (1, 0, 0, 0), "floor")
    # The walls stand on the floor disc rather than on the table: four contacts per wall box with
    # the table would multiply the contact count (and the step time) for nothing.
    wall_half_h = half_h - floor / 2
    for i in range(n):
        a = 2 * math.pi * i / n
        add(
            "box",
            (wall / 2, half_w, wall_half_h),
            (ring * math.cos(a), ring * math.sin(a), floor / 2),
            (math.cos(a / 2), 0.0, 0.0, math.sin(a / 2)),
            f"wall{i}",
        )
    sites = [{"name": FLOOR_SITE, "pos": f"0 0 {spec.floor_top}", "size": "0.004", "rgba": "0 1 0 0"}]
    return CompositeObject(
        name=spec.name,
        total_size=[radius, radius, half_h],
        geom_types=geoms["types"],
        geom_sizes=geoms["sizes"],
        geom_locations=geoms["locations"],
        geom_quats=geoms["quats"],
        geom_names=geoms["names"],
        rgba=list(spec.rgba),
        density=spec.density,
        locations_relative_to_center=True,
        # condim 4 adds torsional friction (0.03 m, six times MuJoCo's default), so a pinched cup
        # does not spin about the finger axis when it is tipped.
        geom_condims=[4] * len(geoms["types"]),
        geom_frictions=[(1.0, 0.03, 0.0001)] * len(geoms["types"]),
        sites=sites,
    )


def _composite(spec: ObjectSpec, pieces: list[Piece], total: tuple[float, float, float], **extra: Any) -> Any:
    """One free body of box ``pieces`` (robosuite's composite object)."""
    from robosuite.models.objects import CompositeObject

    return CompositeObject(
        name=spec.name,
        total_size=list(total),
        geom_types=["box"] * len(pieces),
        geom_sizes=[p.half for p in pieces],
        geom_locations=[p.pos for p in pieces],
        geom_quats=[p.quat for p in pieces],
        geom_names=[p.name for p in pieces],
        rgba=list(spec.rgba),
        density=spec.density,
        locations_relative_to_center=True,
        **extra,
    )


def _table_top(spec: ObjectSpec) -> Any:
    """A slab with the low walls of its rings and slots, one free body (:mod:`skillchain.sim.furniture`).

    Sites ``socket0``, ``socket1``, … mark the sockets on the slab's upward face (a ledge: over it).
    """
    sites = [
        {"name": f"socket{k}", "pos": f"{x} {y} {z}", "size": "0.004", "rgba": "0 1 0 0"}
        for k, (x, y, z) in enumerate(spec.socket_sites())
    ]
    # The bounding box is the slab's, so robosuite's bottom offset stays the slab's.
    return _composite(spec, table_top_pieces(spec), spec.half_extents, sites=sites)


def _pegged_box(spec: ObjectSpec) -> Any:
    """A box with rows of pegs on its x faces (a shelf's side panel), one free body."""
    pieces = pegged_box_pieces(spec)
    extra: dict[str, Any] = {}
    if spec.torsion > 0.0:
        n = len(pieces)
        extra = {"geom_condims": [4] * n, "geom_frictions": [(1.0, spec.torsion, 0.0001)] * n}
    return _composite(spec, pieces, spec.half_extents, **extra)


DRAWER_WALL = 0.03
"""Height (m) of a drawer's sides and back over its floor (a tray behind a full front panel)."""


def drawer_cabinet_mjcf(
    size: tuple[float, ...], rgba: tuple[float, float, float, float], travel: float
) -> str:
    """MJCF of a cabinet with one drawer that slides out towards −x (towards the robot).

    Args:
        size: Half extents ``[x, y, z]`` of the carcass (x is its depth).
        rgba: Colour of the carcass (the drawer is a lighter shade).
        travel: How far the drawer can be pulled out (m).

    The frame origin is the carcass centre. The drawer joint ``drawer`` reads 0 when closed and
    the pulled-out distance (m) when open. The handle is a bar along y, held off the drawer
    front by two posts, with room behind it for a closed gripper to hook into.
    """
    hx, hy, hz = size
    t, dt = DRAWER_PANEL, DRAWER_BOX_PANEL
    dhx, dhy, dhz = drawer_half_extents(size)
    cx = -hx + dhx
    dz = drawer_centre_z(size)
    reach, handle_r, handle_half = HANDLE_REACH, HANDLE_RADIUS, min(0.06, dhy - 0.01)
    hxpos = -dhx - reach  # handle bar, in drawer coordinates
    c, d = shades(rgba)

    carcass = [
        box("floor", (0, 0, -hz + t), (hx, hy, t), c),
        box("top", (0, 0, hz - t), (hx, hy, t), c),
        box("left", (0, -hy + t, 0), (hx, t, hz), c),
        box("right", (0, hy - t, 0), (hx, t, hz), c),
        box("back", (hx - t, 0, 0), (t, hy, hz), c),
    ]
    # The sides and the back rise DRAWER_WALL over the floor, the front panel the full height:
    # the hand is wider across its fingers (~21 cm) than the drawer, and on full-height sides it
    # came to rest with a small box still 3 cm over the floor.
    wz, whz = -dhz + (2 * dt + DRAWER_WALL) / 2, min(dhz, (2 * dt + DRAWER_WALL) / 2)
    drawer = [
        box("d_floor", (0, 0, -dhz + dt), (dhx, dhy, dt), d),
        box("d_front", (-dhx + dt, 0, 0), (dt, dhy, dhz), d),
        box("d_back", (dhx - dt, 0, wz), (dt, dhy, whz), d),
        box("d_left", (0, -dhy + dt, wz), (dhx, dt, whz), d),
        box("d_right", (0, dhy - dt, wz), (dhx, dt, whz), d),
        box(
            "post_l",
            (-dhx - reach / 2, -handle_half, 0),
            (reach / 2, 0.006, 0.006),
            d,
        ),
        box(
            "post_r",
            (-dhx - reach / 2, handle_half, 0),
            (reach / 2, 0.006, 0.006),
            d,
        ),
        f'<geom name="handle" type="capsule" fromto="{hxpos:.5g} {-handle_half:.5g} 0 {hxpos:.5g} '
        f'{handle_half:.5g} 0" size="{handle_r}" rgba="0.2 0.2 0.2 1" {GEOM}/>',
    ]
    body = f"""<body name="drawer" pos="{cx:.5g} 0 {dz:.5g}">
          <joint name="{DRAWER_JOINT}" type="slide" axis="-1 0 0" range="0 {travel:g}" limited="true"
                 damping="5" frictionloss="0.5" armature="0.01"/>
          {INDENT.join(drawer)}
          <site name="handle" pos="{hxpos:.5g} 0 0" size="0.004" rgba="1 0 0 0"/>
          <site name="inside" pos="0 0 {-dhz + 2 * dt:.5g}" size="0.004" rgba="0 1 0 0"/>
        </body>"""
    return fixed_asset("drawer_cabinet", carcass, body, size)


def particle_model(group: ParticlesSpec, index: int) -> Any:
    """Ball ``index`` of a particle group.

    The balls are slippery (friction 0.1), and their geoms take contact priority so that their
    friction, not the container's, applies: with MuJoCo's default (the larger of the two) a
    handful of balls wedge against each other and the wall and never pour out.
    """
    from robosuite.models.objects import BallObject

    ball = BallObject(
        name=f"{group.name}{index}",
        size=[group.radius],
        rgba=list(group.rgba),
        density=group.density,
        friction=[group.friction, 0.001, 0.0001],
    )
    for geom in ball.get_obj().iter("geom"):
        geom.set("priority", "1")
    if group.source is not None:
        # Compiled weightless, so MuJoCo computes gravity compensation at all (it skips it when
        # no body has any); the flow parks and releases it (skillchain.sim.flow).
        ball.get_obj().set("gravcomp", "1")
    return ball


def particle_offsets(host: ObjectSpec, radius: float, count: int) -> np.ndarray:
    """Start positions of ``count`` balls packed in layers inside container ``host``.

    Returns offsets ``(count, 3)`` from the container's centre (upright). Each layer is a ring
    of balls plus one in the middle when the ring leaves room for it.

    Raises:
        SimulationError: The balls do not fit below the container's rim.
    """
    gap = 0.001
    ring = host.inner_radius - radius - gap
    if ring < 0:
        raise SimulationError(f"particles of radius {radius} do not fit into {host.name!r}")
    per_ring = max(1, int(2 * math.pi * ring / (2 * radius + gap))) if ring >= radius else 1
    layer: list[tuple[float, float]] = [(0.0, 0.0)] if per_ring == 1 else []
    if per_ring > 1:
        layer = [
            (ring * math.cos(2 * math.pi * i / per_ring), ring * math.sin(2 * math.pi * i / per_ring))
            for i in range(per_ring)
        ]
        if ring >= 2 * radius + gap:
            layer.append((0.0, 0.0))
    half_h = host.half_height
    out = []
    for i in range(count):
        level, slot = divmod(i, len(layer))
        z = -half_h + host.floor_thickness + radius + gap + level * (2 * radius + gap)
        if z + radius > half_h:
            raise SimulationError(f"{count} particles of radius {radius} overflow {host.name!r}")
        out.append((*layer[slot], z))
    return np.array(out)


def scratch_dir() -> tempfile.TemporaryDirectory[str]:
    """A private folder for a scene's generated MJCF files."""
    return tempfile.TemporaryDirectory(prefix="skillchain-objects-")
