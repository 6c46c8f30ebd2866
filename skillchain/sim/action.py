"""What one unit of a skill's action means to the arm's OSC controller.

The controller is configured from these (``output_max`` in :mod:`skillchain.sim.scene`), and
every oracle converts a wanted displacement into an action with them, so the two cannot drift
apart.
"""

from __future__ import annotations

ACTION_SCALE = 0.05
"""Metres the hand's target moves per control step at a position action of 1."""
ROTATION_SCALE = 0.5
"""Radians the hand's target turns per control step at a rotation action of 1 (``OSC_POSE``)."""
