"""ALP-GMM in train-skill: the env draws each episode's parameters from the teacher and reports
every ended episode to it; the teacher's state is checkpointed and restored by --resume."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from skillchain import checkpoints
from skillchain.curricula.skill_teacher import ParamCurriculum, TeacherCurriculum
from skillchain.curricula.spec import load_curriculum_spec
from skillchain.errors import SpecError
from skillchain.skills.env import SkillEnv
from skillchain.skills.spec import load_skill_spec
from skillchain.training.skill import train_skill


def _alp_spec(tmp_path: Path) -> Path:
    path = tmp_path / "alp.yaml"
    path.write_text(
        "type: alp_gmm\nskill: reach\nparams:\n  - {name: skill.tolerance, low: 0.005, high: 0.05}\n"
        "fit_rate: 4\nk_min: 2\nk_max: 3\n"
    )
    return path


@pytest.mark.mujoco
def test_wrapper_draws_and_reports_every_episode(tiny_reach_spec: Path, tmp_path: Path) -> None:
    spec = load_skill_spec(tiny_reach_spec)
    cur = load_curriculum_spec(_alp_spec(tmp_path))
    teacher = TeacherCurriculum(cur, "reach", spec.params, np.random.default_rng(0))  # type: ignore[arg-type]
    skill_env = SkillEnv(spec)
    env = ParamCurriculum(skill_env, teacher)
    tolerances = []
    for seed in range(3):
        env.reset(seed=seed)
        assert skill_env.skill is not None
        tolerances.append(skill_env.skill.p.tolerance)  # type: ignore[attr-defined]
        for _ in range(200):
            _, _, term, trunc, info = env.step(skill_env.oracle_action())
            if term or trunc:
                break
        assert info["task"]["skill.tolerance"] == pytest.approx(tolerances[-1])
    assert teacher.episodes == 3 and teacher.teacher.n_updates == 3
    assert len(set(tolerances)) == 3 and all(0.005 <= t <= 0.05 for t in tolerances)
    env.close()


@pytest.mark.mujoco
def test_train_skill_checkpoints_and_resumes_the_teacher(tiny_reach_spec: Path, tmp_path: Path) -> None:
    spec = load_skill_spec(tiny_reach_spec)
    run = tmp_path / "run"
    train_skill(spec, tiny_reach_spec, run, timesteps=300, curriculum=_alp_spec(tmp_path), progress=False)
    state = checkpoints.candidates(run / "checkpoints")[0].state["curriculum"]
    assert state["episodes"] > 4 and (run / "curriculum.yaml").exists()
    rows = [json.loads(ln) for ln in (run / "curriculum.jsonl").read_text().splitlines()]
    assert rows and rows[-1]["components"] >= 2  # the mixture was fitted after the bootstrap
    more = train_skill(spec, tiny_reach_spec, run, timesteps=400, resume=True, progress=False)
    after = checkpoints.candidates(run / "checkpoints")[0].state["curriculum"]
    assert more.resumed_from == 300 and after["episodes"] > state["episodes"]
    assert after["teacher"]["tasks"][: len(state["teacher"]["tasks"])] == state["teacher"]["tasks"]


@pytest.mark.mujoco
def test_wrong_curriculum_kind_is_a_spec_error(tiny_reach_spec: Path, tmp_path: Path) -> None:
    spec = load_skill_spec(tiny_reach_spec)
    root = Path(__file__).resolve().parents[1]
    with pytest.raises(SpecError, match="ALP-GMM"):
        train_skill(
            spec, tiny_reach_spec, tmp_path / "r", curriculum=root / "curricula" / "backward_stool.yaml"
        )
    assert not (tmp_path / "r").exists()  # refused before the run folder is made


def test_logged_task_mean_is_in_raw_units(tmp_path: Path) -> None:
    cur = load_curriculum_spec(_alp_spec(tmp_path))
    teacher = TeacherCurriculum(cur, "reach", {}, np.random.default_rng(0))  # type: ignore[arg-type]
    for tol in (0.01, 0.03):
        teacher.record(np.array([tol]), success=True, episode_return=0.0)
    assert teacher.stats()["task_mean/skill.tolerance"] == pytest.approx(0.02)
