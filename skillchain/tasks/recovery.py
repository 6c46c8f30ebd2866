"""Scripted disturbances for recovery evaluations of a high level.

In a share of the episodes (``probability``, drawn per episode from its seed), after a decision
drawn uniformly from 1 to the number of subtasks − 1 (a policy that makes no detour ends
after as many decisions as there are subtasks), the world is disturbed once: a part that a
persistent subtask placed is knocked off, or the object in the hand is pulled out of it (see
:meth:`~skillchain.tasks.high_level.HighLevelEnv.disturb`). If there is nothing to disturb yet
at that decision, the first later decision that has something takes it. Persistent subtasks that
no longer hold come undone, with the transient chains on their objects; a high level that
recovers does them again. Each undone subtask gets its try back and one more decision in the
episode's budget: redoing is the disturbance's cost, not the policy's detour.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

_DISTURB_KEY = 0x44495354  # mixed into the episode seed: the disturbance's own stream


@dataclass(frozen=True)
class DisturbancePlan:
    """When one episode is disturbed.

    Attributes:
        after_decision: The first decision after which it may happen (1-based).
        rng: Draws what is disturbed and where it lands.
    """

    after_decision: int
    rng: np.random.Generator = field(compare=False)


@dataclass(frozen=True)
class Disturbance:
    """A scripted disturbance in a share of the episodes.

    Attributes:
        probability: Share of episodes disturbed (drawn per episode, from its seed).
    """

    probability: float = 0.2

    def __post_init__(self) -> None:
        if not 0.0 <= self.probability <= 1.0:
            raise ValueError(f"disturbance probability {self.probability} is not in [0, 1]")

    def plan(self, seed: int, subtasks: int) -> DisturbancePlan | None:
        """The plan of the episode with reset seed ``seed`` (None: not disturbed). The draws
        come from the seed alone, so every policy meets the same disturbances."""
        rng = np.random.default_rng([seed, _DISTURB_KEY])
        if rng.random() >= self.probability:
            return None
        return DisturbancePlan(int(rng.integers(1, max(2, subtasks))), rng)
