"""carry and place predicates and oracle branches on hand-made states."""

from __future__ import annotations

import numpy as np
import pytest

from skillchain.skills.carry import Carry, CarryParams
from skillchain.skills.place import Place, PlaceParams

from .conftest import make_state

PAD = (0.1, 0.1, 0.805)


def _state(cube, fingers=(True, True), vel=(0.0, 0.0, 0.0), eef=None):  # type: ignore[no-untyped-def]
    s = make_state(eef=eef or (cube[0], cube[1], cube[2]), objects={"cube": cube, "pad": PAD})
    object.__setattr__(s, "finger_contacts", {"cube": fingers, "pad": (False, False)})
    object.__setattr__(
        s, "extents", {"cube": np.array([0.02, 0.02, 0.02]), "pad": np.array([0.05, 0.05, 0.005])}
    )
    object.__setattr__(s, "object_vel", {"cube": np.array(vel), "pad": np.zeros(3)})
    return s


def test_carry_success_over_target_at_height() -> None:
    c = Carry({"object": "cube", "to": "pad"}, CarryParams(), 60, clearance=0.05)
    # pad top 0.81, clearance 0.05, half height 0.02 -> centre at 0.88
    assert c.succeeded(_state((0.11, 0.1, 0.88)))
    assert not c.succeeded(_state((0.16, 0.1, 0.88)))  # 6 cm off horizontally
    assert not c.succeeded(_state((0.11, 0.1, 0.88), fingers=(True, False)))
    assert c.failed(_state((0.0, 0.0, 0.9), fingers=(False, False)))
    a = c.oracle(_state((0.0, 0.1, 0.88)))
    assert a[0] > 0 and c.to_controller(a)[3] == 1.0


def test_place_success_needs_release_rest_and_alignment() -> None:
    p = Place({"object": "cube", "on": "pad"}, PlaceParams(), 60)
    resting = (0.1, 0.1, 0.81 + 0.02)
    assert p.succeeded(_state(resting, fingers=(False, False)))
    assert not p.succeeded(_state(resting, fingers=(True, False)))  # still touching
    assert not p.succeeded(_state(resting, fingers=(False, False), vel=(0.0, 0.0, -0.3)))  # falling
    assert not p.succeeded(_state((0.1, 0.1, 0.9), fingers=(False, False)))  # in the air
    assert p.failed(_state((0.3, 0.1, 0.83), fingers=(False, False)))  # dropped beside


def test_place_oracle_lowers_then_releases() -> None:
    p = Place({"object": "cube", "on": "pad"}, PlaceParams(), 60)
    high = p.oracle(_state((0.1, 0.1, 0.9)))
    assert high[2] < 0 and high[3] > 0  # lower, holding
    low = p.oracle(_state((0.1, 0.1, 0.835)))
    assert low[3] < 0  # open


def test_place_oracle_releases_where_the_hand_stalls_just_short() -> None:
    p = Place({"object": "cube", "on": "pad"}, PlaceParams(release_height=0.008), 60)
    short = _state((0.1, 0.1, 0.81 + 0.02 + 0.012))  # bottom 12 mm above the pad
    assert p.oracle(short)[3] < 0  # the hand is not going lower (arm at full reach): open
    object.__setattr__(short, "eef_vel", np.array([0.0, 0.0, -0.05]))
    a = p.oracle(short)
    assert a[2] < 0 and a[3] > 0  # still on its way down: keep lowering


def test_place_foot_follows_a_leaning_object() -> None:
    import math

    lean = math.radians(15.0)  # about the world y axis: the top leans to +x, the foot to -x
    tilted = _state((0.1, 0.1, 0.9))
    quat = np.array([math.cos(lean / 2), 0.0, math.sin(lean / 2), 0.0])
    object.__setattr__(tilted.objects["cube"], "quat", quat)
    centre = Place({"object": "cube", "on": "pad"}, PlaceParams(), 60)._gap(tilted)
    foot = Place({"object": "cube", "on": "pad"}, PlaceParams(foot=True), 60)._gap(tilted)
    assert abs(centre[0]) < 1e-9  # straight below the centre: over the target
    assert foot[0] == pytest.approx(0.02 * math.sin(lean))  # the foot is 5 mm to -x of it
    assert foot[2] == pytest.approx(centre[2] - 0.02 * (1 - math.cos(lean)))


def test_carry_oracle_can_hold_its_height_until_over_the_target() -> None:
    far_below = _state((-0.1, 0.1, 0.95))  # 20 cm from the pad, above the carrying height
    default = Carry({"object": "cube", "to": "pad"}, CarryParams(), 60, clearance=0.05)
    held = Carry({"object": "cube", "to": "pad"}, CarryParams(oracle_descends_far=False), 60, clearance=0.05)
    assert default.oracle(far_below)[2] < 0  # goes down on the way
    a = held.oracle(far_below)
    assert a[2] == 0.0 and a[0] > 0  # sideways only
    assert held.oracle(_state((0.12, 0.1, 0.95)))[2] < 0  # over the target: down
