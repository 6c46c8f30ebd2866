"""A shipped card records no weaker measurement than it holds, is written atomically and keeps
the card it replaces as card.prev.json (no simulator)."""

from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from skillchain.errors import CheckpointError
from skillchain.metrics import SkillEvalResult, wilson_interval
from skillchain.skills.library import CARD_FILE, PREVIOUS_CARD_FILE, read_card, record_eval, ship

ROOT = Path(__file__).resolve().parents[1]


def _library(tmp_path: Path) -> Path:
    lib = tmp_path / "library"
    shutil.copytree(
        ROOT / "skills" / "library" / "reach", lib / "reach", ignore=shutil.ignore_patterns("*.zip", "*.mp4")
    )
    return lib


def _result(episodes: int, successes: int) -> SkillEvalResult:
    rate = successes / episodes
    return SkillEvalResult(
        "reach", "library", episodes, successes, rate, wilson_interval(successes, episodes), 20.0, -5.0, 0
    )


def test_too_few_episodes_are_refused_and_the_card_is_untouched(tmp_path: Path) -> None:
    lib = _library(tmp_path)
    before = (lib / "reach" / CARD_FILE).read_bytes()
    held = read_card(lib / "reach").held_out.episodes
    with pytest.raises(CheckpointError, match=f"1 episodes, but .* records {held}"):
        record_eval("reach", _result(1, 0), "held_out", lib)
    assert (lib / "reach" / CARD_FILE).read_bytes() == before
    assert not (lib / "reach" / PREVIOUS_CARD_FILE).exists()


def test_a_recorded_result_keeps_the_previous_card(tmp_path: Path) -> None:
    lib = _library(tmp_path)
    before = (lib / "reach" / CARD_FILE).read_bytes()
    held = read_card(lib / "reach").held_out.episodes
    record_eval("reach", _result(held, held - 1), "held_out", lib)
    assert (lib / "reach" / PREVIOUS_CARD_FILE).read_bytes() == before
    assert read_card(lib / "reach").held_out.successes == held - 1
    assert sorted(p.name for p in (lib / "reach").iterdir()) == [
        CARD_FILE,
        PREVIOUS_CARD_FILE,
    ]  # no temp files


def test_ship_keeps_the_card_it_replaces(tmp_path: Path) -> None:
    lib = _library(tmp_path)
    run = tmp_path / "run"
    run.mkdir()
    (run / "policy.zip").write_bytes(b"new policy")
    shutil.copy(lib / "reach" / CARD_FILE, run / CARD_FILE)
    ship(run, "reach", lib)
    assert (lib / "reach" / "policy.zip").read_bytes() == b"new policy"
    assert (lib / "reach" / PREVIOUS_CARD_FILE).exists()


def test_the_cli_refuses_before_it_evaluates(tmp_path: Path) -> None:
    card = ROOT / "skills" / "library" / "reach" / CARD_FILE
    before = card.read_bytes()
    cmd = [sys.executable, "-m", "skillchain", "eval-skill", "reach", "--episodes", "1", "--record-held-out"]
    res = subprocess.run(cmd, cwd=tmp_path, capture_output=True, text=True)
    assert res.returncode == 1 and "records 200" in res.stderr and "Traceback" not in res.stderr
    assert card.read_bytes() == before and not (card.parent / PREVIOUS_CARD_FILE).exists()


def test_off_spec_skips_the_spec_hash_but_not_the_skill_or_the_spaces() -> None:
    from gymnasium import spaces

    from skillchain.skills.library import Spaces, check_compatible
    from skillchain.skills.spec import load_skill_spec

    card = read_card(ROOT / "skills" / "library" / "carry")
    spec = load_skill_spec(ROOT / "benchmarks" / "specs" / "carry_long.yaml")
    env = Spaces(
        spaces.Box(-10.0, 10.0, (12,), dtype=np.float32), spaces.Box(-1.0, 1.0, (3,), dtype=np.float32)
    )
    where = Path("carry/policy.zip")
    with pytest.raises(CheckpointError, match="trained for a different carry spec"):
        check_compatible(card, spec, where, env)
    check_compatible(card, spec, where, env, off_spec=True)
    reach = read_card(ROOT / "skills" / "library" / "reach")
    with pytest.raises(CheckpointError, match="a reach policy, not a carry one"):
        check_compatible(reach, spec, where, env, off_spec=True)
    narrow = Spaces(spaces.Box(-10.0, 10.0, (11,), dtype=np.float32), env.action_space)
    with pytest.raises(CheckpointError, match="observation space"):
        check_compatible(card, spec, where, narrow, off_spec=True)
