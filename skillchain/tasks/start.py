"""Where a task episode may start other than at the scene's reset: a physics snapshot and the
subtasks already done in it (e.g. by fast-forwarding a prefix of the task)."""

from __future__ import annotations

from dataclasses import dataclass

from skillchain.sim.snapshot import Snapshot


@dataclass(frozen=True)
class TaskStart:
    """A start state of a task episode: the physics and the subtasks already done in it."""

    snapshot: Snapshot
    done: frozenset[str]
