"""Shared fixtures: paths, a tiny reach spec for fast training runs, a fake WorldState; and the
guard that holds tests not marked ``mujoco`` to using no MuJoCo simulation."""

from __future__ import annotations

import importlib.util
import os
import tempfile
from collections.abc import Generator, Iterable, Mapping, Sequence
from pathlib import Path
from types import ModuleType

import numpy as np
import pytest
import yaml
from numpy.typing import ArrayLike

from skillchain.sim.world_state import Pose, WorldState

ROOT = Path(__file__).resolve().parents[1]
os.environ.setdefault("MUJOCO_GL", "egl")


# -- the simulation guard ------------------------------------------------------------------------
# A test not marked ``mujoco`` must use no MuJoCo simulation, neither in the pytest process nor
# in a Python process it starts (the CLI). tests/_sim_guard/sitecustomize.py notices model
# compiles and steps and robosuite imports; such a test then fails, naming what it did and where.
# So ``-m "not mujoco"`` (make test-fast) proves its promise on every run, and a mis-marked test
# is caught in any run, with or without xdist. ``--sim-audit`` also lists the tests marked
# ``mujoco`` that used none (candidates to unmark).

_GUARD_DIR = Path(__file__).resolve().parent / "_sim_guard"


def _load_guard_module() -> ModuleType:
    spec = importlib.util.spec_from_file_location(
        "skillchain_test_sim_guard", _GUARD_DIR / "sitecustomize.py"
    )
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


class _SimGuard:
    """Collects the simulation events of the test being watched, in-process and from its children."""

    def __init__(self, audit: bool) -> None:
        self.audit = audit
        self.module = _load_guard_module()
        fd, name = tempfile.mkstemp(prefix="skillchain-sim-guard-", suffix=".log")
        os.close(fd)
        self.log = Path(name)
        self.events: list[str] = []
        self.saved_env: dict[str, str | None] = {}
        self.watch = self.module.Watch(self.events.append)
        self.module.install(self.watch)

    def start(self, item: pytest.Item) -> None:
        if item.get_closest_marker("mujoco") is not None and not self.audit:
            return
        self.watch.reset(on=True)
        self.log.write_text("")
        child_path = os.pathsep.join(p for p in (str(_GUARD_DIR), os.environ.get("PYTHONPATH")) if p)
        for key, value in ((self.module.LOG_ENV, str(self.log)), ("PYTHONPATH", child_path)):
            self.saved_env.setdefault(key, os.environ.get(key))
            os.environ[key] = value

    def take(self) -> list[str]:
        """The events since the last call, each once, in order."""
        if not self.watch.on:
            return []
        events = [*self.events, *self.log.read_text().splitlines()]
        self.events.clear()
        self.log.write_text("")
        return list(dict.fromkeys(events))

    def stop(self) -> None:
        for key, value in self.saved_env.items():
            if value is None:
                os.environ.pop(key, None)
            else:
                os.environ[key] = value
        self.saved_env.clear()
        self.watch.reset(on=False)

    def judge(self, item: pytest.Item, events: list[str]) -> None:
        if not events:
            return
        if item.get_closest_marker("mujoco") is not None:
            item.stash[_BUILT] = True
            return
        shown = "\n  ".join(events[:5]) + ("\n  ..." if len(events) > 5 else "")
        pytest.fail(
            f"{item.nodeid} is not marked mujoco but used a MuJoCo simulation:\n  {shown}\n"
            "Mark it @pytest.mark.mujoco (it then leaves make test-fast), or test it on a hand-made state.",
            pytrace=False,
        )


_GUARD = pytest.StashKey[_SimGuard]()
_BUILT = pytest.StashKey[bool]()


def pytest_addoption(parser: pytest.Parser) -> None:
    parser.addoption(
        "--sim-audit",
        action="store_true",
        help="also list the tests marked mujoco that compiled, stepped and imported no MuJoCo model",
    )


def pytest_configure(config: pytest.Config) -> None:
    config.stash[_GUARD] = _SimGuard(audit=bool(config.getoption("sim_audit")))


def pytest_unconfigure(config: pytest.Config) -> None:
    guard = config.stash.get(_GUARD, None)
    if guard is not None:
        guard.log.unlink(missing_ok=True)


@pytest.hookimpl(wrapper=True, tryfirst=True)
def pytest_runtest_setup(item: pytest.Item) -> Generator[None, None, None]:
    item.config.stash[_GUARD].start(item)
    return (yield)


@pytest.hookimpl(wrapper=True, tryfirst=True)
def pytest_runtest_call(item: pytest.Item) -> Generator[None, None, None]:
    result = yield
    guard = item.config.stash[_GUARD]
    guard.judge(item, guard.take())  # what setup and the test body used
    return result


@pytest.hookimpl(wrapper=True, tryfirst=True)
def pytest_runtest_teardown(item: pytest.Item, nextitem: pytest.Item | None) -> Generator[None, None, None]:
    guard = item.config.stash[_GUARD]
    try:
        result = yield
        events = guard.take()  # what teardown used, or all of it if setup or the body failed
    finally:
        guard.stop()
    if guard.audit and item.get_closest_marker("mujoco") is not None:
        built = bool(events) or item.stash.get(_BUILT, False)
        item.user_properties.append(("sim_built", built))
    guard.judge(item, events)
    return result


def pytest_terminal_summary(terminalreporter: pytest.TerminalReporter, config: pytest.Config) -> None:
    if not config.getoption("sim_audit"):
        return
    idle = sorted(
        {
            report.nodeid
            for reports in terminalreporter.stats.values()
            for report in reports
            if getattr(report, "when", None) == "teardown"
            and any(tuple(p) == ("sim_built", False) for p in report.user_properties)
        }
    )
    terminalreporter.section("sim audit: marked mujoco, used no MuJoCo simulation")
    for nodeid in idle:
        terminalreporter.line(nodeid)
    terminalreporter.line(f"{len(idle)} test(s)")


@pytest.fixture(autouse=True)
def _in_repo_root(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(ROOT)


@pytest.fixture
def tiny_reach_spec(tmp_path: Path) -> Path:
    """The shipped reach spec with a training recipe small enough for a test."""
    data = yaml.safe_load((ROOT / "skills" / "reach.yaml").read_text())
    data["train"].update(
        timesteps=400,
        demos=2,
        eval_every=200,
        eval_episodes=2,
        checkpoint_every=100,
        final_eval_episodes=3,
    )
    data["train"]["sac"].update(batch_size=32, net_arch=[32, 32])
    path = tmp_path / "reach_tiny.yaml"
    path.write_text(yaml.safe_dump(data))
    return path


def make_state(
    eef: tuple[float, float, float] = (0.0, 0.0, 1.0),
    objects: Mapping[str, Sequence[float] | Pose] | None = None,
    gripper: tuple[float, float] = (0.04, -0.04),
    contacts: frozenset[frozenset[str]] = frozenset(),
    *,
    eef_vel: Sequence[float] = (0.0, 0.0, 0.0),
    object_vel: Mapping[str, Sequence[float]] | None = None,
    joints: Mapping[str, float] | None = None,
    finger_contacts: Mapping[str, tuple[bool, bool]] | None = None,
    extents: Mapping[str, Sequence[float]] | None = None,
    particles: Mapping[str, ArrayLike] | None = None,
    sites: Mapping[str, Sequence[float]] | None = None,
    connections: Iterable[frozenset[str]] = (),
) -> WorldState:
    """A hand-made WorldState for logic tests (no simulator).

    Args:
        eef: Grip site position (m); the hand is unrotated.
        objects: Per object, its position (upright: identity quaternion) or its full ``Pose``.
        gripper: Finger joint positions (m); the default is open (8 cm).
        contacts: Pairs of body names in contact.
        eef_vel: Grip site velocity (m/s).
        object_vel: Velocities of the objects that move (m/s); every other object is at rest.
        joints: Named joint values.
        finger_contacts: Per object, whether the left and the right finger touch it.
        extents: Half sizes of objects along their own axes (m).
        particles: Positions ``(n, 3)`` of each particle group.
        sites: World positions of named object points (``"top/socket0"``).
        connections: Pairs of parts welded together.
    """
    quat = np.array([1.0, 0.0, 0.0, 0.0])
    objs = {
        k: v if isinstance(v, Pose) else Pose(pos=np.array(v, dtype=float), quat=quat)
        for k, v in (objects or {}).items()
    }
    return WorldState(
        step=0,
        eef=Pose(pos=np.array(eef, dtype=float), quat=quat),
        eef_vel=np.array(eef_vel, dtype=float),
        gripper_qpos=np.array(gripper),
        objects=objs,
        object_vel={
            **{k: np.zeros(3) for k in objs},
            **{k: np.array(v, dtype=float) for k, v in (object_vel or {}).items()},
        },
        joints=dict(joints or {}),
        contacts=contacts,
        finger_contacts=dict(finger_contacts or {}),
        table_top=np.array([0.0, 0.0, 0.8]),
        extents={k: np.array(v, dtype=float) for k, v in (extents or {}).items()},
        particles={k: np.array(v, dtype=float) for k, v in (particles or {}).items()},
        sites={k: np.array(v, dtype=float) for k, v in (sites or {}).items()},
        connections=frozenset(connections),
    )


def line_of(path: Path, needle: str) -> int:
    """The number of the first line of ``path`` that holds ``needle`` (for located errors)."""
    return next(i for i, ln in enumerate(path.read_text().splitlines(), 1) if needle in ln)
