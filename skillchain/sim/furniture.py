"""Furniture parts as box geoms: a table top's sockets (rings, slots, ledges), a panel's pegs, and
the rack that holds a panel upright.

One description per part, as a list of :class:`Piece` boxes, serves the simulated model (a
robosuite composite body, or the rack's MJCF), the kinematic stand-in's sites and the visual
meshes of ``assets/``. Every insertion is from above with the hand pointing down: a leg's foot
into a ring, a panel's bottom edge into a slot, a board onto a ledge (the pegs of two side
panels standing in slots either side of it).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from skillchain.sim.catalogue import (
    PEG_HALF,
    PEG_INSET,
    PEG_LENGTH,
    RACK_PLATE,
    RACK_WALL,
    rack_half_extents,
)
from skillchain.sim.mjcf import INDENT, box, fixed_asset, shades
from skillchain.sim.spec import ObjectSpec, SocketSpec

SOCKET_WALL = 0.004
"""Half thickness (m) of a ring's or a slot's walls."""
SOCKET_HEIGHT = 0.012
"""Height (m) of a ring's or a slot's walls over the slab."""
RING_WALLS = 8
"""Box walls round a ring socket."""


@dataclass(frozen=True)
class Piece:
    """One box of a part, in the part's own frame.

    Attributes:
        name: The geom's name.
        half: Half extents.
        pos: Centre.
        yaw: Turn about the vertical (rad).
    """

    name: str
    half: tuple[float, float, float]
    pos: tuple[float, float, float]
    yaw: float = 0.0

    @property
    def quat(self) -> tuple[float, float, float, float]:
        """The turn as a quaternion (w, x, y, z)."""
        return (math.cos(self.yaw / 2), 0.0, 0.0, math.sin(self.yaw / 2))


def _ring(k: int, top: ObjectSpec, sock: SocketSpec) -> list[Piece]:
    """The eight low walls of ring socket ``k``."""
    hz = top.size[2]
    r = top.ring_radius(sock) + SOCKET_WALL
    half_w = r * math.sin(math.pi / RING_WALLS) * 1.1  # a little overlap closes the seams
    out = []
    for i in range(RING_WALLS):
        a = 2 * math.pi * i / RING_WALLS
        pos = (sock.at[0] + r * math.cos(a), sock.at[1] + r * math.sin(a), hz + SOCKET_HEIGHT / 2)
        out.append(Piece(f"ring{k}_{i}", (SOCKET_WALL, half_w, SOCKET_HEIGHT / 2), pos, a))
    return out


def _slot(k: int, top: ObjectSpec, sock: SocketSpec) -> list[Piece]:
    """The four low walls of slot socket ``k``: two along x, two along y, round its inner
    rectangle."""
    hz = top.size[2]
    ix, iy = sock.size
    x, y, z = sock.at[0], sock.at[1], hz + SOCKET_HEIGHT / 2
    w, h = SOCKET_WALL, SOCKET_HEIGHT / 2
    return [
        Piece(f"slot{k}_xn", (w, iy + 2 * w, h), (x - ix - w, y, z)),
        Piece(f"slot{k}_xp", (w, iy + 2 * w, h), (x + ix + w, y, z)),
        Piece(f"slot{k}_yn", (ix, w, h), (x, y - iy - w, z)),
        Piece(f"slot{k}_yp", (ix, w, h), (x, y + iy + w, z)),
    ]


def table_top_pieces(top: ObjectSpec) -> list[Piece]:
    """A table top: the slab, and the walls of its rings and slots (a ledge has none)."""
    out = [Piece("slab", (top.size[0], top.size[1], top.size[2]), (0.0, 0.0, 0.0))]
    for k, sock in enumerate(top.socket_specs()):
        if sock.shape == "ring":
            out += _ring(k, top, sock)
        elif sock.shape == "slot":
            out += _slot(k, top, sock)
    return out


def pegged_box_pieces(part: ObjectSpec) -> list[Piece]:
    """A box with rows of pegs: per row, two pegs sticking ``PEG_LENGTH`` out of each x face,
    ``PEG_INSET`` in from its y edges (a side panel a board rests on)."""
    hx, hy, hz = part.size
    out = [Piece("body", (hx, hy, hz), (0.0, 0.0, 0.0))]
    py, pz = PEG_HALF
    for r, height in enumerate(part.pegs):
        z = -hz + height
        for side in (-1, 1):
            for j, y in enumerate((-hy + PEG_INSET, hy - PEG_INSET)):
                x = side * (hx + PEG_LENGTH / 2)
                tag = "n" if side < 0 else "p"
                out.append(Piece(f"peg{r}{tag}{j}", (PEG_LENGTH / 2, py, pz), (x, y, z)))
    return out


def rack_pieces(size: tuple[float, ...]) -> list[Piece]:
    """A rack, in the frame of its bounding box's centre: a base plate and four walls round the
    slot. A panel stands on the plate with its bottom edge between the walls."""
    ix, iy, hz = size[:3]
    bx, by, bz = rack_half_extents(size)
    w = RACK_WALL
    z = -bz + 2 * RACK_PLATE + hz
    return [
        Piece("plate", (bx, by, RACK_PLATE), (0.0, 0.0, -bz + RACK_PLATE)),
        Piece("wall_xn", (w, by, hz), (-ix - w, 0.0, z)),
        Piece("wall_xp", (w, by, hz), (ix + w, 0.0, z)),
        Piece("wall_yn", (ix, w, hz), (0.0, -iy - w, z)),
        Piece("wall_yp", (ix, w, hz), (0.0, iy + w, z)),
    ]


def rack_floor_z(size: tuple[float, ...]) -> float:
    """Height of a rack's plate top (its ``floor`` site) over its centre."""
    return -rack_half_extents(size)[2] + 2 * RACK_PLATE


def rack_mjcf(size: tuple[float, ...], rgba: tuple[float, ...]) -> str:
    """The MJCF of a rack bolted to the table (``size``: see :func:`rack_pieces`)."""
    colour, _ = shades(rgba)
    geoms = [box(p.name, p.pos, p.half, colour) for p in rack_pieces(size)]
    site = f'<site name="floor" pos="0 0 {rack_floor_z(size):.5g}" size="0.004" rgba="0 1 0 0"/>'
    return fixed_asset("rack", geoms, INDENT.join([site]), rack_half_extents(size))
