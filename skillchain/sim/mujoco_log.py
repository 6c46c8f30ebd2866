"""Where MuJoCo's warnings go: a log file we name, never ``MUJOCO_LOG.TXT`` in the current folder.

MuJoCo reports warnings (an unstable simulation, a full contact buffer) through one handler per
process; by default it prints them and appends them to ``MUJOCO_LOG.TXT`` wherever the process
happens to run. This module is the one place that sets that handler: a run writes them into its
folder (``mujoco.log``), anything else into a file under the system's temporary folder.
"""

from __future__ import annotations

import datetime as dt
import os
import tempfile
from pathlib import Path

import mujoco


def default_log() -> Path:
    """The log of a process that runs no training: ``<tmp>/skillchain-mujoco-<pid>.log``."""
    return Path(tempfile.gettempdir()) / f"skillchain-mujoco-{os.getpid()}.log"


def route_warnings(log: Path) -> None:
    """Sends every later MuJoCo warning of this process to ``log`` (appended, time-stamped)."""

    def handler(message: str) -> None:
        stamp = dt.datetime.now(dt.UTC).isoformat(timespec="seconds")
        with open(log, "a") as f:
            f.write(f"{stamp} MuJoCo warning: {message}\n")

    mujoco.set_mju_user_warning(handler)


def ensure_routed() -> None:
    """Routes MuJoCo's warnings to :func:`default_log` unless something already routes them."""
    if mujoco.get_mju_user_warning() is None:
        route_warnings(default_log())
