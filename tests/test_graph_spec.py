"""Task specs: every validation error names file, line and key; the shipped task and schema."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest
from pydantic import ValidationError

from skillchain.errors import SpecError
from skillchain.graph.predicates import AllOf
from skillchain.graph.schema import schema_text, task_json_schema
from skillchain.graph.spec import DEFAULT_MAX_STEPS, TaskSpec, default_max_steps, load_task_spec

from .conftest import ROOT

BASE = """\
name: table
scene:
  controller: OSC_POSE
  objects:
    - {name: top, type: box, size: [0.1, 0.1, 0.01]}
    - {name: leg_a, type: cylinder, size: [0.01, 0.05]}
    - {name: leg_b, type: cylinder, size: [0.01, 0.05]}
    - {name: cabinet, type: drawer_cabinet, size: [0.12, 0.12, 0.07]}
    - {name: cup, type: cup, size: [0.03, 0.045]}
    - {name: bowl, type: bowl, size: [0.08, 0.03]}
  particles:
    - {name: beads, inside: cup}
subtasks:
  - id: open_drawer
    skill: open
    bind: {articulated: cabinet}
    success: {type: joint_above, joint: cabinet/drawer, value: 0.15}
  - id: grasp_a
    skill: grasp
    bind: {object: leg_a}
    params: {depth: 0.01}
    after: [open_drawer]
  - id: grasp_b
    skill: grasp
    bind: {object: leg_b}
    after: [open_drawer]
  - id: place_a
    skill: place
    bind: {object: leg_a, on: top}
    max_steps: 80
    success:
      type: all_of
      of:
        - {type: on, object: leg_a, support: top}
        - {type: not, of: {type: in_gripper, object: leg_a}}
    after: [grasp_a, grasp_b]
"""


def _write(tmp_path: Path, text: str) -> Path:
    p = tmp_path / "task.yaml"
    p.write_text(text)
    return p


def _mutated(tmp_path: Path, old: str, new: str, base: str = BASE) -> Path:
    """``base`` (the test's task, or a shipped file's text) with ``old`` replaced by ``new``."""
    assert old in base, old
    return _write(tmp_path, base.replace(old, new, 1))


def _line_of(path: Path, needle: str, below: str = "") -> int:
    """The first line holding ``needle`` (below the first line holding ``below``)."""
    lines = path.read_text().splitlines()
    start = next(i for i, ln in enumerate(lines) if below in ln)
    return next(i for i, ln in enumerate(lines[start:], start + 1) if needle in ln)


def _error(path: Path) -> str:
    with pytest.raises(SpecError) as exc:
        load_task_spec(path)
    return str(exc.value)


def _assert_at(msg: str, path: Path, needle: str, below: str = "") -> None:
    assert msg.startswith(f"{path}:{_line_of(path, needle, below)}:"), msg


def test_base_task_parses_with_defaults(tmp_path: Path) -> None:
    spec = load_task_spec(_write(tmp_path, BASE))
    assert [s.id for s in spec.subtasks] == ["open_drawer", "grasp_a", "grasp_b", "place_a"]
    assert spec.goal_ids == ("open_drawer", "grasp_a", "grasp_b", "place_a")
    place = spec.subtask("place_a")
    assert place.after == ("grasp_a", "grasp_b") and place.retries == 2
    assert isinstance(place.success, AllOf)
    assert spec.subtask("grasp_b").success is None  # the skill's own success test
    assert spec.subtask("grasp_a").parsed_params().depth == pytest.approx(0.01)  # type: ignore[attr-defined]


def test_max_steps_default_from_the_skill_spec(tmp_path: Path) -> None:
    spec = load_task_spec(_write(tmp_path, BASE))
    assert spec.subtask("place_a").resolved_max_steps() == 80
    grasp = spec.subtask("grasp_a")
    assert grasp.resolved_max_steps() == default_max_steps("grasp") == 60  # skills/grasp.yaml
    assert grasp.resolved_max_steps(tmp_path) == DEFAULT_MAX_STEPS  # no skills/grasp.yaml
    (tmp_path / "grasp.yaml").write_text("skill: grasp\nmax_steps: 33\n")
    assert default_max_steps("grasp", tmp_path) == 33


def test_shipped_kitchen_task_parses() -> None:
    spec = load_task_spec(ROOT / "tasks" / "kitchen.yaml")
    assert [s.skill for s in spec.subtasks] == [
        "open",
        "reach",
        "grasp",
        "lift",
        "carry",
        "pour",
        "carry",
        "place",
    ]
    assert {"cabinet", "cup", "bowl", "counter"} <= {o.name for o in spec.scene.objects}


def test_unknown_skill_suggests(tmp_path: Path) -> None:
    p = _mutated(tmp_path, "skill: place", "skill: plase")
    msg = _error(p)
    _assert_at(msg, p, "skill: plase")
    assert "subtasks.3.skill: unknown skill 'plase'; did you mean 'place'" in msg


def test_unknown_object_in_binding_suggests(tmp_path: Path) -> None:
    p = _mutated(tmp_path, "bind: {object: leg_b}", "bind: {object: leg_c}")
    msg = _error(p)
    _assert_at(msg, p, "leg_c")
    assert "subtasks.2.bind.object: unknown object 'leg_c'; did you mean 'leg_b' or 'leg_a'?" in msg


def test_binding_to_a_particle_group_says_so(tmp_path: Path) -> None:
    p = _mutated(tmp_path, "bind: {object: leg_b}", "bind: {object: beads}")
    msg = _error(p)
    _assert_at(msg, p, "{object: beads}")
    assert "'beads' is a particle group" in msg


def test_binding_to_the_wrong_kind_of_object(tmp_path: Path) -> None:
    p = _mutated(tmp_path, "bind: {articulated: cabinet}", "bind: {articulated: cup}")
    msg = _error(p)
    _assert_at(msg, p, "articulated: cup")
    assert "subtasks.0.bind.articulated: open binds articulated: to a drawer_cabinet; 'cup' is a cup" in msg


def test_binding_with_a_missing_role(tmp_path: Path) -> None:
    p = _mutated(tmp_path, "bind: {object: leg_a, on: top}", "bind: {object: leg_a}")
    msg = _error(p)
    _assert_at(msg, p, "bind: {object: leg_a}", below="id: place_a")
    assert "subtasks.3.bind: skill 'place' binds roles ['object', 'on']; missing ['on']" in msg


def test_unknown_object_in_nested_predicate(tmp_path: Path) -> None:
    p = _mutated(tmp_path, "{type: in_gripper, object: leg_a}", "{type: in_gripper, object: lag_a}")
    msg = _error(p)
    _assert_at(msg, p, "lag_a")
    assert "subtasks.3.success.of.1.of.object: unknown object 'lag_a'; did you mean 'leg_a'" in msg


def test_unknown_joint_in_predicate(tmp_path: Path) -> None:
    p = _mutated(tmp_path, "joint: cabinet/drawer", "joint: cabinet")
    msg = _error(p)
    _assert_at(msg, p, "joint: cabinet,")
    assert "unknown joint 'cabinet'; did you mean 'cabinet/drawer'?" in msg


def test_unknown_particle_group_in_predicate(tmp_path: Path) -> None:
    p = _mutated(
        tmp_path,
        "{type: on, object: leg_a, support: top}",
        "{type: particles_in, group: bead, container: bowl}",
    )
    msg = _error(p)
    _assert_at(msg, p, "group: bead,")
    assert "subtasks.3.success.of.0.group: unknown particle group 'bead'; did you mean 'beads'?" in msg


def test_unknown_predicate_type_suggests(tmp_path: Path) -> None:
    p = _mutated(tmp_path, "{type: on, object: leg_a", "{type: onn, object: leg_a")
    msg = _error(p)
    _assert_at(msg, p, "type: onn")
    assert "subtasks.3.success.of.0.type: unknown predicate type 'onn'; did you mean 'on'" in msg


def test_predicate_without_type(tmp_path: Path) -> None:
    p = _mutated(tmp_path, "{type: joint_above, joint:", "{joint:")
    msg = _error(p)
    _assert_at(msg, p, "success: {joint:")
    assert "a predicate needs a type: key, one of joint_above" in msg


def test_unknown_key_in_predicate_suggests(tmp_path: Path) -> None:
    p = _mutated(tmp_path, "support: top}", "suport: top}")
    msg = _error(p)
    _assert_at(msg, p, "suport")
    assert "subtasks.3.success.of.0.suport: unknown key (did you mean 'support'?)" in msg


def test_unknown_key_in_subtask_suggests(tmp_path: Path) -> None:
    p = _mutated(tmp_path, "after: [open_drawer]\n  - id: grasp_b", "afterr: [open_drawer]\n  - id: grasp_b")
    msg = _error(p)
    _assert_at(msg, p, "afterr:")
    assert "subtasks.1.afterr: unknown key (did you mean 'after'?)" in msg


def test_unknown_key_in_skill_params_suggests(tmp_path: Path) -> None:
    p = _mutated(tmp_path, "params: {depth: 0.01}", "params: {dept: 0.01}")
    msg = _error(p)
    _assert_at(msg, p, "dept:")
    assert "subtasks.1.params.dept: unknown key (did you mean 'depth'?)" in msg


def test_bad_value_in_skill_params(tmp_path: Path) -> None:
    p = _mutated(tmp_path, "params: {depth: 0.01}", "params: {depth: -0.01}")
    msg = _error(p)
    _assert_at(msg, p, "depth: -0.01")
    assert "subtasks.1.params.depth: Input should be greater than or equal to 0 (got -0.01)" in msg


def test_bad_subtask_id(tmp_path: Path) -> None:
    p = _mutated(tmp_path, "id: grasp_b", "id: Grasp-B")
    msg = _error(p)
    _assert_at(msg, p, "id: Grasp-B")
    assert "subtasks.2.id: String should match pattern" in msg


def test_duplicate_subtask_id(tmp_path: Path) -> None:
    p = _mutated(tmp_path, "id: grasp_b", "id: grasp_a")
    msg = _error(p)
    lines = [i for i, ln in enumerate(p.read_text().splitlines(), 1) if "id: grasp_a" in ln]
    assert msg.startswith(f"{p}:{lines[1]}:"), msg  # the second one
    assert "subtasks.2.id: duplicate subtask id 'grasp_a' (also subtasks.1); give each subtask its own" in msg


def test_after_names_an_unknown_subtask(tmp_path: Path) -> None:
    p = _mutated(tmp_path, "after: [grasp_a, grasp_b]", "after: [grasp_a, grasp_bb]")
    msg = _error(p)
    _assert_at(msg, p, "grasp_bb")
    assert "subtasks.3.after.1: unknown subtask 'grasp_bb'; did you mean 'grasp_b'" in msg


def test_dependency_cycle_is_printed(tmp_path: Path) -> None:
    text = BASE.replace(
        "    success: {type: joint_above", "    after: [place_a]\n    success: {type: joint_above", 1
    )
    p = _write(tmp_path, text)
    msg = _error(p)
    _assert_at(msg, p, "after: [place_a]")  # the entry that waits for a later subtask
    assert "subtasks.0.after.0: dependency cycle open_drawer -> grasp_a -> place_a -> open_drawer;" in msg
    assert "remove one of these after: entries" in msg


def test_three_cycle_among_later_subtasks(tmp_path: Path) -> None:
    text = """\
name: loop
scene:
  objects:
    - {name: cube, type: box, size: [0.02, 0.02, 0.02]}
subtasks:
  - {id: start, skill: reach, bind: {target: cube}}
  - {id: a, skill: reach, bind: {target: cube}, after: [start, c]}
  - {id: b, skill: reach, bind: {target: cube}, after: [a]}
  - {id: c, skill: reach, bind: {target: cube}, after: [b]}
"""
    p = _write(tmp_path, text)
    msg = _error(p)
    _assert_at(msg, p, "id: a,")
    assert "subtasks.1.after.1: dependency cycle a -> b -> c -> a;" in msg


def test_subtask_after_itself(tmp_path: Path) -> None:
    p = _mutated(tmp_path, "after: [grasp_a, grasp_b]", "after: [grasp_a, place_a]")
    msg = _error(p)
    _assert_at(msg, p, "after: [grasp_a, place_a]")
    assert "dependency cycle place_a -> place_a" in msg


def test_goal_names_an_unknown_subtask(tmp_path: Path) -> None:
    p = _mutated(tmp_path, "subtasks:\n", "goal: [place_b]\nsubtasks:\n")
    msg = _error(p)
    _assert_at(msg, p, "goal:")
    assert "goal.0: unknown subtask 'place_b'; did you mean 'place_a'?" in msg


def test_scene_errors_keep_their_place(tmp_path: Path) -> None:
    p = _mutated(tmp_path, "{name: beads, inside: cup}", "{name: beads, inside: top}")
    msg = _error(p)
    # At the key the problem is about (a scene-wide check located below the scene).
    assert msg.startswith(f"{p}:{_line_of(p, '{name: beads, inside: top}')}:"), msg
    assert "scene.particles.0.inside: particles 'beads': inside: must name a cup or bowl object" in msg
    assert "Value error" not in msg


def test_particles_that_fit_no_container_are_refused(tmp_path: Path) -> None:
    p = _mutated(tmp_path, "{name: beads, inside: cup}", "{name: beads, inside: cup, radius: 0.05}")
    msg = _error(p)
    assert msg.startswith(f"{p}:{_line_of(p, 'radius: 0.05')}:"), msg
    assert "radius 0.05 m does not fit in 'cup' (its opening's radius is" in msg


def test_yaml_syntax_error_names_the_line(tmp_path: Path) -> None:
    p = _mutated(tmp_path, "bind: {object: leg_b}", "bind: {object: leg_b")
    msg = _error(p)
    # The parser notices on the line after the unclosed brace.
    _assert_at(msg, p, "after: [open_drawer]", below="bind: {object: leg_b")
    assert "YAML syntax error:" in msg and "expected ',' or '}'" in msg  # libyaml: "did not find expected"


def test_missing_file() -> None:
    with pytest.raises(SpecError, match="no such file"):
        load_task_spec("tasks/nowhere.yaml")


def test_built_in_python_the_same_checks_apply() -> None:
    data = {
        "name": "t",
        "scene": {"objects": [{"name": "cube", "type": "box", "size": [0.02, 0.02, 0.02]}]},
        "subtasks": [{"id": "a", "skill": "reach", "bind": {"target": "cube"}, "after": ["b"]}],
    }
    with pytest.raises(ValidationError, match=r"subtasks\.0\.after\.0: unknown subtask 'b'"):
        TaskSpec.model_validate(data)


def test_schema_file_is_in_sync() -> None:
    committed = (ROOT / "tasks" / "schema.json").read_text()
    assert committed == schema_text(), "run: .venv/bin/python -m skillchain.graph.schema"
    schema = task_json_schema()
    assert {"name", "scene", "subtasks"} <= set(schema["required"])
    assert "On" in schema["$defs"] and json.loads(committed) == schema


def _cli(*args: str) -> subprocess.CompletedProcess[str]:
    cmd = [sys.executable, "-m", "skillchain", "validate", *args]
    return subprocess.run(cmd, capture_output=True, text=True, cwd=ROOT, timeout=120)


def test_cli_validate_good_task_and_skill() -> None:
    res = _cli("tasks/kitchen.yaml")
    assert res.returncode == 0, res.stderr
    assert res.stdout.strip() == "tasks/kitchen.yaml: ok (8 subtasks, DAG depth 8)"
    res = _cli("skills/reach.yaml")
    assert res.returncode == 0 and res.stdout.startswith("skills/reach.yaml: ok (skill reach"), res.stderr


def test_cli_validate_bad_task_is_one_line(tmp_path: Path) -> None:
    p = _mutated(tmp_path, "after: [grasp_a, grasp_b]", "after: [grasp_a, grasp_bb]")
    res = _cli(str(p))
    assert res.returncode == 2 and "Traceback" not in res.stderr
    lines = [ln for ln in res.stderr.splitlines() if ln.strip()]
    assert len(lines) == 1 and lines[0].startswith(f"error: {p}:{_line_of(p, 'grasp_bb')}:"), res.stderr
    assert "did you mean 'grasp_b'" in lines[0]


def test_filled_on_a_container_no_particle_fits_is_refused(tmp_path: Path) -> None:
    text = (ROOT / "tasks" / "kitchen_faucet.yaml").read_text()
    p = _mutated(tmp_path, "count: 19, radius: 0.01,", "count: 19, radius: 0.2,", text)
    msg = _error(p)
    _assert_at(msg, p, "{type: filled, container: cup")
    assert "no particle group fits in 'cup' (its opening's radius is 0.025 m; radii: water 0.2 m)" in msg


def test_filled_beyond_what_all_the_water_fills_is_refused_and_the_fix_loads(tmp_path: Path) -> None:
    text = (ROOT / "tasks" / "kitchen_faucet.yaml").read_text()
    # The cup holds 19 of these balls to its brim (147 cm³): 12 fill it to 62%, short of 0.8.
    p = _mutated(tmp_path, "count: 19, radius: 0.01,", "count: 12, radius: 0.01,", text)
    msg = _error(p)
    _assert_at(msg, p, "success: {type: filled, container: cup, fraction: 0.8}")
    assert "filled(cup, 0.8) can never hold: all the scene's balls (water: 12 of radius 0.01 m)" in msg
    assert "fill it to 62% of its brim" in msg and "give water count: 16 or more" in msg
    # The count the message asks for is enough, and one fewer is not.
    assert load_task_spec(_mutated(tmp_path, "count: 19, radius: 0.01,", "count: 16, radius: 0.01,", text))
    assert "count: 16 or more" in _error(_mutated(tmp_path, "count: 19,", "count: 15,", text))


def test_filled_in_a_scene_without_particles_is_refused(tmp_path: Path) -> None:
    text = (ROOT / "tasks" / "kitchen_faucet.yaml").read_text()
    start = text.index("  particles:\n")
    end = text.index("\n", text.index("- {name: water", start)) + 1
    p = _write(tmp_path, text[:start] + text[end:])
    msg = _error(p)
    _assert_at(msg, p, "success: {type: filled, container: cup, fraction: 0.8}")
    assert "filled(cup, 0.8) can never hold: the scene has no particles" in msg


def test_a_connected_success_the_scene_cannot_make_is_refused(tmp_path: Path) -> None:
    text = (ROOT / "tasks" / "table_assembly.yaml").read_text()
    # The part put at another socket than its weld's.
    moved = "bind: {object: leg0, on: top/socket1}"
    p = _mutated(tmp_path, "bind: {object: leg0, on: top/socket3}", moved, text)
    msg = _error(p)
    _assert_at(msg, p, moved)
    assert "puts 'leg0' at 'top/socket1', but the scene welds it to 'top' only at socket 3" in msg
    # No weld for it at all.
    p = _mutated(tmp_path, "    - {part: leg0, to: top, socket: 3, min_cos: 0.94}\n", "", text)
    msg = _error(p)
    _assert_at(msg, p, "{type: connected, a: leg0, b: top}")
    assert "connected(leg0, top) can never hold: the scene joins no 'leg0' to 'top'" in msg
