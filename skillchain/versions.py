"""Versions of the packages that determine a result, recorded in cards and benchmarks."""

from __future__ import annotations

import platform
from importlib import metadata

_PACKAGES = (
    "skillchain",
    "robosuite",
    "mujoco",
    "torch",
    "stable-baselines3",
    "gymnasium",
    "numpy",
)


def package_versions() -> dict[str, str]:
    """Installed versions of the packages that matter, plus Python's."""
    out = {"python": platform.python_version()}
    for name in _PACKAGES:
        try:
            out[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            out[name] = "not installed"
    return out


def machine() -> dict[str, str | int]:
    """What the machine is (for benchmark reports)."""
    import os

    return {
        "platform": platform.platform(),
        "processor": platform.machine(),
        "cpus": os.cpu_count() or 0,
    }
