"""Shared fixtures: paths, a tiny reach spec for fast training runs, a fake WorldState."""

from __future__ import annotations

import os
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path

import numpy as np
import pytest
import yaml
from numpy.typing import ArrayLike

from skillchain.sim.world_state import Pose, WorldState

ROOT = Path(__file__).resolve().parents[1]
os.environ.setdefault("MUJOCO_GL", "egl")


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
