"""Curriculum specs (load, errors with file:line) and the backward schedule's decisions."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
import yaml

from skillchain.curricula import (
    AlpGmmSpec,
    BackwardSchedule,
    BackwardSpec,
    ResetFreeSpec,
    StageEvent,
    load_curriculum_spec,
)
from skillchain.errors import CheckpointError, CurriculumError, SpecError
from skillchain.skills.base import SKILLS
from skillchain.skills.spec import load_skill_spec

from .conftest import ROOT, line_of

CURRICULA = ROOT / "curricula"


def _write(tmp_path: Path, text: str) -> Path:
    p = tmp_path / "curriculum.yaml"
    p.write_text(text)
    return p


def _subtask_ids(task: str) -> list[str]:
    data = yaml.safe_load((ROOT / "tasks" / f"{task}.yaml").read_text())
    return [s["id"] for s in data["subtasks"]]


# -- shipped specs ---------------------------------------------------------------------------


def test_alp_gmm_reach_spec_loads_and_names_a_real_reach_parameter() -> None:
    spec = load_curriculum_spec(CURRICULA / "alp_gmm_reach.yaml")
    assert isinstance(spec, AlpGmmSpec)
    assert spec.skill == "reach" and spec.names == ("skill.tolerance",)
    assert (spec.fit_rate, spec.random_fraction, spec.k_min, spec.k_max) == (250, 0.2, 2, 10)
    # Both ends of the range, applied to the shipped reach spec, are valid reach parameters.
    reach = load_skill_spec(ROOT / "skills" / "reach.yaml")
    model = SKILLS.get("reach").params_model
    for end in ([p.low for p in spec.params], [p.high for p in spec.params]):
        params = model.model_validate(spec.skill_params(end, reach.params))
        assert params.tolerance == pytest.approx(end[0])  # type: ignore[attr-defined]
    teacher = spec.teacher(rng=0)
    task = teacher.sample_task()
    assert spec.params[0].low <= task[0] <= spec.params[0].high


def test_backward_table_assembly_spec_stages_are_task_subtasks_in_order() -> None:
    spec = load_curriculum_spec(CURRICULA / "backward_table_assembly.yaml")
    assert isinstance(spec, BackwardSpec) and spec.task == "table_assembly"
    ids = _subtask_ids("table_assembly")
    assert spec.stages is not None
    positions = [ids.index(s) for s in spec.stages]
    assert positions == sorted(positions)
    schedule = spec.schedule(rng=0)
    assert schedule.n_stages == len(spec.stages) and spec.stages[schedule.stage] == "insert_leg3"


def test_backward_kitchen_spec_loads() -> None:
    spec = load_curriculum_spec(CURRICULA / "backward_kitchen.yaml")
    assert isinstance(spec, BackwardSpec) and spec.task == "kitchen" and spec.stages is None
    assert spec.window_kind == "sliding" and spec.regress_below == pytest.approx(0.2)
    schedule = spec.schedule(rng=0, n_stages=len(_subtask_ids("kitchen")))
    assert schedule.stage == 7 and schedule.regress_below == pytest.approx(0.2)
    with pytest.raises(CurriculumError, match="number of stages"):
        spec.schedule(rng=0)


def test_defaults_match_the_reference(tmp_path: Path) -> None:
    alp = load_curriculum_spec(
        _write(tmp_path, "type: alp_gmm\nparams:\n  - {name: start.subtask, low: 0, high: 5}\n")
    )
    assert isinstance(alp, AlpGmmSpec)
    assert (alp.fit_rate, alp.random_fraction, alp.k_min, alp.k_max) == (250, 0.2, 2, 10)
    assert alp.alp_min_history == 6
    back = BackwardSpec(type="backward", task="kitchen")
    assert (back.window, back.threshold, back.window_kind, back.replay_fraction) == (50, 0.8, "block", 0.2)
    assert back.regress_below is None and back.source == "oracle"


def test_reset_free_spec_q_min() -> None:
    spec = ResetFreeSpec(type="reset_free", forward_skill="reach", reset_skill="home", reset_horizon=100)
    assert spec.switch_every == 300 and spec.q_min_fraction == pytest.approx(0.3)
    assert spec.q_min == pytest.approx(-70.0)


def test_teacher_reward_scales_returns(tmp_path: Path) -> None:
    text = (
        "type: alp_gmm\nskill: reach\nparams:\n  - {name: skill.offset_high.2, low: 0.05, high: 0.3}\n"
        "reward: return\nreturn_low: -50.0\nreturn_high: 10.0\n"
    )
    spec = load_curriculum_spec(_write(tmp_path, text))
    assert isinstance(spec, AlpGmmSpec)
    assert spec.teacher_reward(False, -20.0) == pytest.approx(0.5)
    assert spec.teacher_reward(True, 99.0) == 1.0
    # A vector component replaces one entry of the skill's own vector.
    out = spec.skill_params([0.25], {"offset_high": [0.06, 0.06, 0.2], "tolerance": 0.02})
    assert out == {"offset_high": [0.06, 0.06, 0.25], "tolerance": 0.02}


# -- bad specs -------------------------------------------------------------------------------

_GOOD_ALP = """type: alp_gmm
skill: reach
params:
  - name: skill.tolerance
    low: 0.005
    high: 0.05
fit_rate: 250
k_min: 2
k_max: 10
"""

_GOOD_BACKWARD = """type: backward
task: kitchen
window: 50
threshold: 0.8
replay_fraction: 0.2
"""

_GOOD_RESET_FREE = """type: reset_free
forward_skill: open
reset_skill: close_drawer
reset_horizon: 100
reset_oracle: close_drawer
reset_demos: 30
"""


_A, _B, _R = _GOOD_ALP, _GOOD_BACKWARD, _GOOD_RESET_FREE


@pytest.mark.parametrize(
    ("base", "old", "new", "needle", "expected"),
    [
        (
            _A,
            "    high: 0.05",
            "    high: 0.001",
            "high: 0.001",
            "params.0.high: low (0.005) must be <= high (0.001)",
        ),
        (_A, "k_min: 2", "k_min: 12", "k_max:", "k_max: k_min (12) must be <= k_max (10)"),
        (_A, "fit_rate: 250", "fit_rate: 5", "k_max:", "cannot exceed fit_rate"),
        (_A, "k_max: 10", "k_mx: 10", "k_mx:", "k_mx: unknown key (did you mean 'k_max'?)"),
        (_A, "skill.tolerance", "skill.tolerence", "name:", "has no parameter 'tolerence'"),
        (_A, "skill.tolerance", "skill.offset_high", "name:", "is a vector"),
        (_A, "skill.tolerance", "skill.offset_high.3", "name:", "has 3 components"),
        (_A, "skill.tolerance", "distance", "name:", "a task dimension is skill.<param>"),
        (_A, "    low: 0.005", "    low: 0.0", "low: 0.0", "tolerance = 0.0: Input should be greater"),
        (_A, "skill: reach", "skill: rech", "skill:", "unknown skill 'rech'; did you mean 'reach'?"),
        (_A, "skill: reach\n", "", "name:", "needs skill:"),
        (_A, "k_max: 10", "k_max: 10\nreward: return", "reward:", "needs return_low and return_high"),
        (_A, "k_max: 10", "k_max: 10\nrandom_fraction: 1.5", "random_", "less than or equal to 1"),
        (_A, "type: alp_gmm", "type: alp_gm", "type:", "unknown curriculum type 'alp_gm'; did you mean"),
        (_B, "threshold: 0.8", "threshold: 1.8", "threshold", "less than or equal to 1"),
        (_B, "replay_fraction: 0.2", "replay_fraction: -0.1", "replay", "greater than or equal"),
        (_B, "window: 50", "window: 0", "window:", "greater than 0"),
        (_B, "window: 50", "window: 50\nwindow_kind: rolling", "window_kind", "'block' or 'sliding'"),
        (_B, "window: 50", "window: 50\nregress_below: 0.9", "regress_below", "must be < threshold"),
        (_B, "window: 50", "window: 50\nsource: scripted", "source", "'oracle' or 'skills'"),
        (_R, "reset_oracle: close_drawer", "reset_oracle: close_door", "reset_oracle", "known: close_drawer"),
        (_R, "reset_oracle: close_drawer\n", "", "reset_demos", "reset_demos needs a reset_oracle"),
        (_R, "reset_demos: 30", "reset_demos: -1", "reset_demos", "greater than or equal to 0"),
    ],
)
def test_bad_spec_names_file_line_and_problem(
    tmp_path: Path, base: str, old: str, new: str, needle: str, expected: str
) -> None:
    assert old in base
    p = _write(tmp_path, base.replace(old, new, 1))
    with pytest.raises(SpecError) as exc:
        load_curriculum_spec(p)
    msg = str(exc.value)
    assert msg.startswith(f"{p}:{line_of(p, needle)}:"), msg
    assert expected in msg, msg


def test_missing_type_and_missing_file(tmp_path: Path) -> None:
    with pytest.raises(SpecError, match=r":1:1: type: required key is missing \(one of alp_gmm, backward"):
        load_curriculum_spec(_write(tmp_path, "task: kitchen\n"))
    with pytest.raises(SpecError, match="no such file"):
        load_curriculum_spec(tmp_path / "nope.yaml")


# -- backward schedule -----------------------------------------------------------------------


def _run(schedule: BackwardSchedule, outcomes: list[bool]) -> list[StageEvent | None]:
    return [schedule.record(schedule.stage, ok) for ok in outcomes]


def test_starts_at_the_last_stage() -> None:
    assert BackwardSchedule(5, rng=0).stage == 4


def test_moves_one_stage_earlier_after_a_passing_block() -> None:
    s = BackwardSchedule(4, window=10, threshold=0.8, replay_fraction=0.0, rng=0)
    events = _run(s, [False, False] + [True] * 8)  # 8/10, the failures first
    assert events[:9] == [None] * 9  # a block is judged only when full
    assert events[9] == StageEvent("moved", 3, 2, 0.8, 10)
    assert s.stage == 2 and s.window_results == ()


def test_does_not_move_on_a_failing_block_and_starts_a_new_one() -> None:
    s = BackwardSchedule(4, window=10, threshold=0.8, replay_fraction=0.0, rng=0)
    assert _run(s, [True] * 7 + [False] * 3) == [None] * 10
    assert s.stage == 3 and s.window_results == ()  # block cleared
    # The old block's successes do not carry over: 7 more successes are not enough.
    assert _run(s, [True] * 7) == [None] * 7 and s.stage == 3
    assert _run(s, [True, False, True])[-1] is not None and s.stage == 2


def test_sliding_window_moves_as_soon_as_the_last_window_passes() -> None:
    outcomes = [False] * 3 + [True] * 7 + [True]  # 7/10 after 10 episodes, 8/10 after 11
    sliding = BackwardSchedule(4, window=10, threshold=0.8, window_kind="sliding", replay_fraction=0.0, rng=0)
    block = BackwardSchedule(4, window=10, threshold=0.8, window_kind="block", replay_fraction=0.0, rng=0)
    events = _run(sliding, outcomes)
    assert events[:10] == [None] * 10 and events[10] is not None and events[10].kind == "moved"
    assert sliding.stage == 2
    assert _run(block, outcomes) == [None] * 11 and block.stage == 3


def test_only_episodes_at_the_current_stage_count() -> None:
    s = BackwardSchedule(4, window=5, threshold=0.8, replay_fraction=0.0, rng=0)
    _run(s, [True] * 5)
    assert s.stage == 2
    for _ in range(20):  # replays of the mastered stage 3 never move the start
        assert s.record(3, True) is None
    assert s.stage == 2 and s.window_results == ()
    assert s.episodes == (0, 0, 0, 25) and s.successes == (0, 0, 0, 25)
    with pytest.raises(CurriculumError):
        s.record(4, True)


def test_no_move_past_the_first_stage() -> None:
    s = BackwardSchedule(2, window=3, threshold=0.5, replay_fraction=0.0, rng=0)
    assert _run(s, [True] * 3)[-1] is not None and s.stage == 0
    assert _run(s, [True] * 9) == [None] * 9 and s.stage == 0


def test_replay_fraction_draws_later_stages_uniformly() -> None:
    s = BackwardSchedule(6, window=2, threshold=0.5, replay_fraction=0.2, rng=1)
    assert {s.sample_start() for _ in range(500)} == {5}  # nothing to replay at the last stage
    _run(s, [True] * 6)  # three moves: stage 2, stages 3..5 mastered
    assert s.stage == 2
    n = 12_000
    starts = np.bincount([s.sample_start() for _ in range(n)], minlength=6) / n
    assert starts[:2].sum() == 0.0  # never an earlier, unmastered stage
    assert abs(starts[2] - 0.8) < 4 * np.sqrt(0.16 / n)
    np.testing.assert_allclose(starts[3:], [0.2 / 3] * 3, atol=0.012)


def test_regresses_when_success_collapses_if_enabled() -> None:
    s = BackwardSchedule(4, window=10, threshold=0.8, replay_fraction=0.0, regress_below=0.3, rng=0)
    _run(s, [True] * 10)
    assert s.stage == 2
    events = _run(s, [True] * 2 + [False] * 8)  # 20% < 30%
    assert events[-1] == StageEvent("regressed", 2, 3, 0.2, 20)
    assert s.stage == 3
    # Not below the last stage, however badly it goes.
    assert _run(s, [False] * 10) == [None] * 10 and s.stage == 3


def test_no_regression_when_disabled() -> None:
    s = BackwardSchedule(4, window=10, threshold=0.8, replay_fraction=0.0, rng=0)
    _run(s, [True] * 10)
    assert _run(s, [False] * 30) == [None] * 30 and s.stage == 2


@pytest.mark.parametrize("kind", ["block", "sliding"])
def test_schedule_state_round_trip(kind: str) -> None:
    def episode(s: BackwardSchedule, i: int) -> tuple[int, StageEvent | None]:
        stage = s.sample_start()
        return stage, s.record(stage, (i * 7919) % 10 < 8)

    kwargs = {"window": 10, "threshold": 0.7, "regress_below": 0.3}
    a = BackwardSchedule(8, window_kind=kind, rng=5, **kwargs)  # type: ignore[arg-type]
    for i in range(37):
        episode(a, i)
    saved = json.loads(json.dumps(a.state_dict()))
    b = BackwardSchedule(8, window_kind=kind, rng=123, **kwargs)  # type: ignore[arg-type]
    b.load_state_dict(saved)
    assert (b.stage, b.window_results) == (a.stage, a.window_results)
    trace_a = [episode(a, i) for i in range(37, 200)]
    trace_b = [episode(b, i) for i in range(37, 200)]
    assert trace_a == trace_b
    assert any(e is not None for _, e in trace_a)  # the continuation does move
    assert a.state_dict() == b.state_dict()


def test_schedule_state_from_other_settings_is_refused() -> None:
    a = BackwardSchedule(4, window=10, rng=0)
    with pytest.raises(CheckpointError, match="window"):
        BackwardSchedule(4, window=20, rng=0).load_state_dict(a.state_dict())
    with pytest.raises(CheckpointError, match="malformed"):
        BackwardSchedule(4, window=10, rng=0).load_state_dict({"version": 1, "config": a.config()})


@pytest.mark.parametrize(
    "kwargs",
    [{"n_stages": 0}, {"window": 0}, {"threshold": 1.2}, {"replay_fraction": -0.1}, {"regress_below": 0.9}],
)
def test_bad_schedule_settings_raise(kwargs: dict[str, float]) -> None:
    args = {"n_stages": 3, **kwargs}
    with pytest.raises(CurriculumError):
        BackwardSchedule(rng=0, **args)  # type: ignore[arg-type]
