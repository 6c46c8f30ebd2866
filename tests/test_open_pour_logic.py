"""open, close and pour predicates, rewards and oracle branches on hand-made states."""

from __future__ import annotations

import math

import numpy as np

from skillchain.sim.world_state import Pose
from skillchain.skills.close import Close, CloseParams
from skillchain.skills.open import Open, OpenParams
from skillchain.skills.pour import TIP_BACK, Pour, PourParams

from .conftest import make_state


def _cabinet_state(eef, opening, handle=(-0.1, 0.0, 0.87)):  # type: ignore[no-untyped-def]
    return make_state(
        eef=eef,
        objects={"cab": (0.0, 0.0, 0.87)},
        joints={"cab/drawer": opening},
        sites={"cab/handle": handle},
        extents={"cab": (0.12, 0.12, 0.07)},  # its top at 0.94
    )


def test_open_succeeds_past_the_threshold_and_rewards_progress() -> None:
    o = Open({"articulated": "cab"}, OpenParams(threshold=0.15, clear=0.02), 100)
    hook = o.hook_point(_cabinet_state((0, 0, 1), 0.0))
    assert hook[0] > -0.1  # just behind the bar, towards the drawer (+x for an unturned cabinet)
    assert not o.succeeded(_cabinet_state(hook, 0.1))
    # Out, but done only once the hand is clear of the bar: above the cabinet's top.
    assert not o.succeeded(_cabinet_state(hook, 0.16))
    assert o.succeeded(_cabinet_state((hook[0], hook[1], 0.97), 0.16))
    assert OpenParams().clear == 0.02  # the default
    plain = Open({"articulated": "cab"}, OpenParams(clear=None), 100)  # done once out
    assert plain.succeeded(_cabinet_state(hook, 0.16))
    assert set(plain.reward(_cabinet_state(hook, 0.075))[1]) == {"hook", "opening"}
    r_closed, _ = o.reward(_cabinet_state(hook, 0.0))
    r_half, terms = o.reward(_cabinet_state(hook, 0.075))
    assert r_closed < r_half <= 0.0 and set(terms) == {"hook", "opening", "clear"}


def test_open_oracle_approaches_from_above_then_pulls() -> None:
    o = Open({"articulated": "cab"}, OpenParams(clear=None), 100)
    far = o.oracle(_cabinet_state((-0.3, 0.1, 1.0), 0.0))
    assert far[1] < 0  # towards the handle sideways
    hook = o.hook_point(_cabinet_state((0, 0, 1), 0.0))
    pull = o.oracle(_cabinet_state(hook, 0.05))
    assert pull[0] < -0.5  # out of the drawer, towards the robot
    assert o.to_controller(pull)[3] == 1.0  # fingers closed
    assert o.oracle(_cabinet_state(hook, 0.16))[0] < -0.5  # without clear: it keeps pulling
    clearing = Open({"articulated": "cab"}, OpenParams(), 100)
    rise = clearing.oracle(_cabinet_state(hook, 0.16))
    assert rise[2] > 0 and rise[0] == rise[1] == 0.0  # out: straight up, clear of the bar


def test_close_needs_the_drawer_shut_and_the_hand_clear_of_the_bar() -> None:
    c = Close({"articulated": "cab"}, CloseParams(), 100)
    hook = c.hook_point(_cabinet_state((0, 0, 1), 0.0))
    assert c.can_start(_cabinet_state(hook, 0.15)) and not c.can_start(_cabinet_state(hook, 0.005))
    assert not c.succeeded(_cabinet_state(hook, 0.1))
    assert not c.succeeded(_cabinet_state(hook, 0.005))  # shut, but the fingers behind the bar
    assert c.succeeded(_cabinet_state((hook[0], hook[1], 0.97), 0.005))
    r_open, _ = c.reward(_cabinet_state(hook, 0.15))
    r_half, terms = c.reward(_cabinet_state(hook, 0.05))
    assert r_open < r_half <= 0.0 and set(terms) == {"hook", "opening", "clear"}


def test_close_oracle_approaches_pushes_then_rises() -> None:
    c = Close({"articulated": "cab"}, CloseParams(), 100)
    hook = c.hook_point(_cabinet_state((0, 0, 1), 0.0))
    assert c.oracle(_cabinet_state((-0.3, 0.1, 1.0), 0.15))[1] < 0  # towards the handle sideways
    push = c.oracle(_cabinet_state(hook, 0.1))
    assert push[0] > 0.5  # into the cabinet, away from the robot
    rise = c.oracle(_cabinet_state(hook, 0.005))
    assert rise[2] > 0 and rise[0] == rise[1] == 0.0  # straight up: sideways would catch the bar
    assert c.to_controller(push)[3] == 1.0  # fingers closed
    # At the bar's height but over the drawer itself, 18 cm in from the bar (where a place into
    # the drawer leaves the hand): not behind the bar, so no push; it rises to approach.
    over_drawer = c.oracle(_cabinet_state(hook + np.array([0.18, 0.0, 0.0]), 0.15))
    assert over_drawer[2] > 0 and over_drawer[0] == over_drawer[1] == 0.0


def _cup_state(tilt_deg, beads, cup=(0.0, 0.0, 1.0), bowl=(0.03, 0.0, 0.83)):  # type: ignore[no-untyped-def]
    t = math.radians(tilt_deg)  # about the world y axis: the cup top turns towards +x
    quat = np.array([math.cos(t / 2), 0.0, math.sin(t / 2), 0.0])
    return make_state(
        eef=(cup[0], cup[1], cup[2] + 0.03),
        objects={"cup": Pose(pos=np.array(cup), quat=quat), "bowl": bowl},
        finger_contacts={"cup": (True, True), "bowl": (False, False)},
        extents={"cup": (0.03, 0.03, 0.045), "bowl": (0.08, 0.08, 0.03)},
        particles={"beads": beads},
    )


def _pour() -> Pour:
    # Tilt axis +y: tipping turns the opening towards +x (the spout, axis × z).
    return Pour(
        {"container": "cup", "into": "bowl"}, PourParams(), 120, hold_z=1.03, axis=np.array([0.0, 1.0, 0.0])
    )


def test_pour_counts_beads_in_each_container() -> None:
    p = _pour()
    in_cup = [(0.0, 0.0, 0.97)] * 10
    assert p.shares(_cup_state(0, in_cup)) == (0.0, 1.0)
    poured = [(0.05, 0.0, 0.82)] * 9 + [(0.0, 0.0, 0.97)]
    assert p.shares(_cup_state(0, poured)) == (0.9, 0.1)
    assert p.succeeded(_cup_state(5, poured)) and not p.succeeded(_cup_state(40, poured))  # not upright
    # Upright and poured, but 10 cm past the bowl: not back where the carry left the arm.
    assert not p.succeeded(_cup_state(5, poured, cup=(0.15, 0.0, 1.0)))
    spilled = [(0.5, 0.5, 0.81)] * 3 + [(0.0, 0.0, 0.97)] * 7
    assert p.failed(_cup_state(0, spilled))
    flying = [(0.05, 0.0, 0.95)] * 3 + [(0.0, 0.0, 0.97)] * 7  # above the rim: may still land
    assert not p.failed(_cup_state(0, flying))


def test_pour_tilt_sign_and_oracle_tips_then_rights() -> None:
    p = _pour()
    assert math.isclose(p.tilt(_cup_state(60, [(0.0, 0.0, 0.97)])), math.radians(60), abs_tol=1e-6)
    tip = p.oracle(_cup_state(10, [(0.0, 0.0, 0.97)] * 10))
    assert tip[3] > 0.3  # beads inside: tip further (gently while the tilt is small)
    back = p.oracle(_cup_state(100, [(0.05, 0.0, 0.82)] * 10))
    # Empty: tip back, slowly (a fast turn swings the arm out), and return over the bowl (+x).
    assert back[3] == -TIP_BACK and back[0] > 0.5 and abs(back[1]) < 1e-9
    ctrl = p.to_controller(np.array([0.0, 0.0, 0.0, 1.0, 0.0]))
    assert ctrl.shape == (7,) and np.allclose(ctrl[3:6], [0.0, 1.0, 0.0]) and ctrl[6] == 1.0


def test_inside_a_drawer_cabinet_means_in_its_drawer_pulled_out_or_shut() -> None:
    # The cabinet at the origin, unturned; its drawer pulled out 16 cm: the floor's middle (the
    # inside site) 16 cm towards -x of where it is when shut.
    floor = np.array([-0.0095 - 0.16, 0.0, 0.827])
    state = make_state(
        objects={"cab": (0.0, 0.0, 0.87)},
        joints={"cab/drawer": 0.16},
        sites={"cab/inside": tuple(floor)},
        extents={"cab": (0.12, 0.12, 0.07)},
    )
    points = np.array(
        [
            floor + [0.0, 0.0, 0.03],  # on the drawer's floor, out in front of the carcass
            floor + [0.09, 0.08, 0.05],  # in a corner
            floor + [0.0, 0.12, 0.03],  # beside the drawer
            floor + [-0.13, 0.0, 0.03],  # in front of the drawer's front panel
            floor + [0.0, 0.0, 0.12],  # above it
            (0.0, 0.0, 0.87),  # in the carcass, behind the pulled-out drawer
        ]
    )
    assert state.points_inside(points, "cab").tolist() == [True, True, False, False, False, False]
