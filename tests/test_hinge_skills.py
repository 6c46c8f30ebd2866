"""open_hinge and close_hinge: the push geometry on hand-made states (no simulator), then each
oracle in MuJoCo from its skill env's starts, on doors and faucets."""

from __future__ import annotations

import numpy as np
import pytest

from skillchain.sim.revolute import PIN_HEIGHT, PIN_RADIUS
from skillchain.skills.hinge import FINGERS, PUSH_MARGIN, CloseHinge, CloseHingeParams, HingeParams, OpenHinge

from .conftest import ROOT, make_state

PIN_Z = 0.9
AXIS = (0.1, -0.1, PIN_Z)
PIN = (0.1, -0.03, PIN_Z)  # 7 cm along +y from the axis (a lever, shut)


def _state(eef: tuple[float, float, float], angle: float = 0.0, pin: tuple[float, ...] = PIN):  # type: ignore[no-untyped-def]
    return make_state(
        eef=eef,
        joints={"valve_obj/valve": angle},
        sites={"valve_obj/handle": pin, "valve_obj/hinge": AXIS},
    )


def _open(**params: object) -> OpenHinge:
    return OpenHinge({"articulated": "valve_obj"}, HingeParams(**params), 120)


def _close(**params: object) -> CloseHinge:
    return CloseHinge({"articulated": "valve_obj"}, CloseHingeParams(**params), 120)


def test_the_pin_travels_anticlockwise_to_open_and_back_to_shut() -> None:
    state = _state((0.0, 0.0, 1.0))
    assert np.allclose(_open().travel(state), [-1.0, 0.0, 0.0])  # +y arm, turning anticlockwise
    assert np.allclose(_close().travel(state), [1.0, 0.0, 0.0])
    # The hand's x axis is the world's here (identity pose): the fingers reach FINGERS[0] along it.
    offset = PIN_RADIUS + FINGERS[0] + PUSH_MARGIN
    assert np.allclose(_open().push_point(state), np.array(PIN) + [offset, 0.0, 0.0])
    assert np.allclose(_close().push_point(state), np.array(PIN) - [offset, 0.0, 0.0])
    # A lead turns the push point round the axis with the pin; a quarter turn on, the pin
    # travels along the hand's y axis, along which the fingers reach only FINGERS[1].
    ahead = _open().push_point(state, lead=np.pi / 2)
    across = PIN_RADIUS + FINGERS[1] + PUSH_MARGIN
    assert np.allclose(ahead, np.array(AXIS) + [-0.07, across, 0.0])


def test_pushing_means_behind_the_pin_at_its_height() -> None:
    skill = _open()
    behind = tuple(_open().push_point(_state((0.0, 0.0, 1.0))))
    assert skill.pushing(_state(behind))  # type: ignore[arg-type]
    ahead = tuple(_close().push_point(_state((0.0, 0.0, 1.0))))
    assert not skill.pushing(_state(ahead))  # type: ignore[arg-type]
    high = (behind[0], behind[1], behind[2] + 0.03)
    assert not skill.pushing(_state(high))


def test_success_needs_the_angle_and_the_hand_clear_of_the_pin() -> None:
    skill = _open(threshold=1.3, clear=0.02)
    top = PIN_Z + PIN_HEIGHT / 2
    beside = (PIN[0] + 0.03, PIN[1], PIN_Z)
    assert not skill.succeeded(_state(beside, angle=1.35))  # turned, but low beside the pin
    assert skill.succeeded(_state((beside[0], beside[1], top + 0.021), angle=1.35))
    assert not skill.succeeded(_state((beside[0], beside[1], top + 0.05), angle=1.2))
    assert _open(clear=None).succeeded(_state(beside, angle=1.31))
    shut = _close(threshold=0.05)
    assert not shut.can_start(_state(beside, angle=0.02)) and shut.can_start(_state(beside, angle=0.5))
    assert shut.succeeded(_state((beside[0], beside[1], top + 0.03), angle=0.04))
    assert not _open().can_start(make_state(joints={"other/door": 0.0}))  # no joint of its own


def test_the_oracle_pushes_along_then_rises() -> None:
    skill = _open()
    start = _state((0.0, 0.0, 1.0))
    at = tuple(skill.push_point(start))
    push = skill.oracle(_state(at))  # type: ignore[arg-type]
    assert push[0] < -0.1 and abs(push[2]) < 0.2  # along the pin's travel (-x), at its height
    far = skill.oracle(_state((at[0], at[1] + 0.1, PIN_Z)))
    assert far[2] > 0 and abs(far[0]) < 1e-9 and abs(far[1]) < 1e-9  # low and beside: rise first
    done = skill.oracle(_state(at, angle=1.35))  # type: ignore[arg-type]
    assert done[2] > 0 and done[0] == 0 and done[1] == 0
    obs = skill.observe(_state(at, angle=0.4))  # type: ignore[arg-type]
    assert obs.shape == (OpenHinge.obs_dim,) and np.all(np.isfinite(obs))
    assert obs[6] == pytest.approx(1.3 - 0.4) and obs[9] == pytest.approx(0.07)


@pytest.mark.mujoco
@pytest.mark.parametrize("skill", ["open_hinge", "close_hinge"])
def test_hinge_oracles_succeed_on_doors_and_faucets(skill: str) -> None:
    from skillchain.skills.actors import oracle_actor
    from skillchain.skills.env import SkillEnv
    from skillchain.skills.rollout import rollout
    from skillchain.skills.spec import load_skill_spec

    env = SkillEnv(load_skill_spec(ROOT / "skills" / f"{skill}.yaml"))
    kinds = set()
    for seed in range(4):
        episode = rollout(env, oracle_actor, seed)
        kinds.add(next(o.type for o in env.scene.objects if o.name == "hinged"))
        assert episode.success and not episode.failed, (seed, kinds)
        active = env.active_skill
        assert isinstance(active, (OpenHinge, CloseHinge))
        state = env.state
        assert state.eef.pos[2] >= active.pin_top(state)  # lifted over the pin: nothing to catch
    assert kinds == {"hinged_cabinet", "faucet"}
    env.close()
