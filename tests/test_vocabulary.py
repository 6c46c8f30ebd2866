"""The vocabulary a task author writes with: ``skillchain objects`` and ``skills show`` read off
the catalogue and the registry, and a binding of the wrong kind names what would fit."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path
from typing import get_args

import pytest

from skillchain.errors import SpecError
from skillchain.graph.spec import load_task_spec
from skillchain.sim.catalogue import CATALOGUE, site_kind
from skillchain.sim.spec import ObjectSpec, ObjectType
from skillchain.skills.base import SKILLS
from skillchain.skills.describe import attribute_docs, describe_objects, describe_skill
from skillchain.skills.grasp import GraspParams

SCENE = """\
name: vocab
scene:
  controller: OSC_POSE
  objects:
    - {name: cube, type: box, size: [0.02, 0.02, 0.02]}
    - {name: top, type: table_top, size: [0.12, 0.12, 0.01]}
    - {name: cabinet, type: drawer_cabinet, size: [0.12, 0.12, 0.07]}
    - {name: bowl, type: bowl, size: [0.08, 0.03]}
    - {name: cup, type: cup, size: [0.03, 0.045]}
  particles:
    - {name: beads, inside: cup}
subtasks:
  - id: the_one
    skill: SKILL
    bind: BIND
"""


def _refusal(tmp_path: Path, skill: str, bind: str) -> str:
    path = tmp_path / "task.yaml"
    path.write_text(SCENE.replace("SKILL", skill).replace("BIND", bind))
    with pytest.raises(SpecError) as err:
        load_task_spec(path)
    msg = str(err.value)
    assert msg.startswith(f"{path}:{len(SCENE.splitlines())}:"), msg  # the bind: line
    return msg


def test_an_object_of_the_wrong_kind_names_those_that_fit(tmp_path: Path) -> None:
    msg = _refusal(tmp_path, "grasp", "{object: bowl}")
    assert "grasp binds object: to a box, cylinder or cup; 'bowl' is a bowl (here: 'cube', 'cup')" in msg
    msg = _refusal(tmp_path, "pour", "{container: bowl, into: cup}")
    assert "pour binds container: to a cup; 'bowl' is a bowl (here: 'cup')" in msg


def test_an_object_where_a_site_is_expected_suggests_the_site(tmp_path: Path) -> None:
    msg = _refusal(tmp_path, "place", "{object: cube, on: cabinet}")
    assert "'cabinet' is a drawer_cabinet; did you mean 'cabinet/inside'?" in msg


def test_a_site_where_an_object_is_expected_suggests_the_object(tmp_path: Path) -> None:
    msg = _refusal(tmp_path, "reach", "{target: top/socket1}")
    assert "reach binds target:" in msg
    assert "'top/socket1' is a table_top/socket site; did you mean 'top'?" in msg
    msg = _refusal(tmp_path, "carry", "{object: cube, to: cabinet/handle}")
    assert "'cabinet/handle' is a drawer_cabinet/handle site; did you mean 'cabinet/inside'?" in msg
    msg = _refusal(tmp_path, "grasp", "{object: cabinet/handle}")
    assert "'cabinet/handle' is a drawer_cabinet/handle site" in msg and "did you mean" not in msg
    msg = _refusal(tmp_path, "carry", "{object: cube, to: top/socket7}")
    assert "'top/socket7' is not a site of 'top'" in msg


def test_the_bindings_that_fit_load(tmp_path: Path) -> None:
    for skill, bind in (
        ("place", "{object: cube, on: cabinet/inside}"),
        ("carry", "{object: cup, to: top/socket2}"),
        ("place", "{object: cup, on: top}"),
        ("pour", "{container: cup, into: bowl}"),
    ):
        path = tmp_path / f"{skill}.yaml"
        path.write_text(SCENE.replace("SKILL", skill).replace("BIND", bind))
        assert load_task_spec(path).subtasks[0].bind


def test_the_catalogue_is_the_scene_specs_types_sites_and_sizes() -> None:
    assert set(get_args(ObjectType)) == set(CATALOGUE)
    for kind in CATALOGUE.values():
        size = (0.1,) * len(kind.size)
        obj = ObjectSpec(name="thing", type=kind.type, size=size)  # type: ignore[arg-type]
        assert obj.site_names() == tuple(f"thing/{s}" for s in kind.sites)
        assert obj.fixed == kind.fixed
    accepted = {k for cls in map(SKILLS.get, SKILLS) for kinds in cls.accepts.values() for k in kinds}
    known = set(CATALOGUE) | {site_kind(k.type, s) for k in CATALOGUE.values() for s in k.sites}
    assert accepted <= known  # no skill accepts a kind the catalogue does not have
    for cls in map(SKILLS.get, SKILLS):
        assert set(cls.accepts) <= set(cls.roles)
        for role in cls.accepts:  # only a site role may accept sites
            assert role in cls.site_roles or not any("/" in k for k in cls.accepts[role])


def _cli(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "skillchain", *args], capture_output=True, text=True, timeout=120
    )


def test_objects_json_lists_the_catalogue() -> None:
    done = _cli("objects", "--json")
    assert done.returncode == 0, done.stderr
    rows = json.loads(done.stdout)
    assert [r["type"] for r in rows] == list(CATALOGUE)
    by = {r["type"]: r for r in rows}
    assert by["drawer_cabinet"]["joints"][0]["name"] == "drawer"
    assert "open.articulated" in by["drawer_cabinet"]["bound_by"]
    assert "place.on (table_top/socket)" in by["table_top"]["bound_by"]
    assert by["ball"]["bound_by"] == ["reach.target"]
    assert rows == json.loads(json.dumps(describe_objects()))


def test_skills_show_json_reads_the_registry() -> None:
    for name in SKILLS:
        cls = SKILLS.get(name)
        d = describe_skill(name)
        assert [r["role"] for r in d["roles"]] == list(cls.roles)
        assert [p["name"] for p in d["params"]] == list(cls.params_model.model_fields)
        # Every parameter is documented in its model's docstring, and the skill's option in words.
        assert all(p["description"] for p in d["params"]), name
        assert d["initiation"] and d["termination"], name
    done = _cli("skills", "show", "grasp", "--json")
    assert done.returncode == 0, done.stderr
    shown = json.loads(done.stdout)
    depth = next(p for p in shown["params"] if p["name"] == "depth")
    # No default value: the skill picks it by the object's width (a cup's rim, a leg deep).
    assert depth["default"] is None and depth["range"] == ">= 0.0"
    assert "below the object's top" in depth["description"] and "rim" in depth["description"]
    tolerance = next(p for p in shown["params"] if p["name"] == "xy_tolerance")
    assert tolerance["default"] == GraspParams().xy_tolerance
    assert shown["card"] is None or shown["card"]["skill"] == "grasp"
    bad = _cli("skills", "show", "grap")
    assert bad.returncode == 2 and "did you mean 'grasp'" in bad.stderr


def test_attribute_docs_join_wrapped_lines() -> None:
    class Model:
        """A model.

        Attributes:
            first: One line.
            second (float): Wrapped
                over two.

        Raises:
            ValueError: not an attribute.
        """

    assert attribute_docs(Model) == {"first": "One line.", "second": "Wrapped over two."}


@pytest.mark.parametrize(
    ("bind", "says"),
    [
        ("{object: bowl}", "'bowl' is a bowl (here: 'cube', 'cup')"),  # the wrong kind
        ("{object: top/socket9}", "'top/socket9' is not a site of 'top'"),  # no such site
    ],
)
def test_validate_exits_2_with_one_line(tmp_path: Path, bind: str, says: str) -> None:
    path = tmp_path / "task.yaml"
    path.write_text(SCENE.replace("SKILL", "grasp").replace("BIND", bind))
    done = _cli("validate", str(path))
    assert done.returncode == 2 and done.stdout == ""
    lines = [ln for ln in done.stderr.splitlines() if ln.strip()]
    assert len(lines) == 1 and lines[0].startswith(f"error: {path}:{len(SCENE.splitlines())}:"), done.stderr
    assert says in lines[0]
