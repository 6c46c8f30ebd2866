"""JSON-safe snapshots of a numpy generator's state (shared by the curricula's ``state_dict``)."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np


def _plain(value: Any) -> Any:
    if isinstance(value, Mapping):
        return {str(k): _plain(v) for k, v in value.items()}
    if isinstance(value, np.ndarray):  # MT19937 keeps its key as an array
        return value.tolist()
    if isinstance(value, np.integer):
        return int(value)
    return value


def rng_state(rng: np.random.Generator) -> dict[str, Any]:
    """The generator's bit-generator state as plain JSON data."""
    state: dict[str, Any] = _plain(rng.bit_generator.state)
    return state


def set_rng_state(rng: np.random.Generator, state: Mapping[str, Any]) -> None:
    """Restores :func:`rng_state` into ``rng``.

    Raises:
        ValueError: If ``state`` is not a state of ``rng``'s kind of bit generator.
        TypeError: If ``state`` is not shaped like one.
    """
    rng.bit_generator.state = dict(state)
