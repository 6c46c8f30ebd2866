"""The seeded benchmarks run their conditions as sweeps: each builds the command lines of its
(condition, seed) runs, as a user's sweep file would (no run is started here)."""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Any

import pytest

from benchmarks.common import repo_relative
from skillchain.sweep import SweepSpec, plan

from .conftest import ROOT


class PlannedError(Exception):
    """Stops a benchmark once it has asked for its sweep."""


def _planned(monkeypatch: pytest.MonkeyPatch, module: Any, argv: list[str], tmp_path: Path) -> list[Any]:
    asked: dict[str, Any] = {}

    def fake_sweep(
        name: str, command: str, args: dict[str, Any], grid: dict[str, Any], seeds: list[int], **kw: Any
    ) -> list[Any]:
        asked.update(name=name, command=command, args=args, grid=grid, seeds=seeds, root=kw["root"])
        raise PlannedError

    monkeypatch.setattr(module, "sweep", fake_sweep)
    monkeypatch.setattr(sys, "argv", ["bench", *argv, "--out", str(tmp_path / "bench" / "out")])
    with pytest.raises(PlannedError):
        module.main()
    spec = SweepSpec.model_validate({k: v for k, v in asked.items() if k != "root"} | {"root": "runs/x"})
    assert asked["root"] == tmp_path / "bench"
    return plan(spec, ROOT)


def _option(argv: list[str], flag: str) -> str | None:
    return argv[argv.index(flag) + 1] if flag in argv else None


def test_backward_curriculum_runs_none_and_backward_per_seed(
    monkeypatch: pytest.MonkeyPatch, tmp_path: Path
) -> None:
    from benchmarks import backward_curriculum

    runs = _planned(monkeypatch, backward_curriculum, ["--seeds", "0", "1", "--timesteps", "64"], tmp_path)
    assert [r.folder.name for r in runs] == [
        "curriculum=none-s0",
        "curriculum=none-s1",
        "curriculum=backward_table_assembly_fast-s0",
        "curriculum=backward_table_assembly_fast-s1",
    ]
    none, backward = runs[0].argv(), runs[2].argv()
    assert none[:2] == ["train-task", "tasks/table_assembly.yaml"] and "--curriculum" not in none
    assert _option(backward, "--curriculum") == "curricula/backward_table_assembly_fast.yaml"
    for argv in (none, backward):
        assert _option(argv, "--algo") == "maskable-ppo" and _option(argv, "--actors") == "oracle"
        assert _option(argv, "--timesteps") == "64" and _option(argv, "--eval-every") == "256"


def test_reset_free_runs_both_modes_of_the_forward_skill(
    monkeypatch: pytest.MonkeyPatch, tmp_path: Path
) -> None:
    from benchmarks import reset_free

    runs = _planned(monkeypatch, reset_free, ["--seeds", "2"], tmp_path)
    assert [r.folder.name for r in runs] == ["episodic=False-s2", "episodic=True-s2"]
    free, episodic = runs[0].argv(), runs[1].argv()
    assert free[:2] == ["train-skill", "open"] and "--no-episodic" in free and "--episodic" in episodic
    assert _option(free, "--curriculum") == "curricula/reset_free_open.yaml"
    assert _option(free, "--timesteps") == "20000" and _option(free, "--demos") == "30"


def test_alp_gmm_runs_each_teacher_per_seed(monkeypatch: pytest.MonkeyPatch, tmp_path: Path) -> None:
    from benchmarks import alp_gmm_reach

    runs = _planned(monkeypatch, alp_gmm_reach, ["--seeds", "0", "--timesteps", "400"], tmp_path)
    assert [r.folder.name for r in runs] == ["curriculum=alp_gmm-s0", "curriculum=uniform-s0"]
    argv = runs[1].argv()
    out = tmp_path / "bench" / "out"  # the benchmark writes its spec and curricula there
    assert argv[:2] == ["train-skill", str(out / "reach_bench.yaml")]
    assert _option(argv, "--curriculum") == str(out / "uniform.yaml")
    assert "timesteps: 400" in (out / "reach_bench.yaml").read_text()


def test_skill_curves_trains_every_library_skill(monkeypatch: pytest.MonkeyPatch, tmp_path: Path) -> None:
    from benchmarks import skill_curves

    runs = _planned(monkeypatch, skill_curves, ["--train", "--seeds", "0"], tmp_path)
    skills = sorted(p.parent.name for p in (ROOT / "skills" / "library").glob("*/card.json"))
    assert sorted(r.argv()[1] for r in runs) == skills
    assert all(r.argv()[0] == "train-skill" and _option(r.argv(), "--seed") == "0" for r in runs)


def test_run_folders_under_a_linked_runs_folder_are_named_from_the_repo(tmp_path: Path) -> None:
    link = ROOT / "runs" / f"_linked_{tmp_path.name}"  # runs/ is not committed
    link.parent.mkdir(exist_ok=True)
    link.symlink_to(tmp_path, target_is_directory=True)
    try:
        assert repo_relative(link / "ablation" / "base-s0") == f"runs/{link.name}/ablation/base-s0"
        assert repo_relative(tmp_path / "x") == str((tmp_path / "x").resolve())  # outside: absolute
    finally:
        link.unlink()
