"""Where the repository's specs and shipped artifacts live (absolute, so that commands, tests
and ``gym.make`` behave the same from any working directory)."""

from __future__ import annotations

from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
SKILLS_DIR = REPO / "skills"
"""Skill specs ``<skill>.yaml`` (and ``banks/``, ``library/``)."""
LIBRARY = SKILLS_DIR / "library"
"""Shipped skill policies and cards, one folder per skill."""
TASKS_DIR = REPO / "tasks"
"""Shipped task specs."""


def repo_path(path: str | Path) -> Path:
    """``path`` as given when it exists or is absolute; else relative to the repository (specs
    name shipped files such as ``skills/banks/place.npz`` from the repository root)."""
    p = Path(path)
    return p if p.is_absolute() or p.exists() else REPO / p
