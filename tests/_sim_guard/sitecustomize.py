"""Notices a MuJoCo simulation being built, so that tests not marked ``mujoco`` prove they build none.

It only observes; every wrapped call runs unchanged. Two events count as building a simulation:

- compiling a MuJoCo model: ``mujoco.MjModel.from_xml_string`` / ``from_xml_path`` /
  ``from_binary_path`` or ``mujoco.MjSpec.compile`` (every robosuite env and every plain-MuJoCo
  load passes through one of them);
- importing ``robosuite`` (skillchain imports it only on the way to building a scene).

Importing ``mujoco`` alone does not count: ``skillchain.sim.scene`` imports it at module level,
and pytest imports every test module while collecting, deselected or not.

Two users:

- ``tests/conftest.py`` loads this file under another name and installs the guard in the pytest
  process (and its xdist workers), reporting events to the test that is running;
- a Python process that a test starts (``python -m skillchain ...``) imports it as
  ``sitecustomize``, because conftest puts this folder first on ``PYTHONPATH`` while a test that
  is not marked ``mujoco`` runs. With ``SKILLCHAIN_SIM_GUARD_LOG`` set, it appends one line per
  event to that file, which conftest reads when the test ends. A ``sitecustomize`` that this one
  shadows still runs.
"""

from __future__ import annotations

import importlib.abc
import importlib.machinery
import importlib.util
import inspect
import os
import sys
import traceback
from collections.abc import Callable, Sequence
from types import ModuleType
from typing import Any

LOG_ENV = "SKILLCHAIN_SIM_GUARD_LOG"
HERE = os.path.dirname(os.path.abspath(__file__))
_COMPILERS = (
    ("MjModel", "from_xml_string"),
    ("MjModel", "from_xml_path"),
    ("MjModel", "from_binary_path"),
    ("MjSpec", "compile"),
)
_NOT_THE_CALLER = (os.sep + "robosuite" + os.sep, os.sep + "mujoco" + os.sep, "<frozen ", "importlib")

Report = Callable[[str], None]


def _caller() -> str:
    """``file:line`` of the innermost frame outside this file, robosuite, mujoco and importlib."""
    for frame in reversed(traceback.extract_stack()):
        name = frame.filename
        if name != __file__ and not any(part in name for part in _NOT_THE_CALLER):
            return f"{name}:{frame.lineno}"
    return "?"


def _wrap(func: Callable[..., Any], what: str, report: Report) -> Callable[..., Any]:
    def guarded(*args: Any, **kwargs: Any) -> Any:
        report(f"{what} at {_caller()}")
        return func(*args, **kwargs)

    guarded._sim_guard = True  # type: ignore[attr-defined]
    return guarded


def _patch(mujoco: ModuleType, report: Report) -> None:
    for cls_name, name in _COMPILERS:
        cls = getattr(mujoco, cls_name, None)
        if cls is None or not hasattr(cls, name) or getattr(getattr(cls, name), "_sim_guard", False):
            continue
        guarded = _wrap(getattr(cls, name), f"mujoco.{cls_name}.{name}", report)
        static = isinstance(inspect.getattr_static(cls, name), staticmethod)
        setattr(cls, name, staticmethod(guarded) if static else guarded)


class _Finder(importlib.abc.MetaPathFinder):
    """Reports a first import of robosuite; patches mujoco right after its first import."""

    def __init__(self, report: Report) -> None:
        self.report = report
        self.busy = False

    def find_spec(
        self, fullname: str, path: Sequence[str] | None = None, target: ModuleType | None = None
    ) -> importlib.machinery.ModuleSpec | None:
        if fullname == "robosuite":
            self.report(f"import robosuite at {_caller()}")
        if fullname != "mujoco" or self.busy:
            return None
        self.busy = True
        try:
            spec = importlib.util.find_spec(fullname)
        finally:
            self.busy = False
        loader = spec.loader if spec is not None else None
        if loader is None:
            return None
        execute = loader.exec_module
        report = self.report

        def exec_module(module: ModuleType) -> None:
            execute(module)
            _patch(module, report)

        loader.exec_module = exec_module  # type: ignore[method-assign]  # this module's loader only
        return spec


def install(report: Report) -> None:
    """Calls ``report(event)`` at every model compile and at the first robosuite import."""
    if "mujoco" in sys.modules:
        _patch(sys.modules["mujoco"], report)
    sys.meta_path.insert(0, _Finder(report))


def _append_to_log(event: str) -> None:
    with open(os.environ[LOG_ENV], "a") as log:
        log.write(f"pid {os.getpid()} ({' '.join(sys.argv)[:160]}): {event}\n")


def _run_shadowed_sitecustomize() -> None:
    rest = [p for p in sys.path if os.path.abspath(p or os.curdir) != HERE]
    spec = importlib.machinery.PathFinder.find_spec("sitecustomize", rest)
    if spec is not None and spec.loader is not None:
        spec.loader.exec_module(importlib.util.module_from_spec(spec))


if __name__ == "sitecustomize":
    if os.environ.get(LOG_ENV):
        install(_append_to_log)
    _run_shadowed_sitecustomize()
