"""Every registered skill: spec parses, env passes check_env, oracle solves it, policy loads.

Parametrised over the registry, so a new skill is covered as soon as it is registered.
"""

from __future__ import annotations

import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

from skillchain.skills import SKILLS
from skillchain.skills.env import SkillEnv
from skillchain.skills.library import LIBRARY, load_policy
from skillchain.skills.spec import load_skill_spec

from .conftest import ROOT

NAMES = SKILLS.names()


@pytest.fixture(scope="module", params=NAMES)
def env(request: pytest.FixtureRequest) -> SkillEnv:
    e = SkillEnv(load_skill_spec(ROOT / "skills" / f"{request.param}.yaml"))
    yield e
    e.close()


def test_every_skill_has_a_spec() -> None:
    missing = [n for n in NAMES if not (ROOT / "skills" / f"{n}.yaml").exists()]
    assert not missing


@pytest.mark.mujoco
def test_check_env(env: SkillEnv) -> None:
    check_env(env, skip_render_check=True)
    assert env.observation_space.shape == (env.skill_cls.obs_dim,)


# Wins required of 10 fixed seeds. pour's oracle is weaker (about 95% on held-out episodes,
# benchmarks/results/oracles.md): a few beads can pass through the bowl's 1 cm floor on impact
# and the wrist can knock the bowl; it gets 8 of these 10.
ORACLE_MIN_WINS = {"pour": 8}


@pytest.mark.mujoco
def test_oracle_solves_nine_of_ten_seeds(env: SkillEnv) -> None:
    # The oracles' held-out rates are measured by benchmarks/oracles.py; here a handful of
    # fixed seeds, allowing one miss (e.g. a heavy cup slipping in the fingers).
    wins = 0
    for seed in range(10):
        env.reset(seed=500 + seed)
        for _ in range(env.skill_spec.max_steps):
            _, _, terminated, truncated, info = env.step(env.oracle_action())
            # The reward's outcome terms must agree with the predicates (SkillEnv relies on it).
            assert info["is_success"] == env.skill.succeeded(env.state)  # type: ignore[union-attr]
            assert terminated == (env.skill.succeeded(env.state) or env.skill.failed(env.state))  # type: ignore[union-attr]
            if terminated or truncated:
                break
        wins += bool(info["is_success"])
    assert wins >= ORACLE_MIN_WINS.get(env.skill_spec.skill, 9)


@pytest.mark.mujoco
def test_shipped_policy_loads_and_acts(env: SkillEnv) -> None:
    folder = LIBRARY / env.skill_spec.skill
    if env.skill_cls.scripted:  # nothing learned, nothing shipped: the oracle is the policy
        from skillchain.skills.actors import oracle_actor
        from skillchain.skills.library import library_actor

        assert library_actor(env.skill_spec.skill) is oracle_actor and not folder.exists()
        return
    if not (folder / "policy.zip").exists():
        pytest.skip(f"{env.skill_spec.skill} is not shipped yet")
    model, card = load_policy(folder, env.skill_spec, env)
    obs, _ = env.reset(seed=1)
    action, _ = model.predict(obs, deterministic=True)
    assert env.action_space.contains(np.asarray(action, dtype=np.float32))
    assert card.held_out.episodes >= 200
