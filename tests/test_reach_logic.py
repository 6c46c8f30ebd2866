"""The reach skill's predicates, reward, oracle and goal reward, on hand-made states."""

from __future__ import annotations

import numpy as np
import pytest

from skillchain.skills.reach import Reach, ReachParams

from .conftest import make_state

CUBE = (0.1, 0.0, 0.82)


def _reach(offset: tuple[float, float, float] = (0.0, 0.0, 0.05), **params: object) -> Reach:
    return Reach(
        {"target": "cube"},
        ReachParams(relative_to="center", **params),  # type: ignore[arg-type]
        50,
        offset=np.array(offset),
        object_start=np.array(CUBE),
    )


def test_success_inside_tolerance_only() -> None:
    skill = _reach()
    target = np.array(CUBE) + [0, 0, 0.05]
    assert skill.succeeded(make_state(eef=tuple(target + [0.015, 0, 0]), objects={"cube": CUBE}))
    assert not skill.succeeded(make_state(eef=tuple(target + [0.025, 0, 0]), objects={"cube": CUBE}))


def test_cannot_start_holding_a_load_but_can_beside_an_articulation() -> None:
    skill = _reach()
    assert skill.can_start(make_state(objects={"cube": CUBE}))
    holding = make_state(
        objects={"cube": CUBE, "leg": (0.0, 0.0, 0.95)}, finger_contacts={"leg": (True, True)}
    )
    assert holding.held() == ["leg"] and not skill.can_start(holding)  # reach would drop the leg
    # Fingers closed on a drawer's handle: the cabinet cannot drop, reach may go.
    on_handle = make_state(
        objects={"cube": CUBE, "cab": (0.2, 0.0, 0.87)},
        finger_contacts={"cab": (True, True)},
        joints={"cab/drawer": 0.15},
    )
    assert on_handle.held() == [] and skill.can_start(on_handle)
    # Still touching a leg just welded into its socket: it cannot drop either.
    welded = make_state(
        objects={"cube": CUBE, "leg": (0.0, 0.0, 0.9)},
        finger_contacts={"leg": (True, True)},
        connections=[frozenset(("leg", "top"))],
    )
    assert welded.held() == [] and skill.can_start(welded)


def test_failure_when_object_is_pushed() -> None:
    skill = _reach()
    moved = (CUBE[0] + 0.05, CUBE[1], CUBE[2])
    assert skill.failed(make_state(objects={"cube": moved}))
    assert not skill.failed(make_state(objects={"cube": CUBE}))


def test_shaping_is_never_positive_and_success_pays() -> None:
    skill = _reach()
    far, terms = skill.reward(make_state(eef=(0.5, 0.5, 1.2), objects={"cube": CUBE}))
    assert -1.0 <= far < 0 and set(terms) == {"distance", "travel"}
    target = tuple(np.array(CUBE) + [0, 0, 0.05])
    won, terms = skill.reward(make_state(eef=target, objects={"cube": CUBE}))
    assert won == pytest.approx(sum(terms.values())) and terms["success"] == 10.0


def test_oracle_points_at_target_and_is_bounded() -> None:
    skill = _reach()
    state = make_state(eef=(0.1, 0.3, 0.87), objects={"cube": CUBE})
    a = skill.oracle(state)
    assert a.shape == (3,) and np.all(np.abs(a) <= 1.0)
    assert a[1] < 0  # target is at smaller y
    assert skill.to_controller(a)[-1] == -1.0  # gripper held open


def test_observation_is_object_relative() -> None:
    skill = _reach()
    a = skill.observe(make_state(eef=(0.0, 0.0, 1.0), objects={"cube": CUBE}))
    shifted = skill.observe(make_state(eef=(0.0, 0.0, 1.0), objects={"cube": (0.2, 0.0, 0.82)}))
    assert a.shape == (Reach.obs_dim,)
    assert a[0] == pytest.approx(CUBE[0]) and shifted[0] == pytest.approx(0.2)


def test_goal_reward_is_vectorised() -> None:
    achieved = np.array([[0.0, 0.0, 0.0], [0.1, 0.0, 0.0]])
    desired = np.zeros((2, 3))
    r = Reach.goal_reward(achieved, desired, ReachParams())
    assert r.shape == (2,) and r.tolist() == [0.0, -1.0]


def test_params_reject_inverted_ranges() -> None:
    with pytest.raises(ValueError):
        ReachParams(offset_low=(0.1, 0.0, 0.0), offset_high=(0.0, 0.0, 0.0))


def test_offset_shift_moves_the_drawn_target() -> None:
    params = ReachParams(
        offset_low=(0.0, 0.0, 0.03),
        offset_high=(0.0, 0.0, 0.03),
        offset_shift=(0.0, 0.0, 0.5),
        relative_to="center",
    )
    state = make_state(objects={"cube": CUBE})
    skill = Reach.for_episode({"target": "cube"}, params, 50, state, np.random.default_rng(0))
    assert np.allclose(skill.target(state), np.array(CUBE) + [0.0, 0.0, 0.53])


@pytest.mark.parametrize("half_height", [0.02, 0.1])
def test_default_target_is_over_the_top_whatever_the_height(half_height: float) -> None:
    # A subtask with no params reaches the grasp approach, never into the object.
    state = make_state(objects={"leg": CUBE}, extents={"leg": (0.015, 0.015, half_height)})
    for seed in range(20):
        skill = Reach.for_episode({"target": "leg"}, ReachParams(), 50, state, np.random.default_rng(seed))
        above_top = skill.target(state) - (np.array(CUBE) + [0.0, 0.0, half_height])
        assert 0.02 <= above_top[2] <= 0.06 and np.all(np.abs(above_top[:2]) <= 0.01)


def test_oracle_holds_its_height_until_over_the_target_by_default() -> None:
    skill = _reach()  # the target is 5 cm over the cube's centre, at z 0.87
    high_and_far = make_state(eef=(-0.1, 0.2, 0.97), objects={"cube": CUBE})
    a = skill.oracle(high_and_far)
    assert a[2] == 0.0 and a[0] > 0 and a[1] < 0  # sideways only
    assert skill.oracle(make_state(eef=(0.11, 0.0, 0.97), objects={"cube": CUBE}))[2] < 0  # over it: down
    assert skill.oracle(make_state(eef=(-0.1, 0.2, 0.84), objects={"cube": CUBE}))[2] > 0  # below: up
    straight = _reach(oracle_descends_far=True)
    assert straight.oracle(high_and_far)[2] < 0


def test_reward_charges_a_descent_far_from_the_target() -> None:
    skill = _reach()
    sinking = make_state(eef=(-0.1, 0.2, 0.97), objects={"cube": CUBE}, eef_vel=(0.1, -0.1, -1.0))
    assert skill.reward(sinking)[1]["travel"] == -1.0  # capped at one unit per step
    level = make_state(eef=(-0.1, 0.2, 0.97), objects={"cube": CUBE}, eef_vel=(0.1, -0.1, 0.0))
    assert skill.reward(level)[1]["travel"] == 0.0


def test_a_hand_far_under_the_target_climbs_before_it_travels() -> None:
    skill = _reach()  # the target is at z 0.87
    low_and_far = make_state(eef=(-0.2, 0.2, 0.77), objects={"cube": CUBE})  # 10 cm under, 36 cm away
    a = skill.oracle(low_and_far)
    assert a[2] > 0 and np.linalg.norm(a[:2]) <= a[2] + 1e-9  # rises at least as fast as it moves
    sweeping = make_state(eef=(-0.2, 0.2, 0.77), objects={"cube": CUBE}, eef_vel=(0.3, -0.3, 0.1))
    climbing = make_state(eef=(-0.2, 0.2, 0.77), objects={"cube": CUBE}, eef_vel=(0.05, -0.05, 0.3))
    assert skill.reward(sweeping)[1]["travel"] < -0.5
    assert skill.reward(climbing)[1]["travel"] == 0.0
    just_under = make_state(eef=(-0.2, 0.2, 0.86), objects={"cube": CUBE}, eef_vel=(0.3, -0.3, 0.0))
    assert skill.reward(just_under)[1]["travel"] == 0.0  # within 2 cm of the height: travel


def test_success_needs_a_hand_that_has_nearly_stopped() -> None:
    skill = _reach()
    target = tuple(np.array(CUBE) + [0, 0, 0.05])
    assert not skill.succeeded(make_state(eef=target, objects={"cube": CUBE}, eef_vel=(0.0, 0.0, -0.3)))
    assert skill.succeeded(make_state(eef=target, objects={"cube": CUBE}, eef_vel=(0.0, 0.0, -0.1)))
    free = _reach(max_speed=None)
    assert free.succeeded(make_state(eef=target, objects={"cube": CUBE}, eef_vel=(0.0, 0.0, -0.3)))
