"""Reset-free forward/reset training: the LNT abort rule, the reset goal, and a short run of
both modes that counts hard resets (MuJoCo, the open skill's cabinet scene)."""

from __future__ import annotations

import json
from pathlib import Path
from types import SimpleNamespace
from typing import Any

import numpy as np
import pytest

from skillchain import checkpoints
from skillchain.curricula.spec import ResetFreeSpec
from skillchain.errors import CheckpointError
from skillchain.sim.scene import Scene
from skillchain.skills.base import SKILLS
from skillchain.skills.reset import ResetGoal, close_drawer
from skillchain.skills.spec import load_skill_spec
from skillchain.training.demo_sac import DemoSAC
from skillchain.training.reset_free import ResetFreeTrainer, lnt_abort, train_reset_free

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


def _tiny_spec() -> ResetFreeSpec:
    return ResetFreeSpec.model_validate(
        {
            "type": "reset_free",
            "forward_skill": "open",
            "reset_skill": "close",
            "reset_horizon": 15,
            "switch_every": 20,
        }
    )


@pytest.mark.mujoco
def test_run_checkpoints_and_resumes_where_it_stopped(tmp_path: Path) -> None:
    skill = load_skill_spec(ROOT / "skills" / "open.yaml")
    run = tmp_path / "rf"
    quick = {"eval_every": 1000, "eval_episodes": 1, "progress": False}
    first = train_reset_free(skill, _tiny_spec(), run, steps=70, demos=1, checkpoint_every=30, **quick)
    assert first.env_steps == 70
    saved = checkpoints.candidates(run / "checkpoints")
    assert saved[0].step == 70 and saved[0].state["counters"]["env_steps"] == 70
    with pytest.raises(CheckpointError, match="--resume"):
        train_reset_free(skill, _tiny_spec(), run, steps=70, progress=False)
    # The newest checkpoint is damaged: the resume falls back to the one before it.
    (saved[0].path / "forward.zip").write_bytes(b"not a zip")
    older = saved[1]
    assert 30 <= older.step < 70
    resumed = train_reset_free(skill, None, run, steps=110, resume=True, **quick)
    assert resumed.env_steps == 110
    assert resumed.forward_episodes > older.state["counters"]["forward_episodes"]
    steps = [json.loads(x)["step"] for x in (run / "eval.jsonl").read_text().splitlines()]
    assert steps == [0, 110]  # the first run's final row (step 70) came after the checkpoint used
    final = json.loads((run / "final.json").read_text())
    assert final["env_steps"] == 110 and final["mode"] == "reset_free"
    assert (run / "forward.zip").exists() and (run / "reset.zip").exists()
    newest = checkpoints.candidates(run / "checkpoints")[0].path
    assert (newest / "forward_demo_buffer.pkl").exists()  # DemoSAC's demonstrations travel too


def test_q_min_scales_with_the_reset_critics_discount() -> None:
    spec = _tiny_spec().model_copy(update={"reset_horizon": 100})
    assert spec.q_min_for(1.0) == pytest.approx(spec.q_min)
    assert spec.q_min_for(0.95) == pytest.approx(-0.7 * (1 - 0.95**100) / 0.05)  # -13.9
    assert spec.q_min_for(0.95) > -0.7 / (1 - 0.95)  # within the reach of a Q bounded by -1/(1 - gamma)


@pytest.mark.mujoco
def test_close_drawer_oracle_undoes_the_open_oracle() -> None:
    skill_spec = load_skill_spec(ROOT / "skills" / "open.yaml")
    cls, params = SKILLS.get("open"), skill_spec.parsed_params()
    scene, goal = Scene(skill_spec.scene), ResetGoal()
    rng = np.random.default_rng(3)
    for _ in range(3):
        state = scene.reset(rng)
        goal.add_initial(state)
        skill = cls.for_episode(skill_spec.bind, params, skill_spec.max_steps, state, rng)
        for _ in range(100):
            state = scene.step(skill.to_controller(skill.oracle(state)))
            if skill.succeeded(state):
                break
        assert skill.succeeded(state) and not goal.reached(state)
        for _ in range(100):
            if goal.reached(state):
                break
            state = scene.step(skill.to_controller(close_drawer(skill, state, goal)))
        assert goal.reached(state) and skill.opening(state) < 0.01  # shut, hand home


@pytest.mark.mujoco
def test_demonstrated_resets_warm_start_the_reset_policy(tmp_path: Path) -> None:
    skill = load_skill_spec(ROOT / "skills" / "open.yaml")
    skill = skill.model_copy(update={"train": skill.train.model_copy(update={"bc_steps": 5})})
    spec = _tiny_spec().model_copy(
        update={"reset_oracle": "close_drawer", "reset_demos": 2, "reset_horizon": 60, "switch_every": 30}
    )
    trainer = ResetFreeTrainer(skill, spec, "reset_free", seed=0, learning_starts=50)
    demo = trainer.rst_model.demo_buffer
    assert isinstance(trainer.rst_model, DemoSAC) and demo is not None
    assert demo.size() == trainer.rst_model.replay_buffer.size() > 0
    assert demo.rewards[: demo.size()].max() <= 0.0 and demo.dones[: demo.size()].sum() >= 1  # resets reached
    assert trainer.counters.env_steps == 0  # demonstrations are not counted in the budget
    again = ResetFreeTrainer(skill, spec, "reset_free", seed=0, learning_starts=50, reset_demos=0)
    assert again.rst_model.replay_buffer.size() == 0  # a resume takes its buffers from the checkpoint


@pytest.mark.mujoco
@pytest.mark.parametrize("share", [False, True])
def test_shared_data_gives_the_forward_policy_every_step(share: bool) -> None:
    skill = load_skill_spec(ROOT / "skills" / "open.yaml")
    spec = _tiny_spec().model_copy(update={"share_data": share})
    trainer = ResetFreeTrainer(skill, spec, "reset_free", seed=0, learning_starts=10_000)
    trainer.goal.tolerance = 1e-6  # resets never succeed, so both phases run in full
    c = trainer.run(total_steps=70, eval_every=1000, eval_episodes=1)
    fwd, rst = trainer.fwd_model.replay_buffer, trainer.rst_model.replay_buffer
    assert c.env_steps == 70 and c.reset_attempts >= 2
    assert rst.size() == c.env_steps - spec.switch_every * c.forward_episodes  # the reset steps
    if share:
        assert fwd.size() == 70  # the forward policy's steps and the reset policy's
        # The forward copy of a reset step holds the forward observation and reward.
        obs_dim = trainer.cls.obs_dim
        i = spec.switch_every  # the first reset step: the reset buffer's first row
        assert np.allclose(fwd.observations[i, 0], rst.observations[0, 0, :obs_dim])
        assert np.allclose(fwd.next_observations[i, 0], rst.next_observations[0, 0, :obs_dim])
        assert fwd.rewards[i, 0] != rst.rewards[0, 0]
    else:
        assert fwd.size() + rst.size() == 70 and rst.size() >= spec.reset_horizon


def _fake_state(drawer: float, hand: tuple[float, float, float]) -> Any:
    """The parts of a WorldState that the reset goal reads."""
    return SimpleNamespace(
        joints={"cabinet/drawer": drawer, "robot0_joint1": 0.3},
        eef=SimpleNamespace(pos=np.asarray(hand, dtype=np.float64)),
        objects={"cabinet": SimpleNamespace(pos=np.array([0.1, 0.0, 0.9]))},
    )


def test_reset_goal_checks_joints_and_positions_separately() -> None:
    goal = ResetGoal(tolerance=0.1, joint_tolerance=0.01, scale=3.0)
    goal.add_initial(_fake_state(0.0, (0.0, 0.0, 1.0)))
    goal.add_initial(_fake_state(0.0, (0.3, 0.0, 1.0)))
    assert goal.reached(_fake_state(0.005, (0.08, 0.0, 1.0)))  # shut, hand 8 cm from a start
    assert not goal.reached(_fake_state(0.02, (0.0, 0.0, 1.0)))  # hand home, drawer 2 cm out
    assert not goal.reached(_fake_state(0.0, (0.15, 0.0, 1.0)))  # 15 cm from both starts
    assert goal.reward(_fake_state(0.0, (0.0, 0.0, 1.0))) == 0.0
    far, near = _fake_state(0.05, (0.15, 0.0, 1.0)), _fake_state(0.0, (0.15, 0.0, 1.0))
    assert -1.0 < goal.reward(far) < goal.reward(near) < 0.0
    # In tolerance units a drawer 5 cm open weighs as much as the hand 50 cm from home.
    assert goal.distance(_fake_state(0.05, (0.0, 0.0, 1.0))) == pytest.approx(5.0)
    assert goal.distance(_fake_state(0.0, (0.0, 0.5, 1.0))) == pytest.approx(5.0)
    # The demonstrator heads for a start of the cabinet's own pose, the nearest by hand position.
    assert np.allclose(goal.nearest_eef(_fake_state(0.0, (0.2, 0.0, 1.0))), (0.3, 0.0, 1.0))


def test_forward_train_overrides_the_skills_train_settings() -> None:
    base = load_skill_spec(ROOT / "skills" / "open.yaml").train
    spec = _tiny_spec().model_copy(update={"forward_train": {"critic_warmup": 250, "sac": {"gamma": 0.9}}})
    merged = spec.forward_train_for(base)
    assert merged.critic_warmup == 250 and merged.sac.gamma == 0.9
    assert merged.sac.batch_size == base.sac.batch_size and merged.bc_steps == base.bc_steps
    with pytest.raises(ValueError, match="did you mean 'critic_warmup'"):
        ResetFreeSpec.model_validate(_tiny_spec().model_dump() | {"forward_train": {"critic_warmpu": 1}})


@pytest.mark.mujoco
def test_select_best_ships_the_best_validated_forward_model(tmp_path: Path) -> None:
    skill = load_skill_spec(ROOT / "skills" / "open.yaml")
    spec = _tiny_spec().model_copy(update={"forward_train": {"select": "best"}})
    run = tmp_path / "rf"
    train_reset_free(skill, spec, run, steps=60, demos=1, eval_every=30, eval_episodes=1, progress=False)
    rows = [json.loads(x) for x in (run / "eval.jsonl").read_text().splitlines()]
    best = max(rows, key=lambda r: (r["success_rate"], r["step"]))  # ties: the later
    final = json.loads((run / "final.json").read_text())
    assert final["select"] == "best" and final["selected_step"] == best["step"]
    assert (run / "forward.zip").read_bytes() == (run / "best" / "model.zip").read_bytes()
    assert (run / "forward_final.zip").exists()
    from tensorboard.backend.event_processing.event_accumulator import EventAccumulator

    logged = EventAccumulator(str(run / "tb"))
    logged.Reload()
    scalars = logged.Tags()["scalars"]
    assert {"curriculum/hard_resets", "curriculum/aborts", "curriculum/success_rate"} <= set(scalars)
    assert [e.step for e in logged.Scalars("curriculum/hard_resets")] == [r["step"] for r in rows]
