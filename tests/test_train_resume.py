"""A tiny train-skill run is killed with SIGKILL after a checkpoint and resumed with --resume."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

CLI = [sys.executable, "-m", "skillchain"]


def _train(spec: Path, run: Path, *extra: str) -> subprocess.Popen[str]:
    return subprocess.Popen(
        [*CLI, "train-skill", str(spec), "--run-dir", str(run), "--no-progress", *extra],
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
    )


def _kill_after_checkpoint(proc: subprocess.Popen[str], checkpoint: Path, timeout: float) -> None:
    """SIGKILLs ``proc`` once ``checkpoint`` is complete (its state.json written)."""
    deadline = time.monotonic() + timeout
    while not (checkpoint / "state.json").exists():
        assert proc.poll() is None, proc.communicate()[0]
        assert time.monotonic() < deadline, f"no checkpoint within {timeout} s"
        time.sleep(0.2)
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait()


@pytest.mark.mujoco
def test_kill_and_resume_continues_step_count(tiny_reach_spec: Path, tmp_path: Path) -> None:
    run = tmp_path / "run"
    ckpts = run / "checkpoints"
    _kill_after_checkpoint(_train(tiny_reach_spec, run), ckpts / "step_0000000200", 300)
    assert not (run / "card.json").exists()
    done = sorted(int(p.name.split("_")[1]) for p in ckpts.glob("step_*") if (p / "state.json").exists())
    last = done[-1]
    assert last >= 200

    resumed = _train(tiny_reach_spec, run, "--resume")
    output = resumed.communicate(timeout=600)[0]
    assert resumed.returncode == 0, output
    assert f"from step {last} of 400" in output
    card = json.loads((run / "card.json").read_text())
    assert card["env_steps"] == 400
    steps = [json.loads(ln)["step"] for ln in (run / "eval.jsonl").read_text().splitlines()]
    assert steps == sorted(set(steps)) and steps[0] == 0 and steps[-1] == 400


def test_fresh_start_in_used_folder_refuses(tiny_reach_spec: Path, tmp_path: Path) -> None:
    run = tmp_path / "run"
    (run / "checkpoints" / "step_0000000100").mkdir(parents=True)
    (run / "checkpoints" / "step_0000000100" / "state.json").write_text('{"step": 100}')
    proc = _train(tiny_reach_spec, run)
    out = proc.communicate(timeout=120)[0]
    assert proc.returncode != 0 and "--resume" in out and "Traceback" not in out


@pytest.mark.mujoco
@pytest.mark.timeout(900)
def test_two_envs_train_kill_resume_and_reproduce(tiny_reach_spec: Path, tmp_path: Path) -> None:
    run, again = tmp_path / "run", tmp_path / "again"
    ckpts = run / "checkpoints"
    # Its env processes lose their pipes and exit with it.
    _kill_after_checkpoint(_train(tiny_reach_spec, run, "--n-envs", "2"), ckpts / "step_0000000200", 600)
    state = json.loads((ckpts / "step_0000000200" / "state.json").read_text())
    assert len(state["env_rng"]) == 2  # one generator per env
    refused = _train(tiny_reach_spec, run, "--resume", "--n-envs", "1").communicate(timeout=120)[0]
    assert "resume without --n-envs" in refused and "Traceback" not in refused
    resumed = _train(tiny_reach_spec, run, "--resume")
    output = resumed.communicate(timeout=600)[0]
    assert resumed.returncode == 0, output
    card = json.loads((run / "card.json").read_text())
    assert card["env_steps"] == 400 and card["n_envs"] == 2
    assert len(list(run.glob("monitor_*.monitor.csv"))) == 2
    # Two envs and one seed are reproducible: an uninterrupted run gives the same curve up to
    # the checkpoint the first one resumed from.
    fresh = _train(tiny_reach_spec, again, "--n-envs", "2", "--timesteps", "200")
    output = fresh.communicate(timeout=600)[0]
    assert fresh.returncode == 0, output
    first = [json.loads(ln) for ln in (run / "eval.jsonl").read_text().splitlines()]
    second = [json.loads(ln) for ln in (again / "eval.jsonl").read_text().splitlines()]
    keep = ("step", "success_rate", "mean_length", "mean_return")
    assert [{k: r[k] for k in keep} for r in second] == [
        {k: r[k] for k in keep} for r in first[: len(second)]
    ]
