"""Atomic checkpoint folders: written to a temporary name, then renamed into place.

A checkpoint is a folder ``step_<n>/`` holding whatever files the caller writes plus a
``state.json`` that is written last; a folder without a readable ``state.json`` is partial and
is skipped, so a ``kill -9`` at any moment leaves the previous checkpoint usable.
"""

from __future__ import annotations

import json
import os
import shutil
import sys
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any, TypeVar

from skillchain.errors import CheckpointError

STATE_FILE = "state.json"
T = TypeVar("T")


@dataclass(frozen=True)
class Checkpoint:
    """A complete checkpoint on disk."""

    path: Path
    step: int
    state: dict[str, Any]


def write_atomic(path: Path, data: str | bytes) -> None:
    """Writes a file so that a reader sees the old content or the new one, never a part."""
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    with open(tmp, "wb") as f:
        f.write(data.encode() if isinstance(data, str) else data)
        f.flush()
        os.fsync(f.fileno())
    os.replace(tmp, path)


def copy_atomic(src: Path, dest: Path) -> None:
    """Copies ``src`` to ``dest`` (metadata too) through a temporary file and a rename."""
    tmp = dest.with_name(f".{dest.name}.{os.getpid()}.tmp")
    shutil.copy2(src, tmp)
    os.replace(tmp, dest)


def save(root: Path, step: int, write: Callable[[Path], None], state: dict[str, Any], keep: int = 2) -> Path:
    """Writes a checkpoint atomically and prunes old ones.

    Args:
        root: Folder holding the checkpoints.
        step: Step count the checkpoint is taken at.
        write: Writes the payload files into the folder it is given.
        state: JSON-able state, written last (its presence marks the checkpoint complete).
        keep: How many complete checkpoints to keep.

    Returns:
        The checkpoint folder.
    """
    root.mkdir(parents=True, exist_ok=True)
    final = root / f"step_{step:010d}"
    tmp = root / f".tmp_step_{step:010d}_{os.getpid()}"
    shutil.rmtree(tmp, ignore_errors=True)
    tmp.mkdir()
    write(tmp)
    with open(tmp / STATE_FILE, "w") as f:
        json.dump({**state, "step": step}, f)
        f.flush()
        os.fsync(f.fileno())
    if final.exists():
        shutil.rmtree(final)
    os.replace(tmp, final)
    for old in list(_complete(root))[keep:]:
        shutil.rmtree(old.path, ignore_errors=True)
    return final


def _complete(root: Path) -> Iterator[Checkpoint]:
    """Complete checkpoints, newest first."""
    if not root.exists():
        return
    for d in sorted(root.glob("step_*"), reverse=True):
        try:
            state = json.loads((d / STATE_FILE).read_text())
            yield Checkpoint(path=d, step=int(state["step"]), state=state)
        except (OSError, ValueError, KeyError):
            continue  # partial or corrupt: fall back to an older one


def candidates(root: Path) -> list[Checkpoint]:
    """All complete checkpoints under ``root``, newest first."""
    return list(_complete(root))


def load_newest(root: Path, load: Callable[[Checkpoint], T], hint: str) -> tuple[T, Checkpoint]:
    """``load`` applied to the newest complete checkpoint that it loads without an error,
    falling back to older ones (a damaged zip or pickle is reported on stderr and skipped).

    Args:
        root: Folder holding the checkpoints.
        load: Reads a checkpoint's payload (raises on damage).
        hint: The command that starts a run, for the error message.

    Raises:
        CheckpointError: If there is no complete checkpoint, or none loads.
    """
    found = candidates(root)
    if not found:
        raise CheckpointError(f"--resume: no complete checkpoint in {root}; start with: {hint}")
    for ckpt in found:
        try:
            return load(ckpt), ckpt
        except Exception as exc:  # damaged payload: try the previous checkpoint
            print(f"checkpoint {ckpt.path.name} is unusable ({exc}); trying an older one", file=sys.stderr)
    raise CheckpointError(f"no loadable checkpoint in {root}; start again with: {hint}")


def truncate_log(path: Path, step: int) -> None:
    """Drops the JSON-lines rows of ``path`` written after ``step`` (the checkpoint a resume
    starts from), so a resumed run does not log those steps twice."""
    if path.exists():
        rows = [ln for ln in path.read_text().splitlines() if ln and json.loads(ln)["step"] <= step]
        path.write_text("".join(r + "\n" for r in rows))


def latest(root: Path, hint: str) -> Checkpoint:
    """The newest complete checkpoint.

    Args:
        root: Folder holding the checkpoints.
        hint: The command that creates one, for the error message.

    Raises:
        CheckpointError: If there is none.
    """
    found = candidates(root)
    if not found:
        raise CheckpointError(f"no complete checkpoint in {root}; start the run with: {hint}")
    return found[0]


class BestModel:
    """Keeps the model with the best validation success so far (``train.select: best``).

    Args:
        folder: Where ``model.zip`` and ``best.json`` go.
        model: The model being trained.
        resumed_from: A resume's checkpoint step: a best saved after it is forgotten.
    """

    def __init__(self, folder: Path, model: Any, resumed_from: int | None) -> None:
        self.folder, self.model = folder, model
        self.path = folder / "model.zip"
        self.step: int | None = None
        self.rate = -1.0
        meta = folder / "best.json"
        if meta.exists() and self.path.exists():
            data = json.loads(meta.read_text())
            if resumed_from is None or data["step"] <= resumed_from:
                self.step, self.rate = int(data["step"]), float(data["success_rate"])

    def offer(self, row: dict[str, Any]) -> None:
        """Saves the model if ``row`` (an evaluation) is at least as good as the best so far."""
        if row["success_rate"] >= self.rate:
            self.folder.mkdir(parents=True, exist_ok=True)
            self.model.save(self.folder / "model.tmp.zip")
            (self.folder / "model.tmp.zip").replace(self.path)
            self.step, self.rate = int(row["step"]), float(row["success_rate"])
            (self.folder / "best.json").write_text(json.dumps({"step": self.step, "success_rate": self.rate}))
