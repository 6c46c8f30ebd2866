"""Small MJCF writers shared by the catalogue's generated fixed assets (the drawer cabinet, the
hinged cabinet, the faucet): colours, primitive geoms with one set of contact parameters, and the
wrapper robosuite's ``MujocoXMLObject`` expects around an asset's bodies."""

from __future__ import annotations

INDENT = "\n          "
"""Joins the lines of a body's contents, as they stand in the wrapper."""
GEOM = 'group="0" solref="0.01 1" solimp="0.95 0.99 0.001" friction="1 0.005 0.0001" density="500"'
"""Contact parameters of every geom of a generated fixed asset: stiff, and little torsion."""


def shades(rgba: tuple[float, ...]) -> tuple[str, str]:
    """An asset's colour, and the lighter shade of its moving part (a drawer, a door)."""
    base = " ".join(f"{v:g}" for v in rgba)
    light = " ".join(f"{min(1.0, v * 0.6 + 0.4):g}" for v in rgba[:3]) + " 1"
    return base, light


def box(name: str, pos: tuple[float, ...], half: tuple[float, ...], colour: str) -> str:
    """A box geom of half extents ``half`` at ``pos`` in its body."""
    p = " ".join(f"{v:.5g}" for v in pos)
    s = " ".join(f"{v:.5g}" for v in half)
    return f'<geom name="{name}" type="box" pos="{p}" size="{s}" rgba="{colour}" {GEOM}/>'


def cylinder(
    name: str, pos: tuple[float, ...], radius: float, half: float, colour: str = "0.2 0.2 0.2 1"
) -> str:
    """An upright cylinder geom at ``pos`` in its body."""
    p = " ".join(f"{v:.5g}" for v in pos)
    size = f"{radius:.5g} {half:.5g}"
    return f'<geom name="{name}" type="cylinder" pos="{p}" size="{size}" rgba="{colour}" {GEOM}/>'


def fixed_asset(model: str, fixed: list[str], moving: str, size: tuple[float, ...]) -> str:
    """A whole asset: the ``fixed`` geoms and the ``moving`` body (with its joint) in the body
    ``object``, and the bottom, top and horizontal-radius sites robosuite places it by.

    Args:
        model: The model's name.
        fixed: Geoms of the part bolted to the table.
        moving: The moving part's ``<body>`` (and any sites of the fixed part), as MJCF.
        size: Half extents ``[x, y, z]`` of the asset's bounding box.
    """
    hx, hy, hz = size[:3]
    return f"""<mujoco model="{model}">
  <compiler angle="radian"/>
  <worldbody>
    <body>
      <body name="object">
        {INDENT.join(fixed)}
        {moving}
      </body>
      <site name="bottom_site" pos="0 0 {-hz:g}" size="0.005" rgba="0 0 0 0"/>
      <site name="top_site" pos="0 0 {hz:g}" size="0.005" rgba="0 0 0 0"/>
      <site name="horizontal_radius_site" pos="{hx:g} {hy:g} 0" size="0.005" rgba="0 0 0 0"/>
    </body>
  </worldbody>
</mujoco>
"""
