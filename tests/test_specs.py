"""Skill specs: validation errors name file, line and key; the shipped spec parses."""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml

from skillchain.errors import SpecError, UnknownNameError
from skillchain.graph.spec import load_task_spec
from skillchain.skills.grasp import DEEP_DEPTH, RIM_DEPTH, RIM_MIN_WIDTH, GraspParams
from skillchain.skills.spec import load_skill_spec, resolve_skill_spec

from .conftest import ROOT, line_of

REACH = ROOT / "skills" / "reach.yaml"


def _write(tmp_path: Path, text: str) -> Path:
    p = tmp_path / "spec.yaml"
    p.write_text(text)
    return p


def _mutated(tmp_path: Path, old: str, new: str) -> Path:
    text = REACH.read_text()
    assert old in text
    return _write(tmp_path, text.replace(old, new, 1))


def _line_of(path: Path, needle: str) -> int:
    return next(i for i, ln in enumerate(path.read_text().splitlines(), 1) if needle in ln)


def test_shipped_reach_spec_parses() -> None:
    spec = load_skill_spec(REACH)
    assert spec.skill == "reach" and spec.bind == {"target": "cube"}
    assert spec.parsed_params().tolerance == pytest.approx(0.02)  # type: ignore[attr-defined]


def test_a_chain_fraction_runs_the_chain_in_that_share_of_episodes_only(tmp_path: Path) -> None:
    from types import SimpleNamespace

    import numpy as np

    from skillchain.skills.env import SkillEnv

    spec = load_skill_spec(REACH)  # half its episodes first take the hand over another object
    assert spec.start.type == "chain" and spec.start.chain_fraction == pytest.approx(0.5)
    env = SimpleNamespace(skill_spec=spec, _rng=np.random.default_rng(0))
    skipped = [SkillEnv._skips_chain(env) for _ in range(2000)]  # type: ignore[arg-type]
    assert 0.45 < np.mean(skipped) < 0.55
    # Without it nothing is drawn: a spec's stream of starts is what it was before the option.
    whole = spec.model_copy(update={"start": spec.start.model_copy(update={"chain_fraction": 1.0})})
    env = SimpleNamespace(skill_spec=whole, _rng=np.random.default_rng(0))
    assert not SkillEnv._skips_chain(env)  # type: ignore[arg-type]
    assert env._rng.random() == np.random.default_rng(0).random()
    # Only a chain start takes it.
    bad = _mutated(tmp_path, "  type: chain\n", "  type: scene\n")
    with pytest.raises(SpecError, match="chain_fraction < 1 is for type: chain"):
        load_skill_spec(bad)


def test_unknown_key_names_file_line_and_suggestion(tmp_path: Path) -> None:
    p = _mutated(tmp_path, "    gamma: 0.95", "    gama: 0.95")
    with pytest.raises(SpecError) as exc:
        load_skill_spec(p)
    msg = str(exc.value)
    assert msg.startswith(f"{p}:{_line_of(p, 'gama:')}:")
    assert "train.sac.gama" in msg and "did you mean 'gamma'" in msg


def test_unknown_key_in_skill_params_names_its_line(tmp_path: Path) -> None:
    p = _mutated(tmp_path, "  tolerance: 0.02", "  tolerence: 0.02")
    with pytest.raises(SpecError) as exc:
        load_skill_spec(p)
    msg = str(exc.value)
    assert msg.startswith(f"{p}:{_line_of(p, 'tolerence')}:")
    assert "params.tolerence" in msg and "did you mean 'tolerance'" in msg


def test_wrong_type_reports_value(tmp_path: Path) -> None:
    p = _mutated(tmp_path, "max_steps: 50", "max_steps: fifty")
    with pytest.raises(SpecError, match=r"max_steps: .*fifty"):
        load_skill_spec(p)


def test_unknown_skill_suggests(tmp_path: Path) -> None:
    p = _mutated(tmp_path, "skill: reach", "skill: reahc")
    with pytest.raises(SpecError) as exc:
        load_skill_spec(p)
    assert f":{_line_of(p, 'skill: reahc')}:" in str(exc.value)
    assert "did you mean 'reach'" in str(exc.value)


def test_binding_to_unknown_object(tmp_path: Path) -> None:
    p = _mutated(tmp_path, "  target: cube", "  target: cub")
    with pytest.raises(SpecError, match="unknown object 'cub'; did you mean 'cube'"):
        load_skill_spec(p)


def test_yaml_syntax_error_names_line(tmp_path: Path) -> None:
    p = _write(tmp_path, "skill: reach\nbind: {target: cube\nmax_steps: 3\n")
    with pytest.raises(SpecError, match=r"spec.yaml:\d+:\d+: YAML syntax error"):
        load_skill_spec(p)


def test_object_size_must_match_type(tmp_path: Path) -> None:
    p = _mutated(tmp_path, "size: [0.02, 0.02, 0.02]", "size: [0.02, 0.02]")
    with pytest.raises(SpecError, match="a box takes 3 positive size values"):
        load_skill_spec(p)


def test_timestep_must_divide_control_period(tmp_path: Path) -> None:
    p = _mutated(tmp_path, "sim_timestep: 0.005", "sim_timestep: 0.007")
    with pytest.raises(SpecError, match="whole multiple"):
        load_skill_spec(p)


def test_resolve_by_name_and_unknown_name() -> None:
    spec, path = resolve_skill_spec("reach")
    assert spec.skill == "reach" and path == Path("skills/reach.yaml")
    with pytest.raises(UnknownNameError, match="did you mean 'reach'"):
        resolve_skill_spec("reac")


def test_env_hash_ignores_training_recipe(tmp_path: Path) -> None:
    base = load_skill_spec(REACH)
    more_steps = load_skill_spec(_mutated(tmp_path, "timesteps: 30000", "timesteps: 99"))
    assert base.env_hash() == more_steps.env_hash()
    data = yaml.safe_load(REACH.read_text())
    data["params"]["tolerance"] = 0.05
    other = _write(tmp_path, yaml.safe_dump(data))
    assert load_skill_spec(other).env_hash() != base.env_hash()


def test_yaml_on_is_a_key_not_a_boolean(tmp_path: Path) -> None:
    spec = load_skill_spec(ROOT / "skills" / "place.yaml")
    assert spec.bind == {"object": "cube", "on": "pad"}


def test_chain_step_params_error_names_its_line(tmp_path: Path) -> None:
    text = (ROOT / "skills" / "grasp.yaml").read_text().replace("relative_to: top", "relative_too: top")
    p = _write(tmp_path, text)
    with pytest.raises(SpecError) as exc:
        load_skill_spec(p)
    assert f":{_line_of(p, 'relative_too')}:" in str(exc.value)
    assert "start.chain.0.params.relative_too" in str(exc.value)


def test_start_chain_needs_steps(tmp_path: Path) -> None:
    text = REACH.read_text()
    start, train = text.index("\nstart:\n"), text.index("\ntrain:\n")
    p = _write(tmp_path, text[:start] + "\nstart:\n  type: chain" + text[train:])
    with pytest.raises(SpecError, match="type: chain needs a non-empty chain"):
        load_skill_spec(p)


@pytest.mark.parametrize("task", sorted(p.stem for p in (ROOT / "tasks").glob("*.yaml")))
def test_grasp_trains_the_depth_each_task_asks_for(task: str) -> None:
    """Every grasp in a shipped task closes at a depth the grasp spec trains for that object:
    a cup (at least ``depth_range_min_width`` wide) within ``depth_range``, a leg or box at
    ``depth`` (the spec keeps narrow objects there, since a shallow pinch tips a tall leg)."""
    trained = load_skill_spec(ROOT / "skills" / "grasp.yaml").parsed_params()
    assert isinstance(trained, GraspParams) and trained.depth_range is not None
    assert trained.depth_range_min_width is not None
    # The default depth (no params) follows the same rule as the training spec.
    assert trained.depth_range_min_width == RIM_MIN_WIDTH and trained.depth == DEEP_DEPTH
    spec = load_task_spec(ROOT / "tasks" / f"{task}.yaml")
    objects = {o.name: o for o in spec.scene.objects}
    grasps = [s for s in spec.subtasks if s.skill == "grasp"]
    for sub in grasps:
        asked = sub.parsed_params()
        assert isinstance(asked, GraspParams)
        width = 2 * max(objects[sub.bind["object"]].half_extents[:2])
        depth = asked.depth
        if depth is None:
            depth = RIM_DEPTH if width >= RIM_MIN_WIDTH else DEEP_DEPTH
        if width >= trained.depth_range_min_width:
            lo, hi = trained.depth_range
            assert lo <= depth <= hi, f"{sub.id}: depth {depth} outside {trained.depth_range}"
        else:
            narrow = f"{sub.id}: {width:.3f} m wide, asked for depth {depth}"
            assert depth == pytest.approx(trained.depth), narrow


def test_controller_impl_is_chosen_in_the_scene_and_left_out_of_hashes(tmp_path: Path) -> None:
    fast = load_skill_spec(REACH)
    assert fast.scene.controller_impl == "fast"  # the default
    slow = load_skill_spec(
        _mutated(tmp_path, "sim_timestep: 0.005", "sim_timestep: 0.005\n  controller_impl: robosuite")
    )
    assert slow.scene.controller_impl == "robosuite"
    # One control law: shipped policies and start banks hold under either implementation.
    assert slow.env_hash() == fast.env_hash() and slow.scene_hash() == fast.scene_hash()
    task = load_task_spec(ROOT / "tasks" / "kitchen.yaml")
    other = task.scene.model_copy(update={"controller_impl": "robosuite"})
    assert other.content_hash() == task.scene.content_hash()


@pytest.mark.parametrize(
    ("line", "names"),
    [
        ("controller_impl: turbo", ["'fast'", "'robosuite'"]),
        ("controller: IK_POSE", ["'OSC_POSITION'", "'OSC_POSE'"]),  # what fast (and the spec) supports
        ("robot: Sawyer", ["'Panda'"]),
    ],
)
def test_unsupported_controller_or_robot_names_what_is_supported(
    tmp_path: Path, line: str, names: list[str]
) -> None:
    p = _mutated(tmp_path, "sim_timestep: 0.005", f"sim_timestep: 0.005\n  {line}")
    with pytest.raises(SpecError) as err:
        load_skill_spec(p)
    message = str(err.value)
    assert len(message.splitlines()) == 1 and f"{p}:{line_of(p, line)}" in message
    assert all(n in message for n in names), message
