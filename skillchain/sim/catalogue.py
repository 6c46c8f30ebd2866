"""What the object catalogue offers, in one table: each type's size fields, sites and joints.

The scene spec validates against it (how many size values a type takes, which sites an object
offers), skills name the kinds their roles accept with its words (a type, or a site kind such as
``table_top/socket``), and ``skillchain objects`` prints it. The models themselves are built in
:mod:`skillchain.sim.objects`.
"""

from __future__ import annotations

import re
from dataclasses import dataclass

import numpy as np

from skillchain.sim.revolute import DOOR_JOINT, DOOR_RANGE, SPOUT_SITE, VALVE_JOINT, VALVE_RANGE

DRAWER_JOINT = "drawer"
"""Articulation name of a drawer cabinet, read as ``<object>/drawer``."""
DRAWER_PANEL = 0.008
"""Half thickness (m) of a drawer cabinet's carcass panels."""
DRAWER_BOX_PANEL = 0.005
"""Half thickness (m) of its drawer's panels."""


def drawer_half_extents(size: tuple[float, ...]) -> tuple[float, float, float]:
    """Half extents of a drawer cabinet's drawer box (outside its panels) for the carcass half
    extents ``size``: it fits inside the carcass with clearance (the carcass is welded to the
    world, so MuJoCo does not filter drawer-carcass contacts), its front flush with the carcass
    front."""
    hx, hy, hz = size[:3]
    return hx - DRAWER_PANEL - 0.0015, hy - 2 * DRAWER_PANEL - 0.003, hz - 2 * DRAWER_PANEL - 0.004


def drawer_centre_z(size: tuple[float, ...]) -> float:
    """Height of a drawer cabinet's drawer box centre over the carcass centre (just above the
    carcass floor)."""
    _, _, dhz = drawer_half_extents(size)
    return -size[2] + 2 * DRAWER_PANEL + dhz + 0.001


def drawer_floor_z(size: tuple[float, ...]) -> float:
    """Height of the top of a drawer's floor (its ``inside`` site) over the carcass centre."""
    _, _, dhz = drawer_half_extents(size)
    return drawer_centre_z(size) - dhz + 2 * DRAWER_BOX_PANEL


def in_drawer(local: np.ndarray, size: tuple[float, ...]) -> np.ndarray:
    """Which points ``(n, 3)``, given in the drawer's frame relative to the middle of its floor's
    top (its ``inside`` site), lie in the drawer: within its sides, from its floor up to its
    front panel's top (the carcass's inside when shut)."""
    dhx, dhy, dhz = drawer_half_extents(size)
    inner_x, inner_y = dhx - 2 * DRAWER_BOX_PANEL, dhy - 2 * DRAWER_BOX_PANEL
    height = 2 * dhz - 2 * DRAWER_BOX_PANEL
    return np.asarray(
        (np.abs(local[:, 0]) < inner_x)
        & (np.abs(local[:, 1]) < inner_y)
        & (local[:, 2] >= -0.005)
        & (local[:, 2] < height)
    )


def drawer_headroom(size: tuple[float, ...]) -> float:
    """Height (m) from a drawer's floor to the underside of its cabinet's top panel: the
    tallest object that stands in the drawer as it slides in."""
    return size[2] - 2 * DRAWER_PANEL - drawer_floor_z(size)


CYLINDER_TORSIONAL_FRICTION = 0.03
"""Torsional friction (m, six times MuJoCo's default) a cylinder's contacts get unless its spec
says otherwise: pinched, it touches the fingers' flat pads along two lines only, and with point
contacts and no torsional friction it pivots freely about the pinch axis (a wide cylinder swung
20° in the hand and was let go tilted; a box's faces touch the pads in patches and hold)."""

SOCKETS = 4
"""A table top has by default a leg socket near each corner: sites ``<top>/socket0`` …
``socket3`` (its ``sockets:`` may list others: rings, slots for panels, ledges for boards)."""
PEG_LENGTH = 0.02
"""How far (m) the pegs of a box with ``pegs:`` stick out of its x faces."""
PEG_HALF = (0.004, 0.004)
"""A peg's half extents across (y) and up (z) (m)."""
PEG_INSET = 0.012
"""Distance (m) of a row's two pegs from the box's y edges."""
RACK_WALL = 0.006
"""Half thickness (m) of a rack's walls, round the slot its size gives."""
RACK_PLATE = 0.003
"""Half thickness (m) of a rack's base plate."""


def rack_half_extents(size: tuple[float, ...]) -> tuple[float, float, float]:
    """Half extents of a rack's bounding box for its ``size`` (the slot's inner half extents and
    the walls' half height): the walls round the slot, on the base plate."""
    ix, iy, hz = size[:3]
    return ix + 2 * RACK_WALL, iy + 2 * RACK_WALL, hz + RACK_PLATE


SOCKET_SITE = "socket"
"""The name of a table top's socket sites, before their number (``socket0``)."""
FLOOR_SITE = "floor"
"""A container's (cup, bowl) site at the middle of its floor's top: what a load placed on the
container stands on (``<bowl>/floor``)."""


@dataclass(frozen=True)
class JointKind:
    """A joint an object type has, read as ``<object>/<name>`` in predicates and states.

    Attributes:
        name: The joint's name.
        kind: ``slide`` (metres) or ``hinge`` (radians).
        range: What its value spans, in words.
    """

    name: str
    kind: str
    range: str


@dataclass(frozen=True)
class ObjectKind:
    """One type of the catalogue.

    Attributes:
        type: Its ``type:`` in a scene spec.
        summary: What it is, in a line.
        size: The meaning of each value of ``size:``, in order.
        sites: Named points a skill may bind (``<object>/<site>``).
        joints: Its articulations.
        fixed: Bolted to the table (posed when the scene is built), not free.
        container: Open-topped: particles and objects can go inside.
    """

    type: str
    summary: str
    size: tuple[str, ...]
    sites: tuple[str, ...] = ()
    joints: tuple[JointKind, ...] = ()
    fixed: bool = False
    container: bool = False


CATALOGUE: dict[str, ObjectKind] = {
    k.type: k
    for k in (
        ObjectKind("box", "a solid box", ("half x (m)", "half y (m)", "half z (m)")),
        ObjectKind("cylinder", "a solid upright cylinder (a table leg)", ("radius (m)", "half height (m)")),
        ObjectKind("ball", "a solid ball", ("radius (m)",)),
        ObjectKind(
            "cup",
            "an open-top cylinder of thin walls, pinched at its rim",
            ("outer radius (m)", "half height (m)"),
            sites=(FLOOR_SITE,),
            container=True,
        ),
        ObjectKind(
            "bowl",
            "a wide open-top container, too wide for the hand",
            ("outer radius (m)", "half height (m)"),
            sites=(FLOOR_SITE,),
            container=True,
        ),
        ObjectKind(
            "drawer_cabinet",
            "a cabinet with one drawer that pulls out towards the robot",
            ("carcass half depth x (m)", "half width y (m)", "half height z (m)"),
            sites=("handle", "inside"),
            joints=(JointKind(DRAWER_JOINT, "slide", "0 (shut) to drawer_travel (m)"),),
            fixed=True,
            container=True,
        ),
        ObjectKind(
            "hinged_cabinet",
            "a low cabinet whose door (a front panel and a flap over the front of its top) swings "
            "open towards the robot about its front-left corner",
            ("carcass half depth x (m)", "half width y (m)", "half height z (m)"),
            sites=("handle", "hinge", FLOOR_SITE),
            joints=(JointKind(DOOR_JOINT, "hinge", f"0 (shut) to {DOOR_RANGE:g} (rad)"),),
            fixed=True,
            container=True,
        ),
        ObjectKind(
            "faucet",
            "a column with a spout reaching towards the robot and a lever beside it (the valve)",
            ("column half x (m)", "column half y (m)", "column half height z (m)"),
            sites=("handle", "hinge", SPOUT_SITE),
            joints=(JointKind(VALVE_JOINT, "hinge", f"0 (shut) to {VALVE_RANGE:g} (rad)"),),
            fixed=True,
        ),
        ObjectKind(
            "table_top",
            "a slab lying upside down with a leg socket (a ring) near each corner, or the sockets "
            "its sockets: list (rings, slots for panels, ledges for boards)",
            ("half x (m)", "half y (m)", "half z (m)"),
            sites=tuple(f"{SOCKET_SITE}{i}" for i in range(SOCKETS)),
        ),
        ObjectKind(
            "rack",
            "a low frame bolted to the table that holds a panel upright in its slot",
            ("slot inner half x (m)", "slot inner half y (m)", "walls' half height (m)"),
            sites=(FLOOR_SITE,),
            fixed=True,
        ),
    )
}
"""Every object type, by name."""


def joint_names(obj: str, obj_type: str) -> list[str]:
    """The articulations of object ``obj`` of type ``obj_type``, as predicates read them
    (``cabinet/drawer``)."""
    return [f"{obj}/{j.name}" for j in CATALOGUE[obj_type].joints]


REVOLUTE_TYPES = tuple(t for t, k in CATALOGUE.items() if any(j.kind == "hinge" for j in k.joints))
"""The types whose articulation turns about a hinge (what ``open_hinge`` and ``close_hinge`` move)."""


def site_kind(owner_type: str, site: str) -> str:
    """The kind of site ``site`` of an object of ``owner_type`` (``table_top/socket`` for
    ``socket2``: the sockets are one kind), in the words skills' ``accepts`` use."""
    return owner_type + "/" + re.sub(r"[0-9]+$", "", site)


def socket_index(target: str) -> int | None:
    """The socket a binding names (``top/socket2``: 2), or None (``pad``, ``cabinet/inside``)."""
    _, sep, site = target.rpartition("/")
    found = re.fullmatch(SOCKET_SITE + r"([0-9]+)", site) if sep else None
    return int(found.group(1)) if found else None


def is_socket(target: str) -> bool:
    """Whether a binding (``top/socket2``, ``pad``) names a socket site."""
    return socket_index(target) is not None
