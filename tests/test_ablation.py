"""``benchmarks/ablation.py``: a tiny run of every condition (one seed, a few hundred control
steps) completes and writes a well-formed row; run again, it skips the finished runs."""

from __future__ import annotations

import datetime
import json
import shutil
import subprocess
import sys
from pathlib import Path
from typing import Any

import pytest

REPO = Path(__file__).resolve().parents[1]


@pytest.mark.mujoco
@pytest.mark.timeout(1500)
def test_every_condition_runs_writes_its_row_and_a_rerun_skips_finished_runs(tmp_path: Path) -> None:
    cmd = [
        sys.executable, "-m", "benchmarks.ablation", "--tasks", "table_assembly_goal", "--seeds", "0",
        "--budget", "200", "--reward-scales", "1", "--demos", "60", "--final-episodes", "1",
        "--eval-episodes", "1", "--hl-eval-every", "4", "--root", str(tmp_path / "runs"),
        "--results", str(tmp_path / "results"),
    ]  # fmt: skip
    first = subprocess.run(cmd, cwd=REPO, capture_output=True, text=True)
    assert first.returncode == 0, first.stderr[-2000:]
    data = json.loads((tmp_path / "results" / "ablation.json").read_text())
    assert [r["condition"] for r in data["rows"]] == ["flat_sac", "flat_sac_backward", "hl", "hl_backward"]
    for row in data["rows"]:
        (seed,) = row["seeds"]
        assert seed["seed"] == 0 and 0.0 <= seed["full_success"] <= 1.0 and seed["episodes"] == 1
        assert seed["low_level_steps"] >= 200 and seed["wall_time_s"] > 0 and seed["curve"]
        backward = row["condition"].endswith("_backward")
        assert (seed["fast_forward_steps"] > 0) == backward  # the curriculum's steps are counted
        hierarchy = row["condition"].startswith("hl")
        assert ("skills" in seed) == hierarchy  # which trainings of the skills acted
        if hierarchy:
            card = json.loads((REPO / "skills" / "library" / "carry" / "card.json").read_text())
            assert seed["skills"]["carry"] == Path(card["run_dir"]).name
    assert (tmp_path / "results" / "ablation.png").stat().st_size > 0
    assert "Ours beside theirs" in (tmp_path / "results" / "ablation.md").read_text()
    finals = sorted((tmp_path / "runs").glob("*/base-s0/final.json"))
    assert len(finals) == 4
    stamps = [f.stat().st_mtime_ns for f in finals]
    written = {f: f.stat().st_mtime_ns for f in (tmp_path / "results").glob("ablation.*")}
    again = subprocess.run(cmd, cwd=REPO, capture_output=True, text=True)
    assert again.returncode == 0, again.stderr[-2000:]
    assert [f.stat().st_mtime_ns for f in finals] == stamps  # finished runs are not run again
    # Seeds already in the results file are not run again even when their run folders are gone
    # (a new checkout keeps no runs/).
    shutil.rmtree(tmp_path / "runs")
    third = subprocess.run(cmd, cwd=REPO, capture_output=True, text=True)
    assert third.returncode == 0, third.stderr[-2000:]
    assert not (tmp_path / "runs" / "table_assembly_goal-hl").exists()
    assert json.loads((tmp_path / "results" / "ablation.json").read_text())["rows"] == data["rows"]
    # Nothing ran, so nothing was rewritten (not even the date a committed page would go stale on).
    assert {f: f.stat().st_mtime_ns for f in written} == written
    # After a change to what they measure, seeds finished before a date run again and replace
    # their rows; once rerun, they are not stale any more.
    today = datetime.date.today()
    hl = [*cmd, "--conditions", "hl", "--rerun-before", (today + datetime.timedelta(days=1)).isoformat()]
    rerun = subprocess.run(hl, cwd=REPO, capture_output=True, text=True)
    assert rerun.returncode == 0, rerun.stderr[-2000:]
    assert (tmp_path / "runs" / "table_assembly_goal-hl" / "base-s0" / "final.json").exists()
    rows = {
        r["condition"]: r for r in json.loads((tmp_path / "results" / "ablation.json").read_text())["rows"]
    }
    assert rows["hl"]["seeds"][0]["finished"] == today.isoformat()
    assert rows["flat_sac"] == next(r for r in data["rows"] if r["condition"] == "flat_sac")
    final = tmp_path / "runs" / "table_assembly_goal-hl" / "base-s0" / "final.json"
    stamp = final.stat().st_mtime_ns
    assert subprocess.run([*hl[:-1], today.isoformat()], cwd=REPO, capture_output=True).returncode == 0
    assert final.stat().st_mtime_ns == stamp


def test_a_rerun_sets_finished_runs_aside_and_resumes_an_unfinished_one(tmp_path: Path) -> None:
    import benchmarks.ablation as ablation

    old = {"seed": 0, "finished": "2026-12-01"}
    assert ablation.stale(old, datetime.date(2026, 12, 2)) and not ablation.stale(
        old, datetime.date(2026, 12, 1)
    )
    assert ablation.stale({"seed": 0}, datetime.date(2000, 1, 1)) and not ablation.stale(old, None)
    for seed, finished in ((0, True), (1, False)):
        run = tmp_path / f"base-s{seed}"
        run.mkdir()
        if finished:
            (run / "final.json").write_text("{}")
    ablation.set_aside(tmp_path, [0, 1, 2])
    aside = tmp_path / f"replaced-{datetime.date.today().isoformat()}"
    assert (aside / "base-s0" / "final.json").exists() and not (tmp_path / "base-s0").exists()
    assert (tmp_path / "base-s1").exists() and not (aside / "base-s1").exists()


def _row(
    task: str, condition: str, success: dict[int, float], subtasks: dict[int, float] | None = None
) -> dict[str, object]:
    seeds = [
        {"seed": k, "full_success": v, "mean_subtasks": (subtasks or {}).get(k)} for k, v in success.items()
    ]
    return {"task": task, "condition": condition, "seeds": seeds,
            "summary": {"mean_full_success": sum(success.values()) / len(success)}}  # fmt: skip


def test_the_curriculum_verdict_is_seed_by_seed_on_the_shared_seeds() -> None:
    from benchmarks.ablation import curriculum_effect

    rows = [
        _row("kitchen_goal", "hl", {0: 1.0, 1: 0.35, 2: 0.96}),
        _row("kitchen_goal", "hl_backward", {0: 1.0, 1: 1.0, 2: 1.0}),
        _row("table_assembly_goal", "flat_sac", {0: 0.0, 1: 0.0}, {0: 0.71, 1: 0.15}),
        _row("table_assembly_goal", "flat_sac_backward", {0: 0.0, 1: 0.0, 2: 0.1}, {0: 3.9, 1: 0.0, 2: 5.0}),
        _row("chair_assembly_goal", "hl", {0: 1.0}),  # no curriculum row: no verdict
    ]
    lines = curriculum_effect(rows)  # type: ignore[arg-type]
    assert len(lines) == 2
    assert (
        "`kitchen_goal`, the hierarchy" in lines[0] and "better on 2, worse on 0, equal on 1 of 3" in lines[0]
    )
    assert "seed 1: 35% → 100%" in lines[0]
    assert "`table_assembly_goal`, the flat learner" in lines[1] and "no difference" in lines[1]
    assert "seed 2" not in lines[1]  # only the seeds both rows have
    # Full success ties on every seed: the subtasks done say how far along each got.
    assert "more on 1, fewer on 1 of 2 seeds (0.71 → 3.90, 0.15 → 0.00)" in lines[1]
    assert "subtasks done" not in lines[0]  # full success already tells the hierarchy apart


def test_our_furniture_rows_stand_beside_the_published_ones() -> None:
    from benchmarks.ablation import PUBLISHED, beside_theirs

    payload = {
        "published": PUBLISHED,
        "rows": [_row("chair_assembly_goal", "hl_backward", {0: 0.99, 1: 1.0})],
    }
    text = beside_theirs(payload)
    chair = next(line for line in text.splitlines() if "`chair_assembly_goal` · chair" in line)
    assert "— · 1%" in chair and "100% (2 seeds) · 55%" in chair  # ours · theirs, by condition
    assert "— · 62%" in chair
    assert "`table_assembly_goal` · table LACK" in text and "`shelf_assembly_goal` · shelf" in text


def test_compute_to_the_first_solve_counts_only_what_came_before_it(monkeypatch: pytest.MonkeyPatch) -> None:
    import benchmarks.ablation as ab

    def report(minutes: float, success: float) -> str:
        return (
            f"- wall time: {minutes} min; stopped\n"
            f"- held-out evaluation: 100 episodes, full-task success {success:.1f}% (95% CI …)\n"
        )

    hl = ab.ROOT / "tasks" / "policies" / "t-maskable-ppo"
    versions = {  # newest first, as git log gives them
        hl / "report.md": [
            ("2026-12-20T00:00:00+00:00", report(30, 99.0)),  # a retrain after the solve
            ("2026-12-10T00:00:00+00:00", report(12, 97.0)),  # the first solve
            ("2026-12-05T00:00:00+00:00", report(60, 40.0)),  # a failed attempt before it
        ],
        hl / "init" / "report.md": [],
    }
    cards = [
        {"created": "2026-12-21T00:00:00+00:00", "wall_time_s": 7200.0},  # after: not counted
        {"created": "2026-12-09T00:00:00+00:00", "wall_time_s": 3600.0},
        {"created": "2026-12-01T00:00:00+00:00", "wall_time_s": 1800.0},
    ]
    monkeypatch.setattr(ab, "file_versions", lambda path: versions.get(path, []))
    monkeypatch.setattr(ab, "card_history", lambda path: cards)
    first = ab.first_solve("t", ["grasp"], {"bank grasp": 0.25})
    assert first is not None
    assert first["solved_at"].startswith("2026-12-10") and first["success"] == pytest.approx(0.97)
    assert first["skills_cpu_h"] == {"grasp": 1.5}
    assert first["high_level_cpu_h"] == pytest.approx(1.2)  # 60 + 12 min
    assert first["total_cpu_h"] == pytest.approx(1.5 + 1.2 + 0.25)
    assert ab.first_solve("t", ["grasp"], {}, solved=0.995) is None  # never reached


def test_each_finished_seed_is_written_before_the_next_one_runs(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """A session cut off in seed 1 keeps seed 0 in the results file (its run folder may be lost)."""
    from types import SimpleNamespace

    import benchmarks.ablation as ablation

    calls: list[list[int]] = []

    def fake_sweep(*a: object, **kw: object) -> list[object]:
        seeds = a[4]
        assert isinstance(seeds, list)
        calls.append(seeds)
        if seeds != [0]:
            raise KeyboardInterrupt  # the session stops mid-run
        return [SimpleNamespace(seed=0)]

    row = {"seed": 0, "full_success": 0.5, "mean_subtasks": 3.0, "episodes": 2, "low_level_steps": 10,
           "fast_forward_steps": 0, "wall_time_s": 1.0, "curve": []}  # fmt: skip
    monkeypatch.setattr(ablation, "sweep", fake_sweep)
    monkeypatch.setattr(ablation, "seed_result", lambda run: dict(row))
    monkeypatch.setattr(ablation, "plot", lambda rows, path: None)
    argv = ["ablation", "--tasks", "kitchen_goal", "--conditions", "hl", "--seeds", "0", "1",
            "--root", str(tmp_path / "runs"), "--results", str(tmp_path / "results")]  # fmt: skip
    monkeypatch.setattr(sys, "argv", argv)
    with pytest.raises(KeyboardInterrupt):
        ablation.main()
    assert calls == [[0], [1]]  # one seed per sweep when runs go one at a time
    (kept,) = json.loads((tmp_path / "results" / "ablation.json").read_text())["rows"]
    assert (kept["condition"], [s["seed"] for s in kept["seeds"]]) == ("hl", [0])
    calls.clear()
    with pytest.raises(KeyboardInterrupt):
        ablation.main()
    assert calls == [[1]]  # rerun: seed 0 is not run again


def test_later_flat_runs_get_the_first_flat_runs_oracle_transitions() -> None:
    """The count comes from the results file, so a new checkout (no run folders, changed cards)
    gives the flat learner no more demonstrations than its first run had."""
    from benchmarks.ablation import first_demos

    def row(counts: list[int]) -> dict[str, Any]:
        return {"seeds": [{"seed": k, "demo_transitions": n} for k, n in enumerate(counts)]}

    kept = {
        ("kitchen_goal", "hl"): row([0]),
        ("kitchen_goal", "flat_sac"): row([33989, 33989]),
    }
    assert first_demos(kept, "kitchen_goal") == 33989
    kept[("kitchen_goal", "flat_sac_backward")] = row([37095])
    assert first_demos(kept, "kitchen_goal") == 33989
    assert first_demos(kept, "table_assembly_goal") is None


def test_two_invocations_writing_at_once_keep_each_others_seeds(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """Two lanes (a core each) finish a seed at the same moment: the second writer waits for the
    first and merges its seed, instead of writing the file without it."""
    import argparse
    import threading

    import benchmarks.ablation as ablation

    monkeypatch.setattr(ablation, "plot", lambda rows, path: None)
    monkeypatch.setattr(ablation, "compute_to_solved", lambda task, bank: {"task": task})
    monkeypatch.setattr(ablation, "table", lambda payload: "| rows |")  # the markdown is tested above
    results = tmp_path / "results"

    def args() -> argparse.Namespace:
        return argparse.Namespace(results=results, budget=200, final_episodes=1, demos=None,
                                  root=tmp_path / "runs", hl_eval_every=4, eval_episodes=1,
                                  bank_cpu_h={"bank": 0.1})  # fmt: skip

    def kept(seed: int) -> dict[tuple[str, str], dict[str, Any]]:
        out: dict[tuple[str, str], dict[str, Any]] = {}
        have = {seed: {"seed": seed, "full_success": 1.0, "mean_subtasks": 8.0, "episodes": 1,
                       "low_level_steps": 200, "fast_forward_steps": 0, "wall_time_s": 1.0,
                       "curve": []}}  # fmt: skip
        ablation.keep_row(out, "kitchen_goal", "hl", have)
        return out

    with ablation.results_lock(results):  # the other lane is mid-write
        late = threading.Thread(target=ablation.write, args=(args(), kept(1), {}))
        late.start()
        late.join(timeout=1.0)
        assert late.is_alive()  # it waits for the lock, and reads the file only once it has it
        ablation._merge_and_write(args(), kept(0), {})
    late.join(timeout=30)
    assert not late.is_alive()
    (row,) = json.loads((results / "ablation.json").read_text())["rows"]
    assert [s["seed"] for s in row["seeds"]] == [0, 1]
    assert not list(results.glob(".*.tmp"))  # written through a rename, nothing left behind


def test_a_seed_read_at_the_start_does_not_overwrite_its_rerun(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    import argparse

    import benchmarks.ablation as ablation

    monkeypatch.setattr(ablation, "plot", lambda rows, path: None)
    monkeypatch.setattr(ablation, "compute_to_solved", lambda task, bank: {"task": task})
    monkeypatch.setattr(ablation, "table", lambda payload: "| rows |")
    results = tmp_path / "results"

    def invocation(ran: set[tuple[str, str, int]]) -> argparse.Namespace:
        return argparse.Namespace(results=results, budget=200, final_episodes=1, demos=None,
                                  root=tmp_path / "runs", hl_eval_every=4, eval_episodes=1,
                                  bank_cpu_h={}, ran=ran)  # fmt: skip

    def rows(success: dict[tuple[str, int], float]) -> dict[tuple[str, str], dict[str, Any]]:
        out: dict[tuple[str, str], dict[str, Any]] = {}
        for condition in {c for c, _ in success}:
            have = {s: {"seed": s, "full_success": v, "mean_subtasks": 1.0, "episodes": 1, "curve": []}
                    for (c, s), v in success.items() if c == condition}  # fmt: skip
            ablation.keep_row(out, "kitchen_goal", condition, have)
        return out

    # A lane reads the file (hl seed 0 at 0%), another invocation reruns that seed (now 90%),
    # then the lane writes the flat seed it ran: the rerun stays.
    ablation._merge_and_write(invocation(set()), rows({("hl", 0): 0.0}), {})
    lane = rows({("hl", 0): 0.0, ("flat_sac", 0): 0.1})
    ablation._merge_and_write(invocation({("kitchen_goal", "hl", 0)}), rows({("hl", 0): 0.9}), {})
    ablation._merge_and_write(invocation({("kitchen_goal", "flat_sac", 0)}), lane, {})
    written = {
        r["condition"]: r["seeds"] for r in json.loads((results / "ablation.json").read_text())["rows"]
    }
    assert [s["full_success"] for s in written["hl"]] == [0.9]
    assert [s["full_success"] for s in written["flat_sac"]] == [0.1]
