"""Shared fixtures: paths, a tiny reach spec for fast training runs, a fake WorldState."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pytest
import yaml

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
    objects: dict[str, tuple[float, float, float]] | None = None,
    gripper: tuple[float, float] = (0.04, -0.04),
    contacts: frozenset[frozenset[str]] = frozenset(),
) -> WorldState:
    """A hand-made WorldState for logic tests (no simulator)."""
    quat = np.array([1.0, 0.0, 0.0, 0.0])
    objs = {k: Pose(pos=np.array(v, dtype=float), quat=quat) for k, v in (objects or {}).items()}
    return WorldState(
        step=0,
        eef=Pose(pos=np.array(eef, dtype=float), quat=quat),
        eef_vel=np.zeros(3),
        gripper_qpos=np.array(gripper),
        objects=objs,
        object_vel={k: np.zeros(3) for k in objs},
        joints={},
        contacts=contacts,
        table_top=np.array([0.0, 0.0, 0.8]),
    )
