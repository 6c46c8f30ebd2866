"""The envs, the executor and the curricula around them on the kinematic stand-in scene: skill
episodes with the oracles (fresh and chain starts), a parameter curriculum, the high level's
masks and prefixes, a backward curriculum over it, and the oracle chain executor. No robosuite,
no MuJoCo model: each test runs in well under a second."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

from skillchain.curricula.backward_starts import BackwardCurriculum, BackwardStarts
from skillchain.curricula.skill_teacher import ParamCurriculum, TeacherCurriculum
from skillchain.curricula.spec import BackwardSpec, load_curriculum_spec
from skillchain.graph.spec import TaskSpec, load_task_spec
from skillchain.metrics import Outcome
from skillchain.sim.kinematic import KinematicScene
from skillchain.skills.actors import oracle_actor
from skillchain.skills.base import SKILLS
from skillchain.skills.env import SkillEnv
from skillchain.skills.rollout import rollout
from skillchain.skills.spec import load_skill_spec
from skillchain.tasks.executor import ChainExecutor, task_actors
from skillchain.tasks.high_level import HighLevelEnv
from skillchain.tasks.start import TaskStart

from .conftest import ROOT

# One box; lift may run once the cube is reached, but its initiation set (a pinch) refuses it
# until grasp has run: a subtask the graph makes available and the mask still hides.
BOX_TASK = """\
name: box_lift
scene:
  sim_timestep: 0.005
  control_freq: 20
  robot_init_noise: 0.15
  objects:
    - name: cube
      type: box
      size: [0.02, 0.02, 0.02]
      placement: {x: [-0.1, 0.1], y: [-0.15, 0.15], yaw: [0.0, 1.5708]}
subtasks:
  - id: reach_cube
    skill: reach
    bind: {target: cube}
    params: {relative_to: top, offset_low: [-0.01, -0.01, 0.02], offset_high: [0.01, 0.01, 0.06]}
  - id: grasp_cube
    skill: grasp
    bind: {object: cube}
    params: {depth: 0.03, lift: 0.02, xy_tolerance: 0.005, xy_gain: 2.0}
    success: {type: in_gripper, object: cube}
    after: [reach_cube]
  - id: lift_cube
    skill: lift
    bind: {object: cube}
    params: {height: 0.10, lifted: 0.02}
    after: [reach_cube]
"""


@pytest.fixture
def task(tmp_path: Path) -> TaskSpec:
    path = tmp_path / "box_lift.yaml"
    path.write_text(BOX_TASK)
    return load_task_spec(path)


def _high_level(task: TaskSpec) -> HighLevelEnv:
    return HighLevelEnv(task, actors="oracle", scene=KinematicScene(task.scene))


def _startable(env: HighLevelEnv, done: set[str]) -> set[str]:
    """The subtasks the graph makes available whose skill accepts the current state."""
    out = set()
    for sid in env.graph.available(done):
        sub = env.graph.subtask(sid)
        skill = SKILLS.get(sub.skill).for_episode(
            sub.bind, sub.parsed_params(), 10, env.scene.state, np.random.default_rng(0)
        )
        if skill.can_start(env.scene.state):
            out.add(sid)
    return out


def _masked_in(env: HighLevelEnv) -> set[str]:
    return {env.subtask_ids[i] for i in np.flatnonzero(env.action_masks())}


def test_the_reach_oracle_solves_skill_env_episodes() -> None:
    spec = load_skill_spec(ROOT / "skills" / "reach.yaml")
    env = SkillEnv(spec, scene=KinematicScene(spec.scene))
    obs, info = env.reset(seed=0)
    # Half of reach's episodes first take the hand over another object (a chain start).
    assert info["start"] in ("reset", "chain") and env.observation_space.contains(obs)
    for _ in range(spec.max_steps):
        obs, _, terminated, truncated, info = env.step(env.oracle_action())
        if terminated or truncated:
            break
    assert terminated and not truncated and info["is_success"] and "success" in info["reward_terms"]
    episodes = [rollout(env, oracle_actor, seed) for seed in range(20)]
    assert all(e.success and not e.failed for e in episodes)
    assert all(0 < e.steps < spec.max_steps for e in episodes)
    again = [rollout(env, oracle_actor, seed) for seed in range(3)]
    assert again == episodes[:3]  # a seed fixes the episode
    env.close()


@pytest.mark.parametrize("skill", ["grasp", "lift"])
def test_chain_started_skill_envs_succeed_with_the_oracles(skill: str) -> None:
    spec = load_skill_spec(ROOT / "skills" / f"{skill}.yaml")  # cubes, cups and legs, redrawn
    # The chain alone (the shipped grasp also starts from a bank of MuJoCo snapshots).
    spec = spec.model_copy(update={"start": spec.start.model_copy(update={"type": "chain", "bank": None})})
    env = SkillEnv(spec, scene=KinematicScene(spec.scene))
    _, info = env.reset(seed=0)
    assert info["start"] == "chain"
    episodes = [rollout(env, oracle_actor, seed) for seed in range(12)]
    assert all(e.success for e in episodes) and env.chain_failures == 0


def test_param_curriculum_draws_and_reports_every_episode(tmp_path: Path) -> None:
    spec = load_skill_spec(ROOT / "skills" / "reach.yaml")
    alp = tmp_path / "alp.yaml"
    alp.write_text(
        "type: alp_gmm\nskill: reach\nparams:\n  - {name: skill.tolerance, low: 0.005, high: 0.05}\n"
        "fit_rate: 4\nk_min: 2\nk_max: 3\n"
    )
    cur = load_curriculum_spec(alp)
    teacher = TeacherCurriculum(cur, "reach", spec.params, np.random.default_rng(0))  # type: ignore[arg-type]
    skill_env = SkillEnv(spec, scene=KinematicScene(spec.scene))
    env = ParamCurriculum(skill_env, teacher)
    tolerances = []
    for seed in range(8):
        env.reset(seed=seed)
        tolerances.append(skill_env.active_skill.p.tolerance)  # type: ignore[attr-defined]
        for _ in range(spec.max_steps):
            _, _, term, trunc, info = env.step(skill_env.oracle_action())
            if term or trunc:
                break
        assert info["task"]["skill.tolerance"] == pytest.approx(tolerances[-1])
        assert info["is_success"]  # reach's oracle gets within any of these tolerances
    assert teacher.episodes == 8 and teacher.teacher.n_updates == 8
    assert len(set(tolerances)) == 8 and all(0.005 <= t <= 0.05 for t in tolerances)
    assert teacher.stats()["components"] >= 2  # fitted after the bootstrap of 4


def test_high_level_masks_only_startable_subtasks(task: TaskSpec) -> None:
    env = _high_level(task)
    check_env(env, skip_render_check=True)
    obs, info = env.reset(seed=0)
    assert env.observation_space.contains(obs) and info["completed"] == 0
    assert _masked_in(env) == _startable(env, set()) == {"reach_cube"}
    _, reward, terminated, _, info = env.step(env.subtask_ids.index("reach_cube"))
    assert info["outcome"] == Outcome.SUCCESS and not terminated
    assert reward == pytest.approx(1.0 - env.step_cost * info["low_level_steps"])
    # lift is available now, but nothing is in the hand: only grasp may run.
    assert set(env.graph.available({"reach_cube"})) == {"grasp_cube", "lift_cube"}
    assert _masked_in(env) == _startable(env, {"reach_cube"}) == {"grasp_cube"}
    _, reward, terminated, _, info = env.step(env.subtask_ids.index("lift_cube"))
    assert info["outcome"] == "invalid" and reward == env.invalid_action_penalty and not terminated
    env.step(env.subtask_ids.index("grasp_cube"))
    assert _masked_in(env) == {"lift_cube"} and env.scene.state.pinched("cube")
    _, reward, terminated, truncated, info = env.step(env.subtask_ids.index("lift_cube"))
    assert terminated and not truncated and info["is_success"] and not info["dead_end"]
    assert reward == pytest.approx(1.0 + env.completion_bonus - env.step_cost * info["low_level_steps"])
    assert [a.subtask for a in env.attempts] == ["reach_cube", "grasp_cube", "lift_cube"]


def test_high_level_reset_plays_a_prefix(task: TaskSpec) -> None:
    env = _high_level(task)
    obs, info = env.reset(seed=1, options={"prefix": ("reach_cube", "grasp_cube")})
    start = info["start"]
    assert isinstance(start, TaskStart) and start.done == {"reach_cube", "grasp_cube"}
    assert info["fast_forward_steps"] > 0 and info["completed"] == 2
    assert env.scene.state.pinched("cube") and _masked_in(env) == {"lift_cube"}
    env.step(env.subtask_ids.index("lift_cube"))
    again, info = env.reset(options={"start": start})  # the banked start, restored
    assert np.array_equal(again, obs) and info["completed"] == 2 and _masked_in(env) == {"lift_cube"}


def test_backward_curriculum_starts_late_and_moves_earlier(task: TaskSpec) -> None:
    spec = BackwardSpec(
        type="backward", task="box_lift", window=2, threshold=0.5, replay_fraction=0.0, bank_size=1
    )
    starts = BackwardStarts(spec, task, np.random.default_rng(0))
    env = BackwardCurriculum(_high_level(task), starts)
    high = env.unwrapped
    assert isinstance(high, HighLevelEnv)
    stages, events = [], []
    for seed in range(6):
        _, info = env.reset(seed=seed)
        stages.append(info["start_stage"])
        done = False
        while not done:  # the first subtask the mask allows: the oracle chain's order
            action = int(np.flatnonzero(high.action_masks())[0])
            _, _, terminated, truncated, info = env.step(action)
            done = terminated or truncated
        assert info["is_success"]
        if "curriculum_event" in info:
            events.append(info["curriculum_event"])
    assert stages == [2, 2, 1, 1, 0, 0]  # the last subtask first, one earlier per 2 successes
    assert [(e.from_stage, e.to_stage) for e in events] == [(2, 1), (1, 0)]
    assert [len(b) for b in starts.banks] == [0, 1, 1]  # each stage's prefix played once, then restored
    assert starts.fast_forward_steps > 0


def test_the_oracle_chain_executor_completes_the_task(task: TaskSpec) -> None:
    executor = ChainExecutor(task, task_actors(task, "oracle")[0], scene=KinematicScene(task.scene))
    for seed in range(5):
        episode = executor.run(seed)
        assert episode.success and episode.completed == 3
        assert [a.subtask for a in episode.attempts] == ["reach_cube", "grasp_cube", "lift_cube"]
        assert all(a.outcome == Outcome.SUCCESS for a in episode.attempts)
        assert episode.steps == sum(a.steps for a in episode.attempts) > 0
    assert executor.run(3) == executor.run(3)  # a seed fixes the episode
    executor.close()


def test_the_stool_chain_runs_up_to_the_insertions() -> None:
    # The stand-in makes no furniture connections: every reach, grasp, lift and carry of the
    # stool succeeds with the oracles, and each insertion ends with its skill done but no weld.
    stool = load_task_spec(ROOT / "tasks" / "stool.yaml")
    executor = ChainExecutor(stool, task_actors(stool, "oracle")[0], scene=KinematicScene(stool.scene))
    episode = executor.run(0)
    assert {sid for sid, done in episode.done.items() if not done} == {"insert_leg0", "insert_leg1"}
    inserts = [a.outcome for a in episode.attempts if a.subtask.startswith("insert")]
    assert inserts[0] == Outcome.UNMET and Outcome.SUCCESS not in inserts
