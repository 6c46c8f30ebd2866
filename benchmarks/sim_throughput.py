"""Env steps/s: stock robosuite vs our env with robosuite's controller vs our env with ``fast``.

For each scene (reach's skill scene, the kitchen's and table_assembly's task scenes) and sim
timestep (0.002 s, 0.005 s), in one process and in interleaved rounds:

- ``stock``: the scene's robosuite env stepped directly (``env.step``, robosuite's controller);
- ``env_robosuite``: our env (``SkillEnv`` for reach, the flat ``TaskEnv`` for the tasks) with
  ``controller_impl: robosuite``: controller, WorldState, observation and reward;
- ``env_fast``: the same env with ``controller_impl: fast``.

All three replay identical trajectories: each episode starts from one snapshot, our env with
robosuite's controller runs random actions and the controller vectors it hands robosuite are
replayed into ``stock``; the fast env replays the same actions. Which runs first rotates per
episode. Resets are not timed here but separately (soft reset, snapshot restore).

A separate instrumented pass splits a step into physics (``mj_step1`` + ``mj_step2``), the
controller and ours (WorldState, observation, reward), per implementation. High-level
decisions/s on ``table_assembly`` (the shipped skills, random valid choices) are measured
under both implementations.

Run: ``.venv/bin/python -m benchmarks.sim_throughput``. Writes
``benchmarks/results/sim_throughput.{json,md}``.
"""

from __future__ import annotations

import argparse
import functools
import statistics
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import mujoco
import numpy as np

from benchmarks.common import md_table, write_results
from skillchain.graph.spec import TaskSpec, load_task_spec
from skillchain.sim.fast_control import FastControl
from skillchain.sim.spec import ControllerImpl, with_controller_impl
from skillchain.skills.env import SkillEnv
from skillchain.skills.spec import SkillSpec, load_skill_spec
from skillchain.tasks.env import TaskEnv
from skillchain.tasks.high_level import HighLevelEnv

SCENES = ("reach", "kitchen", "table_assembly")
TIMESTEPS = (0.002, 0.005)
IMPLS: tuple[ControllerImpl, ...] = ("robosuite", "fast")


def _spec(name: str, ts: float, impl: ControllerImpl) -> SkillSpec | TaskSpec:
    spec: SkillSpec | TaskSpec = (
        load_skill_spec(Path("skills/reach.yaml"))
        if name == "reach"
        else load_task_spec(Path(f"tasks/{name}.yaml"))
    )
    spec = with_controller_impl(spec, impl)
    return spec.model_copy(update={"scene": spec.scene.model_copy(update={"sim_timestep": ts})})


def _env(name: str, ts: float, impl: ControllerImpl) -> Any:
    """The scene's env, warmed up: a few untimed steps (the fast kernel compiles, or loads
    from numba's cache, on its first call)."""
    spec = _spec(name, ts, impl)
    env = SkillEnv(spec) if isinstance(spec, SkillSpec) else TaskEnv(spec)
    env.reset(seed=0)
    for _ in range(3):
        env.step(env.action_space.sample() * 0)
    return env


def _episode_len(env: Any) -> int:
    return int(env.skill_spec.max_steps) if isinstance(env, SkillEnv) else 60


def _start(env: Any, seed: int) -> Any:
    env.reset(seed=seed)
    return env.scene.snapshot()


def _restart(env: Any, snap: Any) -> None:
    """Starts ``env``'s episode from ``snap`` (the skill env binds its skill there)."""
    if isinstance(env, SkillEnv):
        env.reset(options={"snapshot": snap})
    else:
        env.reset()
        env.scene.restore(snap)


def _timed_env_steps(
    env: Any, snap: Any, actions: np.ndarray, capture: list[np.ndarray] | None
) -> list[float]:
    """Per-step times of ``env.step`` from ``snap`` (until the episode ends); ``capture``
    collects the controller vectors handed to robosuite (robosuite implementation only)."""
    _restart(env, snap)
    raw = env.scene.env
    original = raw.step
    if capture is not None:

        def recording(vector: np.ndarray) -> Any:
            capture.append(np.array(vector))
            return original(vector)

        raw.step = recording
    times = []
    try:
        for a in actions:
            t = time.perf_counter()
            _, _, term, trunc, _ = env.step(a)
            times.append(time.perf_counter() - t)
            if term or trunc:
                break
    finally:
        if capture is not None:
            del raw.step  # back to the class's method
    return times


def _timed_stock_steps(env: Any, snap: Any, vectors: list[np.ndarray]) -> list[float]:
    env.scene.restore(snap)
    raw, times = env.scene.env, []
    for v in vectors:
        t = time.perf_counter()
        raw.step(v)
        times.append(time.perf_counter() - t)
    return times


def throughput(name: str, ts: float, steps: int, rounds: int, seed: int) -> dict[str, float]:
    """Median steps/s over interleaved rounds of stock robosuite and our env (both impls)."""
    slow, fast = _env(name, ts, "robosuite"), _env(name, ts, "fast")
    rng = np.random.default_rng(seed)
    dim = slow.action_space.shape[0]
    res: dict[str, list[float]] = {"stock": [], "env_robosuite": [], "env_fast": []}
    episode = 0
    for _ in range(rounds):
        busy = dict.fromkeys(res, 0.0)
        done = 0
        while done < steps:
            snap = _start(slow, int(rng.integers(1 << 30)))
            actions = rng.uniform(-1, 1, (_episode_len(slow), dim)).astype(np.float32)
            vectors: list[np.ndarray] = []
            runs: list[tuple[str, Callable[[], list[float]]]] = [
                ("env_robosuite", functools.partial(_timed_env_steps, slow, snap, actions, vectors)),
                ("stock", functools.partial(_timed_stock_steps, slow, snap, vectors)),
                ("env_fast", functools.partial(_timed_env_steps, fast, snap, actions, None)),
            ]
            k = episode % 3  # rotate who runs first; stock always after the run it replays
            order = runs if k == 0 else [runs[2], runs[0], runs[1]] if k == 1 else [runs[0], runs[2], runs[1]]
            times = {key: run() for key, run in order}
            n = min(len(t) for t in times.values())  # the same steps of the same trajectory
            for key, t in times.items():
                busy[key] += sum(t[:n])
            done += n
            episode += 1
        for key in res:
            res[key].append(done / busy[key])
    slow.close()
    fast.close()
    return {k: statistics.median(v) for k, v in res.items()}


@contextmanager
def _timers(env: Any) -> Iterator[dict[str, float]]:
    """Accumulates seconds spent in MuJoCo's step halves, in the controller step (robosuite's
    ``env.step`` or ours) and in the env's step as a whole."""
    acc = {"physics": 0.0, "control_step": 0.0, "world_state": 0.0}
    step1, step2 = mujoco.mj_step1, mujoco.mj_step2
    scene = env.scene

    def timed(fn: Any, key: str) -> Any:
        def wrapper(*args: Any) -> Any:
            t = time.perf_counter()
            out = fn(*args)
            acc[key] += time.perf_counter() - t
            return out

        return wrapper

    mujoco.mj_step1, mujoco.mj_step2 = timed(step1, "physics"), timed(step2, "physics")
    # The fast controller is rebuilt with the model (a scene whose objects vary rebuilds on
    # every seeded reset): time its class's step; robosuite's env object lives on.
    fast_step = FastControl.step
    FastControl.step = timed(fast_step, "control_step")  # type: ignore[method-assign]
    if scene._control is None:
        scene.env.step = timed(scene.env.step, "control_step")
    scene._refresh = timed(scene._refresh, "world_state")
    try:
        yield acc
    finally:
        mujoco.mj_step1, mujoco.mj_step2 = step1, step2
        FastControl.step = fast_step  # type: ignore[method-assign]
        if scene._control is None:
            del scene.env.step
        del scene._refresh


def profile(name: str, ts: float, impl: ControllerImpl, steps: int, seed: int) -> dict[str, float]:
    """Shares of a step: physics, controller (control step minus physics), ours (the rest)."""
    env = _env(name, ts, impl)
    rng = np.random.default_rng(seed)
    dim = env.action_space.shape[0]
    total = physics = control = world = 0.0
    done = 0
    with _timers(env) as acc:
        while done < steps:
            env.reset(seed=int(rng.integers(1 << 30)))
            for a in rng.uniform(-1, 1, (_episode_len(env), dim)).astype(np.float32):
                p0, c0, w0 = acc["physics"], acc["control_step"], acc["world_state"]  # steps, not resets
                t = time.perf_counter()
                _, _, term, trunc, _ = env.step(a)
                total += time.perf_counter() - t
                physics += acc["physics"] - p0
                control += acc["control_step"] - c0
                world += acc["world_state"] - w0
                done += 1
                if term or trunc:
                    break
    env.close()
    return {
        "physics": physics / total,
        "controller": (control - physics) / total,
        "ours": (total - control) / total,
        "world_state": world / total,
        "observation_reward_rest": (total - control - world) / total,
        "steps_per_s": done / total,
    }


def reset_times(name: str, ts: float, impl: ControllerImpl, n: int, seed: int) -> dict[str, float]:
    """Milliseconds per soft reset (the env's unseeded reset) and per snapshot restore."""
    env = _env(name, ts, impl)
    env.reset(seed=seed)
    snap = env.scene.snapshot()
    t = time.perf_counter()
    for _ in range(n):
        env.reset()
    soft = (time.perf_counter() - t) / n
    t = time.perf_counter()
    for _ in range(n):
        env.scene.restore(snap)
    restore = (time.perf_counter() - t) / n
    env.close()
    return {"soft_reset_ms": 1e3 * soft, "restore_ms": 1e3 * restore}


def decisions(impl: ControllerImpl, n: int, seed: int) -> dict[str, float]:
    """High-level decisions/s on table_assembly: the shipped skills, uniformly random valid
    choices, ``n`` decisions (episodes restart when they end)."""
    spec = with_controller_impl(load_task_spec(Path("tasks/table_assembly.yaml")), impl)
    env = HighLevelEnv(spec, actors="skills")
    rng = np.random.default_rng(seed)
    env.reset(seed=seed)
    env.step(int(np.flatnonzero(env.action_masks())[0]))  # untimed: compiles the fast kernel
    env.reset(seed=seed)
    busy, low = 0.0, 0
    for _ in range(n):
        valid = np.flatnonzero(env.action_masks())
        t = time.perf_counter()
        _, _, term, trunc, info = env.step(int(rng.choice(valid)))
        busy += time.perf_counter() - t
        low += int(info.get("low_level_steps", 0))
        if term or trunc:
            env.reset(seed=int(rng.integers(1 << 30)))
    env.close()
    return {"decisions_per_s": n / busy, "low_level_steps": low, "decisions": n}


def main() -> None:
    """Runs the benchmark and writes its results."""
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--steps", type=int, default=1000, help="steps per round")
    ap.add_argument("--rounds", type=int, default=5)
    ap.add_argument("--profile-steps", type=int, default=600)
    ap.add_argument("--decisions", type=int, default=40, help="high-level decisions per implementation")
    ap.add_argument("--scenes", nargs="*", default=list(SCENES))
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args()
    payload: dict[str, Any] = {
        "steps_per_round": args.steps,
        "rounds": args.rounds,
        "seed": args.seed,
        "actions": "uniform random in [-1, 1]",
        "scenes": {},
    }
    rows, split_rows = [], []
    for name in args.scenes:
        payload["scenes"][name] = {}
        for ts in TIMESTEPS:
            r = throughput(name, ts, args.steps, args.rounds, args.seed)
            prof = {impl: profile(name, ts, impl, args.profile_steps, args.seed) for impl in IMPLS}
            resets = {impl: reset_times(name, ts, impl, 20, args.seed) for impl in IMPLS}
            speedup = r["env_fast"] / r["stock"]
            payload["scenes"][name][str(ts)] = {**r, "speedup": speedup, "profile": prof, "reset": resets}
            rows.append(
                [
                    name,
                    f"{ts:g} s",
                    f"{r['stock']:.0f}",
                    f"{r['env_robosuite']:.0f}",
                    f"{r['env_fast']:.0f}",
                    f"**{speedup:.2f}×**",
                    f"{resets['robosuite']['soft_reset_ms']:.1f} / {resets['fast']['soft_reset_ms']:.1f}",
                    f"{resets['robosuite']['restore_ms']:.2f} / {resets['fast']['restore_ms']:.2f}",
                ]
            )
            for impl in IMPLS:
                p = prof[impl]
                split_rows.append(
                    [
                        name,
                        f"{ts:g} s",
                        impl,
                        f"{p['physics']:.0%}",
                        f"{p['controller']:.0%}",
                        f"{p['ours']:.0%}",
                        f"{p['world_state']:.0%}",
                        f"{p['observation_reward_rest']:.0%}",
                    ]
                )
            print(rows[-1], flush=True)
    if "reach" in payload["scenes"]:
        payload["speedup"] = {str(ts): payload["scenes"]["reach"][str(ts)]["speedup"] for ts in TIMESTEPS}
    hl = {impl: decisions(impl, args.decisions, args.seed) for impl in IMPLS} if args.decisions else {}
    payload["high_level_table_assembly"] = hl
    table = "## Simulation throughput (env steps/s, one process, random actions)\n\n" + md_table(
        [
            "scene",
            "sim timestep",
            "stock robosuite",
            "our env, robosuite controller",
            "our env, fast",
            "fast vs stock",
            "soft reset ms (robosuite / fast)",
            "restore ms (robosuite / fast)",
        ],
        rows,
    )
    table += (
        f"\nMedian of {args.rounds} interleaved rounds of {args.steps} steps each, Panda, 20 Hz, uniformly "
        "random actions, identical trajectories (one start snapshot per episode; robosuite is handed the "
        "very controller vectors our env gave it; which runs first rotates). Our env: `SkillEnv` (reach) "
        "or the flat `TaskEnv` (kitchen, table_assembly), i.e. controller plus WorldState, observation "
        "and reward.\n\n### Where a step's time goes\n\n"
        + md_table(
            [
                "scene",
                "sim timestep",
                "controller_impl",
                "physics",
                "controller",
                "ours",
                "of which WorldState",
                "of which observation, reward, rest",
            ],
            split_rows,
        )
        + "\nPhysics: `mj_step1` + `mj_step2`; controller: the rest of the control step (robosuite's "
        "`env.step`, or ours); ours: WorldState, observation, reward and bookkeeping. From a separate, "
        f"instrumented pass of {args.profile_steps} steps per row.\n"
    )
    if hl:
        table += (
            "\n### High-level decisions on table_assembly (shipped skills, random valid choices)\n\n"
            + md_table(
                ["controller_impl", "decisions/s", "decisions", "low-level steps"],
                [
                    [k, f"{v['decisions_per_s']:.2f}", v["decisions"], v["low_level_steps"]]
                    for k, v in hl.items()
                ],
            )
        )
        ratio = hl["fast"]["decisions_per_s"] / hl["robosuite"]["decisions_per_s"]
        payload["high_level_speedup"] = ratio
        table += f"\nfast vs robosuite: {ratio:.2f}×\n"
    write_results("sim_throughput", payload, table)


if __name__ == "__main__":
    main()
