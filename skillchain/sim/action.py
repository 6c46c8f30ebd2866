"""What one unit of a skill's action means to the arm's OSC controller.

The controller is configured from these (``output_max`` in :mod:`skillchain.sim.scene`), and
every oracle converts a wanted displacement into an action with them, so the two cannot drift
apart.
"""

from __future__ import annotations

import numpy as np

ACTION_SCALE = 0.05
"""Metres the hand's target moves per control step at a position action of 1."""
ROTATION_SCALE = 0.5
"""Radians the hand's target turns per control step at a rotation action of 1 (``OSC_POSE``)."""


def displacement_action(displacement: np.ndarray, limit: float = 1.0) -> np.ndarray:
    """The position action that moves the hand's target by ``displacement`` (m), scaled down
    along its own direction so that no component exceeds ``limit`` (clipping each axis on its
    own would bend a climb into a diagonal)."""
    a = np.asarray(displacement, dtype=float) / ACTION_SCALE
    peak = float(np.max(np.abs(a))) if a.size else 0.0
    return a if peak <= limit else a * (limit / peak)
