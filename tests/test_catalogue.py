"""The object catalogue without MuJoCo: spec rules, particle packing, lazy contact views."""

from __future__ import annotations

import math

import numpy as np
import pytest
from pydantic import ValidationError

from skillchain.errors import SimulationError
from skillchain.sim.catalogue import is_socket
from skillchain.sim.contacts import ArrayMapping, BodyContacts, ContactTable, FingerContacts, GeomTables
from skillchain.sim.objects import DRAWER_WALL, drawer_cabinet_mjcf, particle_offsets
from skillchain.sim.spec import ObjectSpec, SceneSpec

CUP = {"name": "cup", "type": "cup", "size": [0.03, 0.045]}


def test_particles_must_start_in_a_container() -> None:
    with pytest.raises(ValidationError, match="must name a cup or bowl"):
        SceneSpec.model_validate(
            {
                "objects": [{"name": "box", "type": "box", "size": [0.02] * 3}],
                "particles": [{"name": "beads", "inside": "box"}],
            }
        )
    SceneSpec.model_validate({"objects": [CUP], "particles": [{"name": "beads", "inside": "cup"}]})


def test_fixed_objects_get_a_pose_drawn_from_their_placement() -> None:
    cab = ObjectSpec.model_validate(
        {
            "name": "cab",
            "type": "drawer_cabinet",
            "size": [0.12, 0.12, 0.07],
            "placement": {"x": [0.0, 0.1], "y": [-0.1, 0.1], "yaw": [-0.2, 0.2]},
        }
    )
    assert cab.fixed and cab.varies
    posed = cab.sample(np.random.default_rng(0))
    x, y, yaw = posed.pose  # type: ignore[misc]
    assert 0.0 <= x <= 0.1 and -0.1 <= y <= 0.1 and -0.2 <= yaw <= 0.2
    still = ObjectSpec.model_validate({**CUP})
    assert not still.fixed and not still.varies and still.sample(np.random.default_rng(0)) is still


def test_particles_pack_inside_below_the_rim() -> None:
    cup = ObjectSpec.model_validate(CUP)
    off = particle_offsets(cup, 0.005, 10)
    assert off.shape == (10, 3)
    assert np.all(np.hypot(off[:, 0], off[:, 1]) + 0.005 <= cup.inner_radius + 1e-9)
    assert np.all(off[:, 2] - 0.005 >= -cup.half_height + cup.floor_thickness)
    # no two balls overlap
    d = np.linalg.norm(off[:, None] - off[None], axis=-1) + np.eye(10)
    assert d.min() >= 0.01 - 1e-9
    with pytest.raises(SimulationError, match="overflow"):
        particle_offsets(cup, 0.01, 200)


def test_drawer_mjcf_has_the_sites_and_joint_robosuite_needs() -> None:
    xml = drawer_cabinet_mjcf((0.12, 0.12, 0.07), (0.5, 0.4, 0.3, 1.0), 0.2)
    for needle in (
        'name="object"',
        'name="drawer"',
        'type="slide"',
        'range="0 0.2"',
        'name="handle"',
        "bottom_site",
        "top_site",
        "horizontal_radius_site",
    ):
        assert needle in xml


def test_contacts_decode_body_pairs_and_finger_touches_lazily() -> None:
    tables = GeomTables(
        body=[0, 1, 2, 3],
        body_name=["table", "left", "right", "cup"],
        finger_side=[0, 1, 2, 0],
        object_body={"cup": 3},
    )
    table = ContactTable(np.array([[1, 3], [3, 2], [0, 3]]), tables)
    assert "decoded" not in table.__dict__  # nothing decoded until asked
    contacts, fingers = BodyContacts(table), FingerContacts(table)
    assert frozenset(("table", "cup")) in contacts and len(contacts) == 3
    assert fingers["cup"] == (True, True) and dict(fingers) == {"cup": (True, True)}
    none = FingerContacts(ContactTable(np.zeros((0, 2), dtype=int), tables))
    assert none.get("cup") == (False, False) and none.get("bowl", (False, False)) == (False, False)


def test_array_mapping_reads_named_values() -> None:
    m = ArrayMapping(np.array([0.5, -1.0]), {"a": 0, "cab/drawer": 1})
    assert m["cab/drawer"] == -1.0 and dict(m) == {"a": 0.5, "cab/drawer": -1.0}
    assert math.isclose(sum(m.values()), -0.5)


def test_is_socket_names_a_table_tops_socket_sites_only() -> None:
    assert is_socket("top/socket0") and is_socket("table/socket3")
    assert not is_socket("pad") and not is_socket("cabinet/inside") and not is_socket("top/socketx")


def test_an_object_too_tall_for_the_drawer_is_an_error() -> None:
    cabinet = {"name": "cabinet", "type": "drawer_cabinet", "size": [0.12, 0.12, 0.07]}

    def scene(cup: dict[str, object]) -> SceneSpec:
        return SceneSpec.model_validate({"objects": [cabinet, {**cup, "placement": {"inside": "cabinet"}}]})

    scene(CUP)  # the kitchen's cup, 9 cm tall
    with pytest.raises(ValidationError, match=r"'cup' is 10\.0 cm tall, but at most 9\.4 cm stands"):
        scene({**CUP, "size": [0.03, 0.05]})
    tall_variant = {"type": "cup", "size_low": [0.03, 0.04], "size_high": [0.03, 0.05]}
    with pytest.raises(ValidationError, match="jam the drawer"):
        scene({**CUP, "variants": [tall_variant]})


def test_the_drawer_is_a_tray_behind_a_full_front() -> None:
    xml = drawer_cabinet_mjcf((0.12, 0.12, 0.07), (0.5, 0.4, 0.3, 1.0), 0.2)
    half = {
        name: float(xml.split(f'name="{name}"')[1].split('size="')[1].split('"')[0].split()[2])
        for name in ("d_front", "d_left", "d_right", "d_back")
    }
    assert half["d_front"] == pytest.approx(0.05)  # the full 10 cm: it carries the handle
    for side in ("d_left", "d_right", "d_back"):
        assert 2 * half[side] == pytest.approx(DRAWER_WALL + 0.01)  # the floor panel and 3 cm
