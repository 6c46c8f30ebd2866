"""The backward curriculum applied to a task env: start states for each stage of a task.

A stage is a subtask where the learner takes over; every subtask declared before it is
fast-forwarded (by oracles or learned skills) and the resulting start (a physics snapshot and
the subtasks it completed) is cached in a per-stage bank of ``bank_size`` starts. Once a
stage's bank is full, a start there costs a restore, not a replay. The
:class:`BackwardSchedule` decides which stage each episode starts at.

:class:`BackwardCurriculum` wraps the high-level env: it turns each decision into the env's
reset options (``start`` or ``prefix``, see
:meth:`~skillchain.tasks.high_level.HighLevelEnv.reset`), banks the starts the env reports, and
gives the schedule each episode's outcome. The env knows nothing of curricula.
"""

from __future__ import annotations

import json
from collections.abc import Mapping
from pathlib import Path
from typing import Any, SupportsFloat

import gymnasium as gym
import numpy as np

from skillchain.curricula.backward import BackwardSchedule, StageEvent
from skillchain.curricula.spec import BackwardSpec
from skillchain.errors import CheckpointError, CurriculumError
from skillchain.graph.graph import TaskGraph
from skillchain.graph.spec import TaskSpec
from skillchain.skills.bank import StartBank
from skillchain.tasks.start import TaskStart

PREFIX_TRIES = 20
"""Fresh starts attempted at a stage's prefix before giving up (a prefix subtask can fail)."""


def _stages_at(where: str, order: list[str], graph: TaskGraph) -> tuple[str, ...]:
    """The stages of ``order`` by the rule ``where`` (:attr:`BackwardSpec.stage_at`).

    ``object`` keeps the last object's run whole (the skills learnt there are reused on the
    earlier objects) and one stage where each earlier object's run begins.
    """
    if where == "subtask" or not order:
        return tuple(order)
    objects = [graph.object_of(sid) for sid in order]
    last = len(order) - 1
    while last > 0 and objects[last - 1] == objects[-1]:
        last -= 1
    starts = [i for i in range(last) if i == 0 or objects[i] != objects[i - 1]]
    return tuple(order[i] for i in [*starts, *range(last, len(order))])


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
        order = spec.play_order(task)
        self.order: tuple[str, ...] = tuple(order)
        """The order the subtasks before a stage are played in (recorded, or the task's)."""
        self.stage_ids: tuple[str, ...] = spec.stages or _stages_at(spec.stage_at, order, TaskGraph(task))
        unknown = [s for s in self.stage_ids if s not in order]
        whose = "the recorded order" if spec.order_from is not None else "the task's order"
        if unknown:
            raise CurriculumError(
                f"stages {unknown} are not subtasks of {task.name!r} in {whose} ({', '.join(order)})"
            )
        if [order.index(s) for s in self.stage_ids] != sorted(order.index(s) for s in self.stage_ids):
            raise CurriculumError(f"stages: must be listed in {whose}")
        self.prefixes = [tuple(order[: order.index(s)]) for s in self.stage_ids]
        self.spec = spec
        self.schedule: BackwardSchedule = spec.schedule(rng, len(self.stage_ids))
        self._rng = rng
        self.banks: list[list[TaskStart]] = [[] for _ in self.stage_ids]
        self.events: list[StageEvent] = []
        self.current: int | None = None
        self.fast_forward_steps = 0
        """Control steps spent fast-forwarding (bank fills and replays), reported apart."""

    @property
    def current_stage(self) -> int:
        """The schedule's current start stage."""
        return self.schedule.stage

    def next_start(self) -> dict[str, Any]:
        """Chooses this episode's stage; returns the env's reset options that start there:
        a banked ``start`` once the stage's bank is full, else the stage's ``prefix`` to play."""
        stage = self.schedule.sample_start()
        self.current = stage
        bank = self.banks[stage]
        if not self.prefixes[stage]:
            return {"prefix": ()}
        if self.spec.bank_size and len(bank) >= self.spec.bank_size:
            return {"start": bank[int(self._rng.integers(len(bank)))]}
        return {
            "prefix": self.prefixes[stage],
            "prefix_actors": self.spec.source,
            "prefix_tries": PREFIX_TRIES,
        }

    def started(self, info: Mapping[str, Any]) -> None:
        """Takes the env's reset ``info``: counts its fast-forward steps and banks the start it
        played (when the current stage has a prefix and room in its bank)."""
        self.fast_forward_steps += int(info.get("fast_forward_steps", 0))
        start = info.get("start")  # only there when the env played a prefix: the bank had room
        if (
            self.current is not None
            and start is not None
            and self.prefixes[self.current]
            and self.spec.bank_size
        ):
            self.banks[self.current].append(start)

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
            self.banks[int(m["stage"])].append(TaskStart(snap, frozenset(m["done"])))


class BackwardCurriculum(gym.Wrapper[Any, Any, Any, Any]):
    """Starts each episode of a high-level env where a :class:`BackwardStarts` chooses, and
    reports each ended episode's outcome to it.

    ``info`` of a reset gets ``start_stage`` (the stage index); the last step of an episode
    gets ``curriculum_event`` when the schedule moved.

    Args:
        env: A high-level task env.
        starts: The curriculum's stage choice and start banks.
    """

    def __init__(self, env: gym.Env[Any, Any], starts: BackwardStarts) -> None:
        super().__init__(env)
        self.starts = starts
        actors_of = getattr(env.unwrapped, "actors_of", None)
        if actors_of is not None:
            actors_of(starts.spec.source)  # loads the prefix's policies now: a missing one fails here

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[Any, dict[str, Any]]:
        choice = self.starts.next_start()
        obs, info = self.env.reset(seed=seed, options={**(options or {}), **choice})
        self.starts.started(info)
        info["start_stage"] = self.starts.current
        return obs, info

    def step(self, action: Any) -> tuple[Any, SupportsFloat, bool, bool, dict[str, Any]]:
        obs, reward, terminated, truncated, info = self.env.step(action)
        if terminated or truncated:
            event = self.starts.finish(terminated and not info.get("dead_end", False))
            if event is not None:
                info["curriculum_event"] = event
        return obs, reward, terminated, truncated, info
