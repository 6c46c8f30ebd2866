"""Success predicates on hand-made WorldStates (no simulator)."""

from __future__ import annotations

import math
from collections.abc import Mapping

import numpy as np
import pytest
from pydantic import TypeAdapter, ValidationError

from skillchain.graph.predicates import (
    PREDICATE_TYPES,
    AllOf,
    AnyOf,
    Connected,
    InGripper,
    Inside,
    JointAbove,
    Lifted,
    Near,
    Not,
    On,
    ParticlesIn,
    Predicate,
    Reference,
    Upright,
)
from skillchain.sim.world_state import Pose, WorldState

from .conftest import make_state

TABLE_Z = 0.8
PREDICATE: TypeAdapter[Predicate] = TypeAdapter(Predicate)


def _state(
    objects: Mapping[str, tuple[float, float, float] | Pose],
    extents: dict[str, tuple[float, float, float]],
    pinched: tuple[str, ...] = (),
    particles: np.ndarray | None = None,
) -> WorldState:
    return make_state(
        objects=objects,
        extents=extents,
        finger_contacts={k: (True, True) for k in pinched},
        particles=None if particles is None else {"beads": particles},
    )


def _tilted(pos: tuple[float, float, float], deg: float) -> Pose:
    """A pose at ``pos`` turned by ``deg`` about the world x axis."""
    half = math.radians(deg) / 2
    quat = np.array([math.cos(half), math.sin(half), 0.0, 0.0])
    return Pose(pos=np.array(pos, dtype=float), quat=quat)


# A cup (radius 3 cm, half height 4.5 cm) standing on the table, a pad 1 cm thick next to it.
CUP = {"cup": (0.0, 0.0, TABLE_Z + 0.045)}
EXTENTS = {"cup": (0.03, 0.03, 0.045), "pad": (0.05, 0.05, 0.005), "bowl": (0.08, 0.08, 0.03)}


def test_joint_above() -> None:
    s = make_state(joints={"cabinet/drawer": 0.16})
    assert JointAbove(joint="cabinet/drawer", value=0.15).evaluate(s)
    assert JointAbove(joint="cabinet/drawer", value=0.16).evaluate(s)  # at the value counts
    assert not JointAbove(joint="cabinet/drawer", value=0.17).evaluate(s)


def test_in_gripper_needs_both_fingers() -> None:
    s = _state(CUP, EXTENTS, pinched=("cup",))
    assert InGripper(object="cup").evaluate(s)
    one_finger = make_state(objects=CUP, extents=EXTENTS, finger_contacts={"cup": (True, False)})
    assert not InGripper(object="cup").evaluate(one_finger)


def test_on_rests_bottom_on_top_and_not_held() -> None:
    pad = (0.0, 0.0, TABLE_Z + 0.005)
    resting = (0.01, 0.01, TABLE_Z + 0.01 + 0.045)  # bottom on the pad's top, 1.4 cm off-centre
    on = On(object="cup", support="pad")
    assert on.evaluate(_state({"cup": resting, "pad": pad}, EXTENTS))
    assert not on.evaluate(_state({"cup": resting, "pad": pad}, EXTENTS, pinched=("cup",)))
    hovering = (0.0, 0.0, TABLE_Z + 0.01 + 0.045 + 0.02)
    assert not on.evaluate(_state({"cup": hovering, "pad": pad}, EXTENTS))
    beside = (0.05, 0.0, resting[2])
    assert not on.evaluate(_state({"cup": beside, "pad": pad}, EXTENTS))
    wide = On(object="cup", support="pad", xy_tolerance=0.06)
    assert wide.evaluate(_state({"cup": beside, "pad": pad}, EXTENTS))


def test_inside_container_footprint_and_height() -> None:
    bowl = (0.0, 0.0, TABLE_Z + 0.03)
    extents = {**EXTENTS, "ball": (0.01, 0.01, 0.01)}
    inside = Inside(object="ball", container="bowl")
    assert inside.evaluate(_state({"ball": (0.05, 0.0, TABLE_Z + 0.02), "bowl": bowl}, extents))
    assert not inside.evaluate(_state({"ball": (0.09, 0.0, TABLE_Z + 0.02), "bowl": bowl}, extents))
    assert not inside.evaluate(_state({"ball": (0.0, 0.0, TABLE_Z + 0.07), "bowl": bowl}, extents))


def test_inside_goes_by_the_bottom_so_a_tall_load_standing_in_a_bowl_is_in_it() -> None:
    bowl = (0.0, 0.0, TABLE_Z + 0.03)  # 6 cm tall
    extents = {**EXTENTS, "leg": (0.015, 0.015, 0.07)}
    inside = Inside(object="leg", container="bowl")
    standing = (0.02, 0.0, TABLE_Z + 0.006 + 0.07)  # on the bowl's floor, its centre over the rim
    assert inside.evaluate(_state({"leg": standing, "bowl": bowl}, extents))
    on_rim = (0.02, 0.0, TABLE_Z + 0.06 + 0.07)  # its bottom level with the rim's top
    assert not inside.evaluate(_state({"leg": on_rim, "bowl": bowl}, extents))


def test_near_is_centre_distance() -> None:
    s = _state({"cup": (0.0, 0.0, 0.9), "pad": (0.03, 0.04, 0.9)}, EXTENTS)
    assert Near(object="cup", to="pad", distance=0.05).evaluate(s)
    assert not Near(object="cup", to="pad", distance=0.049).evaluate(s)


def test_lifted_measures_the_bottom_above_the_table() -> None:
    lifted = Lifted(object="cup", height=0.05)
    assert not lifted.evaluate(_state(CUP, EXTENTS))
    assert lifted.evaluate(_state({"cup": (0.0, 0.0, TABLE_Z + 0.045 + 0.05)}, EXTENTS))


def test_upright() -> None:
    s = _state(CUP, EXTENTS)
    assert Upright(object="cup", max_tilt_deg=10.0).evaluate(s)
    tipped = _state({"cup": _tilted(CUP["cup"], 30.0)}, EXTENTS)
    assert not Upright(object="cup", max_tilt_deg=20.0).evaluate(tipped)
    assert Upright(object="cup", max_tilt_deg=35.0).evaluate(tipped)


def test_particles_in_counts_the_share_in_the_container_frame() -> None:
    objects = {"cup": (0.0, 0.0, 1.0), "bowl": (0.3, 0.0, TABLE_Z + 0.03)}
    in_bowl = [(0.3, 0.0, TABLE_Z + 0.02)] * 8
    s = _state(objects, EXTENTS, particles=np.array([*in_bowl, (0.0, 0.0, 1.0), (0.0, 0.0, 1.0)]))
    assert ParticlesIn(group="beads", container="bowl", fraction=0.8).evaluate(s)
    assert not ParticlesIn(group="beads", container="bowl", fraction=0.9).evaluate(s)
    assert ParticlesIn(group="beads", container="cup", fraction=0.2).evaluate(s)
    # Tipped by 90°, the cup's cylinder lies along y: a bead 4 cm off along y is still inside.
    tipped = {**objects, "cup": _tilted(objects["cup"], 90.0)}
    s = _state(tipped, EXTENTS, particles=np.array([(0.0, 0.04, 1.0)]))
    assert ParticlesIn(group="beads", container="cup", fraction=1.0).evaluate(s)
    s = _state(tipped, EXTENTS, particles=np.zeros((0, 3)))
    assert not ParticlesIn(group="beads", container="bowl").evaluate(s)


def test_connected_reads_connections_when_the_state_has_them() -> None:
    s = make_state()
    assert not Connected(a="leg_a", b="top").evaluate(s)  # no connections attribute yet
    s = make_state(connections={frozenset(("top", "leg_a"))})
    assert Connected(a="leg_a", b="top").evaluate(s)
    assert not Connected(a="leg_b", b="top").evaluate(s)


def test_combinators() -> None:
    s = _state(CUP, EXTENTS, pinched=("cup",))
    held, high = InGripper(object="cup"), Lifted(object="cup", height=0.05)
    assert not AllOf(of=(held, high)).evaluate(s)
    assert AnyOf(of=(held, high)).evaluate(s)
    assert Not(of=high).evaluate(s)
    assert not Not(of=held).evaluate(s)


def test_the_lasting_part_drops_held_near_and_lifted() -> None:
    held, high = InGripper(object="cup"), Lifted(object="cup", height=0.05)
    poured = ParticlesIn(group="beads", container="bowl")
    on = On(object="cup", support="pad")
    assert (
        held.lasting() is None
        and high.lasting() is None
        and Near(object="cup", to="bowl", distance=0.1).lasting() is None
    )
    assert poured.lasting() == poured  # a lasting leaf is itself
    assert AllOf(of=(poured, held)).lasting() == poured  # a pour: what it poured lasts
    assert AllOf(of=(held, high)).lasting() is None  # a lift: nothing lasts
    assert AllOf(of=(on, Upright(object="cup", max_tilt_deg=15.0), Not(of=held))).lasting() == AllOf(
        of=(on, Upright(object="cup", max_tilt_deg=15.0))
    )
    assert AnyOf(of=(held, on)).lasting() == on
    assert Not(of=on).lasting() == Not(of=on) and Not(of=held).lasting() is None


def test_parsed_from_data_by_type_with_nested_references() -> None:
    pred = PREDICATE.validate_python(
        {
            "type": "all_of",
            "of": [
                {"type": "particles_in", "group": "beads", "container": "bowl"},
                {"type": "not", "of": {"type": "on", "object": "cup", "support": "pad"}},
                {"type": "joint_above", "joint": "cabinet/drawer", "value": 0.1},
            ],
        }
    )
    assert isinstance(pred, AllOf) and isinstance(pred.of[1], Not)
    assert pred.objects() == {"bowl", "cup", "pad", "cabinet"}  # the joint's object, not the beads
    refs = list(pred.references())
    assert Reference(("of", 0, "group"), "particles", "beads") in refs
    assert Reference(("of", 1, "of", "support"), "object", "pad") in refs
    assert Reference(("of", 2, "joint"), "joint", "cabinet/drawer") in refs


def test_bad_predicates_are_rejected() -> None:
    with pytest.raises(ValidationError, match="does not match any of the expected tags"):
        PREDICATE.validate_python({"type": "eval", "code": "True"})
    with pytest.raises(ValidationError, match="Extra inputs"):
        PREDICATE.validate_python({"type": "on", "object": "a", "support": "b", "tol": 1})
    with pytest.raises(ValidationError):
        PREDICATE.validate_python({"type": "all_of", "of": []})
    with pytest.raises(ValidationError):
        PREDICATE.validate_python({"type": "particles_in", "group": "g", "container": "c", "fraction": 1.5})
    assert set(PREDICATE_TYPES) >= {"on", "all_of", "any_of", "not", "connected"}


def test_predicates_are_frozen() -> None:
    p = InGripper(object="cup")
    with pytest.raises(ValidationError):
        p.object = "bowl"  # type: ignore[misc]
