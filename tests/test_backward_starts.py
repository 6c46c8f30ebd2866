"""The env side of the backward curriculum without MuJoCo: stage prefixes, bank filling and
reuse, outcome recording, errors and state round-trip (with a fake fast-forward)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from skillchain.curricula.backward_starts import BackwardStarts, StageStart
from skillchain.curricula.spec import BackwardSpec
from skillchain.errors import CurriculumError
from skillchain.graph.spec import load_task_spec
from skillchain.sim.snapshot import Snapshot

STOOL = load_task_spec(Path(__file__).resolve().parents[1] / "tasks" / "stool.yaml")


def _spec(**kw: object) -> BackwardSpec:
    data = {"type": "backward", "task": "stool", "stages": ["reach_leg0", "reach_leg1", "insert_leg1"]}
    return BackwardSpec.model_validate({**data, "window": 2, "threshold": 0.5, "replay_fraction": 0.0, **kw})


class FakeForward:
    """Counts calls; succeeds unless told to fail; the snapshot records the call number."""

    def __init__(self, fail: bool = False) -> None:
        self.calls: list[tuple[str, ...]] = []
        self.fail = fail

    def __call__(self, prefix: tuple[str, ...]) -> StageStart | None:
        self.calls.append(prefix)
        if self.fail and prefix:
            return None
        snap = Snapshot(physics=np.array([float(len(self.calls))]), controllers=(), env_timestep=0)
        return StageStart(snap, frozenset(prefix))


def test_prefixes_are_the_subtasks_declared_before_each_stage() -> None:
    starts = BackwardStarts(_spec(), STOOL, np.random.default_rng(0))
    ids = [s.id for s in STOOL.subtasks]
    assert starts.prefixes[0] == ()
    assert starts.prefixes[1] == tuple(ids[:5])  # leg0's five subtasks
    assert starts.prefixes[2] == tuple(ids[:-1])


def test_bank_fills_then_restores_instead_of_replaying() -> None:
    starts = BackwardStarts(_spec(bank_size=3), STOOL, np.random.default_rng(0))
    ff = FakeForward()
    got = [starts.start(ff) for _ in range(10)]
    assert starts.current == 2  # the last stage comes first
    assert len(ff.calls) == 3 and len(starts.banks[2]) == 3  # three replays, then restores
    assert {g.snapshot.physics[0] for g in got[3:]} <= {1.0, 2.0, 3.0}
    assert all(g.done == frozenset(starts.prefixes[2]) for g in got)


def test_outcomes_move_the_stage_and_are_logged() -> None:
    starts = BackwardStarts(_spec(), STOOL, np.random.default_rng(0))
    ff = FakeForward()
    for _ in range(2):
        starts.start(ff)
        event = starts.finish(True)
    assert event is not None and event.to_stage == 1 and starts.schedule.stage == 1
    assert starts.finish(True) is None  # no episode in flight: nothing recorded
    assert len(starts.events) == 1


def test_failing_fast_forward_is_a_clear_error() -> None:
    starts = BackwardStarts(_spec(), STOOL, np.random.default_rng(0))
    with pytest.raises(CurriculumError, match="fast-forwarding to stage 'insert_leg1' failed 5 times"):
        starts.start(FakeForward(fail=True), tries=5)


@pytest.mark.parametrize(
    ("kw", "message"),
    [
        ({"task": "kitchen"}, "for task 'kitchen', not 'stool'"),
        ({"stages": ["reach_leg0", "fly"]}, "not subtasks of 'stool'"),
        ({"stages": ["reach_leg1", "reach_leg0"]}, "in the task's order"),
    ],
)
def test_bad_stages(kw: dict[str, object], message: str) -> None:
    with pytest.raises(CurriculumError, match=message):
        BackwardStarts(_spec(**kw), STOOL, np.random.default_rng(0))


def test_state_round_trip_continues_identically() -> None:
    a = BackwardStarts(_spec(replay_fraction=0.5), STOOL, np.random.default_rng(3))
    ff = FakeForward()
    for ok in (True, True, False):
        a.start(ff)
        a.finish(ok)
    b = BackwardStarts(_spec(replay_fraction=0.5), STOOL, np.random.default_rng(99))
    b.load_state_dict(a.state_dict())
    b.banks = a.banks
    assert [a.schedule.sample_start() for _ in range(20)] == [b.schedule.sample_start() for _ in range(20)]
    assert b.events == a.events
