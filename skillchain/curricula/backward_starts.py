"""The env side of the backward curriculum: start states for each stage of a task.

A stage is a subtask where the learner takes over; every subtask declared before it is
fast-forwarded (by oracles or learned skills) and the resulting physics state, with the set of
subtasks it completed, is cached in a per-stage bank of ``bank_size`` snapshots. Once a stage's
bank is full, a start there costs a restore, not a replay. The :class:`BackwardSchedule`
decides which stage each episode starts at; the env reports each episode's outcome back.
"""

from __future__ import annotations

import json
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from skillchain.curricula.backward import BackwardSchedule, StageEvent
from skillchain.curricula.spec import BackwardSpec
from skillchain.errors import CheckpointError, CurriculumError
from skillchain.graph.spec import TaskSpec
from skillchain.sim.snapshot import Snapshot
from skillchain.skills.bank import StartBank


@dataclass(frozen=True)
class StageStart:
    """A start state of one stage: the physics and the subtasks already done in it."""

    snapshot: Snapshot
    done: frozenset[str]


FastForward = Callable[[tuple[str, ...]], StageStart | None]
"""Plays the given subtasks in order from a fresh reset; None if one of them fails."""


class BackwardStarts:
    """Stage choice (the schedule) plus cached start states (the banks) for one task.

    Args:
        spec: The curriculum.
        task: The task it runs on (``spec.task`` must name it).
        rng: Generator for the schedule and for drawing from the banks.

    Raises:
        CurriculumError: The spec names another task or a stage that is not a subtask.
    """

    def __init__(self, spec: BackwardSpec, task: TaskSpec, rng: np.random.Generator) -> None:
        if spec.task != task.name:
            raise CurriculumError(f"the curriculum is for task {spec.task!r}, not {task.name!r}")
        order = [s.id for s in task.subtasks]
        self.stage_ids: tuple[str, ...] = spec.stages or tuple(order)
        unknown = [s for s in self.stage_ids if s not in order]
        if unknown:
            raise CurriculumError(f"stages {unknown} are not subtasks of {task.name!r} ({', '.join(order)})")
        if [order.index(s) for s in self.stage_ids] != sorted(order.index(s) for s in self.stage_ids):
            raise CurriculumError("stages: must be listed in the task's order")
        self.prefixes = [tuple(order[: order.index(s)]) for s in self.stage_ids]
        self.spec = spec
        self.schedule: BackwardSchedule = spec.schedule(rng, len(self.stage_ids))
        self._rng = rng
        self.banks: list[list[StageStart]] = [[] for _ in self.stage_ids]
        self.events: list[StageEvent] = []
        self.current: int | None = None
        self.fast_forward_steps = 0
        """Control steps spent fast-forwarding (bank fills and replays), reported apart."""

    @property
    def current_stage(self) -> int:
        """The schedule's current start stage."""
        return self.schedule.stage

    def start(self, fast_forward: FastForward, tries: int = 20) -> StageStart:
        """Chooses this episode's stage and returns a start state for it.

        Args:
            fast_forward: Builds a fresh start by playing the stage's prefix.
            tries: Fresh starts attempted before giving up (a prefix subtask can fail).

        Raises:
            CurriculumError: If no attempt at the prefix succeeds.
        """
        stage = self.schedule.sample_start()
        self.current = stage
        bank = self.banks[stage]
        if not self.prefixes[stage]:
            start = fast_forward(())
            if start is None:
                raise CurriculumError("the task's initial state could not be reset")
            return start
        if self.spec.bank_size and len(bank) >= self.spec.bank_size:
            return bank[int(self._rng.integers(len(bank)))]
        for _ in range(tries):
            start = fast_forward(self.prefixes[stage])
            if start is not None:
                if self.spec.bank_size:
                    bank.append(start)
                return start
        raise CurriculumError(
            f"fast-forwarding to stage {self.stage_ids[stage]!r} failed {tries} times in a row "
            f"(source: {self.spec.source}); check that the task's oracle chain succeeds"
        )

    def finish(self, success: bool) -> StageEvent | None:
        """Records the outcome of the episode started by :meth:`start`."""
        if self.current is None:
            return None
        event = self.schedule.record(self.current, success)
        self.current = None
        if event is not None:
            self.events.append(event)
        return event

    # -- checkpoints -----------------------------------------------------------------------

    def state_dict(self) -> dict[str, Any]:
        """JSON-able state: the schedule and the events so far (banks: :meth:`save_banks`)."""
        return {
            "schedule": self.schedule.state_dict(),
            "events": [e.__dict__ for e in self.events],
            "fast_forward_steps": self.fast_forward_steps,
            "rng": dict(self._rng.bit_generator.state),
        }

    def load_state_dict(self, state: Mapping[str, Any]) -> None:
        """Restores :meth:`state_dict`'s output."""
        self.schedule.load_state_dict(state["schedule"])
        self.events = [StageEvent(**e) for e in state["events"]]
        self.fast_forward_steps = int(state["fast_forward_steps"])
        self._rng.bit_generator.state = state["rng"]

    def save_banks(self, path: Path, scene_hash: str) -> None:
        """Writes every stage's cached starts as one start bank (``.npz``) + done sets (JSON)."""
        entries = [(k, s) for k, bank in enumerate(self.banks) for s in bank]
        if not entries:
            return
        StartBank(tuple(s.snapshot for _, s in entries), scene_hash, "backward curriculum").save(path)
        meta = [{"stage": k, "done": sorted(s.done)} for k, s in entries]
        path.with_suffix(".json").write_text(json.dumps(meta))

    def load_banks(self, path: Path, scene_hash: str) -> None:
        """Reads :meth:`save_banks`'s files (nothing if there are none)."""
        if not path.exists():
            return
        bank = StartBank.load(path, scene_hash)
        try:
            meta = json.loads(path.with_suffix(".json").read_text())
        except (OSError, ValueError) as exc:
            raise CheckpointError(f"{path.with_suffix('.json')}: unreadable ({exc})") from None
        self.banks = [[] for _ in self.stage_ids]
        for snap, m in zip(bank.snapshots, meta, strict=True):
            self.banks[int(m["stage"])].append(StageStart(snap, frozenset(m["done"])))
