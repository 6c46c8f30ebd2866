"""The backward curriculum without MuJoCo: stage prefixes, the reset options it gives the
env, bank filling and reuse, outcome recording, errors and state round-trip (with a fake env
that plays prefixes the way the high-level env's ``reset(options=…)`` does)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
import pytest

from skillchain.curricula.backward_starts import PREFIX_TRIES, BackwardCurriculum, BackwardStarts
from skillchain.curricula.spec import BackwardSpec
from skillchain.errors import CurriculumError
from skillchain.graph.spec import load_task_spec
from skillchain.sim.snapshot import Snapshot
from skillchain.tasks.start import TaskStart

STOOL = load_task_spec(Path(__file__).resolve().parents[1] / "tasks" / "stool.yaml")


def _spec(**kw: object) -> BackwardSpec:
    data = {"type": "backward", "task": "stool", "stages": ["reach_leg0", "reach_leg1", "insert_leg1"]}
    return BackwardSpec.model_validate({**data, "window": 2, "threshold": 0.5, "replay_fraction": 0.0, **kw})


class FakeTaskEnv(gym.Env[np.ndarray, int]):
    """Plays a prefix on ``reset(options={"prefix": …})`` (the snapshot records the call number)
    and starts from ``options["start"]``; action 1 completes the task, action 0 is a dead end."""

    observation_space = gym.spaces.Box(0.0, 1.0, (1,))
    action_space = gym.spaces.Discrete(2)

    def __init__(self) -> None:
        self.played: list[tuple[str, ...]] = []
        self.options: list[dict[str, Any]] = []
        self.start: TaskStart | None = None

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        options = options or {}
        self.options.append(options)
        info: dict[str, Any] = {}
        if "start" in options:
            self.start = options["start"]
        else:
            prefix = tuple(options["prefix"])
            self.played.append(prefix)
            snap = Snapshot(physics=np.array([float(len(self.played))]), controllers=(), env_timestep=0)
            self.start = TaskStart(snap, frozenset(prefix))
            info = {"start": self.start, "fast_forward_steps": 10 * len(prefix)}
        return np.zeros(1, dtype=np.float32), info

    def step(self, action: int) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        return np.zeros(1, dtype=np.float32), 0.0, True, False, {"dead_end": action == 0}


def _episode(env: BackwardCurriculum, success: bool) -> dict[str, Any]:
    env.reset()
    return env.step(int(success))[4]


def test_prefixes_are_the_subtasks_declared_before_each_stage() -> None:
    starts = BackwardStarts(_spec(), STOOL, np.random.default_rng(0))
    ids = [s.id for s in STOOL.subtasks]
    assert starts.prefixes[0] == ()
    assert starts.prefixes[1] == tuple(ids[:5])  # leg0's five subtasks
    assert starts.prefixes[2] == tuple(ids[:-1])


def test_bank_fills_then_restores_instead_of_replaying() -> None:
    starts = BackwardStarts(_spec(bank_size=3), STOOL, np.random.default_rng(0))
    fake = FakeTaskEnv()
    env = BackwardCurriculum(fake, starts)
    got = []
    for _ in range(10):
        _, info = env.reset()
        assert info["start_stage"] == 2  # the last stage comes first
        got.append(fake.start)
    assert len(fake.played) == 3 and len(starts.banks[2]) == 3  # three replays, then restores
    assert fake.options[0] == {
        "prefix": starts.prefixes[2],
        "prefix_actors": "oracle",
        "prefix_tries": PREFIX_TRIES,
    }
    assert all(set(o) == {"start"} for o in fake.options[3:])
    assert {g.snapshot.physics[0] for g in got if g is not None} == {1.0, 2.0, 3.0}
    assert all(g is not None and g.done == frozenset(starts.prefixes[2]) for g in got)
    assert starts.fast_forward_steps == 3 * 10 * len(starts.prefixes[2])


def test_the_first_stage_starts_at_the_task_reset_and_is_not_banked() -> None:
    starts = BackwardStarts(_spec(stages=["reach_leg0"]), STOOL, np.random.default_rng(0))
    fake = FakeTaskEnv()
    env = BackwardCurriculum(fake, starts)
    env.reset()
    assert fake.options == [{"prefix": ()}] and starts.banks == [[]]


def test_outcomes_move_the_stage_and_are_logged() -> None:
    starts = BackwardStarts(_spec(), STOOL, np.random.default_rng(0))
    env = BackwardCurriculum(FakeTaskEnv(), starts)
    infos = [_episode(env, True) for _ in range(2)]
    event = infos[-1].get("curriculum_event")
    assert "curriculum_event" not in infos[0]
    assert event is not None and event.to_stage == 1 and starts.schedule.stage == 1
    assert starts.finish(True) is None  # no episode in flight: nothing recorded
    assert len(starts.events) == 1


def test_a_dead_end_is_recorded_as_a_failure() -> None:
    starts = BackwardStarts(_spec(), STOOL, np.random.default_rng(0))
    env = BackwardCurriculum(FakeTaskEnv(), starts)
    for _ in range(2):
        assert "curriculum_event" not in _episode(env, False)
    assert starts.schedule.stage == 2  # two failures at the last stage: the start stays late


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
    env = BackwardCurriculum(FakeTaskEnv(), a)
    for ok in (True, True, False):
        _episode(env, ok)
    b = BackwardStarts(_spec(replay_fraction=0.5), STOOL, np.random.default_rng(99))
    b.load_state_dict(a.state_dict())
    b.banks = a.banks
    assert [a.schedule.sample_start() for _ in range(20)] == [b.schedule.sample_start() for _ in range(20)]
    assert b.events == a.events
