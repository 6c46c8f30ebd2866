"""Goal-only tasks: a goal predicate, ``requires:`` in the mask, and state-based done-ness of
persistent subtasks (a part knocked off is undone, with the transient chain that put it there).
Checked on hand-made states and on the kinematic stand-in scene (no MuJoCo)."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from skillchain.errors import SpecError
from skillchain.graph.graph import TaskGraph
from skillchain.graph.spec import TaskSpec, load_task_spec
from skillchain.metrics import summarise
from skillchain.sim.kinematic import KinematicScene
from skillchain.tasks.executor import ChainExecutor, task_actors
from skillchain.tasks.high_level import HighLevelEnv, empty_start
from skillchain.tasks.recovery import Disturbance
from skillchain.tasks.task_policy import ScriptedPolicy, run_task_episode

from .conftest import make_state

ROOT_TASKS = Path(__file__).resolve().parents[1] / "tasks"

# A cube to put on a pad, no `after:` anywhere: the goal says what must hold.
GOAL_TASK = """\
name: cube_on_pad
scene:
  sim_timestep: 0.005
  control_freq: 20
  robot_init_noise: 0.15
  objects:
    - name: cube
      type: box
      size: [0.02, 0.02, 0.02]
      placement: {x: [-0.1, 0.1], y: [-0.2, 0.0], yaw: [0.0, 1.5]}
    - name: pad
      type: box
      size: [0.05, 0.05, 0.01]
      placement: {x: [0.1, 0.15], y: [0.15, 0.2]}
goal: {type: on, object: cube, support: pad}
subtasks:
  - id: place_cube
    skill: place
    bind: {object: cube, on: pad}
    success: {type: on, object: cube, support: pad}
    persistent: true
  - id: carry_cube
    skill: carry
    bind: {object: cube, to: pad}
  - id: reach_cube
    skill: reach
    bind: {target: cube}
    params: {relative_to: top, offset_low: [-0.01, -0.01, 0.02], offset_high: [0.01, 0.01, 0.06]}
  - id: grasp_cube
    skill: grasp
    bind: {object: cube}
    params: {depth: 0.03, lift: 0.02, xy_tolerance: 0.005, xy_gain: 2.0}
    success: {type: in_gripper, object: cube}
  - id: lift_cube
    skill: lift
    bind: {object: cube}
    params: {height: 0.10, lifted: 0.02}
"""


def _spec(tmp_path: Path, text: str = GOAL_TASK) -> TaskSpec:
    path = tmp_path / "task.yaml"
    path.write_text(text)
    return load_task_spec(path)


def _refused(tmp_path: Path, text: str, key: str, after: int = 0) -> str:
    """The error of ``text``, which must name the first line holding ``key`` after line ``after``."""
    path = tmp_path / "task.yaml"
    path.write_text(text)
    with pytest.raises(SpecError) as err:
        load_task_spec(path)
    message = str(err.value)
    lines = path.read_text().splitlines()
    line = next(i for i, ln in enumerate(lines, 1) if i > after and key in ln)
    assert message.startswith(f"{path}:{line}:"), message
    return message


def line_of_text(text: str, needle: str) -> int:
    return next(i for i, ln in enumerate(text.splitlines(), 1) if needle in ln)


def _on_pad(on: bool) -> object:
    """A hand-made state: the cube resting on the pad, or beside it on the table."""
    cube = (0.12, 0.17, 0.81 + 0.01 + 0.02) if on else (0.0, -0.1, 0.82)
    return make_state(
        objects={"cube": cube, "pad": (0.12, 0.17, 0.81)},
        extents={"cube": (0.02, 0.02, 0.02), "pad": (0.05, 0.05, 0.01)},
    )


def test_a_persistent_subtask_is_done_while_its_success_holds(tmp_path: Path) -> None:
    graph = TaskGraph(_spec(tmp_path))
    on, off = _on_pad(True), _on_pad(False)
    assert graph.subtask("place_cube").success.evaluate(on) and not graph.is_complete(set(), off)  # type: ignore[union-attr]
    done, undone = graph.refresh({"reach_cube", "grasp_cube", "lift_cube", "carry_cube"}, on)
    assert "place_cube" in done and undone == [] and graph.is_complete(done, on)
    # Knocked off: place is undone and takes the transient chain on the cube with it.
    done, undone = graph.refresh(done, off)
    assert done == set() and undone == ["place_cube", "carry_cube", "reach_cube", "grasp_cube", "lift_cube"]
    assert not graph.is_complete(done, off)
    with pytest.raises(ValueError, match="needs a state"):
        graph.is_complete(done)


def test_a_transient_subtask_on_another_object_stays_done(tmp_path: Path) -> None:
    text = GOAL_TASK.replace(
        "  - id: lift_cube\n",
        "  - id: reach_pad\n    skill: reach\n    bind: {target: pad}\n  - id: lift_cube\n",
    )
    graph = TaskGraph(_spec(tmp_path, text))
    done, undone = graph.refresh({"place_cube", "reach_pad", "reach_cube"}, _on_pad(False))
    assert done == {"reach_pad"} and undone == ["place_cube", "reach_cube"]


def test_the_hand_leaving_an_object_undoes_its_chain_until_the_object_is_placed(tmp_path: Path) -> None:
    text = GOAL_TASK.replace(
        "  - id: lift_cube\n",
        "  - id: reach_pad\n    skill: reach\n    bind: {target: pad}\n  - id: lift_cube\n",
    )
    graph = TaskGraph(_spec(tmp_path, text))
    off, on = _on_pad(False), _on_pad(True)
    # The hand went to the pad: reaching the cube must be done again; the pad has no
    # persistent subtask, so its reach stays done whatever runs next.
    done, undone = graph.refresh({"reach_cube", "grasp_cube"}, off, ran="reach_pad")
    assert done == set() and undone == ["reach_cube", "grasp_cube"]
    done, undone = graph.refresh({"reach_pad", "reach_cube"}, off, ran="reach_cube")
    assert done == {"reach_pad", "reach_cube"} and undone == []
    # Once the cube is placed its chain is moot: it stays done, and the steps it skipped
    # (grasp, lift) count as done with it.
    done, undone = graph.refresh({"reach_cube", "carry_cube", "place_cube"}, on, ran="reach_pad")
    assert done == {"reach_cube", "grasp_cube", "lift_cube", "carry_cube", "place_cube"} and undone == []


def test_an_object_where_it_must_be_needs_no_chain(tmp_path: Path) -> None:
    graph = TaskGraph(_spec(tmp_path))
    # Placed straight from the grasp (no lift, no carry run): the cube is on the pad, so lifting
    # or carrying it would only undo that; every transient subtask on it counts as done.
    done, undone = graph.refresh({"reach_cube", "grasp_cube"}, _on_pad(True), ran="place_cube")
    assert done == {"reach_cube", "grasp_cube", "lift_cube", "carry_cube", "place_cube"} and undone == []
    # Knocked off again, none of them is done: the chain runs again.
    done, undone = graph.refresh(done, _on_pad(False))
    assert done == set() and undone == ["place_cube", "carry_cube", "reach_cube", "grasp_cube", "lift_cube"]


def test_a_failed_persistent_attempt_reruns_its_objects_chain(tmp_path: Path) -> None:
    graph = TaskGraph(_spec(tmp_path))
    chain = {"reach_cube", "grasp_cube", "lift_cube", "carry_cube"}
    # The place missed: the cube lies beside the pad, so the chain that moves it reruns.
    done, undone = graph.refresh(chain, _on_pad(False), ran="place_cube")
    assert done == set() and undone == ["carry_cube", "reach_cube", "grasp_cube", "lift_cube"]
    # So does a carry that dropped it (a failed attempt is one not in the done set passed in).
    done, undone = graph.refresh(chain - {"carry_cube"}, _on_pad(False), ran="carry_cube")
    assert done == set() and undone == ["reach_cube", "grasp_cube", "lift_cube"]
    # One that succeeded keeps the chain.
    done, undone = graph.refresh(chain, _on_pad(False), ran="carry_cube")
    assert done == chain and undone == []
    # A place that failed with the cube still in the hand keeps it too: the hand has it.
    held = make_state(
        objects={"cube": (0.12, 0.17, 0.9), "pad": (0.12, 0.17, 0.81)},
        extents={"cube": (0.02, 0.02, 0.02), "pad": (0.05, 0.05, 0.01)},
        finger_contacts={"cube": (True, True)},
    )
    assert held.pinched("cube")
    done, undone = graph.refresh(chain, held, ran="place_cube")
    assert done == chain and undone == []


def test_requires_joins_the_mask_and_the_goal_ends_the_episode(tmp_path: Path) -> None:
    text = GOAL_TASK.replace(
        "    params: {height: 0.10, lifted: 0.02}\n",
        "    params: {height: 0.10, lifted: 0.02}\n    requires: {type: in_gripper, object: cube}\n",
    )
    spec = _spec(tmp_path, text)
    env = HighLevelEnv(spec, actors="oracle", scene=KinematicScene(spec.scene))
    env.reset(seed=1)
    ids = list(env.subtask_ids)

    def valid() -> set[str]:
        return {sid for sid, ok in zip(ids, env.action_masks(), strict=True) if ok}

    assert "lift_cube" not in valid() and "reach_cube" in valid()  # nothing held yet
    total = 0.0
    for sid in ("reach_cube", "grasp_cube"):
        _, r, *_ = env.step(ids.index(sid))
        total += float(r)
    assert "lift_cube" in valid()  # the cube is held now
    for sid in ("lift_cube", "carry_cube"):
        env.step(ids.index(sid))
    _, r, terminated, _, info = env.step(ids.index("place_cube"))
    assert terminated and info["goal_met"] and info["is_success"] and float(r) > 1.0  # done + bonus
    env.close()


def test_the_executor_runs_a_goal_task_in_file_order_and_reports_the_goal(tmp_path: Path) -> None:
    spec = _spec(tmp_path)
    ex = ChainExecutor(spec, task_actors(spec, "oracle")[0], scene=KinematicScene(spec.scene))
    episode = ex.run(seed=2)
    # File order puts place first: it cannot start (nothing held) and spends its tries, so the
    # file-order executor does not solve what a high level choosing the order can.
    assert episode.attempts[0].subtask == "place_cube" and episode.goal_met is False
    assert not episode.success
    ordered = spec.model_copy(
        update={
            "subtasks": tuple(
                spec.subtask(s) for s in ("reach_cube", "grasp_cube", "lift_cube", "carry_cube", "place_cube")
            )
        }
    )
    ex2 = ChainExecutor(ordered, task_actors(ordered, "oracle")[0], scene=KinematicScene(ordered.scene))
    episode = ex2.run(seed=2)
    assert episode.goal_met is True and episode.success


def test_bad_goal_tasks_are_refused_with_their_line(tmp_path: Path) -> None:
    msg = _refused(
        tmp_path,
        GOAL_TASK.replace(
            "goal: {type: on, object: cube, support: pad}",
            "goal: {type: on, object: cube, support: table_top}",
        ),
        "goal:",
    )
    assert "table_top" in msg
    msg = _refused(
        tmp_path,
        GOAL_TASK.replace(
            "goal: {type: on, object: cube, support: pad}",
            "goal: {type: inside, object: cube, container: pad}",
        ),
        "goal:",
    )
    assert "no subtask can make this goal true" in msg
    msg = _refused(
        tmp_path,
        GOAL_TASK.replace(
            "    params: {height: 0.10, lifted: 0.02}\n",
            "    params: {height: 0.10, lifted: 0.02}\n    requires: {type: in_gripper, object: cub}\n",
        ),
        "requires:",
    )
    assert "'cube'" in msg  # did you mean
    msg = _refused(
        tmp_path,
        GOAL_TASK.replace(
            "    success: {type: in_gripper, object: cube}\n",
            "    success: {type: in_gripper, object: cube}\n    persistent: true\n",
        ),
        "    success: {type: in_gripper",
    )
    assert "in_gripper" in msg and "must last" in msg
    msg = _refused(
        tmp_path,
        GOAL_TASK.replace(
            "    bind: {object: cube, to: pad}\n", "    bind: {object: cube, to: pad}\n    persistent: true\n"
        ),
        "persistent: true",
        after=line_of_text(GOAL_TASK, "{object: cube, to: pad}"),
    )
    assert "give it a success predicate" in msg


def test_ordered_tasks_keep_their_sticky_done_flags() -> None:
    graph = TaskGraph(load_task_spec(Path(__file__).resolve().parents[1] / "tasks" / "kitchen.yaml"))
    assert graph.persistent == () and graph.goal_predicate is None
    done, undone = graph.refresh({graph.ids[0]}, make_state())
    assert done == {graph.ids[0]} and undone == []  # no persistent subtask: nothing re-checked


@pytest.mark.mujoco
def test_kitchen_goal_is_solved_in_the_kitchens_order_and_its_mask_leaves_choices() -> None:
    spec = load_task_spec(Path(__file__).resolve().parents[1] / "tasks" / "kitchen_goal.yaml")
    assert all(not s.after for s in spec.subtasks) and spec.goal_predicate is not None
    env = HighLevelEnv(spec, actors="oracle")
    ids = list(env.subtask_ids)
    env.reset(seed=1000)
    valid = []
    info: dict[str, object] = {}
    for sid in ("open_drawer", "reach_cup", "grasp_cup", "lift_cup", "carry_cup", "pour_beads", "place_cup"):
        valid.append(int(env.action_masks().sum()))
        _, _, terminated, _, info = env.step(ids.index(sid))
    env.close()
    assert terminated and info["goal_met"]
    assert min(valid) >= 1 and sum(valid) / len(valid) > 1  # the mask has not rebuilt the chain


def test_a_task_whose_mask_is_empty_at_the_start_is_refused(tmp_path: Path) -> None:
    # reach is the only skill that may start with nothing held; requiring the cube lifted first
    # leaves nothing to do in any layout.
    text = GOAL_TASK.replace(
        "    bind: {target: cube}\n",
        "    bind: {target: cube}\n    requires: {type: lifted, object: cube, height: 0.05}\n",
    )
    spec = _spec(tmp_path, text)
    refused = empty_start(spec)
    assert refused is not None and "reach_cube: its requires: does not hold" in refused
    assert "grasp_cube: grasp's initiation set refuses the state" in refused
    env = HighLevelEnv(spec, actors="oracle", scene=KinematicScene(spec.scene))
    with pytest.raises(SpecError, match="no subtask may start at the first reset"):
        env.reset(seed=3)
    assert empty_start(_spec(tmp_path)) is None  # the task as it was has something to start
    path = tmp_path / "task.yaml"
    path.write_text(text)
    res = subprocess.run(
        [sys.executable, "-m", "skillchain", "validate", str(path)],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert res.returncode != 0 and "no subtask may start" in res.stderr and "reach_cube" in res.stderr


def _kinematic_env(spec: TaskSpec) -> HighLevelEnv:
    return HighLevelEnv(spec, actors="oracle", scene=KinematicScene(spec.scene))


def _ordered_cube_task(tmp_path: Path) -> TaskSpec:
    """GOAL_TASK listed in the order its chain runs (file order then solves it)."""
    spec = _spec(tmp_path)
    order = ("reach_cube", "grasp_cube", "lift_cube", "carry_cube", "place_cube")
    return spec.model_copy(update={"subtasks": tuple(spec.subtask(s) for s in order)})


def test_scripted_high_levels_act_by_the_mask(tmp_path: Path) -> None:
    spec = _ordered_cube_task(tmp_path)
    env = _kinematic_env(spec)
    first = ScriptedPolicy("first-valid", "unused.yaml", "oracle")
    episode = run_task_episode(env, first, seed=2)
    assert episode.success and [a.subtask for a in episode.attempts] == [s.id for s in spec.subtasks]
    assert episode.decisions == 5 and episode.valid_actions is not None and min(episode.valid_actions) >= 1
    rand = ScriptedPolicy("random-valid", "unused.yaml", "oracle")
    runs = [[a.subtask for a in run_task_episode(env, rand, seed=s).attempts] for s in (3, 3, 4)]
    assert runs[0] == runs[1]  # seeded by the episode: serial and parallel agree
    with pytest.raises(ValueError, match="first-valid"):
        ScriptedPolicy("greedy", "unused.yaml")
    env.close()


def test_a_disturbance_knocks_a_placed_part_off_and_the_high_level_redoes_it(tmp_path: Path) -> None:
    spec = _ordered_cube_task(tmp_path)
    env = _kinematic_env(spec)
    first = ScriptedPolicy("first-valid", "unused.yaml", "oracle")
    env.reset(seed=2)
    assert env.disturb(np.random.default_rng(0)) is None  # nothing placed or held yet
    for _ in range(5):
        env.step(int(np.flatnonzero(env.action_masks())[0]))
    assert env.disturbance_targets() == [("knocked off", "cube")]
    hit = env.disturb(np.random.default_rng(0))
    assert hit is not None
    obs, record = hit
    assert record["undone"] == ["reach_cube", "grasp_cube", "lift_cube", "carry_cube", "place_cube"]
    assert not env.info_now()["is_success"] and env.action_masks().any()
    assert obs.shape == env.observation_space.shape
    # Every episode disturbed, after its first decision at the earliest: the cube is knocked off
    # once placed (or pulled from the hand), and first-valid does its subtasks again.
    always = Disturbance(1.0)
    episodes = [run_task_episode(env, first, seed=s, disturbance=always) for s in range(4)]
    for e in episodes:
        assert e.disturbance is not None and e.disturbance["applied"]
        assert e.disturbance["undone"] and e.disturbance["redone"] == e.disturbance["undone"]
        assert e.success and e.decisions is not None and e.decisions > 5
    res = summarise("cube", "first-valid", episodes)
    assert res.recovery is not None and res.recovery["disturbed"] == 4
    assert res.recovery["redone_and_succeeded"] == 4
    assert res.mean_decisions == np.mean([e.decisions for e in episodes]) and res.mean_valid_actions >= 1  # type: ignore[operator]
    never = Disturbance(0.0)
    assert run_task_episode(env, first, seed=0, disturbance=never).disturbance is None
    env.close()


def test_disturbance_plans_come_from_the_seed_alone() -> None:
    d = Disturbance(0.2)
    plans = [d.plan(s, 7) for s in range(200)]
    drawn = [p for p in plans if p is not None]
    assert 20 < len(drawn) < 60 and all(1 <= p.after_decision <= 6 for p in drawn)
    again = [d.plan(s, 7) for s in range(200)]
    assert [p is None for p in plans] == [p is None for p in again]
    assert [p.after_decision for p in drawn] == [p.after_decision for p in again if p is not None]
    with pytest.raises(ValueError):
        Disturbance(1.5)


# A red cube to put on a pad, and a blue distractor whose chain the mask allows as well: within
# four decisions only the red chain reaches the goal.
DISTRACTOR_TASK = """\
name: red_on_pad
scene:
  sim_timestep: 0.005
  control_freq: 20
  robot_init_noise: 0.15
  objects:
    - {name: red, type: box, size: [0.02, 0.02, 0.02], placement: {x: [-0.1, 0.0], y: [-0.2, -0.05]}}
    - {name: blue, type: box, size: [0.02, 0.02, 0.02], placement: {x: [0.02, 0.1], y: [-0.2, -0.05]}}
    - {name: pad, type: box, size: [0.05, 0.05, 0.01], placement: {x: [0.1, 0.15], y: [0.15, 0.2]}}
goal: {type: on, object: red, support: pad}
subtasks:
"""
for _c in ("blue", "red"):
    DISTRACTOR_TASK += (
        f"  - {{id: reach_{_c}, skill: reach, bind: {{target: {_c}}}, params: {{relative_to: top, "
        "offset_low: [-0.01, -0.01, 0.02], offset_high: [0.01, 0.01, 0.06]}}\n"
        f"  - {{id: grasp_{_c}, skill: grasp, bind: {{object: {_c}}}, params: {{depth: 0.03, lift: 0.02, "
        f"xy_tolerance: 0.005, xy_gain: 2.0}}, success: {{type: in_gripper, object: {_c}}}}}\n"
        f"  - {{id: place_{_c}, skill: place, bind: {{object: {_c}, on: pad}}, "
        f"success: {{type: on, object: {_c}, support: pad}}, persistent: true}}\n"
    )


def test_a_tiny_maskable_ppo_learns_to_beat_random_on_an_oracle_goal_task(tmp_path: Path) -> None:
    from sb3_contrib import MaskablePPO

    spec = _spec(tmp_path, DISTRACTOR_TASK)

    def env() -> HighLevelEnv:
        return HighLevelEnv(spec, actors="oracle", scene=KinematicScene(spec.scene), max_decisions=4)

    evaluation = env()
    seeds = range(10_000, 10_030)
    random_valid = ScriptedPolicy("random-valid", "unused.yaml", "oracle")
    baseline = np.mean([run_task_episode(evaluation, random_valid, s).success for s in seeds])
    # The goal outweighs the distractor's chain (its bonus is the number of subtasks), so the
    # learner cannot settle for placing the blue cube.
    assert evaluation.completion_bonus == 6.0
    model = MaskablePPO("MlpPolicy", env(), n_steps=64, batch_size=32, n_epochs=10, seed=0, device="cpu")
    model.learn(384)

    class Learned:
        high_level = True

        def begin(self, seed: int) -> None:
            pass

        def act(self, e: HighLevelEnv, obs: np.ndarray) -> int:
            action, _ = model.predict(obs, action_masks=e.action_masks(), deterministic=True)
            return int(action)

    learned = np.mean([run_task_episode(evaluation, Learned(), s).success for s in seeds])  # type: ignore[arg-type]
    assert baseline < 0.4 and learned >= 0.9, (baseline, learned)
    evaluation.close()


def test_a_task_decision_budget_truncates_the_high_level(tmp_path: Path) -> None:
    spec = _spec(tmp_path, GOAL_TASK.replace("goal: {type: on", "decisions: 2\ngoal: {type: on"))
    assert spec.decisions == 2
    env = _kinematic_env(spec)
    assert env.max_decisions == 2 and _kinematic_env(_spec(tmp_path)).max_decisions == 2 * 5 + 2
    env.reset(seed=0)
    truncated = False
    for _ in range(2):
        *_, truncated, _ = env.step(int(np.flatnonzero(env.action_masks())[0]))
    assert truncated


def test_init_from_copies_a_policys_weights_and_refuses_another_task(tmp_path: Path) -> None:
    import torch as th
    from sb3_contrib import MaskablePPO

    from skillchain.tasks.algorithms import TaskRunConfig
    from skillchain.training.task import _init_weights

    path = tmp_path / "task.yaml"
    path.write_text(GOAL_TASK)
    spec = load_task_spec(path)
    config = TaskRunConfig(
        task=str(path),
        algo="maskable-ppo",
        actors="oracle",
        seed=0,
        timesteps=64,
        hours=None,
        target_success=None,
    )
    source = tmp_path / "pretrained"
    source.mkdir()
    config.write(source)
    trained = MaskablePPO("MlpPolicy", _kinematic_env(spec), seed=1, device="cpu")
    trained.save(source / "model.zip")
    fresh = MaskablePPO("MlpPolicy", _kinematic_env(spec), seed=2, device="cpu")
    _init_weights(fresh, source, config.model_copy(update={"init_from": str(source)}))
    for (k, a), b in zip(
        fresh.policy.state_dict().items(), trained.policy.state_dict().values(), strict=True
    ):
        assert th.equal(a, b), k
    other = config.model_copy(update={"task": str(ROOT_TASKS / "stool.yaml")})
    with pytest.raises(SpecError, match="not a maskable-ppo policy of"):
        _init_weights(fresh, source, other)


def test_shipping_a_run_started_from_another_takes_that_run_along(tmp_path: Path) -> None:
    from skillchain.tasks.algorithms import TaskRunConfig
    from skillchain.tasks.task_policy import ship_task_policy

    base = {"algo": "maskable-ppo", "seed": 0, "timesteps": 64, "hours": None, "target_success": None}
    pre, run = tmp_path / "pre", tmp_path / "run"
    for folder, actors, init in ((pre, "oracle", None), (run, "skills", str(pre))):
        folder.mkdir()
        TaskRunConfig(
            task=str(ROOT_TASKS / "free_pad_goal.yaml"), actors=actors, init_from=init, **base
        ).write(folder)
        for name in ("model.zip", "final.json", "report.md", "commands.txt"):
            (folder / name).write_text(f"{folder.name} {name}")
    dest = ship_task_policy(run, tmp_path / "policies")
    assert (dest / "report.md").read_text() == "run report.md"
    assert (dest / "init" / "report.md").read_text() == "pre report.md"
    shipped = TaskRunConfig.read(dest)
    assert shipped.task == "tasks/free_pad_goal.yaml" and shipped.init_from == str(dest / "init")
    assert TaskRunConfig.read(dest / "init").actors == "oracle"
    assert TaskRunConfig.read(dest / "init").task == "tasks/free_pad_goal.yaml"


def _pull_after_the_carry(env: HighLevelEnv) -> list[str]:
    """Runs reach, grasp, lift and carry in file order (the cube then in the hand), pulls the
    cube out of the hand, and returns what came undone."""
    env.reset(seed=2)
    for _ in range(4):
        env.step(int(np.flatnonzero(env.action_masks())[0]))
    hit = env.disturb(np.random.default_rng(0))
    assert hit is not None and hit[1]["kind"] == "pulled out of the hand"
    return list(hit[1]["undone"])


def test_a_disturbance_grants_the_decisions_and_tries_it_undid(tmp_path: Path) -> None:
    spec = _ordered_cube_task(tmp_path).model_copy(update={"decisions": 5})
    env = _kinematic_env(spec)
    undone = _pull_after_the_carry(env)
    assert undone == ["reach_cube", "grasp_cube", "lift_cube", "carry_cube"]
    steps = 0
    terminated = truncated = False
    while not (terminated or truncated):
        _, _, terminated, truncated, info = env.step(int(np.flatnonzero(env.action_masks())[0]))
        steps += 1
    # 5 decisions of budget, 4 spent, 4 granted back: the redone chain and the place fit.
    assert terminated and info["is_success"] and steps == 5
    env.close()


def test_a_held_object_without_persistent_subtasks_is_taken_again_after_a_pull(tmp_path: Path) -> None:
    # place_cube not persistent: every flag on the cube is sticky (as on kitchen_faucet_goal's
    # cup). Pulled out of the hand, the cube is no longer grasped, lifted or carried: those
    # subtasks come undone, and file order takes the cube again.
    text = GOAL_TASK.replace("    persistent: true\n", "")
    spec = _spec(tmp_path, text)
    order = ("reach_cube", "grasp_cube", "lift_cube", "carry_cube", "place_cube")
    spec = spec.model_copy(update={"subtasks": tuple(spec.subtask(s) for s in order)})
    assert not any(s.persistent for s in spec.subtasks)
    env = _kinematic_env(spec)
    undone = _pull_after_the_carry(env)
    assert {"grasp_cube", "lift_cube", "carry_cube"} <= set(undone) <= set(order[:4])
    first = ScriptedPolicy("first-valid", "unused.yaml", "oracle")
    episodes = [run_task_episode(env, first, seed=s, disturbance=Disturbance(1.0)) for s in range(4)]
    pulled = [e for e in episodes if e.disturbance is not None and e.disturbance["applied"]]
    assert pulled and all(e.disturbance["undone"] for e in pulled)  # type: ignore[index]
    assert all(e.success for e in pulled)
    env.close()
