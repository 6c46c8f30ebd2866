"""The algorithm table of ``train-task`` and its run config: defaults, overrides, old configs,
and the model each entry builds (no simulator: a toy env stands in for the task's)."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import gymnasium as gym
import pytest
from pydantic import ValidationError

from skillchain.errors import CheckpointError
from skillchain.tasks.algorithms import ALGORITHMS, FlatSACParams, PPOParams, TaskRunConfig

ROOT = Path(__file__).resolve().parents[1]


def _config(**kw: object) -> TaskRunConfig:
    base = {"task": "tasks/stool.yaml", "algo": "maskable-ppo", "actors": "oracle", "seed": 0}
    return TaskRunConfig.model_validate(
        {"timesteps": 64, "hours": None, "target_success": None, **base, **kw}
    )


def test_each_algorithm_says_where_it_acts() -> None:
    assert set(ALGORITHMS) == {"maskable-ppo", "ppo", "flat-sac"}
    assert ALGORITHMS["maskable-ppo"].masked and ALGORITHMS["maskable-ppo"].high_level
    assert not ALGORITHMS["ppo"].masked and ALGORITHMS["ppo"].high_level
    flat = ALGORITHMS["flat-sac"]
    assert not flat.high_level and flat.off_policy and flat.params is FlatSACParams


def test_overrides_apply_over_the_defaults_and_bad_ones_are_refused() -> None:
    assert _config().hyperparameters() == PPOParams()
    tuned = _config(hparams={"n_steps": 128, "ent_coef": 0.0}).hyperparameters()
    assert isinstance(tuned, PPOParams) and tuned.n_steps == 128 and tuned.batch_size == 32
    with pytest.raises(ValidationError, match="n_stepz"):
        _config(hparams={"n_stepz": 128}).hyperparameters()
    with pytest.raises(ValidationError):
        _config(hparams={"learning_rate": float("nan")}).hyperparameters()


def test_a_config_round_trips_and_one_written_before_hparams_loads(tmp_path: Path) -> None:
    config = _config(hparams={"n_epochs": 3})
    config.write(tmp_path)
    assert TaskRunConfig.read(tmp_path) == config
    old = {k: v for k, v in json.loads((tmp_path / "config.json").read_text()).items() if k != "hparams"}
    (tmp_path / "config.json").write_text(json.dumps(old))
    assert TaskRunConfig.read(tmp_path).hparams == {}
    (tmp_path / "config.json").write_text("{not json")
    with pytest.raises(CheckpointError, match="unreadable run config"):
        TaskRunConfig.read(tmp_path)


def test_make_builds_the_model_with_the_hyperparameters() -> None:
    env = gym.make("CartPole-v1")
    model = ALGORITHMS["ppo"].make(env, PPOParams(n_steps=32, batch_size=16), seed=3, tensorboard=None)
    assert (model.n_steps, model.batch_size, model.n_epochs, model.seed) == (32, 16, 10, 3)
    assert model.policy.net_arch == [64, 64]
    env.close()


def test_cli_hparams_errors_name_the_file_and_line(tmp_path: Path) -> None:
    bad = tmp_path / "ppo.yaml"
    bad.write_text("n_steps: 128\nbatch_sise: 16\n")
    res = subprocess.run(
        [
            sys.executable,
            "-m",
            "skillchain",
            "train-task",
            "tasks/stool.yaml",
            "--timesteps",
            "64",
            "--hparams",
            str(bad),
        ],
        cwd=ROOT,
        capture_output=True,
        text=True,
    )
    assert res.returncode == 2
    assert f"{bad}:2:1: batch_sise: unknown key (did you mean 'batch_size'?)" in res.stderr
