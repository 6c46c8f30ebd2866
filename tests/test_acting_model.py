"""A saved model read back to act with gives the algorithm's own actions, builds no optimizer,
and refuses a damaged file (no MuJoCo: SB3's and sb3-contrib's toy envs)."""

from __future__ import annotations

import zipfile
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import torch
from sb3_contrib import MaskablePPO
from sb3_contrib.common.envs import InvalidActionEnvDiscrete
from stable_baselines3 import PPO, SAC
from stable_baselines3.common.envs import BitFlippingEnv, IdentityEnvBox

from skillchain.acting_model import load_acting_model
from skillchain.errors import CheckpointError


def _observations(space: Any, n: int) -> list[Any]:
    space.seed(0)
    return [space.sample() for _ in range(n)]


@pytest.mark.parametrize(
    ("algo", "policy", "env"),
    [
        (SAC, "MlpPolicy", lambda: IdentityEnvBox(low=-1.0, high=1.0)),
        (SAC, "MultiInputPolicy", lambda: BitFlippingEnv(n_bits=4, continuous=True)),
        (PPO, "MlpPolicy", lambda: IdentityEnvBox(low=-2.0, high=2.0)),
    ],
    ids=["sac", "sac-dict-obs", "ppo"],
)
def test_same_actions_as_the_algorithm(tmp_path: Path, algo: Any, policy: str, env: Any) -> None:
    model = algo(policy, env(), seed=3, device="cpu")
    model.save(tmp_path / "m.zip")
    acting = load_acting_model(tmp_path / "m.zip")
    full = algo.load(tmp_path / "m.zip", device="cpu")
    assert acting.observation_space == full.observation_space
    assert acting.action_space == full.action_space
    for obs in _observations(acting.observation_space, 50):
        mine, _ = acting.predict(obs, deterministic=True)
        theirs, _ = full.predict(obs, deterministic=True)
        np.testing.assert_array_equal(mine, theirs)
    saved = full.policy.state_dict()
    assert acting.policy.state_dict().keys() == saved.keys()
    assert all(np.array_equal(v, saved[k]) for k, v in acting.policy.state_dict().items())
    built = [v for m in acting.policy.modules() for v in vars(m).values()]
    assert not any(isinstance(v, torch.optim.Optimizer) for v in built)
    assert any(isinstance(v, torch.optim.Optimizer) for m in full.policy.modules() for v in vars(m).values())


def test_maskable_policy_obeys_the_mask(tmp_path: Path) -> None:
    env = InvalidActionEnvDiscrete(dim=6, n_invalid_actions=3)
    model = MaskablePPO("MlpPolicy", env, seed=1, device="cpu")
    model.save(tmp_path / "m.zip")
    acting = load_acting_model(tmp_path / "m.zip")
    full = MaskablePPO.load(tmp_path / "m.zip", device="cpu")
    rng = np.random.default_rng(0)
    for obs in _observations(acting.observation_space, 50):
        mask = rng.random(6) < 0.5
        mask[rng.integers(6)] = True
        mine, _ = acting.predict(obs, action_masks=mask, deterministic=True)
        theirs, _ = full.predict(obs, action_masks=mask, deterministic=True)
        assert mine == theirs
        assert mask[int(mine)]


def test_a_damaged_or_foreign_file_is_a_checkpoint_error(tmp_path: Path) -> None:
    bad = tmp_path / "bad.zip"
    bad.write_bytes(b"not a zip")
    with pytest.raises(CheckpointError, match=r"bad\.zip: cannot be loaded"):
        load_acting_model(bad)
    with pytest.raises(CheckpointError, match="cannot be loaded"):
        load_acting_model(tmp_path / "missing.zip")
    model = SAC("MlpPolicy", IdentityEnvBox(low=-1.0, high=1.0), seed=0, device="cpu")
    model.save(tmp_path / "m.zip")
    other = PPO("MlpPolicy", IdentityEnvBox(low=-1.0, high=1.0), seed=0, device="cpu")
    other.save(tmp_path / "o.zip")
    # A SAC file whose weights are a PPO policy's: the shapes and keys do not fit.
    with (
        zipfile.ZipFile(tmp_path / "m.zip") as src,
        zipfile.ZipFile(tmp_path / "o.zip") as ppo,
        zipfile.ZipFile(tmp_path / "mixed.zip", "w") as out,
    ):
        for name in src.namelist():
            out.writestr(name, ppo.read("policy.pth") if name == "policy.pth" else src.read(name))
    with pytest.raises(CheckpointError, match="weights do not fit"):
        load_acting_model(tmp_path / "mixed.zip")
