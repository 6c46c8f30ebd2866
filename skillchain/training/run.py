"""One run folder, whatever trains in it: the skill SAC, the task level, the reset-free pair.

A :class:`Run` owns the folder's life cycle and the files every trainer keeps:

- ``create`` refuses a folder that already holds a run (so nothing is overwritten by accident),
  clears the logs of a run that never checkpointed, and writes the run's config;
- ``resume`` reads the config back, and :meth:`Run.load` loads the newest checkpoint that loads
  cleanly (older ones when it is damaged), restores the wall clock and cuts the logs back to its
  step, so a resumed run writes the rows an uninterrupted one would;
- ``commands.txt`` records every invocation (the first and each ``--resume``);
- ``run.lock`` keeps a second process out while the run writes; ``mujoco.log`` collects the
  simulator's warnings;
- ``eval.jsonl`` (the learning curve), ``tb/`` (tensorboard), ``best/`` (the best validated
  model) and ``checkpoints/step_<n>/`` (written atomically; what goes in is declared by the
  trainer as a writer and a JSON-able state).
"""

from __future__ import annotations

import atexit
import datetime as dt
import json
import os
import shutil
import socket
import sys
import time
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any, ClassVar, Protocol, Self, TypeVar

from skillchain import checkpoints
from skillchain.errors import CheckpointError, RunInUseError
from skillchain.sim.mujoco_log import route_warnings

EVAL_FILE = "eval.jsonl"
LOCK_FILE = "run.lock"
MUJOCO_LOG = "mujoco.log"
COMMANDS_FILE = "commands.txt"
T = TypeVar("T")


class WallClock:
    """Wall time of a run across resumes."""

    def __init__(self, before: float = 0.0) -> None:
        self.before = before
        self.started = time.monotonic()

    def total(self) -> float:
        """Seconds spent in this run so far, including earlier processes."""
        return self.before + time.monotonic() - self.started


class RunConfig(Protocol):
    """What a run trains, as kept in its folder (``file_name``) for resumes and records."""

    file_name: ClassVar[str]

    def dump(self) -> str:
        """The file's text."""
        ...

    @classmethod
    def parse(cls, path: Path) -> Self:
        """Reads the file back.

        Raises:
            CheckpointError: If it is unreadable.
        """
        ...


C = TypeVar("C", bound=RunConfig)


def read_jsonl(path: Path) -> list[dict[str, Any]]:
    """The rows of a JSON-lines log (none if it does not exist)."""
    if not path.exists():
        return []
    return [json.loads(line) for line in path.read_text().splitlines() if line.strip()]


class RunLock:
    """One writer per run folder: ``run.lock`` holds the owner's PID, host and start time.

    A lock of a live process is refused; one left by a dead process on this host is taken over
    (and said so); one from another host is refused unless ``force`` (this host cannot tell
    whether that process still runs).

    Args:
        folder: The run folder (it must exist).
    """

    def __init__(self, folder: Path) -> None:
        self.path = folder / LOCK_FILE
        self.held = False

    def acquire(self, force: bool = False) -> str | None:
        """Takes the lock.

        Returns:
            A note when a stale or foreign lock was taken over, else None.

        Raises:
            RunInUseError: Another live process (or, without ``force``, another host) holds it.
        """
        mine = {
            "pid": os.getpid(),
            "host": socket.gethostname(),
            "since": dt.datetime.now(dt.UTC).isoformat(),
        }
        note = None
        for _ in range(2):
            try:
                fd = os.open(self.path, os.O_CREAT | os.O_EXCL | os.O_WRONLY)
            except FileExistsError:
                note = self._judge(self._owner(), force) or note
                self.path.unlink(missing_ok=True)
                continue
            with os.fdopen(fd, "w") as f:
                json.dump(mine, f)
            self.held = True
            atexit.register(self.release)
            return note
        raise RunInUseError(f"run folder {self.path.parent} is being locked by another process; try again")

    def _owner(self) -> dict[str, Any]:
        try:
            return dict(json.loads(self.path.read_text()))
        except (OSError, ValueError):
            return {}  # written half by a process killed at that moment: stale

    def _judge(self, owner: dict[str, Any], force: bool) -> str | None:
        """Why the lock at hand may be taken over (None: it is this process's own), or raises
        why not."""
        pid, host = owner.get("pid"), owner.get("host")
        if pid == os.getpid() and host == socket.gethostname():
            return None
        where = self.path.parent
        if host is not None and host != socket.gethostname():
            if not force:
                raise RunInUseError(
                    f"run folder {where} in use by PID {pid} on host {host} (since {owner.get('since')}); "
                    "add --force if that run is gone"
                )
            return f"took over the lock of PID {pid} on host {host} (--force)"
        if isinstance(pid, int) and pid != os.getpid() and _alive(pid):
            raise RunInUseError(f"run folder {where} in use by PID {pid} (since {owner.get('since')})")
        return f"took over a stale lock of PID {pid} (no such process)"

    def release(self) -> None:
        """Gives the lock back (if this process still holds it)."""
        if self.held and self._owner().get("pid") == os.getpid():
            self.path.unlink(missing_ok=True)
        self.held = False


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True  # another user's process
    return True


class Run:
    """A run folder (see the module docstring). Build it with :meth:`create` or :meth:`resume`.

    Attributes:
        folder: The run folder.
        clock: Wall time across resumes (restored by :meth:`load`).
        resumed_from: The step of the checkpoint :meth:`load` restored, or None.
    """

    def __init__(self, folder: Path, logs: Sequence[str], hint: str) -> None:
        self.folder = folder
        self.logs = (EVAL_FILE, *logs)
        self.hint = hint
        self.clock = WallClock()
        self.resumed_from: int | None = None
        self.lock = RunLock(folder)

    def _lock(self, force: bool) -> None:
        route_warnings(self.folder / MUJOCO_LOG)  # the simulator's warnings belong to the run
        note = self.lock.acquire(force)
        if note is not None:
            print(f"{self.folder}: {note}", file=sys.stderr)
            self.log_command(f"# {note}")

    def close(self) -> None:
        """Releases the folder (also done when the process exits)."""
        self.lock.release()

    @classmethod
    def create(
        cls,
        folder: Path,
        config: RunConfig,
        *,
        command: str,
        hint: str,
        logs: Sequence[str] = (),
        finished: Sequence[str] = (),
        force: bool = False,
    ) -> Run:
        """A fresh run in ``folder``.

        Args:
            folder: The run folder (created).
            config: What the run trains (written to ``config.file_name``).
            command: How it was started (for ``commands.txt`` and the card).
            hint: The command that resumes it, for error messages.
            logs: JSON-lines logs besides ``eval.jsonl`` that a resume cuts back.
            finished: Files whose presence means the folder holds a finished run.
            force: Take over a lock left by another host (see :class:`RunLock`).

        Raises:
            CheckpointError: If the folder already holds a run (checkpoints or ``finished``).
            RunInUseError: If another process writes in it.
        """
        if folder.exists() and not folder.is_dir():
            raise CheckpointError(f"--run-dir {folder}: is a file, not a folder; pick another --run-dir")
        folder.mkdir(parents=True, exist_ok=True)
        run = cls(folder, logs, hint)
        run._lock(force)  # first: a run without checkpoints yet may be writing here
        if checkpoints.candidates(folder / "checkpoints") or any((folder / f).exists() for f in finished):
            run.close()
            raise CheckpointError(
                f"{folder} already holds a run; continue it with --resume or pick another --run-dir"
            )
        for name in (*run.logs, COMMANDS_FILE):  # left by a run that never checkpointed
            (folder / name).unlink(missing_ok=True)
        shutil.rmtree(folder / "best", ignore_errors=True)  # its best model too
        run.write_config(config)
        run.log_command(command)
        return run

    @classmethod
    def resume(
        cls,
        folder: Path,
        config_type: type[C],
        *,
        command: str,
        hint: str,
        kind: str,
        logs: Sequence[str] = (),
        force: bool = False,
    ) -> tuple[Run, C]:
        """An existing run in ``folder`` and its config; call :meth:`load` next.

        Args:
            folder: The run folder.
            config_type: The type of its config.
            command: How this resume was invoked (for ``commands.txt``).
            hint: The command that starts such a run, for error messages.
            kind: What trains in such a run (``train-skill``, …), for error messages.
            logs: JSON-lines logs besides ``eval.jsonl`` that :meth:`load` cuts back.
            force: Take over a lock left by another host (see :class:`RunLock`).

        Raises:
            CheckpointError: If ``folder`` holds no such run (its config is missing or unreadable).
            RunInUseError: If another process writes in it.
        """
        path = folder / config_type.file_name
        if not path.exists():
            raise CheckpointError(
                f"--resume: {folder} holds no run (not a {kind} run: no {path.name}); start one with: {hint}"
            )
        run = cls(folder, logs, hint)
        run._lock(force)
        try:
            config = config_type.parse(path)
        except CheckpointError:
            run.close()
            raise
        run.log_command(command)
        return run, config

    # -- files -----------------------------------------------------------------------------

    @property
    def checkpoints_dir(self) -> Path:
        """``checkpoints/``."""
        return self.folder / "checkpoints"

    @property
    def tensorboard_dir(self) -> Path:
        """``tb/``."""
        return self.folder / "tb"

    @property
    def eval_log(self) -> Path:
        """``eval.jsonl``: one row per validation evaluation."""
        return self.folder / EVAL_FILE

    def write_config(self, config: RunConfig) -> None:
        """Writes (or, on a resume with new budgets, rewrites) the run's config atomically."""
        checkpoints.write_atomic(self.folder / config.file_name, config.dump())

    def log_command(self, command: str) -> None:
        """Appends one invocation to ``commands.txt``."""
        with open(self.folder / COMMANDS_FILE, "a") as f:
            f.write(command + "\n")

    def commands(self) -> list[str]:
        """Every recorded invocation, in order."""
        return (self.folder / COMMANDS_FILE).read_text().splitlines()

    def log_eval(self, row: dict[str, Any]) -> None:
        """Appends one evaluation row to ``eval.jsonl``."""
        self.append(EVAL_FILE, row)

    def append(self, log: str, row: dict[str, Any]) -> None:
        """Appends one row to the JSON-lines log ``log``."""
        with open(self.folder / log, "a") as f:
            f.write(json.dumps(row) + "\n")

    def eval_rows(self) -> list[dict[str, Any]]:
        """The rows of ``eval.jsonl``."""
        return read_jsonl(self.eval_log)

    def evaluated_at(self, step: int) -> bool:
        """Whether ``eval.jsonl`` has a row for ``step``."""
        return any(r["step"] == step for r in self.eval_rows())

    # -- checkpoints -----------------------------------------------------------------------

    def save(self, step: int, write: Callable[[Path], None], state: dict[str, Any]) -> Path:
        """Writes a checkpoint: ``write(folder)`` writes its files, ``state`` (plus the wall
        time so far) goes into its ``state.json``."""
        return checkpoints.save(
            self.checkpoints_dir, step, write, {**state, "wall_time_s": self.clock.total()}
        )

    def load(self, load: Callable[[checkpoints.Checkpoint], T]) -> tuple[T, checkpoints.Checkpoint]:
        """Loads the newest checkpoint that loads cleanly (falling back to older ones), restores
        the wall clock and cuts the logs back to its step.

        Raises:
            CheckpointError: If no checkpoint loads.
        """
        loaded, ckpt = checkpoints.load_newest(self.checkpoints_dir, load, self.hint)
        self.resumed_from = ckpt.step
        self.clock = WallClock(float(ckpt.state.get("wall_time_s", 0.0)))  # older reset-free runs kept none
        for log in self.logs:
            checkpoints.truncate_log(self.folder / log, ckpt.step)
        return loaded, ckpt

    def best_model(self, model: Any) -> checkpoints.BestModel:
        """Keeps the best validated model in ``best/`` (a resume keeps the earlier best)."""
        return checkpoints.BestModel(self.folder / "best", model, self.resumed_from)

    def say_resumed(self, of: str = "") -> None:
        """Tells stderr where the run resumes."""
        print(f"resuming {self.folder} from step {self.resumed_from}{of}", file=sys.stderr)
