"""Seed streams kept apart by purpose, so held-out evaluation never sees a training start."""

from __future__ import annotations

from enum import IntEnum
from typing import Any

import numpy as np


class Stream(IntEnum):
    """Purposes that get their own independent seed streams."""

    TRAIN = 1
    DEMOS = 2
    VALIDATION = 3  # evaluation during training
    HELD_OUT = 4  # final evaluation, cards, eval-skill
    BANK = 5  # start-state banks
    CURRICULUM = 6  # curriculum decisions (stage choice, teacher sampling)


def seeds(stream: Stream, seed: int, n: int) -> list[int]:
    """``n`` episode seeds of ``stream`` for the user-facing ``seed``."""
    return [int(s) for s in np.random.SeedSequence([int(stream), seed]).generate_state(n)]


def generator(stream: Stream, seed: int) -> np.random.Generator:
    """A generator of ``stream`` for the user-facing ``seed``."""
    return np.random.default_rng(np.random.SeedSequence([int(stream), seed]))


class RngCheckpoint:
    """Mixin for envs that draw from ``self._rng``: its state in and out of checkpoints."""

    _rng: np.random.Generator

    def get_rng_state(self) -> dict[str, Any]:
        """The generator's state, for checkpoints."""
        return dict(self._rng.bit_generator.state)

    def set_rng_state(self, state: dict[str, Any]) -> None:
        """Restores the generator's state from a checkpoint."""
        self._rng.bit_generator.state = state
