"""``controller_impl: fast`` against robosuite's controller, per call and over whole trajectories.

For every shipped skill's scene and every shipped task's scene:

1. The oracle runs 200 control steps under robosuite's controller (a skill's oracle goes on
   acting after it succeeds; a task runs its oracle chain), recording the controller actions
   and a snapshot every 10 steps.
2. **Per call:** at each snapshot, our torques and robosuite's for the same state and goal
   (largest relative difference of the torque vector, before clipping).
3. **Trajectories:** from the first snapshot, both implementations replay the recorded actions;
   the largest deviation over the 200 steps of the arm's joint positions and the objects'
   positions and orientations, and the first step at which the joints differ by > 1e-6 rad.

Contact-rich scenes may diverge from float rounding alone (a grasp is a chaotic system); the
deviations are reported as measured, not held to a tolerance.

Run: ``.venv/bin/python -m benchmarks.controller_equivalence``. Writes
``benchmarks/results/controller_equivalence.{json,md}``.
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

import numpy as np

from benchmarks.common import md_table, write_results
from skillchain.graph.spec import load_task_spec
from skillchain.seeding import Stream, seeds
from skillchain.sim.fast_control import FastControl
from skillchain.sim.scene import Scene
from skillchain.sim.snapshot import Snapshot
from skillchain.sim.spec import with_controller_impl
from skillchain.sim.world_state import WorldState
from skillchain.skills.env import SkillEnv
from skillchain.skills.spec import load_skill_spec
from skillchain.tasks.executor import ChainExecutor, task_actors

SKILLS = ("reach", "grasp", "lift", "carry", "place", "open", "pour")
TASKS = ("kitchen", "table_assembly", "stool", "drawer_to_table")


class _EnoughStepsError(Exception):
    """Stops a task episode once enough steps are recorded."""


def _record_skill(
    name: str, steps: int, seed: int
) -> tuple[Scene, Snapshot, list[np.ndarray], list[Snapshot]]:
    env = SkillEnv(with_controller_impl(load_skill_spec(Path(f"skills/{name}.yaml")), "robosuite"))
    env.reset(seed=seed)
    scene = env.scene
    assert isinstance(scene, Scene) and env.skill is not None
    start, actions, snaps = scene.snapshot(), [], []
    state = scene.state
    for i in range(steps):
        if i % 10 == 0:
            snaps.append(scene.snapshot())
        action = env.skill.to_controller(env.skill.oracle(state))
        actions.append(action)
        state = scene.step(action)
    return scene, start, actions, snaps


def _record_task(
    name: str, steps: int, seed: int
) -> tuple[Scene, Snapshot, list[np.ndarray], list[Snapshot]]:
    spec = with_controller_impl(load_task_spec(Path(f"tasks/{name}.yaml")), "robosuite")
    executor = ChainExecutor(spec, task_actors(spec, "oracle")[0])
    scene = executor.scene
    assert isinstance(scene, Scene)
    actions: list[np.ndarray] = []
    snaps: list[Snapshot] = []
    step = scene.step

    def recording(controller_action: np.ndarray) -> WorldState:
        if len(actions) == steps:
            raise _EnoughStepsError
        if len(actions) % 10 == 0:
            snaps.append(scene.snapshot())
        actions.append(np.array(controller_action))
        return step(controller_action)

    scene.step = recording  # type: ignore[method-assign]
    try:
        executor.run(seed)
    except _EnoughStepsError:
        pass
    finally:
        del scene.step
    return scene, snaps[0], actions, snaps


def _replay(
    scene: Scene, start: Snapshot, actions: list[np.ndarray]
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Arm joint positions, object positions and object orientations after each action."""
    scene.restore(start)
    joints, pos, quat = [], [], []
    arm = [n for n in scene.state.joints if "/" not in n]
    for a in actions:
        s = scene.step(a)
        joints.append([s.joints[n] for n in arm])
        pos.append([p.pos for p in s.objects.values()] or [np.zeros(3)])
        quat.append([p.quat for p in s.objects.values()] or [np.array([1.0, 0, 0, 0])])
    return np.array(joints), np.array(pos), np.array(quat)


def _angle(q1: np.ndarray, q2: np.ndarray) -> np.ndarray:
    """Rotation angle between (w, x, y, z) unit quaternions, elementwise over leading axes;
    ``atan2`` of the relative rotation's vector and scalar parts keeps small angles exact."""
    w1, v1 = q1[..., :1], q1[..., 1:]
    w2, v2 = q2[..., :1], q2[..., 1:]
    w = np.abs(w1[..., 0] * w2[..., 0] + np.sum(v1 * v2, axis=-1))  # conj(q1)·q2, scalar part
    v = w1 * v2 - w2 * v1 - np.cross(v1, v2)  # its vector part
    return np.asarray(2 * np.arctan2(np.linalg.norm(v, axis=-1), w))


def compare(kind: str, name: str, steps: int, seed: int) -> dict[str, Any]:
    """One scene's per-call and trajectory comparison."""
    record = _record_skill if kind == "skill" else _record_task
    slow, start, actions, snaps = record(name, steps, seed)
    worst_call = 0.0
    for snap in snaps:
        slow.restore(snap)
        ours, theirs = FastControl(slow.env).against_robosuite()
        worst_call = max(worst_call, float(np.max(np.abs(ours - theirs)) / np.max(np.abs(theirs))))
    fast = Scene(slow.spec.model_copy(update={"controller_impl": "fast"}))
    j_slow, p_slow, q_slow = _replay(slow, start, actions)
    j_fast, p_fast, q_fast = _replay(fast, start, actions)
    slow.close()
    fast.close()
    dj = np.max(np.abs(j_fast - j_slow), axis=1)
    apart = np.flatnonzero(dj > 1e-6)
    return {
        "scene": name,
        "kind": kind,
        "controller": slow.spec.controller,
        "steps": len(actions),
        "calls_checked": len(snaps),
        "max_rel_torque_diff": worst_call,
        "max_joint_dev_rad": float(dj.max()),
        "max_object_pos_dev_m": float(np.max(np.linalg.norm(p_fast - p_slow, axis=-1))),
        "max_object_angle_dev_rad": float(np.max(_angle(q_fast, q_slow))),
        "first_step_joints_apart_1e-6": int(apart[0]) if len(apart) else None,
    }


def main() -> None:
    """Runs every scene and writes the table."""
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--steps", type=int, default=200)
    ap.add_argument("--seed", type=int, default=0, help="held-out stream seed of the recorded episode")
    args = ap.parse_args()
    seed = seeds(Stream.HELD_OUT, args.seed, 1)[0]
    rows = [compare("skill", n, args.steps, seed) for n in SKILLS] + [
        compare("task", n, args.steps, seed) for n in TASKS
    ]
    for r in rows:
        print(r, flush=True)
    table = "## fast vs robosuite's controller: per call and over trajectories\n\n" + md_table(
        [
            "scene",
            "controller",
            "per call: max rel. torque diff",
            "max joint dev (rad)",
            "max object pos dev (m)",
            "max object angle dev (rad)",
            "joints apart > 1e-6 from step",
        ],
        [
            [
                f"{r['kind']} {r['scene']}",
                r["controller"],
                f"{r['max_rel_torque_diff']:.1e}",
                f"{r['max_joint_dev_rad']:.1e}",
                f"{r['max_object_pos_dev_m']:.1e}",
                f"{r['max_object_angle_dev_rad']:.1e}",
                r["first_step_joints_apart_1e-6"]
                if r["first_step_joints_apart_1e-6"] is not None
                else "never",
            ]
            for r in rows
        ],
    )
    table += (
        f"\nThe oracle's episode on held-out seed {args.seed}, {args.steps} control steps recorded under "
        "robosuite's controller, then replayed by both from its first state; per call: at every 10th "
        "step, the same state and goal.\n"
    )
    write_results("controller_equivalence", {"seed": args.seed, "steps": args.steps, "rows": rows}, table)


if __name__ == "__main__":
    main()
