"""Writes the catalogue's generated assets into ``assets/`` (one folder per asset).

Run ``python -m skillchain.sim.assets`` after changing a generator in
:mod:`skillchain.sim.objects`; the scenes build the same models from their spec parameters at
run time, so these folders document the default asset and let it be inspected (``simulate``,
MuJoCo's viewer) without skillchain.
"""

from __future__ import annotations

import argparse
import xml.etree.ElementTree as ET
from pathlib import Path
from typing import Any

from skillchain.sim.catalogue import PEG_LENGTH
from skillchain.sim.furniture import SOCKET_HEIGHT, pegged_box_pieces, table_top_pieces
from skillchain.sim.objects import DRAWER_WALL, HANDLE_RADIUS, HANDLE_REACH, articulated_mjcf, object_model
from skillchain.sim.revolute import DOOR_RANGE, LEVER_LENGTH, PIN_HEIGHT, VALVE_RANGE
from skillchain.sim.spec import ObjectSpec, SocketSpec

ASSETS = Path("assets")

_DEFAULTS: dict[str, tuple[ObjectSpec, str]] = {
    "drawer_cabinet": (
        ObjectSpec(
            name="cabinet", type="drawer_cabinet", size=(0.12, 0.12, 0.07), rgba=(0.55, 0.4, 0.3, 1.0)
        ),
        "A carcass of five panels (bottom, top, two sides, back; 16 mm thick) bolted to the table, "
        "with one drawer on a slide joint `drawer` (0 = shut, + = pulled out towards −x, range "
        "0–0.2 m, damping 5, friction loss 0.5): a tray whose sides and back rise "
        f"{DRAWER_WALL * 100:.0f} cm over its floor behind a full-height front panel (the hand, "
        "wider than the drawer, can set a small object down inside). The handle is a bar along y held "
        f"{HANDLE_REACH * 100:.1f} cm off the drawer front (radius {HANDLE_RADIUS * 100:.1f} cm), so "
        "a closed Panda hand can hook behind it without touching the top panel. Sites: `handle` "
        "(bar centre) and `inside` (middle of the drawer floor), both moving with the drawer.",
    ),
    "cup": (
        ObjectSpec(name="cup", type="cup", size=(0.03, 0.045), rgba=(0.85, 0.85, 0.9, 1.0)),
        "An open-top cup: a 1.5 cm floor disc and sixteen 5 mm box walls standing on it, one rigid "
        "body with a free joint. condim 4 with torsional friction 0.03 so that a rim pinch holds "
        "it when tipped. `size` is [outer radius, half height].",
    ),
    "bowl": (
        ObjectSpec(name="bowl", type="bowl", size=(0.08, 0.03), rgba=(0.3, 0.45, 0.8, 1.0)),
        "An open-top bowl, built like the cup (1.5 cm floor, sixteen 5 mm walls). `size` is [outer "
        "radius, half height].",
    ),
    "hinged_cabinet": (
        ObjectSpec(name="cabinet", type="hinged_cabinet", size=(0.1, 0.12, 0.06), rgba=(0.55, 0.4, 0.3, 1.0)),
        "A low cabinet of five panels (bottom, back, two sides, and a top over its back part only; "
        "16 mm thick) bolted to the table, with an L-shaped door on a hinge joint `door` at its "
        f"front-left corner (0 = shut, + = swung open towards −x, range 0–{DOOR_RANGE:g} rad): a front "
        "panel and a flap lying just above the carcass over its front `door_opening` (10 cm). Shut, "
        "the flap covers the front part; swung out past ~1.2 rad it uncovers it, so an object "
        "standing there is reached from above with the hand pointing down. The handle is a pin "
        f"({PIN_HEIGHT * 100:.0f} cm tall) on the flap near the free edge, pushed round the hinge. "
        "Sites: `handle` (the pin's middle) and `hinge` (the axis at the pin's height), both on the "
        "door, and `floor` (the middle of the floor under the opening). `mesh_object.stl` and "
        "`mesh_door.stl` (trimesh) are the visuals; collision is the primitives.",
    ),
    "faucet": (
        ObjectSpec(name="faucet", type="faucet", size=(0.03, 0.03, 0.2), rgba=(0.7, 0.72, 0.75, 1.0)),
        "A faucet bolted to the table: a column, a spout arm at its top reaching `spout_reach` "
        "(16 cm) towards −x with a nozzle pointing down (site `spout`: the outlet's middle), and a "
        f"valve box on the column's +y side carrying a lever on a hinge joint `valve` (0 = shut, "
        f"the lever pointing +y; + = turned anticlockwise seen from above, towards −x; range "
        f"0–{VALVE_RANGE:g} rad). The lever ends {LEVER_LENGTH * 100:.0f} cm from its hinge in a pin "
        "the hand pushes round (sites `handle` and `hinge`). A particle group with `source:` the "
        "faucet flows from the spout while the valve is open (skillchain/sim/flow.py). "
        "`mesh_object.stl` and `mesh_lever.stl` (trimesh) are the visuals; collision is the primitives.",
    ),
    "table_top": (
        ObjectSpec(
            name="top",
            type="table_top",
            size=(0.16, 0.12, 0.012),
            rgba=(0.75, 0.6, 0.4, 1.0),
            socket_radius=0.032,
            socket_inset=0.05,
        ),
        "A table top lying upside down: a slab with a leg socket near each corner of its upward "
        f"face, each a ring of eight low box walls ({SOCKET_HEIGHT * 100:.1f} cm high). Sites "
        "`socket0`…`socket3` (corners "
        "−x−y, +x−y, +x+y, −x+y) mark the socket centres on the slab's face; a scene's "
        "`connections:` weld a leg there. One free body. `mesh.stl` (trimesh) is the visual; "
        "collision is the primitives.",
    ),
    "chair_seat": (
        ObjectSpec(
            name="seat",
            type="table_top",
            size=(0.1, 0.11, 0.012),
            rgba=(0.7, 0.55, 0.38, 1.0),
            sockets=(
                SocketSpec(at=(-0.06, -0.07), size=(0.028,)),
                SocketSpec(at=(0.06, -0.07), size=(0.028,)),
                SocketSpec(at=(0.06, 0.02), size=(0.028,)),
                SocketSpec(at=(-0.06, 0.02), size=(0.028,)),
                SocketSpec(at=(0.0, 0.085), shape="slot", size=(0.075, 0.015)),
            ),
        ),
        "The seat of tasks/chair_assembly.yaml, upside down: a table top whose `sockets:` list four "
        "rings for the legs "
        "and a slot along its rear (+y) edge for the backrest's bottom edge (four low walls round "
        "a rectangle, as high as the rings). Sites `socket0`…`socket4`. One free body.",
    ),
    "shelf_base": (
        ObjectSpec(
            name="base",
            type="table_top",
            size=(0.12, 0.05, 0.012),
            rgba=(0.62, 0.5, 0.36, 1.0),
            sockets=(
                SocketSpec(at=(-0.09, 0.0), shape="slot", size=(0.015, 0.04)),
                SocketSpec(at=(0.09, 0.0), shape="slot", size=(0.015, 0.04)),
                SocketSpec(at=(0.0, 0.0), shape="ledge", height=0.084),
                SocketSpec(at=(0.0, 0.0), shape="ledge", height=0.18),
            ),
        ),
        "The base of tasks/shelf_assembly.yaml: a table top with a slot near each x end for a side "
        "panel, and two ledges "
        "(sites over the middle of the base, nothing on the slab) where boards come to rest on the "
        "side panels' pegs. Sites `socket0`…`socket3`. One free body.",
    ),
    "side_panel": (
        ObjectSpec(
            name="side",
            type="box",
            size=(0.006, 0.03, 0.09),
            rgba=(0.66, 0.52, 0.36, 1.0),
            pegs=(0.08,),
        ),
        "A shelf's side panel: a box with a row of pegs 8 cm up (small boxes sticking "
        f"{PEG_LENGTH * 100:.0f} cm out of both x faces, two a row), for boards to rest on. One free "
        "body.",
    ),
    "rack": (
        ObjectSpec(name="rack", type="rack", size=(0.009, 0.04, 0.012), rgba=(0.35, 0.35, 0.38, 1.0)),
        "A rack bolted to the table that holds a panel upright: a base plate and four walls round "
        "a slot (`size` is the slot's inner half extents and the walls' half height). Site `floor`: "
        "the plate's top in the middle of the slot, where a panel placed `inside:` the rack stands.",
    ),
    "table_leg": (
        ObjectSpec(name="leg", type="cylinder", size=(0.015, 0.07), rgba=(0.8, 0.65, 0.45, 1.0)),
        "A table leg: a cylinder standing upright, its connector the centre of its bottom face. "
        "`mesh.stl` (trimesh) is the visual; collision is the cylinder.",
    ),
}

_MESHED = ("table_top", "chair_seat", "shelf_base", "side_panel", "table_leg")
_MESHED_BODIES = ("hinged_cabinet", "faucet", "rack")
"""Articulated assets: one visual mesh per body (the fixed part, the door or lever)."""


def _mesh(spec: ObjectSpec) -> Any:
    """A trimesh visual of a furniture part (a slab with its sockets, a pegged panel, or a leg)."""
    import trimesh

    if spec.type == "cylinder":
        return trimesh.creation.cylinder(radius=spec.size[0], height=2 * spec.size[1], sections=48)
    pieces = table_top_pieces(spec) if spec.type == "table_top" else pegged_box_pieces(spec)
    parts = []
    for p in pieces:
        mesh = trimesh.creation.box(extents=[2 * v for v in p.half])
        mesh.apply_transform(trimesh.transformations.rotation_matrix(p.yaw, (0, 0, 1)))
        mesh.apply_translation(p.pos)
        parts.append(mesh)
    return trimesh.util.concatenate(parts)


def _primitive_mesh(geom: ET.Element) -> Any:
    """The trimesh of one MJCF box or cylinder geom, placed where the geom is in its body."""
    import trimesh

    size = [float(v) for v in geom.get("size", "").split()]
    if geom.get("type") == "box":
        mesh = trimesh.creation.box(extents=[2 * v for v in size])
    else:
        mesh = trimesh.creation.cylinder(radius=size[0], height=2 * size[1], sections=32)
    mesh.apply_translation([float(v) for v in geom.get("pos", "0 0 0").split()])
    return mesh


def _with_body_meshes(xml: str, out: Path) -> str:
    """``xml`` with a visual mesh per body (``mesh_<body>.stl``, the union of the body's
    primitives, written into ``out``) and the primitives moved to group 3 (collision only,
    hidden in MuJoCo's viewer by default)."""
    import trimesh

    root = ET.fromstring(xml)
    asset = ET.Element("asset")
    for body in root.iter("body"):
        geoms = [g for g in body.findall("geom") if g.get("type") in ("box", "cylinder")]
        if not geoms:
            continue
        name = body.get("name", "")
        trimesh.util.concatenate([_primitive_mesh(g) for g in geoms]).export(out / f"mesh_{name}.stl")
        ET.SubElement(asset, "mesh", name=f"{name}_mesh", file=f"mesh_{name}.stl")
        for g in geoms:
            g.set("group", "3")
        ET.SubElement(
            body,
            "geom",
            type="mesh",
            mesh=f"{name}_mesh",
            group="1",
            contype="0",
            conaffinity="0",
            rgba=geoms[0].get("rgba", "0.5 0.5 0.5 1"),
            mass="1e-8",
        )
    root.insert(1, asset)
    ET.indent(root)
    return ET.tostring(root, encoding="unicode") + "\n"


def _mjcf(spec: ObjectSpec, workdir: Path, meshed: bool) -> str:
    if spec.fixed:
        xml = articulated_mjcf(spec)
        return _with_body_meshes(xml, workdir) if spec.type in _MESHED_BODIES else xml
    body = object_model(spec, workdir).get_obj()
    asset = ""
    if meshed:
        # Visual from the mesh: the primitives' visual copies go, a mesh geom takes their place.
        for geom in list(body.iter("geom")):
            if geom.get("group") == "1":
                body.remove(geom)
        colour = " ".join(f"{v:g}" for v in spec.rgba)
        ET.SubElement(
            body,
            "geom",
            type="mesh",
            mesh=f"{spec.name}_mesh",
            group="1",
            contype="0",
            conaffinity="0",
            rgba=colour,
            mass="1e-8",
        )
        asset = f'  <asset>\n    <mesh name="{spec.name}_mesh" file="mesh.stl"/>\n  </asset>\n'
    ET.indent(body)
    inner = ET.tostring(body, encoding="unicode")
    return f'<mujoco model="{spec.type}">\n{asset}  <worldbody>\n{inner}\n  </worldbody>\n</mujoco>\n'


def write(root: Path = ASSETS) -> list[Path]:
    """Writes ``<root>/<asset>/model.xml`` and ``README.md`` for every generated asset."""
    written = []
    for folder, (spec, text) in _DEFAULTS.items():
        out = root / folder
        out.mkdir(parents=True, exist_ok=True)
        meshed = folder in _MESHED
        if meshed:
            _mesh(spec).export(out / "mesh.stl")
        (out / "model.xml").write_text(_mjcf(spec, out, meshed))
        half = ", ".join(f"{v:g}" for v in spec.size)
        (out / "README.md").write_text(
            f"# {folder}\n\nGenerated by `python -m skillchain.sim.assets` from "
            f"`skillchain/sim/objects.py` (do not edit by hand).\n\n{text}\n\n"
            f"- Default size (`size:` in a scene spec): [{half}] m.\n"
            f"- Origin: the centre of the bounding box; it rests on the table with its bottom at "
            f"z = −{spec.half_height:g} m.\n"
            + (
                "- Collision: box and cylinder primitives (group 3); the meshes are drawn.\n"
                if folder in _MESHED_BODIES
                else "- Collision: box, cylinder and capsule primitives only; the same geoms are drawn.\n"
            )
        )
        written.append(out)
    return written


def main() -> None:
    """Regenerates the assets folder."""
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--root", type=Path, default=ASSETS)
    for path in write(ap.parse_args().root):
        print(f"wrote {path}/")


if __name__ == "__main__":
    main()
