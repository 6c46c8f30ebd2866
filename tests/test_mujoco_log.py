"""MuJoCo's warnings go to the run folder (or a temporary log), never to MUJOCO_LOG.TXT in the
current folder."""

from __future__ import annotations

import json
from collections.abc import Iterator
from pathlib import Path
from typing import ClassVar

import mujoco
import numpy as np
import pytest

from skillchain.sim.mujoco_log import default_log, ensure_routed, route_warnings
from skillchain.skills.env import SkillEnv
from skillchain.skills.spec import resolve_skill_spec
from skillchain.training.run import MUJOCO_LOG, Run

pytestmark = pytest.mark.mujoco


@pytest.fixture(autouse=True)
def _restore_handler() -> Iterator[None]:
    before = mujoco.get_mju_user_warning()
    yield
    mujoco.set_mju_user_warning(before)


def _unstable_step() -> None:
    model = mujoco.MjModel.from_xml_string(
        '<mujoco><worldbody><body><freejoint/><geom size=".1"/></body></worldbody></mujoco>'
    )
    data = mujoco.MjData(model)
    data.qvel[:] = np.nan
    mujoco.mj_step(model, data)


def test_warnings_go_to_the_log_not_the_current_folder(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.chdir(tmp_path)
    route_warnings(tmp_path / "sim.log")
    _unstable_step()
    assert "The simulation is unstable" in (tmp_path / "sim.log").read_text()
    assert not (tmp_path / "MUJOCO_LOG.TXT").exists()


def test_a_run_collects_them_in_its_folder(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    class Config:
        file_name: ClassVar[str] = "config.json"

        def dump(self) -> str:
            return json.dumps({})

    monkeypatch.chdir(tmp_path)
    run = Run.create(tmp_path / "run", Config(), command="c", hint="h")
    _unstable_step()
    run.close()
    assert "unstable" in (tmp_path / "run" / MUJOCO_LOG).read_text()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run"]


def test_without_a_run_they_go_to_a_temporary_log() -> None:
    mujoco.set_mju_user_warning(None)
    ensure_routed()
    _unstable_step()
    assert default_log().exists() and "unstable" in default_log().read_text()
    default_log().unlink()


def test_a_diverged_step_ends_the_episode_as_truncated(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:

    monkeypatch.chdir(tmp_path)
    route_warnings(tmp_path / "sim.log")
    env = SkillEnv(resolve_skill_spec("reach")[0])
    env.reset(seed=0)
    _, _, terminated, truncated, info = env.step(env.oracle_action())
    assert not info.get("sim_unstable") and not truncated
    env.scene.env.sim.data.qvel[:] = 1e12  # the arm thrown: MuJoCo resets the simulation
    _, _, terminated, truncated, info = env.step(env.oracle_action())
    assert info["sim_unstable"] and truncated and not terminated and not info["is_success"]
    assert env.state.sim_unstable and "unstable" in (tmp_path / "sim.log").read_text()
    env.reset(seed=1)
    assert not env.state.sim_unstable  # a reset starts sound
    env.close()
    assert not (tmp_path / "MUJOCO_LOG.TXT").exists()
