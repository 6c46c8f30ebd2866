"""The one place where robosuite's global macros are set.

robosuite reads its simulation timestep from the module-level ``robosuite.macros`` when a model
is built, so every scene build calls :func:`configure` right before it, with that scene's value.
"""

from __future__ import annotations

import logging
import os


def _only_errors(record: logging.LogRecord) -> bool:
    """robosuite warns at every import about optional extras we do not use; keep errors only."""
    return record.levelno >= logging.ERROR


def configure(sim_timestep: float) -> None:
    """Sets robosuite's macros for the next model build.

    Args:
        sim_timestep: MuJoCo integration timestep in seconds.
    """
    os.environ.setdefault("MUJOCO_GL", "egl")
    os.environ.setdefault("PYOPENGL_PLATFORM", os.environ["MUJOCO_GL"])
    logging.getLogger("robosuite_logs").addFilter(_only_errors)  # before the import that warns
    import robosuite.macros as macros

    macros.SIMULATION_TIMESTEP = sim_timestep
    macros.CONSOLE_LOGGING_LEVEL = "WARNING"
    macros.IMAGE_CONVENTION = "opencv"  # rendered frames come out upright
