"""Notices a MuJoCo simulation being used, so that tests not marked ``mujoco`` prove they use none.

It only observes; every wrapped call runs unchanged. These events count as using a simulation:

- compiling a MuJoCo model: ``mujoco.MjModel.from_xml_string`` / ``from_xml_path`` /
  ``from_binary_path`` or ``mujoco.MjSpec.compile`` (every robosuite env and every plain-MuJoCo
  load passes through one of them);
- stepping one: ``mujoco.mj_step`` / ``mj_step1`` / ``mj_step2`` / ``mj_forward`` (so a test
  that borrows a scene built by another test's module-scoped fixture counts too);
- importing ``robosuite`` (skillchain imports it only on the way to building a scene).

Each kind of event is reported once per watch (a test, or a whole child process), and a wrapped
call costs one attribute test while nothing is watched.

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
_STEPPERS = ("mj_step", "mj_step1", "mj_step2", "mj_forward")
_NOT_THE_CALLER = (os.sep + "robosuite" + os.sep, os.sep + "mujoco" + os.sep, "<frozen ", "importlib")


def _caller() -> str:
    """``file:line`` of the innermost frame outside this file, robosuite, mujoco and importlib."""
    for frame in reversed(traceback.extract_stack()):
        name = frame.filename
        if name != __file__ and not any(part in name for part in _NOT_THE_CALLER):
            return f"{name}:{frame.lineno}"
    return "?"


class Watch:
    """Passes each kind of event, once, to ``report`` while ``on``; ``reset`` starts a new watch."""

    def __init__(self, report: Callable[[str], None], on: bool = False) -> None:
        self.report = report
        self.on = on
        self.seen: set[str] = set()

    def event(self, what: str) -> None:
        if self.on and what not in self.seen:
            self.seen.add(what)
            self.report(f"{what} at {_caller()}")

    def reset(self, on: bool) -> None:
        self.on = on
        self.seen.clear()


def _wrap(func: Callable[..., Any], what: str, watch: Watch) -> Callable[..., Any]:
    def guarded(*args: Any, **kwargs: Any) -> Any:
        if watch.on:
            watch.event(what)
        return func(*args, **kwargs)

    guarded._sim_guard = True  # type: ignore[attr-defined]
    return guarded


def _patch(mujoco: ModuleType, watch: Watch) -> None:
    targets: list[tuple[Any, str, str]] = [(mujoco, name, f"mujoco.{name}") for name in _STEPPERS]
    for cls_name, name in _COMPILERS:
        if hasattr(mujoco, cls_name):
            targets.append((getattr(mujoco, cls_name), name, f"mujoco.{cls_name}.{name}"))
    for owner, name, what in targets:
        func = getattr(owner, name, None)
        if func is None or getattr(func, "_sim_guard", False):
            continue
        guarded = _wrap(func, what, watch)
        static = isinstance(owner, type) and isinstance(inspect.getattr_static(owner, name), staticmethod)
        setattr(owner, name, staticmethod(guarded) if static else guarded)


class _Finder(importlib.abc.MetaPathFinder):
    """Reports a first import of robosuite; patches mujoco right after its first import."""

    def __init__(self, watch: Watch) -> None:
        self.watch = watch
        self.busy = False

    def find_spec(
        self, fullname: str, path: Sequence[str] | None = None, target: ModuleType | None = None
    ) -> importlib.machinery.ModuleSpec | None:
        if fullname == "robosuite":
            self.watch.event("import robosuite")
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
        watch = self.watch

        def exec_module(module: ModuleType) -> None:
            execute(module)
            _patch(module, watch)

        loader.exec_module = exec_module  # type: ignore[method-assign]  # this module's loader only
        return spec


def install(watch: Watch) -> None:
    """Feeds ``watch`` every model compile and step, and the first robosuite import."""
    if "mujoco" in sys.modules:
        _patch(sys.modules["mujoco"], watch)
    sys.meta_path.insert(0, _Finder(watch))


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
        install(Watch(_append_to_log, on=True))
    _run_shadowed_sitecustomize()
