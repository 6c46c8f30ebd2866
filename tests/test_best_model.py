"""``train.select: best``: the best validation model is kept (ties: the later), survives a
resume from a checkpoint after it, and is forgotten by a resume from one before it."""

from __future__ import annotations

from pathlib import Path

from skillchain.checkpoints import BestModel


class FakeModel:
    """Writes its current version into the zip it is asked to save."""

    def __init__(self) -> None:
        self.version = 0

    def save(self, path: Path) -> None:
        Path(path).write_text(str(self.version))


def test_keeps_the_best_and_prefers_the_later_on_ties(tmp_path: Path) -> None:
    model = FakeModel()
    best = BestModel(tmp_path / "best", model, None)
    for step, rate in [(0, 0.5), (5, 0.8), (10, 0.6), (15, 0.8), (20, 0.7)]:
        model.version = step
        best.offer({"step": step, "success_rate": rate})
    assert best.step == 15 and best.rate == 0.8
    assert best.path.read_text() == "15"


def test_resume_keeps_an_earlier_best_and_forgets_a_later_one(tmp_path: Path) -> None:
    model = FakeModel()
    model.version = 10
    BestModel(tmp_path / "best", model, None).offer({"step": 10, "success_rate": 0.9})
    assert BestModel(tmp_path / "best", model, resumed_from=20).step == 10
    forgotten = BestModel(tmp_path / "best", model, resumed_from=5)
    assert forgotten.step is None and forgotten.rate < 0
