"""``train-task``: a run killed with SIGKILL resumes from its newest checkpoint (or the one
before, when the newest is damaged) and ends at its step budget; its policy evaluates with
``evaluate --policy RUN``; bad invocations fail with exit code 2 and one line."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from skillchain import checkpoints

REPO = Path(__file__).resolve().parents[1]
STOOL = REPO / "tasks" / "stool.yaml"


def _cli(*args: str) -> list[str]:
    return [sys.executable, "-m", "skillchain", *args]


def _train_args(run: Path, timesteps: int, algo: str = "maskable-ppo", eval_every: int = 64) -> list[str]:
    return [
        "train-task",
        str(STOOL),
        "--algo",
        algo,
        "--actors",
        "oracle",
        "--timesteps",
        str(timesteps),
        "--run-dir",
        str(run),
        "--checkpoint-minutes",
        "0.005",
        "--eval-every",
        str(eval_every),
        "--eval-episodes",
        "1",
        "--final-episodes",
        "2",
        "--no-progress",
    ]


@pytest.mark.mujoco
def test_kill_resume_and_evaluate(tmp_path: Path) -> None:
    run = tmp_path / "run"
    proc = subprocess.Popen(_cli(*_train_args(run, 256)), cwd=REPO, stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 300
    # Wait for two checkpoints past step 0, then kill the run mid-flight.
    while len([c for c in checkpoints.candidates(run / "checkpoints") if c.step > 0]) < 2:
        assert proc.poll() is None, proc.stderr.read() if proc.stderr else ""
        assert time.monotonic() < deadline
        time.sleep(0.2)
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait()
    found = checkpoints.candidates(run / "checkpoints")
    newest, older = found[0], found[1]
    assert not (run / "final.json").exists()

    # The newest checkpoint is damaged: resume falls back to the one before.
    (newest.path / "model.zip").write_bytes(b"not a zip")
    res = subprocess.run(
        _cli(
            "train-task", "--resume", str(run), "--final-episodes", "2", "--eval-every", "64", "--no-progress"
        ),
        cwd=REPO,
        capture_output=True,
        text=True,
    )
    assert res.returncode == 0, res.stderr
    assert f"resuming {run} from step {older.step}" in res.stderr
    assert "unusable" in res.stderr
    state = checkpoints.candidates(run / "checkpoints")[0].state
    assert state["step"] == 256 and state["low_level_steps"] > 0
    rows = [json.loads(ln) for ln in (run / "eval.jsonl").read_text().splitlines()]
    assert [r["step"] for r in rows] == sorted({r["step"] for r in rows})  # no duplicate after resume
    assert (run / "report.md").exists() and (run / "curve.png").exists()
    final = json.loads((run / "final.json").read_text())
    assert final["episodes"] == 2 and len(final["subtasks"]) == 10

    out = tmp_path / "eval.json"
    ev = subprocess.run(
        _cli(
            "evaluate",
            str(STOOL),
            "--policy",
            str(run),
            "--episodes",
            "2",
            "--json",
            str(out),
            "--no-progress",
        ),
        cwd=REPO,
        capture_output=True,
        text=True,
    )
    assert ev.returncode == 0, ev.stderr
    data = json.loads(out.read_text())
    assert data["episodes"] == 2 and 0.0 <= data["full_success_rate"] <= 1.0
    assert {"id", "reached", "succeeded"} <= set(data["subtasks"][0])
    assert "full task" in ev.stdout

    # Shipping copies the policy with a repository-relative task; it loads from there.
    from skillchain.tasks.task_policy import load_task_policy, ship_task_policy

    shipped = ship_task_policy(run, tmp_path / "policies")
    assert json.loads((shipped / "config.json").read_text())["task"] == "tasks/stool.yaml"
    assert load_task_policy(shipped).config.algo == "maskable-ppo"


@pytest.mark.mujoco
def test_flat_sac_runs_and_reports(tmp_path: Path) -> None:
    run = tmp_path / "flat"
    res = subprocess.run(
        _cli(*_train_args(run, 120, algo="flat-sac", eval_every=100)),
        cwd=REPO,
        capture_output=True,
        text=True,
    )
    assert res.returncode == 0, res.stderr
    report = (run / "report.md").read_text()
    assert "flat-sac" in report and "low-level SAC" in report
    assert checkpoints.candidates(run / "checkpoints")[0].state["low_level_steps"] == 120


@pytest.mark.mujoco
def test_a_low_level_budget_stops_a_high_level_at_its_control_steps(tmp_path: Path) -> None:
    run = tmp_path / "low"
    args = _train_args(run, 1)
    i = args.index("--timesteps")
    args[i : i + 2] = ["--low-level-steps", "150"]  # no decision budget: control steps decide
    res = subprocess.run(_cli(*args), cwd=REPO, capture_output=True, text=True)
    assert res.returncode == 0, res.stderr
    # The console wraps its summary at the terminal's width (a long tmp path moves the breaks).
    assert "low-level budget of 150 control steps spent" in " ".join(res.stdout.split())
    state = checkpoints.candidates(run / "checkpoints")[0].state
    # It stops at the first decision whose skill run crosses the budget: past it by less than
    # one skill's step limit.
    assert 150 <= state["low_level_steps"] < 150 + 100
    assert json.loads((run / "config.json").read_text())["low_level_steps"] == 150


@pytest.mark.parametrize(
    ("args", "code", "message"),
    [
        (["train-task", str(STOOL), "--timesteps", "10", "--algo", "dqn"], 2, "--algo 'dqn'"),
        (["train-task", str(STOOL)], 2, "give a budget"),
        (
            ["train-task", str(STOOL), "--hours", "1", "--curriculum", "curricula/alp_gmm_reach.yaml"],
            2,
            "backward",
        ),
        (["evaluate", str(STOOL), "--policy", "/nonexistent/run"], 2, "not 'oracle', 'skills'"),
        (["train-task", str(STOOL), "--hours", "1", "--init-from", "/nonexistent/run"], 2, "--init-from"),
        (["evaluate", str(STOOL), "--policy", "skills", "--disturb", "0.2"], 2, "not a high level"),
        (
            ["evaluate", str(STOOL), "--policy", "first-valid", "--actors", "orcale"],
            2,
            "did you mean 'oracle'",
        ),
        # Checkpoint problems exit 1, as for train-skill.
        (["train-task", "--resume", "/nonexistent/run"], 1, "not a train-task run"),
    ],
)
def test_bad_invocations_fail_in_one_line(args: list[str], code: int, message: str) -> None:
    res = subprocess.run(_cli(*args), cwd=REPO, capture_output=True, text=True)
    assert res.returncode == code
    assert message in res.stderr and "Traceback" not in res.stderr
    assert len(res.stderr.strip().splitlines()) == 1


@pytest.mark.mujoco
@pytest.mark.slow
def test_backward_curriculum_moves_checkpoints_and_resumes(tmp_path: Path) -> None:
    spec = tmp_path / "bw.yaml"
    spec.write_text(
        "type: backward\ntask: stool\nstages: [reach_leg0, reach_leg1, insert_leg1]\n"
        "window: 2\nthreshold: 0.5\nreplay_fraction: 0.0\nbank_size: 4\n"
    )
    run = tmp_path / "bw"
    first = subprocess.run(
        _cli(*_train_args(run, 64), "--curriculum", str(spec)), cwd=REPO, capture_output=True, text=True
    )
    assert first.returncode == 0, first.stderr
    events = [json.loads(ln) for ln in (run / "curriculum.jsonl").read_text().splitlines()]
    assert events and events[0]["from_stage"] == 2 and events[0]["kind"] == "moved"
    ckpt = checkpoints.candidates(run / "checkpoints")[0]
    saved = ckpt.state["curriculum"]
    assert len(saved["events"]) == len(events)
    assert (ckpt.path / "curriculum_bank.npz").exists()

    more = subprocess.run(
        _cli(
            "train-task", "--resume", str(run), "--timesteps", "128", "--final-episodes", "1", "--no-progress"
        ),
        cwd=REPO,
        capture_output=True,
        text=True,
    )
    assert more.returncode == 0, more.stderr
    after = checkpoints.candidates(run / "checkpoints")[0].state["curriculum"]
    assert after["events"][: len(saved["events"])] == saved["events"]  # history kept across the resume
    assert after["schedule"]["stage"] <= saved["schedule"]["stage"]


@pytest.mark.mujoco
@pytest.mark.timeout(900)
def test_two_envs_train_kill_resume_and_reproduce(tmp_path: Path) -> None:
    run, again = tmp_path / "run", tmp_path / "again"
    args = [*_train_args(run, 256), "--n-envs", "2"]
    proc = subprocess.Popen(_cli(*args), cwd=REPO, stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 600
    while not [c for c in checkpoints.candidates(run / "checkpoints") if c.step > 0]:
        assert proc.poll() is None, proc.stderr.read() if proc.stderr else ""
        assert time.monotonic() < deadline
        time.sleep(0.2)
    os.kill(proc.pid, signal.SIGKILL)  # its env processes lose their pipes and exit
    proc.wait()
    state = checkpoints.candidates(run / "checkpoints")[0].state
    assert len(state["per_env"]) == 2 and state["low_level_steps"] > 0
    res = subprocess.run(
        _cli("train-task", "--resume", str(run), "--no-progress"), cwd=REPO, capture_output=True, text=True
    )
    assert res.returncode == 0, res.stderr
    assert (
        checkpoints.candidates(run / "checkpoints")[0].state["step"] == 256 and (run / "final.json").exists()
    )
    assert json.loads((run / "config.json").read_text())["n_envs"] == 2
    # The resume went on with the run's own cadence (options.json), not the defaults.
    assert json.loads((run / "options.json").read_text())["eval_every"] == 64
    assert all(json.loads(ln)["step"] % 64 == 0 for ln in (run / "eval.jsonl").read_text().splitlines())
    # Two envs and one seed are reproducible: an uninterrupted run reaches the same first rollout.
    res = subprocess.run(
        _cli(*[a if a != str(run) else str(again) for a in _train_args(run, 128)], "--n-envs", "2"),
        cwd=REPO,
        capture_output=True,
        text=True,
    )
    assert res.returncode == 0, res.stderr
    first = [json.loads(ln) for ln in (run / "eval.jsonl").read_text().splitlines()]
    second = [json.loads(ln) for ln in (again / "eval.jsonl").read_text().splitlines()]
    keep = ("step", "low_level_steps", "full_success", "subtasks")
    assert [{k: r[k] for k in keep} for r in second] == [
        {k: r[k] for k in keep} for r in first[: len(second)]
    ]


def test_two_envs_are_refused_where_they_do_not_fit() -> None:
    res = subprocess.run(
        _cli(*_train_args(Path("/tmp/never"), 64, algo="flat-sac"), "--n-envs", "2"),
        cwd=REPO,
        capture_output=True,
        text=True,
    )
    assert res.returncode != 0 and len(res.stderr.strip().splitlines()) == 1 and "--n-envs 2" in res.stderr
