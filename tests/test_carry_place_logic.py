"""carry and place predicates and oracle branches on hand-made states."""

from __future__ import annotations

import math

import numpy as np
import pytest

from skillchain.sim.world_state import Pose
from skillchain.skills.carry import Carry, CarryParams
from skillchain.skills.place import Place, PlaceParams

from .conftest import make_state

PAD = (0.1, 0.1, 0.805)


def _state(  # type: ignore[no-untyped-def]
    cube,
    fingers=(True, True),
    vel=(0.0, 0.0, 0.0),
    eef=None,
    *,
    lean=0.0,
    eef_vel=(0.0, 0.0, 0.0),
    gripper=(0.04, -0.04),
):
    """The cube at ``cube``, ``lean`` degrees tilted, held by ``fingers``, above the pad."""
    return make_state(
        eef=eef or (cube[0], cube[1], cube[2]),
        objects={"cube": Pose(pos=np.array(cube, dtype=float), quat=_lean(lean)), "pad": PAD},
        gripper=gripper,
        eef_vel=eef_vel,
        object_vel={"cube": vel},
        finger_contacts={"cube": fingers, "pad": (False, False)},
        extents={"cube": (0.02, 0.02, 0.02), "pad": (0.05, 0.05, 0.005)},
    )


def _lean(deg):  # type: ignore[no-untyped-def]
    lean = math.radians(deg)  # about the world y axis: the top leans to +x
    return np.array([math.cos(lean / 2), 0.0, math.sin(lean / 2), 0.0])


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
    p = Place({"object": "cube", "on": "pad"}, PlaceParams(clear=None), 60)  # ends on the release
    resting = (0.1, 0.1, 0.81 + 0.02)
    assert p.succeeded(_state(resting, fingers=(False, False)))
    assert not p.succeeded(_state(resting, fingers=(True, False)))  # still touching
    assert not p.succeeded(_state(resting, fingers=(False, False), vel=(0.0, 0.0, -0.3)))  # falling
    assert not p.succeeded(_state((0.1, 0.1, 0.9), fingers=(False, False)))  # in the air
    assert p.failed(_state((0.3, 0.1, 0.83), fingers=(False, False)))  # dropped beside


def test_place_with_clear_ends_only_once_the_hand_is_over_the_object() -> None:
    p = Place({"object": "cube", "on": "pad"}, PlaceParams(), 60)  # clear: 0.02, the default
    resting = (0.1, 0.1, 0.81 + 0.02)  # its top at 0.85
    assert not p.succeeded(_state(resting, fingers=(False, False), eef=(0.1, 0.1, 0.84)))  # around it
    assert p.succeeded(_state(resting, fingers=(False, False), eef=(0.1, 0.1, 0.875)))
    _, low = p.reward(_state(resting, fingers=(False, False), eef=(0.1, 0.1, 0.84)))
    _, held = p.reward(_state(resting, eef=(0.1, 0.1, 0.84)))
    assert low["clear"] == -0.25 and held["clear"] == 0.0  # rise only once let go
    assert (
        "clear"
        not in Place({"object": "cube", "on": "pad"}, PlaceParams(clear=None), 60).reward(_state(resting))[1]
    )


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
    lowering = _state((0.1, 0.1, 0.81 + 0.02 + 0.012), eef_vel=(0.0, 0.0, -0.05))
    a = p.oracle(lowering)
    assert a[2] < 0 and a[3] > 0  # still on its way down: keep lowering


def test_place_foot_follows_a_leaning_object() -> None:
    lean = math.radians(15.0)  # the top leans to +x, the foot to -x
    tilted = _state((0.1, 0.1, 0.9), lean=15.0)
    centre = Place({"object": "cube", "on": "pad"}, PlaceParams(), 60)._gap(tilted)
    foot = Place({"object": "cube", "on": "pad"}, PlaceParams(foot=True), 60)._gap(tilted)
    assert abs(centre[0]) < 1e-9  # straight below the centre: over the target
    assert foot[0] == pytest.approx(0.02 * math.sin(lean))  # the foot is 5 mm to -x of it
    assert foot[2] == pytest.approx(centre[2] - 0.02 * (1 - math.cos(lean)))


def test_place_measures_the_foot_by_default_only_into_a_socket() -> None:
    assert Place({"object": "leg", "on": "top/socket2"}, PlaceParams(), 60).foot
    assert not Place({"object": "cube", "on": "pad"}, PlaceParams(), 60).foot
    assert not Place({"object": "leg", "on": "top/socket2"}, PlaceParams(foot=False), 60).foot


def test_carry_holds_its_height_until_over_the_target_by_default() -> None:
    far_below = _state((-0.1, 0.1, 0.95))  # 20 cm from the pad, above the carrying height
    held = Carry({"object": "cube", "to": "pad"}, CarryParams(), 60, clearance=0.05)  # the default
    descends = Carry(
        {"object": "cube", "to": "pad"}, CarryParams(oracle_descends_far=True), 60, clearance=0.05
    )
    assert descends.oracle(far_below)[2] < 0  # a straight line: goes down on the way
    a = held.oracle(far_below)
    assert a[2] == 0.0 and a[0] > 0  # sideways only
    assert held.oracle(_state((0.12, 0.1, 0.95)))[2] < 0  # over the target: down


def test_carry_reward_charges_a_descent_far_from_the_target_only() -> None:
    held = Carry({"object": "cube", "to": "pad"}, CarryParams(), 60, clearance=0.05)
    straight = Carry(
        {"object": "cube", "to": "pad"}, CarryParams(oracle_descends_far=True), 60, clearance=0.05
    )
    sinking = _state((-0.1, 0.1, 0.95), eef_vel=(0.2, 0.0, -0.25))
    _, terms = held.reward(sinking)
    assert terms["travel"] == pytest.approx(-0.5)  # 0.25 m/s down of the 0.5 that costs 1
    assert straight.reward(sinking)[1]["travel"] == 0.0
    assert held.reward(_state((-0.1, 0.1, 0.95), eef_vel=(0.2, 0.0, 0.0)))[1]["travel"] == 0.0
    over = _state((0.12, 0.1, 0.95), eef_vel=(0.0, 0.0, -0.25))
    assert held.reward(over)[1]["travel"] == 0.0  # over the target it may go down


def test_carry_aim_offset_moves_the_carry_point_off_the_target() -> None:
    s = _state((0.1, 0.1, 0.9))
    rng = np.random.default_rng(0)
    off = CarryParams(aim_offset=(0.05, 0.2), aim_fraction=1.0)
    for _ in range(20):
        c = Carry.for_episode({"object": "cube", "to": "pad"}, off, 60, s, rng)
        r = float(np.hypot(*(c.carry_point(s)[:2] - np.array(PAD[:2]))))
        assert 0.05 <= r <= 0.2
    never = CarryParams(aim_offset=(0.05, 0.2), aim_fraction=0.0)
    c = Carry.for_episode({"object": "cube", "to": "pad"}, never, 60, s, rng)
    np.testing.assert_allclose(c.carry_point(s)[:2], PAD[:2])
    with pytest.raises(ValueError, match="aim_offset"):
        CarryParams(aim_offset=(0.2, 0.05))


def test_carry_without_aim_offset_draws_as_before() -> None:
    # Specs without aim_offset keep their random streams (and so their benchmarks).
    s = _state((0.1, 0.1, 0.9))
    a, b = np.random.default_rng(3), np.random.default_rng(3)
    c = Carry.for_episode({"object": "cube", "to": "pad"}, CarryParams(), 60, s, a)
    assert c.clearance == b.uniform(0.05, 0.10) and a.random() == b.random()


def test_place_oracle_keeps_holding_a_load_that_loses_contact_for_a_step() -> None:
    p = Place({"object": "cube", "on": "pad"}, PlaceParams(), 60)
    # Closed on the 4 cm cube.
    slipping = _state((0.1, 0.1, 0.9), fingers=(False, False), gripper=(0.02, -0.02))
    a = p.oracle(slipping)
    assert a[2] < 0 and a[3] > 0  # still lowering, still closed
    let_go = _state((0.1, 0.1, 0.9), fingers=(False, False), gripper=(0.04, -0.04))  # open: really let go
    assert p.oracle(let_go)[3] < 0


def test_place_oracle_moves_over_at_half_speed_and_hovers_down() -> None:
    p = Place({"object": "cube", "on": "pad"}, PlaceParams(), 60)
    far_high = p.oracle(_state((-0.1, 0.1, 1.0)))  # 20 cm off, bottom 17 cm above the pad
    assert far_high[0] == pytest.approx(0.5) and far_high[2] < 0  # half speed, coming down
    far_low = p.oracle(_state((-0.1, 0.1, 0.85)))  # bottom 2 cm above: below the hover height
    assert far_low[2] > 0 and far_low[3] > 0  # back up to it, still holding
    near = p.oracle(_state((0.07, 0.1, 0.9)))  # 3 cm off: the final approach holds its height
    assert near[0] == pytest.approx(1.0) and near[2] == 0.0


def test_carry_aim_angle_keeps_the_offset_toward_the_robot() -> None:
    s = _state((0.1, 0.1, 0.9))
    rng = np.random.default_rng(1)
    back = CarryParams(aim_offset=(0.05, 0.2), aim_fraction=1.0, aim_angle_deg=(120.0, 240.0))
    for _ in range(50):
        c = Carry.for_episode({"object": "cube", "to": "pad"}, back, 60, s, rng)
        dx, dy = c.carry_point(s)[:2] - np.array(PAD[:2])
        assert dx <= -0.5 * np.hypot(dx, dy) + 1e-9  # within 60° of -x, the robot's side
    with pytest.raises(ValueError, match="aim_angle_deg"):
        CarryParams(aim_offset=(0.05, 0.2), aim_angle_deg=(240.0, 120.0))


def test_place_oracle_steers_a_swinging_load_by_the_hand() -> None:
    p = Place({"object": "cube", "on": "pad"}, PlaceParams(), 60)
    # The hand is over the pad; the load hangs 2 cm to +x of it.
    still = _state((0.12, 0.1, 0.9), eef=(0.1, 0.1, 0.93))
    assert p.oracle(still)[0] < -0.5  # at rest it is where it is: bring it over
    swinging = _state((0.12, 0.1, 0.9), eef=(0.1, 0.1, 0.93), vel=(0.3, 0.0, 0.0))
    assert abs(p.oracle(swinging)[0]) < 1e-9  # swinging: the hand is over, chasing would pump it
    low = _state((0.1, 0.1, 0.835), vel=(0.3, 0.0, 0.0))
    assert p.oracle(low)[3] > 0  # low enough to let go, but swinging: hold on until it is still


def test_place_oracle_pivots_a_tilted_load_upright_before_letting_go() -> None:
    p = Place({"object": "cube", "on": "pad"}, PlaceParams(), 60)
    # 35° tilted (the 4 cm cube tips at 45°) with its lowest edge on the pad: its centre is
    # h cos + r sin = 2.8 cm above the pad's top.
    down = _state((0.1, 0.1, 0.81 + 0.028), lean=35.0)
    a = p.oracle(down)
    assert a[0] < 0 and a[3] > 0  # hand back over the bottom (-x), still holding
    high = _state((0.1, 0.1, 0.9), lean=35.0)
    assert p.oracle(high)[2] < 0  # first down to the pad
    assert p.oracle(_state((0.1, 0.1, 0.81 + 0.023), lean=15.0))[3] < 0  # far from tipping: open
    upright = _state((0.1, 0.1, 0.81 + 0.02))
    assert p.oracle(upright)[3] < 0  # upright on the pad: open


def test_place_oracle_lifts_a_load_set_down_off_the_target_and_moves_it_over() -> None:
    p = Place({"object": "cube", "on": "pad"}, PlaceParams(), 60)
    beside = _state((0.13, 0.1, 0.83))  # on the pad's top, 3 cm off its centre
    a = p.oracle(beside)
    assert a[0] < 0 and a[2] > 0 and a[3] > 0  # up, over, still holding
    assert p.oracle(_state((0.115, 0.1, 0.83)))[3] < 0  # 1.5 cm off: near enough, let go


def test_place_on_a_bowl_goes_down_onto_its_floor_and_carry_stays_over_its_rim() -> None:
    bowl = (0.1, 0.1, 0.83)  # 6 cm tall, its floor's top 6 mm over the table at 0.80
    floor = np.array([0.1, 0.1, 0.806])

    def in_bowl(z: float, fingers: tuple[bool, bool] = (False, False)):  # type: ignore[no-untyped-def]
        return make_state(
            eef=(0.1, 0.1, z + 0.05),
            objects={"cube": (0.1, 0.1, z), "bowl": bowl},
            object_vel={"cube": (0.0, 0.0, 0.0)},
            finger_contacts={"cube": fingers, "bowl": (False, False)},
            extents={"cube": (0.02, 0.02, 0.02), "bowl": (0.08, 0.08, 0.03)},
            sites={"bowl/floor": tuple(floor)},
        )

    p = Place({"object": "cube", "on": "bowl"}, PlaceParams(), 80)
    assert p.succeeded(in_bowl(0.806 + 0.02))  # resting on the floor
    assert not p.succeeded(in_bowl(0.86 + 0.02))  # level with the rim: not in it
    # the policy sees the rim 5.4 cm over the floor (a bowl's floor looks like a pad without it)
    assert p.observe(in_bowl(0.9))[-1] == pytest.approx(0.86 - 0.806, abs=1e-6)
    on_pad = Place({"object": "cube", "on": "pad"}, PlaceParams(), 80)
    assert on_pad.observe(_state((0.1, 0.1, 0.9)))[-1] == 0.0
    c = Carry({"object": "cube", "to": "bowl"}, CarryParams(), 60, clearance=0.05)
    assert c.carry_point(in_bowl(0.9))[2] == pytest.approx(0.86 + 0.05 + 0.02)  # over the rim


def test_place_oracle_brings_a_load_over_a_bowls_rim_not_through_it() -> None:
    bowl = (0.1, 0.1, 0.83)  # 6 cm tall: its rim at 0.86, its floor's top at 0.806
    ext = {"cube": (0.02, 0.02, 0.02), "bowl": (0.08, 0.08, 0.03), "pad": (0.05, 0.05, 0.005)}

    def beside(target: str, bottom: float):  # type: ignore[no-untyped-def]
        z = bottom + 0.02  # the cube's centre
        return make_state(
            eef=(-0.05, 0.1, z),
            objects={"cube": (-0.05, 0.1, z), "bowl": bowl, "pad": (0.1, 0.1, 0.805)},
            finger_contacts={"cube": (True, True)},
            extents=ext,
            sites={"bowl/floor": (0.1, 0.1, 0.806)},
        )

    into = Place({"object": "cube", "on": "bowl"}, PlaceParams(), 80)
    # 15 cm off, the bottom 6 cm over the floor (5 cm is the hover over a pad) and at the rim:
    # it rises to 3 cm over the rim before it goes in (at 5 cm over the floor a leg's foot
    # caught the rim and was knocked out of the pinch).
    assert into.oracle(beside("bowl", 0.866))[2] > 0
    assert into.oracle(beside("bowl", 0.895))[2] < 0  # 3.5 cm over the rim: down to 3
    onto = Place({"object": "cube", "on": "pad"}, PlaceParams(), 80)
    assert onto.oracle(beside("pad", 0.866))[2] < 0  # 5.6 cm over a pad: down to 5


def test_place_keeps_the_hand_opening_once_the_load_is_set_down() -> None:
    p = Place({"object": "cube", "on": "pad"}, PlaceParams(), 60)
    close = np.array([0.0, 0.0, 0.0, 1.0])
    resting = (0.1, 0.1, 0.81 + 0.02)
    # set down, one finger still touching: a close is turned into an open, the motion kept
    moved = np.array([0.3, -0.2, 0.5, 1.0])
    assert list(p.command(moved, _state(resting, fingers=(True, False)))) == [0.3, -0.2, 0.5, -1.0]
    # in the air, off the target or tilted: the policy's close stands
    assert p.command(close, _state((0.1, 0.1, 0.9)))[3] == 1.0
    assert p.command(close, _state(resting, vel=(0.0, 0.3, 0.0)))[3] == -1.0  # shaken where it stands
    assert p.command(close, _state((0.3, 0.1, 0.83)))[3] == 1.0
    assert p.command(close, _state(resting, lean=30.0))[3] == 1.0  # tilted: it may pivot it up
    # other skills pass the action through to the controller
    c = Carry({"object": "cube", "to": "pad"}, CarryParams(), 60, clearance=0.05)
    assert list(c.command(close, _state(resting))) == list(c.to_controller(close))


def _seat_state(standing: dict[str, tuple[float, float]], leg_at: tuple[float, float] = (-0.05, 0.25)):  # type: ignore[no-untyped-def]
    """An upturned seat (top at z 0.824) with two sockets, legs 14 cm tall standing in it at
    ``standing`` (x, y), and ``leg`` held 15 cm up at ``leg_at``."""
    seat_top = 0.824
    objects: dict[str, tuple[float, float, float]] = {"seat": (0.0, 0.0, 0.812), "leg": (*leg_at, 0.95)}
    extents = {"seat": (0.1, 0.11, 0.012), "leg": (0.015, 0.015, 0.07)}
    for name, (x, y) in standing.items():
        objects[name] = (x, y, seat_top + 0.07)
        extents[name] = (0.015, 0.015, 0.07)
    return make_state(
        objects=objects,
        extents=extents,
        sites={"seat/socket0": (-0.06, -0.07, seat_top), "seat/socket3": (-0.06, 0.02, seat_top)},
        finger_contacts={"leg": (True, True)},
    )


def test_crossed_parts_sees_a_standing_leg_on_the_way_but_not_one_beside_the_target() -> None:
    from skillchain.skills.carry import crossed_parts

    bottom = 0.824 + 0.05  # the load's bottom at a 5 cm carry over the socket
    # The mirrored chair: a leg stands in the near socket 3; leg carried from +y to socket 0.
    crossing = _seat_state({"near": (-0.06, 0.02)})
    assert crossed_parts(crossing, "leg", "seat/socket0", bottom) == ["near"]
    # Lower than the carried load's bottom: nothing in the way.
    assert crossed_parts(crossing, "leg", "seat/socket0", 0.824 + 0.15) == []
    # A leg 12 cm to the side of the target socket (the shipped order's neighbour): not passed.
    beside = _seat_state({"side": (0.06, -0.07)}, leg_at=(-0.05, -0.25))
    assert crossed_parts(beside, "leg", "seat/socket0", bottom) == []
    # A part the load starts next to, or one that the load comes to rest against, is not passed.
    start = _seat_state({"rack": (-0.05, 0.27)})
    assert crossed_parts(start, "leg", "seat/socket0", bottom) == []
    end = _seat_state({"side": (-0.06, -0.095)})
    assert crossed_parts(end, "leg", "seat/socket0", bottom) == []


def test_carry_rises_to_clearance_high_over_a_standing_part_keeping_the_draw() -> None:
    crossing = _seat_state({"near": (-0.06, 0.02)})
    clear = _seat_state({})
    bind = {"object": "leg", "to": "seat/socket0"}
    params = CarryParams()
    up = Carry.for_episode(bind, params, 60, crossing, np.random.default_rng(3))
    drawn = Carry.for_episode(bind, params, 60, clear, np.random.default_rng(3))
    assert up.clearance == params.clearance_high
    assert params.clearance_low <= drawn.clearance < params.clearance_high
    off = Carry.for_episode(bind, CarryParams(rise_over_parts=False), 60, crossing, np.random.default_rng(3))
    assert off.clearance == drawn.clearance  # the same draw: the rule takes nothing from the stream
