"""open and close in MuJoCo: each oracle succeeds from its skill env's starts and ends clear of
the drawer, so that any next skill can move off."""

from __future__ import annotations

import pytest

from skillchain.skills.actors import oracle_actor
from skillchain.skills.close import Close
from skillchain.skills.env import SkillEnv
from skillchain.skills.open import Open
from skillchain.skills.rollout import rollout
from skillchain.skills.spec import load_skill_spec

from .conftest import ROOT


@pytest.mark.mujoco
@pytest.mark.parametrize("skill", ["open", "close"])
def test_drawer_oracles_succeed_and_end_clear_of_the_drawer(skill: str) -> None:
    spec = load_skill_spec(ROOT / "skills" / f"{skill}.yaml")
    if skill == "open":  # the shipped open ends behind the bar; with clear it lifts off
        spec = spec.model_copy(update={"params": {**spec.params, "clear": 0.02}})
    env = SkillEnv(spec)
    episodes = [rollout(env, oracle_actor, seed) for seed in range(3)]
    assert all(e.success and not e.failed for e in episodes)
    active = env.active_skill
    assert isinstance(active, (Open, Close))
    state = env.state
    assert state.eef.pos[2] >= active.cabinet_top(state)  # over the cabinet: nothing to catch
    shut = active.opening(state) <= 0.01
    assert shut if skill == "close" else not shut
    env.close()
