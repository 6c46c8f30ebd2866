"""Revolute articulations of the catalogue: a cabinet with a hinged door and a faucet.

Both turn about a vertical axis, so a hand pointing down moves them by pushing a pin (a short
upright post) round its hinge; the joint reads 0 shut and grows as it opens (anticlockwise
seen from above, the world's +z). Their geometry lives here as numbers (the sites' offsets at
a joint value, the hinge axis) shared by the MJCF writers below, the kinematic stand-in and
the skills, so the three cannot drift apart.

- ``hinged_cabinet``: a low cabinet whose top covers only its back part; the door is an L (a
  front panel and a flap over the uncovered front part, just above the carcass) hinged at the
  front-left corner. Shut, the flap covers the opening; swung out past ~1.2 rad it uncovers it,
  and an object standing inside the front part can be reached from above. The pin stands on
  the flap near the free edge.
- ``faucet``: a tall column with a spout arm at its top reaching towards the robot (−x) and
  a nozzle pointing down, high enough for the hand and wrist to set a cup down below it (the
  Panda's wrist reaches ~30 cm over its grip site); 6 cm in front of the column and 15 cm to
  its +y side a low valve box carries the lever, whose hinge is the valve, where the robot reaches
  it without passing the column. Water (a particle group with ``source:`` the faucet) leaves
  the nozzle while the valve is open (:mod:`skillchain.sim.flow`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Protocol

import numpy as np

from skillchain.sim.mjcf import INDENT, box, cylinder, fixed_asset, shades

SPOUT_SITE = "spout"
"""A faucet's site at the middle of its nozzle's outlet."""
DOOR_JOINT = "door"
"""Articulation name of a hinged cabinet's door, read as ``<object>/door`` (rad, 0 shut)."""
VALVE_JOINT = "valve"
"""Articulation name of a faucet's lever, read as ``<object>/valve`` (rad, 0 shut)."""
DOOR_RANGE = 1.75
"""How far (rad) a door swings open."""
VALVE_RANGE = 1.6
"""How far (rad) a faucet's lever turns."""
PANEL = 0.008
"""Half thickness (m) of a hinged cabinet's panels."""
CLEARANCE = 0.001
"""Gap (m) between a moving part and the fixed one: the fixed body is welded to the world, so
MuJoCo does not filter their contacts."""
PIN_RADIUS = 0.008
"""Radius (m) of the pin a hand pushes round a hinge."""
PIN_HEIGHT = 0.04
"""Height (m) of the pin over the flap or lever it stands on."""
PIN_INSET = 0.025
"""Distance (m) of a door's pin from the door's free edge."""
VALVE_BOX = (0.03, 0.03, 0.04)
"""Half extents (m) of a faucet's valve box, beside the column on its +y side."""
VALVE_OFFSET = 0.15
"""Distance (m) along +y from a faucet column's axis to its lever's hinge. The Panda's palm is
21 cm wide across its fingers: a lever any nearer the tall column and the palm hits the column
while the fingers push the pin."""
VALVE_AHEAD = 0.06
"""Gap (m) between a faucet column's front face and its valve box: the lever comes nearer the
robot than the column, where the arm reaches down to it (the column itself stands back, behind
the cup under its spout)."""
LEVER_LENGTH = 0.07
"""Distance (m) from a faucet lever's hinge to its pin."""
LEVER_LIFT = 0.008
"""Height (m) of the lever bar's middle over the valve box's top."""
SPOUT_ARM = 0.012
"""Half thickness (m) of a faucet's spout arm and nozzle."""
NOZZLE = 0.015
"""Half length (m) of the nozzle below the spout arm."""


@dataclass(frozen=True)
class Hinge:
    """Where a revolute articulation's parts are, in its object's frame (the body's centre).

    Attributes:
        axis: A point of the (vertical) hinge axis, at the pin's middle height.
        pin: The pin's middle at joint value 0.
    """

    axis: np.ndarray
    pin: np.ndarray

    @property
    def radius(self) -> float:
        """Horizontal distance from the axis to the pin (m)."""
        return float(np.hypot(*(self.pin - self.axis)[:2]))

    def pin_at(self, angle: float) -> np.ndarray:
        """The pin's middle with the joint at ``angle`` (rad), in the object's frame."""
        c, s = math.cos(angle), math.sin(angle)
        dx, dy, dz = self.pin - self.axis
        return self.axis + np.array([c * dx - s * dy, s * dx + c * dy, dz])


def _hinged_body(
    body: str,
    at: str,
    joint: str,
    top: float,
    damping: float,
    geoms: list[str],
    pin: tuple[float, float],
    pin_z: float,
    sites: str,
) -> str:
    """The moving part: a body at ``at`` turning on a vertical hinge ``joint`` (0 to ``top``
    rad) with its ``geoms``, the ``handle`` site at the pin and the ``hinge`` site on the axis
    (both at ``pin_z``), then ``sites`` of the fixed part."""
    return f"""<body name="{body}" pos="{at}">
          <joint name="{joint}" type="hinge" axis="0 0 1" range="0 {top:g}" limited="true"
                 damping="{damping:g}" frictionloss="0.05" armature="0.01"/>
          {INDENT.join(geoms)}
          <site name="handle" pos="{pin[0]:.5g} {pin[1]:.5g} {pin_z:.5g}" size="0.004" rgba="1 0 0 0"/>
          <site name="hinge" pos="0 0 {pin_z:.5g}" size="0.004" rgba="1 0 0 0"/>
        </body>
        {sites}"""


# -- hinged cabinet ------------------------------------------------------------------------------


def door_hinge(size: tuple[float, ...], opening: float) -> Hinge:
    """The door's hinge and pin of a hinged cabinet of carcass half extents ``size`` whose top
    leaves the front ``opening`` (m) uncovered."""
    hx, hy, hz = size[:3]
    pin_z = hz + CLEARANCE + 2 * PANEL + PIN_HEIGHT / 2
    return Hinge(
        axis=np.array([-hx, -hy, pin_z]),
        pin=np.array([-hx + opening / 2, hy - PIN_INSET, pin_z]),
    )


def cabinet_floor(size: tuple[float, ...], opening: float) -> np.ndarray:
    """The middle of a hinged cabinet's floor under its front opening (its ``floor`` site), in
    its frame: what an object placed ``inside:`` it stands on."""
    hx, _, hz = size[:3]
    return np.array([-hx + opening / 2, 0.0, -hz + 2 * PANEL])


def cabinet_headroom(size: tuple[float, ...]) -> float:
    """Height (m) from a hinged cabinet's floor to the top of its carcass: the tallest object
    that stands in its front part with the door shut (the flap lies just above)."""
    return 2 * size[2] - 2 * PANEL


def hinged_cabinet_mjcf(size: tuple[float, ...], rgba: tuple[float, ...], opening: float) -> str:
    """MJCF of a cabinet whose door swings open towards −x about its front-left corner.

    Args:
        size: Half extents ``[x, y, z]`` of the carcass (x is its depth).
        rgba: Colour of the carcass (the door is a lighter shade).
        opening: Depth (m) of the front part its top leaves uncovered (the door's flap covers it).
    """
    hx, hy, hz = size[:3]
    t, c = PANEL, CLEARANCE
    hinge = door_hinge(size, opening)
    ax, ay = hinge.axis[:2]
    col, door_col = shades(rgba)
    carcass = [
        box("floor", (0, 0, -hz + t), (hx, hy, t), col),
        box("back", (hx - t, 0, 0), (t, hy, hz), col),
        box("left", (0, -hy + t, 0), (hx, t, hz), col),
        box("right", (0, hy - t, 0), (hx, t, hz), col),
        box("top", (opening / 2, 0, hz - t), (hx - opening / 2, hy, t), col),
    ]
    # Door coordinates: origin on the hinge axis at the carcass's mid height.
    px, py, _ = hinge.pin - hinge.axis
    pz = float(hinge.pin[2])
    door = [
        box("d_front", (-t - c, hy, c), (t, hy - c, hz - c), door_col),
        box("d_flap", (opening / 2, hy, hz + c + t), (opening / 2 - c, hy - c, t), door_col),
        cylinder("d_pin", (px, py, hz + c + 2 * t + PIN_HEIGHT / 2), PIN_RADIUS, PIN_HEIGHT / 2),
    ]
    floor = cabinet_floor(size, opening)
    sites = f'<site name="floor" pos="{floor[0]:.5g} 0 {floor[2]:.5g}" size="0.004" rgba="0 1 0 0"/>'
    door_body = _hinged_body(
        "door", f"{ax:.5g} {ay:.5g} 0", DOOR_JOINT, DOOR_RANGE, 0.5, door, (px, py), pz, sites
    )
    return fixed_asset("hinged_cabinet", carcass, door_body, size)


# -- faucet --------------------------------------------------------------------------------------


def faucet_hinge(size: tuple[float, ...]) -> Hinge:
    """The lever's hinge and pin of a faucet whose column has half extents ``size``."""
    x, y = valve_box_centre(size)
    top = -size[2] + 2 * VALVE_BOX[2] + CLEARANCE
    pin_z = top + LEVER_LIFT + PIN_HEIGHT / 2
    return Hinge(axis=np.array([x, y, pin_z]), pin=np.array([x, y + LEVER_LENGTH, pin_z]))


def valve_box_centre(size: tuple[float, ...]) -> tuple[float, float]:
    """Where a faucet's valve box stands (x, y from the column's axis): :data:`VALVE_AHEAD` in
    front of the column's front face, :data:`VALVE_OFFSET` to its +y side."""
    return -size[0] - VALVE_AHEAD - VALVE_BOX[0], VALVE_OFFSET


def spout_exit(size: tuple[float, ...], reach: float) -> np.ndarray:
    """The middle of the nozzle's outlet (its ``spout`` site), in the faucet's frame."""
    hx, _, hz = size[:3]
    return np.array([-hx - reach + SPOUT_ARM, 0.0, hz - 2 * SPOUT_ARM - 2 * NOZZLE])


def faucet_footprint(size: tuple[float, ...]) -> list[tuple[float, float, float]]:
    """Circles ``(x, y, radius)`` in the faucet's frame that hold what stands on the table: the
    column and the valve box (the spout overhangs what stands below it, so it is left out)."""
    hx, hy, _ = size[:3]
    bx, by = valve_box_centre(size)
    return [(0.0, 0.0, math.hypot(hx, hy)), (bx, by, math.hypot(VALVE_BOX[0], VALVE_BOX[1]))]


def faucet_mjcf(size: tuple[float, ...], rgba: tuple[float, ...], reach: float) -> str:
    """MJCF of a faucet: a column, a spout arm reaching ``reach`` (m) towards −x from its top
    with a nozzle pointing down, and a valve box on its +y side whose lever turns anticlockwise
    (seen from above) from pointing +y (shut) towards −x.

    Args:
        size: Half extents ``[x, y, z]`` of the column.
        rgba: Colour of the column (the lever is a darker grey).
        reach: How far the spout arm reaches out from the column's front (m).
    """
    hx, hy, hz = size[:3]
    bx, by, bz = VALVE_BOX
    col, _ = shades(rgba)
    a = SPOUT_ARM
    outlet = spout_exit(size, reach)
    fixed = [
        box("column", (0, 0, 0), (hx, hy, hz), col),
        box("arm", (-hx - reach / 2, 0, hz - a), (reach / 2, a, a), col),
        box("nozzle", (outlet[0], 0, hz - 2 * a - NOZZLE), (a, a, NOZZLE), col),
        box("valve_box", (*valve_box_centre(size), -hz + bz), (bx, by, bz), col),
    ]
    hinge = faucet_hinge(size)
    ax, ay, az = hinge.axis
    base = az - PIN_HEIGHT / 2 - LEVER_LIFT  # the lever body's origin: on the valve box's top
    lever_col = "0.25 0.25 0.28 1"
    lever = [
        cylinder("l_hub", (0, 0, LEVER_LIFT), 0.012, LEVER_LIFT, lever_col),
        box("l_bar", (0, LEVER_LENGTH / 2, LEVER_LIFT), (0.006, LEVER_LENGTH / 2, 0.005), lever_col),
        cylinder(
            "l_pin", (0, LEVER_LENGTH, LEVER_LIFT + PIN_HEIGHT / 2), PIN_RADIUS, PIN_HEIGHT / 2, lever_col
        ),
    ]
    pin_z = LEVER_LIFT + PIN_HEIGHT / 2
    sites = f'<site name="{SPOUT_SITE}" pos="{outlet[0]:.5g} 0 {outlet[2]:.5g}" size="0.004" rgba="0 0 1 0"/>'
    lever_body = _hinged_body(
        "lever",
        f"{ax:.5g} {ay:.5g} {base:.5g}",
        VALVE_JOINT,
        VALVE_RANGE,
        0.3,
        lever,
        (0.0, LEVER_LENGTH),
        pin_z,
        sites,
    )
    return fixed_asset("faucet", fixed, lever_body, size)


class _Revolute(Protocol):
    """What :func:`site_offsets` reads of an object spec."""

    @property
    def type(self) -> str: ...
    @property
    def size(self) -> tuple[float, ...]: ...
    @property
    def door_opening(self) -> float: ...
    @property
    def spout_reach(self) -> float: ...


HINGE_TURN = 1.4
"""How far (rad) the oracle of ``open_hinge`` turns a door or lever (its reach is checked that far)."""


def hinge_of(obj: _Revolute) -> Hinge:
    """The hinge and pin of a hinged cabinet's door or a faucet's lever (``obj``: its spec).

    Raises:
        ValueError: ``obj`` is of another type.
    """
    if obj.type == "hinged_cabinet":
        return door_hinge(obj.size, obj.door_opening)
    if obj.type == "faucet":
        return faucet_hinge(obj.size)
    raise ValueError(f"a {obj.type} has no hinge")


def site_offsets(obj: _Revolute) -> dict[str, np.ndarray]:
    """The sites of a hinged cabinet or a faucet (``obj``: its :class:`ObjectSpec`) relative
    to its centre, in its own frame, with its joint at 0; ``{}`` for any other type."""
    if obj.type == "hinged_cabinet":
        hinge = door_hinge(obj.size, obj.door_opening)
        floor = cabinet_floor(obj.size, obj.door_opening)
        return {"handle": hinge.pin, "hinge": hinge.axis, "floor": floor}
    if obj.type == "faucet":
        hinge = faucet_hinge(obj.size)
        return {"handle": hinge.pin, "hinge": hinge.axis, SPOUT_SITE: spout_exit(obj.size, obj.spout_reach)}
    return {}
