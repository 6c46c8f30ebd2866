"""The backward (reverse) curriculum's decisions, free of any simulator.

Episodes of a chained task start at a *stage*: the index of the subtask (or phase) where the
learner takes over, everything before it being fast-forwarded (by oracles or learned skills).
Training starts at the last stage, the easiest, and moves one stage earlier once the learner
succeeds often enough from the current one (the seed blog's ``ManualCurriculum``: a window of
50, threshold 0.8). As in Salimans & Chen 2018 a fraction of episodes replays later, already
mastered stages against forgetting, and the start may optionally move later again when success
collapses.

:class:`BackwardSchedule` only decides; the env hook that builds the start state and the SB3
callback that logs events call it.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any, Literal

import numpy as np

from skillchain.curricula._rng import rng_state, set_rng_state
from skillchain.errors import CheckpointError, CurriculumError

WindowKind = Literal["block", "sliding"]
STATE_VERSION = 1
"""Version of the :meth:`BackwardSchedule.state_dict` layout."""


@dataclass(frozen=True)
class StageEvent:
    """The start stage changed.

    Attributes:
        kind: ``"moved"`` one stage earlier (harder) or ``"regressed"`` one stage later.
        from_stage: The stage before the change.
        to_stage: The stage after it.
        success_rate: Success over the window that decided it.
        episode: Number of episodes recorded so far (all stages), when it happened.
    """

    kind: Literal["moved", "regressed"]
    from_stage: int
    to_stage: int
    success_rate: float
    episode: int


class BackwardSchedule:
    """Which stage episodes start at, moved backwards as the learner masters each one.

    Args:
        n_stages: Number of stages; stage ``n_stages - 1`` (the last subtask) comes first.
        window: Episodes started at the current stage over which success is measured.
        threshold: Success rate over a full window at which the start moves one stage earlier.
        window_kind: ``"block"``: judge every ``window`` episodes, then start a new block;
            ``"sliding"``: judge the last ``window`` episodes after each one.
        replay_fraction: Probability that an episode starts at a later, already mastered stage
            (uniformly chosen) instead of the current one.
        regress_below: If set, a full window with success below it moves the start one stage
            later again; ``None`` never regresses.
        rng: The generator this schedule owns (or a seed for one).

    Raises:
        CurriculumError: On inconsistent settings.
    """

    def __init__(
        self,
        n_stages: int,
        window: int = 50,
        threshold: float = 0.8,
        window_kind: WindowKind = "block",
        replay_fraction: float = 0.2,
        regress_below: float | None = None,
        *,
        rng: np.random.Generator | int,
    ) -> None:
        if n_stages < 1:
            raise CurriculumError(f"a backward curriculum needs at least one stage (got {n_stages})")
        if window < 1:
            raise CurriculumError(f"window must be >= 1 (got {window})")
        if not 0.0 <= threshold <= 1.0:
            raise CurriculumError(f"threshold must be in [0, 1] (got {threshold})")
        if window_kind not in ("block", "sliding"):
            raise CurriculumError(f"window_kind must be 'block' or 'sliding' (got {window_kind!r})")
        if not 0.0 <= replay_fraction <= 1.0:
            raise CurriculumError(f"replay_fraction must be in [0, 1] (got {replay_fraction})")
        if regress_below is not None and not 0.0 <= regress_below < threshold:
            raise CurriculumError(f"regress_below must be in [0, threshold) (got {regress_below})")
        self.n_stages = n_stages
        self.window = window
        self.threshold = threshold
        self.window_kind: WindowKind = window_kind
        self.replay_fraction = replay_fraction
        self.regress_below = regress_below
        self._rng = rng if isinstance(rng, np.random.Generator) else np.random.default_rng(rng)
        self._stage = n_stages - 1
        self._window: list[bool] = []
        self._episodes = [0] * n_stages
        self._successes = [0] * n_stages

    @property
    def stage(self) -> int:
        """The current start stage (``n_stages - 1`` at first, 0 when the whole task is learnt)."""
        return self._stage

    @property
    def window_results(self) -> tuple[bool, ...]:
        """The outcomes in the current window (episodes started at the current stage)."""
        return tuple(self._window)

    @property
    def episodes(self) -> tuple[int, ...]:
        """Episodes recorded per start stage (replays included)."""
        return tuple(self._episodes)

    @property
    def successes(self) -> tuple[int, ...]:
        """Successful episodes recorded per start stage."""
        return tuple(self._successes)

    def sample_start(self) -> int:
        """The stage this episode starts at: the current one, or a later one to replay."""
        later = self.n_stages - 1 - self._stage
        if later > 0 and self._rng.random() < self.replay_fraction:
            return int(self._rng.integers(self._stage + 1, self.n_stages))
        return self._stage

    def record(self, stage: int, success: bool) -> StageEvent | None:
        """Records an episode's outcome and moves the start when a full window decides so.

        Only episodes started at the current stage count toward a decision; replays are
        counted in :attr:`episodes` / :attr:`successes` only.

        Args:
            stage: The stage the episode started at (as :meth:`sample_start` gave it).
            success: Whether the episode succeeded.

        Returns:
            The change of stage, or ``None``.

        Raises:
            CurriculumError: If ``stage`` is not a stage index.
        """
        if not 0 <= stage < self.n_stages:
            raise CurriculumError(f"stage {stage} is not in 0..{self.n_stages - 1}")
        success = bool(success)
        self._episodes[stage] += 1
        self._successes[stage] += int(success)
        if stage != self._stage:
            return None
        self._window.append(success)
        if self.window_kind == "sliding":
            del self._window[: -self.window]
        if len(self._window) < self.window:
            return None
        rate = sum(self._window) / len(self._window)
        if self.window_kind == "block":
            self._window.clear()
        if rate >= self.threshold and self._stage > 0:
            return self._change("moved", self._stage - 1, rate)
        if self.regress_below is not None and rate < self.regress_below and self._stage < self.n_stages - 1:
            return self._change("regressed", self._stage + 1, rate)
        return None

    def _change(self, kind: Literal["moved", "regressed"], to_stage: int, rate: float) -> StageEvent:
        event = StageEvent(kind, self._stage, to_stage, rate, sum(self._episodes))
        self._stage = to_stage
        self._window.clear()  # the outcomes measured the old stage
        return event

    # -- persistence -------------------------------------------------------------------------

    def config(self) -> dict[str, Any]:
        """The settings a saved state must match to be loaded."""
        return {
            "n_stages": self.n_stages,
            "window": self.window,
            "threshold": self.threshold,
            "window_kind": self.window_kind,
            "replay_fraction": self.replay_fraction,
            "regress_below": self.regress_below,
        }

    def state_dict(self) -> dict[str, Any]:
        """Everything needed to continue exactly where this schedule stands, as plain JSON data."""
        return {
            "version": STATE_VERSION,
            "config": self.config(),
            "stage": self._stage,
            "window": list(self._window),
            "episodes": list(self._episodes),
            "successes": list(self._successes),
            "rng": rng_state(self._rng),
        }

    def load_state_dict(self, state: Mapping[str, Any]) -> None:
        """Restores a :meth:`state_dict`.

        Raises:
            CheckpointError: If the state is malformed or was saved with other settings.
        """
        try:
            if state["version"] != STATE_VERSION:
                raise CheckpointError(
                    f"backward curriculum state version {state['version']}, expected {STATE_VERSION}"
                )
            saved = dict(state["config"])
            for key, value in self.config().items():
                if saved.get(key) != value:
                    raise CheckpointError(
                        f"backward curriculum state was saved with {key}={saved.get(key)!r}, "
                        f"this schedule has {value!r}"
                    )
            stage = int(state["stage"])
            window = [bool(x) for x in state["window"]]
            episodes = [int(x) for x in state["episodes"]]
            successes = [int(x) for x in state["successes"]]
            # A block is cleared once full; a sliding window stays full between decisions.
            max_window = self.window - 1 if self.window_kind == "block" else self.window
            if not 0 <= stage < self.n_stages or len(window) > max_window:
                raise CheckpointError(f"backward curriculum state has stage {stage}, {len(window)} results")
            if len(episodes) != self.n_stages or len(successes) != self.n_stages:
                raise CheckpointError("backward curriculum state has per-stage counts of the wrong length")
            rng = np.random.Generator(type(self._rng.bit_generator)())
            set_rng_state(rng, state["rng"])  # on a scratch copy: a bad state changes nothing
        except CheckpointError:
            raise
        except (KeyError, TypeError, ValueError) as exc:
            raise CheckpointError(f"malformed backward curriculum state: {exc!r}") from None
        self._stage, self._window = stage, window
        self._episodes, self._successes = episodes, successes
        self._rng.bit_generator.state = rng.bit_generator.state
