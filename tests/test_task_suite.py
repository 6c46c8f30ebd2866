"""The procedural task suite: its instances are valid task files in reach, drawn afresh per
suite seed, with no params; and each template's oracle episode runs end to end."""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml

from benchmarks.task_suite import TEMPLATES, _evaluate, write_instance
from skillchain.graph.reach_check import reachability
from skillchain.graph.spec import load_task_spec


@pytest.mark.parametrize("template", list(TEMPLATES))
def test_instances_are_valid_reachable_and_carry_no_params(template: str, tmp_path: Path) -> None:
    for k in range(10):
        path = write_instance(template, 0, k, tmp_path)
        spec = load_task_spec(path)  # validates bindings, kinds, predicates and reach
        assert all(r.share == 1.0 for r in reachability(spec)), path
        assert all(not s.params for s in spec.subtasks)
        assert path == tmp_path / "s0" / template / f"{k:03d}.yaml"
    a = yaml.safe_load(write_instance(template, 0, 0, tmp_path).read_text())
    b = yaml.safe_load(write_instance(template, 1, 0, tmp_path).read_text())
    again = yaml.safe_load(write_instance(template, 0, 0, tmp_path / "again").read_text())
    assert a == again and a["scene"] != b["scene"]  # drawn from the suite seed, afresh per seed


@pytest.mark.mujoco
@pytest.mark.parametrize("template", list(TEMPLATES))
def test_an_oracle_episode_of_each_template_runs(template: str, tmp_path: Path) -> None:
    path = write_instance(template, 0, 0, tmp_path)
    data = _evaluate(path, "oracle", 1, 0)
    (episode,) = data["per_episode"]
    assert set(episode["done"]) == {s.id for s in load_task_spec(path).subtasks}
    assert episode["attempts"] and episode["attempts"][0]["subtask"] == load_task_spec(path).subtasks[0].id
    assert _evaluate(path, "oracle", 1, 0) == data  # cached beside the task file
    assert len(list(path.parent.glob(f"{path.stem}.oracle.*.json"))) == 1


def test_a_partial_run_keeps_the_other_templates_rows_dated(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    import argparse
    import datetime
    import json
    from collections import Counter

    import benchmarks.common
    import benchmarks.task_suite as suite

    monkeypatch.setattr(suite, "RESULTS", tmp_path)
    monkeypatch.setattr(benchmarks.common, "RESULTS", tmp_path)
    old = {"template": "pick_place", "policy": "oracle", "suite_seed": 0, "episodes": 4, "successes": 4}
    old |= {"full_success": 1.0, "ci95": [0.5, 1.0], "failures": {}}
    stale = {**old, "template": "pour_place", "successes": 1, "full_success": 0.25}
    other_suite = {**stale, "suite_seed": 1, "successes": 2, "full_success": 0.5}
    (tmp_path / "task_suite.json").write_text(
        json.dumps({"date": "2026-12-01T00:00:00", "rows": [old, stale, other_suite]})
    )
    rows = {
        (0, "pour_place", "oracle"): {
            "episodes": 4,
            "successes": 3,
            "failures": Counter({"carry: timeout": 1}),
        }
    }
    args = argparse.Namespace(
        templates=["pour_place"],
        policies=["oracle"],
        suite_seeds=[0],
        instances=2,
        episodes=2,
        keep_other_templates=True,
    )
    suite._report(rows, args)
    out = json.loads((tmp_path / "task_suite.json").read_text())["rows"]
    # pour_place of suite 0 is replaced by this run's measurement; pick_place and pour_place of
    # suite 1 (not run now) are kept with their old date.
    today = datetime.datetime.now(datetime.UTC).strftime("%Y-%m-%d")
    assert [(r["template"], r["suite_seed"], r["successes"], r["measured"][:10]) for r in out] == [
        ("pick_place", 0, 4, "2026-12-01"),
        ("pour_place", 0, 3, today),
        ("pour_place", 1, 2, "2026-12-01"),
    ]
    assert (
        out[0]["measured"] == "2026-12-01 00:00"
        and "2026-12-01 00:00" in (tmp_path / "task_suite.md").read_text()
    )
