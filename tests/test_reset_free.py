"""Reset-free forward/reset training: the LNT abort rule, the reset goal, and a short run of
both modes that counts hard resets (MuJoCo, the open skill's cabinet scene)."""

from __future__ import annotations

from pathlib import Path

import pytest

from skillchain.curricula.reset_free import ResetFreeTrainer, lnt_abort
from skillchain.curricula.spec import ResetFreeSpec
from skillchain.skills.spec import load_skill_spec

ROOT = Path(__file__).resolve().parents[1]


def test_lnt_aborts_below_q_min() -> None:
    spec = ResetFreeSpec.model_validate(
        {"type": "reset_free", "forward_skill": "open", "reset_skill": "close", "reset_horizon": 100}
    )
    assert spec.q_min == pytest.approx(-70.0)  # -(1 - 0.3) * T, as Leave No Trace sets it
    assert lnt_abort(-70.5, spec.q_min) and not lnt_abort(-69.5, spec.q_min)


@pytest.mark.mujoco
@pytest.mark.parametrize("mode", ["reset_free", "episodic"])
def test_short_run_counts_steps_and_hard_resets(mode: str) -> None:
    skill = load_skill_spec(ROOT / "skills" / "open.yaml")
    spec = ResetFreeSpec.model_validate(
        {
            "type": "reset_free",
            "forward_skill": "open",
            "reset_skill": "close",
            "reset_horizon": 20,
            "switch_every": 30,
        }
    )
    trainer = ResetFreeTrainer(skill, spec, mode, seed=0, learning_starts=50)  # type: ignore[arg-type]
    trainer.goal.tolerance = 1e-6  # unreachable: every reset attempt fails and is counted
    c = trainer.run(total_steps=120, eval_every=1000, eval_episodes=1)
    assert c.env_steps == 120 and len(c.curve) == 2  # evaluated at the start and the end
    assert c.forward_episodes >= 2
    if mode == "episodic":
        assert c.reset_attempts == 0 and c.hard_resets == c.forward_episodes - 1
    else:
        assert c.reset_attempts >= 1 and c.hard_resets == c.reset_attempts - c.reset_successes
        assert c.reset_successes == 0
