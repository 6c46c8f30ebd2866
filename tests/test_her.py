"""HER is available for goal skills: a tiny SAC+HER run trains, with demos in the HER buffer."""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml

from skillchain.skills.spec import load_skill_spec
from skillchain.training.skill import train_skill

pytestmark = pytest.mark.mujoco


def test_tiny_her_run_writes_card(tiny_reach_spec: Path, tmp_path: Path) -> None:
    data = yaml.safe_load(tiny_reach_spec.read_text())
    data["train"].update(her={"n_sampled_goal": 2}, timesteps=200, checkpoint_every=200)
    data["train"]["sac"]["learning_starts"] = 100  # HER samples finished episodes only
    path = tmp_path / "reach_her.yaml"
    path.write_text(yaml.safe_dump(data))
    spec = load_skill_spec(path)
    res = train_skill(spec, path, tmp_path / "run", progress=False)
    assert res.card.algorithm == "SAC+HER" and res.env_steps == 200
    assert "Dict" in res.card.observation_space
    assert res.card.demo_transitions > 0
    assert (tmp_path / "run" / "checkpoints" / "step_0000000200" / "replay_buffer.pkl").exists()
