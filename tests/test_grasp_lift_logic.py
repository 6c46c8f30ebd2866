"""grasp and lift predicates, rewards and oracle branches on hand-made states."""

from __future__ import annotations

import numpy as np
import pytest
from pydantic import ValidationError

from skillchain.sim.world_state import WorldState
from skillchain.skills.grasp import DEEP_DEPTH, RIM_DEPTH, Grasp, GraspParams
from skillchain.skills.lift import MAX_HEIGHT, MIN_HEIGHT, OVER, Lift, LiftParams, clearing_height

from .conftest import make_state

CUBE = (0.0, 0.0, 0.82)


def _state(eef, cube=CUBE, fingers=(False, False), opening=0.04, extents=(0.02, 0.02, 0.02)):  # type: ignore[no-untyped-def]
    return make_state(
        eef=eef,
        objects={"cube": cube},
        gripper=(opening / 2, -opening / 2),
        finger_contacts={"cube": fingers},
        extents={"cube": extents},
    )


def _grasp() -> Grasp:
    params = GraspParams(depth=0.02, xy_tolerance=0.008, xy_gain=1.0)
    return Grasp({"object": "cube"}, params, 60, object_start=np.array(CUBE))


def test_grasp_success_needs_pinch_and_rise() -> None:
    g = _grasp()
    up = (CUBE[0], CUBE[1], CUBE[2] + 0.025)
    assert g.succeeded(_state(eef=up, cube=up, fingers=(True, True)))
    assert not g.succeeded(_state(eef=up, cube=up, fingers=(True, False)))
    assert not g.succeeded(_state(eef=CUBE, fingers=(True, True)))


def test_grasp_failures() -> None:
    g = _grasp()
    assert g.failed(_state(eef=CUBE, cube=(0.08, 0.0, 0.82)))  # pushed away
    assert g.failed(_state(eef=CUBE, opening=0.001))  # closed on nothing
    assert not g.failed(_state(eef=CUBE))


def test_grasp_depth_tolerance_fails_a_pinch_held_elsewhere() -> None:
    # grasp point: 1 cm below the top of a 4 cm cube lifted 2.5 cm (top at 0.865)
    g = Grasp(
        {"object": "cube"},
        GraspParams(depth=0.01, depth_tolerance=0.005),
        60,
        object_start=np.array(CUBE),
    )
    cube = (CUBE[0], CUBE[1], CUBE[2] + 0.025)
    on_depth = _state(eef=(cube[0], cube[1], cube[2] + 0.012), cube=cube, fingers=(True, True))
    assert g.depth_error(on_depth) == pytest.approx(0.002)
    assert g.succeeded(on_depth) and not g.failed(on_depth)
    too_deep = _state(eef=cube, cube=cube, fingers=(True, True))  # pinched at the centre
    assert not g.succeeded(too_deep) and g.failed(too_deep)
    assert _grasp().succeeded(too_deep)  # without a tolerance any pinch will do


def test_grasp_oracle_backs_off_a_fingertip_on_the_rim() -> None:
    g = _grasp()
    s = _state(eef=(0.004, 0.0, 0.87), fingers=(True, False))  # 3 cm above the grasp point
    a = g.oracle(s)
    assert a[2] > 0 and a[0] < 0 and a[3] < 0  # up, re-centre, open
    near = g.oracle(_state(eef=(0.0, 0.0, 0.825), fingers=(True, False)))
    assert near[3] > 0  # at depth: finish closing


def test_grasp_oracle_phases() -> None:
    g = _grasp()
    far = g.oracle(_state(eef=(0.1, 0.0, 0.9)))
    assert far[0] < 0 and far[3] < 0  # move towards the object with the hand open
    above = g.oracle(_state(eef=(0.0, 0.0, 0.88)))
    assert above[2] < 0 and above[3] < 0  # descend, open
    at = g.oracle(_state(eef=CUBE))
    assert at[3] > 0  # close
    held = g.oracle(_state(eef=CUBE, fingers=(True, True)))
    assert held[2] > 0 and held[3] > 0  # raise while closed


def test_grasp_reward_terms_nonpositive_until_success() -> None:
    g = _grasp()
    r, terms = g.reward(_state(eef=(0.1, 0.1, 1.0)))
    assert r <= 0 and all(v <= 0 for v in terms.values())


def test_grasp_initiation_needs_open_empty_hand() -> None:
    g = _grasp()
    assert g.can_start(_state(eef=(0.0, 0.0, 0.9)))
    assert not g.can_start(_state(eef=CUBE, fingers=(True, True)))
    assert not g.can_start(_state(eef=CUBE, opening=0.0))


def test_lift_success_failure_and_oracle() -> None:
    lift = Lift({"object": "cube"}, LiftParams(), 40, CUBE[2], np.array(CUBE[:2]), height=0.15)
    high = (0.0, 0.0, CUBE[2] + 0.16)
    assert lift.succeeded(_state(eef=high, cube=high, fingers=(True, True)))
    assert not lift.succeeded(_state(eef=high, cube=high, fingers=(False, True)))
    assert lift.failed(_state(eef=CUBE, fingers=(False, False)))
    low = _state(eef=CUBE, fingers=(True, True))
    assert lift.can_start(low) and lift.oracle(low)[2] > 0
    assert lift.to_controller(np.zeros(3))[3] == 1.0  # gripper stays closed


def test_lift_oracle_rises_straight_up_from_where_it_started() -> None:
    start = _state(eef=CUBE, fingers=(True, True))
    lift = Lift.for_episode({"object": "cube"}, LiftParams(), 40, start, np.random.default_rng(0))
    drifted = (CUBE[0] - 0.02, CUBE[1], CUBE[2] + 0.05)  # the OSC let the hand slide 2 cm to -x
    a = lift.oracle(_state(eef=drifted, cube=drifted, fingers=(True, True)))
    assert a[0] > 0 and a[1] == 0.0 and a[2] > 0  # back over the start while rising


def _scene(post_height: float, *, drawer: bool = False) -> WorldState:
    """A 4 cm cube just grasped (2 cm up) beside a standing post ``post_height`` tall (a leg),
    and, with ``drawer``, a cabinet 40 cm tall with a drawer joint."""
    table = 0.8
    lifted = (0.0, 0.0, table + 0.02 + 0.02)
    objects = {"cube": lifted, "post": (0.1, 0.0, table + post_height / 2)}
    extents = {"cube": (0.02, 0.02, 0.02), "post": (0.015, 0.015, post_height / 2)}
    joints = {}
    if drawer:
        objects["cabinet"] = (-0.2, 0.2, table + 0.2)
        extents["cabinet"] = (0.1, 0.1, 0.2)
        joints["cabinet/drawer"] = 0.0
    return make_state(
        eef=lifted, objects=objects, extents=extents, joints=joints, finger_contacts={"cube": (True, True)}
    )


def test_automatic_lift_clears_the_tallest_free_object_and_no_less_than_the_minimum() -> None:
    short, tall = _scene(0.08), _scene(0.20)
    assert clearing_height(short, "cube", 0.02) == MIN_HEIGHT  # an 8 cm post is cleared anyway
    # The cube's bottom rests on the table (0.8); lifted, it must pass OVER above the 20 cm post.
    assert clearing_height(tall, "cube", 0.02) == pytest.approx(0.20 + OVER)
    assert clearing_height(_scene(0.60), "cube", 0.02) == MAX_HEIGHT  # out of reach: capped
    # A drawer cabinet is furniture the carry goes into, not over.
    assert clearing_height(_scene(0.08, drawer=True), "cube", 0.02) == MIN_HEIGHT
    rng = np.random.default_rng(0)
    auto = Lift.for_episode({"object": "cube"}, LiftParams(), 40, tall, rng)
    assert auto.height == pytest.approx(0.20 + OVER)
    fixed = Lift.for_episode({"object": "cube"}, LiftParams(height=0.1), 40, tall, rng)
    assert fixed.height == 0.1  # an explicit height is kept as given
    # Raised to MIN_HEIGHT above its support, the cube is not done next to the tall post.
    up = (0.0, 0.0, 0.8 + 0.02 + MIN_HEIGHT)
    state = make_state(
        eef=up,
        objects={"cube": up},
        extents={"cube": (0.02, 0.02, 0.02)},
        finger_contacts={"cube": (True, True)},
    )
    assert not auto.succeeded(state) and fixed.succeeded(state)


def test_grasp_depth_range_draws_each_episode_and_moves_the_grasp_point() -> None:
    params = GraspParams(depth_range=(0.005, 0.015))
    big = _state(eef=(0.0, 0.0, 0.9), extents=(0.02, 0.02, 0.04))
    rng = np.random.default_rng(0)
    grasps = [Grasp.for_episode({"object": "cube"}, params, 60, big, rng) for _ in range(20)]
    depths = np.array([g.p.depth for g in grasps])
    assert depths.min() >= 0.005 and depths.max() <= 0.015 and depths.std() > 0.001
    heights = np.array([g.grasp_point(big)[2] for g in grasps])
    np.testing.assert_allclose(heights, CUBE[2] + 0.04 - depths)
    # Without a range, the fixed depth is used.
    fixed = Grasp.for_episode({"object": "cube"}, GraspParams(depth=0.01), 60, big, rng)
    assert fixed.p.depth == 0.01


def test_default_depth_pinches_a_cup_by_its_rim_and_a_leg_deep() -> None:
    # No params: the rim of a wide object (pour needs the palm clear), 3 cm down a narrow one.
    cup = _state(eef=(0.0, 0.0, 0.9), extents=(0.03, 0.03, 0.045))
    leg = _state(eef=(0.0, 0.0, 0.9), extents=(0.015, 0.015, 0.07))
    rng = np.random.default_rng(0)
    assert Grasp.for_episode({"object": "cube"}, GraspParams(), 60, cup, rng).p.depth == RIM_DEPTH
    assert Grasp.for_episode({"object": "cube"}, GraspParams(), 60, leg, rng).p.depth == DEEP_DEPTH
    assert RIM_DEPTH < DEEP_DEPTH


def test_grasp_depth_range_must_be_ordered() -> None:
    with pytest.raises(ValidationError, match="depth_range"):
        GraspParams(depth_range=(0.03, 0.01))


def test_grasp_depth_range_min_width_keeps_narrow_objects_at_depth() -> None:
    params = GraspParams(depth=0.03, depth_range=(0.005, 0.015), depth_range_min_width=0.05)
    wide = _state(eef=(0.0, 0.0, 0.9), extents=(0.03, 0.03, 0.04))  # 6 cm: a cup
    narrow = _state(eef=(0.0, 0.0, 0.9), extents=(0.015, 0.015, 0.08))  # 3 cm: a leg
    rng = np.random.default_rng(0)
    assert 0.005 <= Grasp.for_episode({"object": "cube"}, params, 60, wide, rng).p.depth <= 0.015
    assert Grasp.for_episode({"object": "cube"}, params, 60, narrow, rng).p.depth == 0.03


def test_grasp_starts_only_from_a_hand_near_its_object() -> None:
    g = _grasp()
    assert g.can_start(_state(eef=(0.01, -0.01, 0.82 + 0.02 + 0.06)))  # where reach leaves it
    assert not g.can_start(_state(eef=(0.10, 0.0, 0.88)))  # above another object: reach again
    assert not g.can_start(_state(eef=(0.0, 0.0, 0.82 + 0.02 + 0.20)))  # high above: reach again
    assert not g.can_start(_state(eef=(0.0, 0.0, 0.86), opening=0.01))  # the hand is not open


def _under_spout(
    spout_height: float,
    column_xy: tuple[float, float] = (0.18, 0.0),
    outlet_xy: tuple[float, float] = (0.0, 0.0),
) -> WorldState:
    """A cup-sized cube just grasped (2 cm up) at the origin, and a faucet whose spout's outlet
    is ``spout_height`` over the table at ``outlet_xy``, its column at ``column_xy``."""
    table = 0.8
    lifted = (0.0, 0.0, table + 0.02 + 0.02)
    objects = {"cube": lifted, "faucet": (*column_xy, table + 0.28)}
    extents = {"cube": (0.02, 0.02, 0.02), "faucet": (0.03, 0.03, 0.28)}
    sites = {"faucet/spout": (*outlet_xy, table + spout_height)}
    return make_state(
        eef=lifted,
        objects=objects,
        extents=extents,
        sites=sites,
        joints={"faucet/valve": 0.0},
        finger_contacts={"cube": (True, True)},
    )


def test_automatic_lift_under_a_spout_keeps_the_wrist_below_it() -> None:
    from skillchain.skills.lift import HEADROOM_MARGIN, MIN_RISE, WRIST_RISE, headroom_height

    state = _under_spout(0.45)
    # The grip site rises by (height - lifted) from 0.84; the wrist WRIST_RISE over it stays
    # HEADROOM_MARGIN under the spout at 1.25.
    expected = 1.25 - HEADROOM_MARGIN - WRIST_RISE - 0.84 + 0.02
    assert headroom_height(state, "cube", 0.02) == pytest.approx(expected)
    assert clearing_height(state, "cube", 0.02) == pytest.approx(expected)
    assert expected < MIN_HEIGHT  # lower than any lift without the spout
    # A spout so low that the wrist cannot rise at all under it: the lift still raises 2 cm.
    assert clearing_height(_under_spout(0.30), "cube", 0.02) == pytest.approx(0.02 + MIN_RISE)
    # Beside the spout's arm: its column 40 cm off, the outlet 22 cm off.
    aside = _under_spout(0.45, column_xy=(0.0, 0.40), outlet_xy=(0.0, 0.22))
    assert headroom_height(aside, "cube", 0.02) is None
    assert clearing_height(aside, "cube", 0.02) == MIN_HEIGHT
