"""Start-state banks: collected from the predecessors, saved, loaded, and used as starts."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import yaml

from skillchain.errors import CheckpointError
from skillchain.skills.bank import StartBank, collect
from skillchain.skills.env import SkillEnv
from skillchain.skills.spec import SkillSpec, load_skill_spec

from .conftest import ROOT

pytestmark = pytest.mark.mujoco


def _chain_started(spec: SkillSpec) -> SkillSpec:
    """``spec`` starting from its chain only (the shipped grasp also starts from a bank)."""
    return spec.model_copy(update={"start": spec.start.model_copy(update={"type": "chain", "bank": None})})


def test_bank_roundtrip_and_bank_start(tmp_path: Path) -> None:
    spec = _chain_started(load_skill_spec(ROOT / "skills" / "grasp.yaml"))
    snaps, failed = collect(spec, "oracle", 3, seed=0, progress=False)
    env = SkillEnv(spec)
    assert len(snaps) == 3 and failed >= 0
    path = tmp_path / "grasp.npz"
    StartBank(tuple(snaps), spec.scene_hash(), "test").save(path)
    bank = StartBank.load(path, spec.scene_hash())
    assert len(bank.snapshots) == 3
    np.testing.assert_array_equal(bank.snapshots[1].physics, snaps[1].physics)

    # A bank start is a restore of one of the bank's states: the grip is above the cube.
    data = yaml.safe_load((ROOT / "skills" / "grasp.yaml").read_text())
    data["start"].update(type="bank", bank=str(path))
    bank_spec_path = tmp_path / "grasp_bank.yaml"
    bank_spec_path.write_text(yaml.safe_dump(data))
    benv = SkillEnv(load_skill_spec(bank_spec_path))
    eefs = [env.scene.restore(s).eef.pos.copy() for s in snaps]
    for seed in range(4):
        _, info = benv.reset(seed=seed)
        assert info["start"] == "bank"  # bank_fraction defaults to 1
        assert any(np.allclose(benv.scene.state.eef.pos, e, atol=1e-9) for e in eefs)
    assert env.reset(seed=0)[1]["start"] == "chain"
    env.close()
    benv.close()


def test_bank_from_another_scene_is_refused(tmp_path: Path) -> None:
    spec = load_skill_spec(ROOT / "skills" / "grasp.yaml")
    path = tmp_path / "b.npz"
    snaps, _ = collect(spec, "oracle", 1, seed=0, progress=False)
    StartBank(tuple(snaps), "0000", "test").save(path)
    with pytest.raises(CheckpointError, match="another scene"):
        StartBank.load(path, spec.scene_hash())
    with pytest.raises(CheckpointError, match="skillchain bank"):
        StartBank.load(tmp_path / "missing.npz")
