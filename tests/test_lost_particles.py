"""Particles lost for good, and the predicates and tasks that can no longer come to hold
because of them, on hand-made WorldStates (no simulator)."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from skillchain.graph.graph import TaskGraph
from skillchain.graph.predicates import AllOf, AnyOf, Filled, JointBelow, Not, ParticlesIn
from skillchain.graph.spec import load_task_spec
from skillchain.paths import SKILLS_DIR, TASKS_DIR
from skillchain.sim.world_state import FILL_PACKING, WorldState

from .conftest import make_state

TABLE_Z = 0.8
BALL = 1e-6  # m³ per particle
CUP_VOLUME = 10 * BALL / FILL_PACKING  # ten balls fill it to the brim
IN_CUP = (0.0, 0.0, TABLE_Z + 0.02)
ON_TABLE = (0.3, 0.0, TABLE_Z + 0.01)
HEAPED = (0.0, 0.0, TABLE_Z + 0.1)  # over the rim, above the cup's footprint
PARKED = (0.2, 0.2, TABLE_Z + 0.2)  # in a faucet's column


def _state(points: list[tuple[float, float, float]], grounded: list[bool]) -> WorldState:
    base = make_state(
        objects={"cup": (0.0, 0.0, TABLE_Z + 0.045)},
        extents={"cup": (0.03, 0.03, 0.045)},
        particles={"water": np.array(points, dtype=float)},
    )
    return dataclasses.replace(
        base,
        volumes={"cup": CUP_VOLUME},
        particle_volumes={"water": BALL},
        particles_grounded={"water": np.array(grounded)},
    )


def test_only_particles_at_rest_outside_every_container_are_lost() -> None:
    state = _state([IN_CUP, ON_TABLE, ON_TABLE, HEAPED, PARKED], [True, True, False, True, False])
    # The one in the cup and the one heaped on it are kept; the one still falling may yet go
    # anywhere, the parked one is still in its reservoir.
    assert state.lost("water") == 1
    assert _state([ON_TABLE], [True]).lost("water") == 1
    assert make_state(particles={"water": np.array([ON_TABLE])}).lost("water") == 0  # none grounded


def test_filled_is_possible_while_enough_particles_are_not_lost() -> None:
    # 10 balls fill the cup: 8 needed for 0.8. Seven on the table leave 3 (cup, heaped, parked).
    points = [IN_CUP, HEAPED, PARKED] + [ON_TABLE] * 7
    spoiled = _state(points, [True, True, False] + [True] * 7)
    assert spoiled.fill_within_reach("cup") == pytest.approx(0.3)
    assert not Filled(container="cup", fraction=0.8).possible(spoiled)
    assert Filled(container="cup", fraction=0.3).possible(spoiled)
    # The same balls still falling from the spout: nothing is lost yet.
    falling = _state(points, [True, True, False] + [False] * 7)
    assert Filled(container="cup", fraction=0.8).possible(falling)
    assert not Filled(container="cup", fraction=0.8).evaluate(falling)


def test_particles_in_is_possible_while_enough_of_its_group_is_not_lost() -> None:
    state = _state([IN_CUP, IN_CUP, IN_CUP, ON_TABLE], [True] * 4)
    assert ParticlesIn(group="water", container="cup", fraction=0.75).possible(state)
    assert not ParticlesIn(group="water", container="cup", fraction=0.8).possible(state)


def test_combinators_are_possible_as_their_parts_are() -> None:
    spoiled = _state([ON_TABLE] * 10, [True] * 10)
    filled, shut = Filled(container="cup", fraction=0.5), JointBelow(joint="faucet/valve", value=0.1)
    assert shut.possible(spoiled)  # a leaf that cannot tell
    assert not AllOf(of=(filled, shut)).possible(spoiled)
    assert AnyOf(of=(filled, shut)).possible(spoiled)
    assert Not(of=filled).possible(spoiled)


def test_a_task_is_impossible_when_its_goal_or_an_undone_goal_subtask_is() -> None:
    spoiled, fine = _state([ON_TABLE] * 19, [True] * 19), _state([PARKED] * 19, [False] * 19)
    for name, undone in (("kitchen_faucet_goal", set()), ("kitchen_faucet", set())):
        graph = TaskGraph(load_task_spec(TASKS_DIR / f"{name}.yaml"), SKILLS_DIR)
        assert graph.possible(undone, fine)
        assert not graph.possible(undone, spoiled)
    ordered = TaskGraph(load_task_spec(TASKS_DIR / "kitchen_faucet.yaml"), SKILLS_DIR)
    needs_water = {
        s.id
        for s in ordered.spec.subtasks
        if s.success is not None and any(isinstance(p, Filled) for p in s.success.leaves())
    }
    # Once every subtask that needs the water is done, the water on the table spoils nothing.
    assert ordered.possible(needs_water, spoiled)
