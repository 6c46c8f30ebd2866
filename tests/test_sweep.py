"""Sweeps: the file is checked with located errors, runs are planned as ordinary command lines,
finished runs are skipped and started ones resumed, and seeds are summarised."""

from __future__ import annotations

import json
import subprocess
import sys
import time
from pathlib import Path

import pytest

from skillchain import checkpoints
from skillchain.errors import SpecError
from skillchain.sweep import interval, load_sweep, plan, run_sweep

from .conftest import ROOT, line_of

SWEEP = """\
name: demo-sweep
root: {root}
command: train-skill
args:
  skill: reach
  timesteps: 300
grid:
  demos: [0, 5]
seeds: [0, 1]
metric: held_out.success_rate
"""


def _file(tmp_path: Path, text: str = SWEEP) -> Path:
    path = tmp_path / "sweep.yaml"
    path.write_text(text.format(root=tmp_path / "runs"))
    return path


def test_a_bad_sweep_file_names_the_line(tmp_path: Path) -> None:
    path = _file(tmp_path, SWEEP.replace("command: train-skill", "command: train-skil"))
    with pytest.raises(SpecError) as err:
        load_sweep(path)
    assert f"{path}:{line_of(path, 'command:')}" in str(err.value) and "'train-skill'" in str(err.value)
    path = _file(tmp_path, SWEEP.replace("  timesteps: 300", "  timesteps: 300\n  seed: 3"))
    with pytest.raises(SpecError, match=r"sets .* itself"):
        load_sweep(path)


def test_runs_are_the_grid_times_the_seeds_as_command_lines(tmp_path: Path) -> None:
    runs = plan(load_sweep(_file(tmp_path)))
    assert [r.folder.name for r in runs] == ["demos=0-s0", "demos=0-s1", "demos=5-s0", "demos=5-s1"]
    argv = runs[2].argv()
    assert argv[:2] == ["train-skill", "reach"]
    assert argv[argv.index("--demos") + 1] == "5" and argv[argv.index("--seed") + 1] == "0"
    assert argv[argv.index("--run-dir") + 1] == str(runs[2].folder) and "--resume" not in argv


def test_finished_runs_are_skipped_started_ones_resumed_and_seeds_summarised(tmp_path: Path) -> None:
    spec = load_sweep(_file(tmp_path))
    runs = plan(spec)
    runs[0].folder.mkdir(parents=True)
    (runs[0].folder / "card.json").write_text(json.dumps({"held_out": {"success_rate": 0.5}}))
    checkpoints.save(runs[1].folder / "checkpoints", 100, lambda _: None, {})  # killed after one
    calls: list[list[str]] = []

    def fake(argv: list[str], folder: str, cwd: str) -> int:
        calls.append(argv)
        (Path(folder) / "card.json").write_text(json.dumps({"held_out": {"success_rate": 1.0}}))
        return 0

    summary = run_sweep(spec, runner=fake, progress=False)
    assert len(calls) == 3  # the finished run was not run again
    assert "--resume" in calls[0] and all("--resume" not in c for c in calls[1:])
    first, second = summary["grid"]
    assert first["values"] == {0: 0.5, 1: 1.0} and first["mean"] == pytest.approx(0.75)
    assert second["mean"] == 1.0 and second["finished"] == 2
    saved = json.loads((tmp_path / "runs" / "demo-sweep" / "sweep.json").read_text())
    assert saved["grid"][0]["mean"] == pytest.approx(0.75)
    assert run_sweep(spec, runner=fake, progress=False)["failed"] == [] and len(calls) == 3  # all done


def test_interval_over_seeds() -> None:
    mean, ci = interval([0.8, 0.9, 1.0])
    assert mean == pytest.approx(0.9) and ci is not None
    assert ci[0] == pytest.approx(0.9 - 4.303 * 0.1 / 3**0.5, abs=1e-3)  # t(0.975, 2) = 4.303
    assert interval([0.7]) == (0.7, None) and interval([]) == (None, None)


@pytest.mark.mujoco
@pytest.mark.timeout(600)
def test_a_sweep_of_evaluations_runs_then_skips(tmp_path: Path) -> None:
    text = """\
name: oracle-evals
root: {root}
command: eval-skill
args: {{skill: reach, policy: oracle, episodes: 3}}
seeds: [0, 1]
metric: success_rate
"""
    path = _file(tmp_path, text)
    cmd = [sys.executable, "-m", "skillchain", "sweep", str(path), "--no-progress"]
    first = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True, timeout=600)
    assert first.returncode == 0, first.stderr
    summary = json.loads((tmp_path / "runs" / "oracle-evals" / "sweep.json").read_text())
    assert summary["grid"][0]["finished"] == 2 and summary["grid"][0]["mean"] == 1.0
    logs = sorted((tmp_path / "runs" / "oracle-evals").glob("*/sweep.log"))
    before = [p.read_text() for p in logs]
    again = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True, timeout=600)
    assert again.returncode == 0 and [p.read_text() for p in logs] == before  # nothing ran again


def test_a_null_grid_value_leaves_its_option_out_and_paths_name_folders_by_stem(tmp_path: Path) -> None:
    text = SWEEP.replace("  demos: [0, 5]", "  curriculum: [null, curricula/backward_kitchen.yaml]")
    runs = plan(load_sweep(_file(tmp_path, text)))
    assert [r.folder.name for r in runs[::2]] == ["curriculum=none-s0", "curriculum=backward_kitchen-s0"]
    assert "--curriculum" not in runs[0].argv()
    argv = runs[2].argv()
    assert argv[argv.index("--curriculum") + 1] == "curricula/backward_kitchen.yaml"


def test_the_positional_may_be_a_grid_axis_and_a_reset_free_run_finishes_with_final_json(
    tmp_path: Path,
) -> None:
    text = SWEEP.replace("  skill: reach\n", "").replace("  demos: [0, 5]", "  skill: [reach, lift]")
    runs = plan(load_sweep(_file(tmp_path, text)))
    assert [r.argv()[:2] for r in runs[::2]] == [["train-skill", "reach"], ["train-skill", "lift"]]
    runs[0].folder.mkdir(parents=True)
    (runs[0].folder / "final.json").write_text(json.dumps({"held_out": {"success_rate": 0.75}}))
    assert runs[0].finished and runs[0].metric("held_out.success_rate") == 0.75
    with pytest.raises(SpecError, match="cannot be left out"):
        load_sweep(_file(tmp_path, text.replace("[reach, lift]", "[reach, null]")))


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="the tie is Linux's prctl")
def test_a_killed_sweep_takes_its_running_command_with_it(tmp_path: Path) -> None:
    # The sweep's process, as `kill -9` (or a session's end) finds it: running one command.
    child_pid = tmp_path / "child.pid"
    command = f"import os, time; open({str(child_pid)!r}, 'w').write(str(os.getpid())); time.sleep(120)"
    sweep_process = subprocess.Popen(
        [
            sys.executable,
            "-c",
            "import sys; from skillchain.sweep import call_tied; "
            f"call_tied([sys.executable, '-c', {command!r}], cwd='.', log=sys.stdout)",
        ],
        cwd=ROOT,
    )
    for _ in range(600):
        if child_pid.exists() and child_pid.read_text():
            break
        assert sweep_process.poll() is None, "the sweep's process ended before its command started"
        time.sleep(0.05)
    pid = int(child_pid.read_text())
    sweep_process.kill()
    sweep_process.wait()
    for _ in range(200):  # the kernel's SIGTERM reaches the command at once; allow a slow machine
        if not _running(pid):
            break
        time.sleep(0.05)
    assert not _running(pid), f"the command (PID {pid}) outlived its killed sweep"


def _running(pid: int) -> bool:
    """Whether ``pid`` is a live process (a zombie, killed but not yet reaped, is not)."""
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except FileNotFoundError:
        return False
    return state != "Z"
