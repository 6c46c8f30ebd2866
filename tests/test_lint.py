"""The code stays ruff- and mypy-clean (both are part of the project's definition of done)."""

from __future__ import annotations

import subprocess
import sys

from .conftest import ROOT


def _tool(name: str, *args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", name, *args], cwd=ROOT, capture_output=True, text=True)


def test_ruff_clean() -> None:
    res = _tool("ruff", "check", "skillchain", "tests", "benchmarks")
    assert res.returncode == 0, res.stdout + res.stderr
    res = _tool("ruff", "format", "--check", "skillchain", "tests", "benchmarks")
    assert res.returncode == 0, res.stdout + res.stderr


def test_mypy_clean() -> None:
    res = _tool("mypy", "skillchain")
    assert res.returncode == 0, res.stdout + res.stderr
