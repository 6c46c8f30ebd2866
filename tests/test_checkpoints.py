from __future__ import annotations

from pathlib import Path

import pytest

from skillchain import checkpoints
from skillchain.errors import CheckpointError


def _payload(text: str):  # type: ignore[no-untyped-def]
    def write(folder: Path) -> None:
        (folder / "model.bin").write_text(text)

    return write


def test_save_is_complete_and_prunes(tmp_path: Path) -> None:
    for step in (100, 200, 300):
        checkpoints.save(tmp_path, step, _payload(str(step)), {"x": step}, keep=2)
    found = checkpoints.candidates(tmp_path)
    assert [c.step for c in found] == [300, 200]
    assert (found[0].path / "model.bin").read_text() == "300"
    assert found[0].state["x"] == 300
    assert not list(tmp_path.glob(".tmp_*"))


def test_partial_and_corrupt_checkpoints_are_skipped(tmp_path: Path) -> None:
    checkpoints.save(tmp_path, 100, _payload("ok"), {})
    # A kill during writing leaves a temp folder; a crash during rename a folder without state.
    (tmp_path / ".tmp_step_0000000200_1").mkdir()
    (tmp_path / "step_0000000300").mkdir()
    (tmp_path / "step_0000000400").mkdir()
    (tmp_path / "step_0000000400" / "state.json").write_text("{not json")
    assert checkpoints.latest(tmp_path, "hint").step == 100


def test_latest_without_checkpoint_names_the_command(tmp_path: Path) -> None:
    with pytest.raises(CheckpointError, match="skillchain train-skill reach"):
        checkpoints.latest(tmp_path / "none", "skillchain train-skill reach")
