"""TaskGraph: availability in a partial order, completion, step budgets, success tests."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pytest

from skillchain.errors import UnknownNameError
from skillchain.graph.graph import TaskGraph
from skillchain.graph.spec import DEFAULT_MAX_STEPS, TaskSpec
from skillchain.skills.open import Open, OpenParams

from .conftest import ROOT, make_state

LEGS = ("leg1", "leg2", "leg3", "leg4")


def _table(goal: list[str] | None = None) -> TaskSpec:
    """Look at the top, attach four legs in any order, then look again."""
    objects: list[dict[str, Any]] = [{"name": "top", "type": "table_top", "size": [0.1, 0.1, 0.012]}]
    objects += [{"name": leg, "type": "cylinder", "size": [0.01, 0.05]} for leg in LEGS]
    # The welds that make `connected` true (a leg per socket of the top).
    welds = [{"part": leg, "to": "top", "socket": k} for k, leg in enumerate(LEGS)]
    subtasks: list[dict[str, Any]] = [{"id": "look", "skill": "reach", "bind": {"target": "top"}}]
    subtasks += [
        {
            "id": f"attach_{leg}",
            "skill": "place",
            "bind": {"object": leg, "on": "top"},
            "success": {"type": "connected", "a": leg, "b": "top"},
            "after": ["look"],
        }
        for leg in LEGS
    ]
    subtasks.append(
        {
            "id": "check",
            "skill": "reach",
            "bind": {"target": "top"},
            "max_steps": 7,
            "after": [f"attach_{leg}" for leg in LEGS],
        }
    )
    data: dict[str, Any] = {
        "name": "table",
        "scene": {"objects": objects, "connections": welds},
        "subtasks": subtasks,
    }
    if goal is not None:
        data["goal"] = goal
    return TaskSpec.model_validate(data)


ATTACH = [f"attach_{leg}" for leg in LEGS]


def test_partial_order_offers_every_ready_subtask_in_declaration_order() -> None:
    g = TaskGraph(_table())
    assert g.available(set()) == ["look"]
    assert g.available({"look"}) == ATTACH
    # The legs go on in any order; whatever is left stays available, "check" waits for all.
    assert g.available({"look", "attach_leg3"}) == ["attach_leg1", "attach_leg2", "attach_leg4"]
    assert g.available({"look", "attach_leg4", "attach_leg2", "attach_leg1"}) == ["attach_leg3"]
    assert g.available({"look", *ATTACH}) == ["check"]
    assert g.available({"look", *ATTACH, "check"}) == []


def test_order_depth_and_levels() -> None:
    g = TaskGraph(_table())
    assert g.order == ("look", *ATTACH, "check")
    assert g.depth == 3
    assert g.levels() == [["look"], ATTACH, ["check"]]


def test_topological_order_is_stable_when_declared_out_of_order() -> None:
    data = {
        "name": "t",
        "scene": {"objects": [{"name": "cube", "type": "box", "size": [0.02, 0.02, 0.02]}]},
        "subtasks": [
            {"id": "last", "skill": "reach", "bind": {"target": "cube"}, "after": ["first", "middle"]},
            {"id": "middle", "skill": "reach", "bind": {"target": "cube"}, "after": ["first"]},
            {"id": "first", "skill": "reach", "bind": {"target": "cube"}},
            {"id": "free", "skill": "reach", "bind": {"target": "cube"}},
        ],
    }
    g = TaskGraph(TaskSpec.model_validate(data))
    assert g.order == ("first", "middle", "last", "free")
    assert g.available(set()) == ["first", "free"]
    assert g.depth == 3


def test_completion_flags_in_declaration_order() -> None:
    g = TaskGraph(_table())
    flags = g.flags({"look", "attach_leg2"})
    assert list(flags) == ["look", *ATTACH, "check"]
    assert [k for k, v in flags.items() if v] == ["look", "attach_leg2"]
    assert not g.is_complete({"look", *ATTACH})
    assert g.is_complete({"look", *ATTACH, "check"})


def test_goal_subset_completes_the_task() -> None:
    g = TaskGraph(_table(goal=["attach_leg1", "attach_leg2"]))
    assert g.goal == frozenset({"attach_leg1", "attach_leg2"})
    assert not g.is_complete({"look", "attach_leg1"})
    assert g.is_complete({"look", "attach_leg1", "attach_leg2"})


def test_unknown_ids_are_rejected_with_a_suggestion() -> None:
    g = TaskGraph(_table())
    with pytest.raises(UnknownNameError, match="unknown subtask 'attach_leg0'; did you mean"):
        g.available({"attach_leg0"})
    with pytest.raises(UnknownNameError, match="unknown subtask 'chek'"):
        g.subtask("chek")


def test_max_steps_explicit_or_from_the_skill_spec(tmp_path: Path) -> None:
    g = TaskGraph(_table(), skills_dir=ROOT / "skills")
    assert g.max_steps("check") == 7
    assert g.max_steps("look") == 50  # skills/reach.yaml
    assert g.max_steps("attach_leg1") == 80  # skills/place.yaml
    bare = TaskGraph(_table(), skills_dir=tmp_path)
    assert bare.max_steps("look") == DEFAULT_MAX_STEPS


def test_success_is_the_predicate_or_else_the_skills_own() -> None:
    g = TaskGraph(_table())
    skill = Open({"articulated": "cabinet"}, OpenParams(threshold=0.1, clear=None), 100)
    drawer_out = make_state(joints={"cabinet/drawer": 0.2})
    assert not g.succeeded("attach_leg1", drawer_out, skill)  # its predicate: not connected yet
    leg1 = frozenset({frozenset(("leg1", "top"))})
    joined = make_state(joints={"cabinet/drawer": 0.2}, connections=leg1)
    assert g.succeeded("attach_leg1", joined, skill)
    assert g.succeeded("look", joined, skill)  # no predicate: the skill says (drawer out 0.2 >= 0.1)
    drawer_in = make_state(joints={"cabinet/drawer": 0.05}, connections=leg1)
    assert not g.succeeded("look", drawer_in, skill)


def test_kitchen_is_a_chain() -> None:
    from skillchain.graph.spec import load_task_spec

    g = TaskGraph(load_task_spec(ROOT / "tasks" / "kitchen.yaml"))
    assert g.depth == len(g.ids) == 8
    assert g.available(set()) == ["open_drawer"]
    assert g.max_steps("pour_beads") == 180  # skills/pour.yaml
