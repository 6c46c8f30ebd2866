"""The run folder every trainer shares: fresh starts refuse a used folder, resumes read the
config back, load the newest loadable checkpoint, restore the clock and cut the logs back;
every invocation is recorded (no simulator)."""

from __future__ import annotations

import json
import os
import re
import subprocess
import sys
import time
from pathlib import Path
from typing import ClassVar

import pytest

from skillchain.errors import CheckpointError, RunInUseError
from skillchain.training.run import LOCK_FILE, Run, read_jsonl

ROOT = Path(__file__).resolve().parents[1]


class _Config:
    file_name: ClassVar[str] = "config.json"

    def __init__(self, value: int) -> None:
        self.value = value

    def dump(self) -> str:
        return json.dumps({"value": self.value})

    @classmethod
    def parse(cls, path: Path) -> _Config:
        return cls(json.loads(path.read_text())["value"])


def _write(folder: Path) -> None:
    (folder / "model.txt").write_text("weights")


def test_create_writes_the_config_and_refuses_a_used_folder(tmp_path: Path) -> None:
    run = Run.create(tmp_path / "r", _Config(3), command="skillchain train x", hint="skillchain train x")
    assert json.loads((tmp_path / "r" / "config.json").read_text()) == {"value": 3}
    assert run.commands() == ["skillchain train x"]
    run.save(10, _write, {"counter": 1})
    with pytest.raises(CheckpointError, match="already holds a run"):
        Run.create(tmp_path / "r", _Config(4), command="again", hint="h")


def test_a_finished_run_is_refused_too(tmp_path: Path) -> None:
    (tmp_path / "policy.zip").write_text("done")
    with pytest.raises(CheckpointError, match="already holds a run"):
        Run.create(tmp_path, _Config(1), command="c", hint="h", finished=("policy.zip",))


def test_a_fresh_start_clears_what_a_run_without_checkpoints_left(tmp_path: Path) -> None:
    for name in ("eval.jsonl", "curriculum.jsonl", "commands.txt"):
        (tmp_path / name).write_text('{"step": 5}\n')
    (tmp_path / "best").mkdir()
    (tmp_path / "best" / "model.zip").write_text("stale")
    Run.create(tmp_path, _Config(1), command="c", hint="h", logs=("curriculum.jsonl",))
    assert not (tmp_path / "eval.jsonl").exists() and not (tmp_path / "curriculum.jsonl").exists()
    assert not (tmp_path / "best").exists()
    assert (tmp_path / "commands.txt").read_text() == "c\n"


def test_resume_loads_the_newest_checkpoint_and_cuts_the_logs_back(tmp_path: Path) -> None:
    run = Run.create(tmp_path, _Config(7), command="first", hint="h", logs=("curriculum.jsonl",))
    for step in (0, 10, 20):
        run.log_eval({"step": step, "success_rate": step / 20})
        run.append("curriculum.jsonl", {"step": step})
        if step:
            run.save(step, _write, {"counter": step})
    (tmp_path / "checkpoints" / "step_0000000020" / "model.txt").write_text("")  # damaged newest

    def load(ckpt: object) -> str:
        text = (ckpt.path / "model.txt").read_text()  # type: ignore[attr-defined]
        if not text:
            raise ValueError("empty model")
        return text

    resumed, config = Run.resume(
        tmp_path, _Config, command="second", hint="h", kind="test", logs=("curriculum.jsonl",)
    )
    assert config.value == 7
    model, ckpt = resumed.load(load)
    assert model == "weights" and ckpt.step == 10 and resumed.resumed_from == 10
    assert ckpt.state["counter"] == 10 and resumed.clock.total() >= ckpt.state["wall_time_s"]
    assert [r["step"] for r in resumed.eval_rows()] == [0, 10]
    assert [r["step"] for r in read_jsonl(tmp_path / "curriculum.jsonl")] == [0, 10]
    assert resumed.commands() == ["first", "second"]


def test_resume_of_a_folder_without_a_run_names_the_command(tmp_path: Path) -> None:
    expected = re.escape("holds no run (not a test run: no config.json); start one with: go")
    with pytest.raises(CheckpointError, match=expected):
        Run.resume(tmp_path, _Config, command="c", hint="go", kind="test")


def _holder(folder: Path, ready: Path) -> subprocess.Popen[str]:
    """A process that opens a run in ``folder`` and then waits (until it is killed)."""
    code = (
        "import sys, time, json; from pathlib import Path\n"
        "from skillchain.training.run import Run\n"
        "class C:\n"
        "    file_name = 'config.json'\n"
        "    def dump(self): return json.dumps({'value': 0})\n"
        f"Run.create(Path({str(folder)!r}), C(), command='holder', hint='h')\n"
        f"Path({str(ready)!r}).write_text('ok')\n"
        "time.sleep(120)\n"
    )
    return subprocess.Popen([sys.executable, "-c", code], cwd=ROOT, text=True)


def test_a_second_writer_is_refused_and_a_stale_lock_is_taken_over(tmp_path: Path) -> None:
    folder, ready = tmp_path / "run", tmp_path / "ready"
    holder = _holder(folder, ready)
    try:
        deadline = time.monotonic() + 60
        while not ready.exists():
            assert holder.poll() is None and time.monotonic() < deadline
            time.sleep(0.05)
        with pytest.raises(RunInUseError, match=f"in use by PID {holder.pid}"):
            Run.resume(folder, _Config, command="second", hint="h", kind="test")
        with pytest.raises(RunInUseError, match=f"in use by PID {holder.pid}"):
            Run.create(folder, _Config(1), command="second", hint="h")
    finally:
        holder.kill()
        holder.wait()
    assert json.loads((folder / LOCK_FILE).read_text())["pid"] == holder.pid  # left by a dead process
    run, _ = Run.resume(folder, _Config, command="after", hint="h", kind="test")
    assert json.loads((folder / LOCK_FILE).read_text())["pid"] == os.getpid()
    assert f"# took over a stale lock of PID {holder.pid}" in run.commands()[-2]
    run.close()
    assert not (folder / LOCK_FILE).exists()


def test_a_lock_from_another_host_needs_force(tmp_path: Path) -> None:
    Run.create(tmp_path, _Config(1), command="c", hint="h").close()
    (tmp_path / LOCK_FILE).write_text(json.dumps({"pid": 1, "host": "elsewhere", "since": "then"}))
    with pytest.raises(RunInUseError, match=r"on host elsewhere .* add --force"):
        Run.resume(tmp_path, _Config, command="c", hint="h", kind="test")
    run, _ = Run.resume(tmp_path, _Config, command="c", hint="h", kind="test", force=True)
    assert "--force" in run.commands()[-2]
    run.close()


def test_a_file_given_as_the_run_folder_is_one_clear_error(tmp_path: Path) -> None:
    (tmp_path / "f").write_text("not a folder")
    with pytest.raises(CheckpointError, match="is a file, not a folder"):
        Run.create(tmp_path / "f", _Config(1), command="c", hint="h")
