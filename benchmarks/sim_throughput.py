"""Env steps/s: stock robosuite vs our scene vs SkillEnv, at sim timesteps 0.002 s and 0.005 s.

Also measures whether reach still succeeds at the coarser timestep (oracle, and the shipped
policy if there is one). Run: ``.venv/bin/python -m benchmarks.sim_throughput``.
Writes ``benchmarks/results/sim_throughput.{json,md}``.
"""

from __future__ import annotations

import argparse
import statistics
import time
from pathlib import Path
from typing import Any

import numpy as np

from benchmarks.common import md_table, write_results
from skillchain.seeding import Stream, seeds
from skillchain.sim import robosuite_setup
from skillchain.sim.scene import _controller_config
from skillchain.skills.actors import oracle_actor, policy_actor
from skillchain.skills.env import SkillEnv
from skillchain.skills.evaluate import run_episodes
from skillchain.skills.library import LIBRARY, load_policy
from skillchain.skills.spec import SkillSpec, load_skill_spec

SPEC = Path("skills/reach.yaml")


def _with_timestep(spec: SkillSpec, ts: float) -> SkillSpec:
    return spec.model_copy(update={"scene": spec.scene.model_copy(update={"sim_timestep": ts})})


def _lift_rate(lift: Any, n: int, episode: int, rng: np.random.Generator) -> float:
    """Steps/s of stock robosuite Lift (random actions, a reset every ``episode`` steps, untimed)."""
    busy = 0.0
    for i, a in enumerate(rng.uniform(-1, 1, (n, 4))):
        if i % episode == 0:
            lift.reset()
        t = time.perf_counter()
        lift.step(a)
        busy += time.perf_counter() - t
    return n / busy


def _raw_steps(env: SkillEnv, snap: Any, actions: np.ndarray) -> list[float]:
    """Per-step times of the robosuite env's own step, from ``snap`` with ``actions``."""
    env.scene.restore(snap)
    times = []
    for a in actions:
        ctrl = np.concatenate([a, [-1.0]])
        t = time.perf_counter()
        env.scene.env.step(ctrl)
        times.append(time.perf_counter() - t)
    return times


def _our_steps(env: SkillEnv, snap: Any, actions: np.ndarray) -> tuple[float, int]:
    """Time and count of SkillEnv steps from ``snap`` with ``actions`` (until it terminates)."""
    env.reset(options={"snapshot": snap})
    busy, steps = 0.0, 0
    for a in actions:
        t = time.perf_counter()
        _, _, term, trunc, _ = env.step(a)
        busy += time.perf_counter() - t
        steps += 1
        if term or trunc:
            break
    return busy, steps


def _paired_rates(env: SkillEnv, n: int, rng: np.random.Generator) -> tuple[float, float]:
    """Steps/s of SkillEnv.step and of the same robosuite env stepped directly, on identical
    trajectories: each episode starts from the same snapshot and replays the same actions, so
    the physics work is equal and the difference is our overhead. Which of the two runs first
    alternates per episode, so cache warmth favours neither. Resets are not timed."""
    busy_ours = busy_raw = 0.0
    done = episode = 0
    while done < n:
        env.reset(seed=int(rng.integers(1 << 30)))
        snap = env.scene.snapshot()
        actions = rng.uniform(-1, 1, (env.skill_spec.max_steps, 3)).astype(np.float32)
        if episode % 2:
            raw = _raw_steps(env, snap, actions)
            ours, steps = _our_steps(env, snap, actions)
        else:
            ours, steps = _our_steps(env, snap, actions)
            raw = _raw_steps(env, snap, actions)
        busy_ours += ours
        busy_raw += sum(raw[:steps])  # the same steps of the same trajectory
        done += steps
        episode += 1
    return done / busy_ours, done / busy_raw


def throughput(spec: SkillSpec, ts: float, steps: int, rounds: int) -> dict[str, float]:
    """Median steps/s over interleaved rounds for the three ways of stepping the same sim."""
    import robosuite as suite

    s = _with_timestep(spec, ts)
    robosuite_setup.configure(ts)
    lift = suite.make(
        "Lift",
        robots="Panda",
        controller_configs=_controller_config(s.scene),
        has_renderer=False,
        has_offscreen_renderer=False,
        use_camera_obs=False,
        ignore_done=True,
        hard_reset=False,
        control_freq=s.scene.control_freq,
        horizon=10**9,
    )
    env = SkillEnv(s)
    rng = np.random.default_rng(0)
    res: dict[str, list[float]] = {"robosuite_lift": [], "robosuite_scene": [], "skill_env": []}
    for _ in range(rounds):  # interleaved so drift in machine load hits all three alike
        res["robosuite_lift"].append(_lift_rate(lift, steps, s.max_steps, rng))
        ours, raw = _paired_rates(env, steps, rng)
        res["skill_env"].append(ours)
        res["robosuite_scene"].append(raw)
    lift.close()
    env.close()
    return {k: statistics.median(v) for k, v in res.items()}


def success(spec: SkillSpec, ts: float, episodes: int) -> dict[str, Any]:
    """Reach success (oracle and shipped policy) at sim timestep ``ts``."""
    env = SkillEnv(_with_timestep(spec, ts))
    ep_seeds = seeds(Stream.HELD_OUT, 0, episodes)
    out: dict[str, Any] = {
        "oracle": run_episodes(env, oracle_actor, ep_seeds, name="oracle", seed=0).success_rate
    }
    if (LIBRARY / "reach" / "policy.zip").exists():
        model, _ = load_policy(LIBRARY / "reach", spec, env)
        out["policy"] = run_episodes(env, policy_actor(model), ep_seeds, name="policy", seed=0).success_rate
    env.close()
    return out


def main() -> None:
    """Runs the benchmark and writes its results."""
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--steps", type=int, default=1000, help="steps per round")
    ap.add_argument("--rounds", type=int, default=5)
    ap.add_argument("--episodes", type=int, default=100, help="episodes per success measurement")
    args = ap.parse_args()
    spec = load_skill_spec(SPEC)
    rows, payload = (
        [],
        {
            "steps_per_round": args.steps,
            "rounds": args.rounds,
            "episodes": args.episodes,
            "seed_stream": "HELD_OUT seed 0",
            "timesteps": {},
        },
    )
    for ts in (0.002, 0.005):
        r = throughput(spec, ts, args.steps, args.rounds)
        ok = success(spec, ts, args.episodes)
        overhead = 1 - r["skill_env"] / r["robosuite_scene"]
        payload["timesteps"][str(ts)] = {**r, "skill_env_overhead": overhead, "reach_success": ok}
        rows.append(
            [
                f"{ts:g} s",
                f"{r['robosuite_lift']:.0f}",
                f"{r['robosuite_scene']:.0f}",
                f"{r['skill_env']:.0f}",
                f"{overhead:+.1%}",
                f"{ok['oracle']:.0%}",
                f"{ok['policy']:.0%}" if "policy" in ok else "n/a",
            ]
        )
        print(rows[-1], flush=True)
    table = "## Simulation throughput (env steps/s, one process, random actions)\n\n" + md_table(
        [
            "sim timestep",
            "robosuite Lift",
            "robosuite (our scene)",
            "SkillEnv",
            "SkillEnv overhead",
            f"reach oracle ({args.episodes} ep)",
            f"reach policy ({args.episodes} ep)",
        ],
        rows,
    )
    table += (
        f"\nMedian of {args.rounds} interleaved rounds of {args.steps} steps; Panda, OSC_POSITION, "
        "20 Hz, random actions, resets untimed. Overhead: SkillEnv.step vs the same robosuite env's "
        "step on identical trajectories (same start snapshot, same actions, which runs first alternating), "
        "so it is the cost of our "
        "WorldState, reward, observation and bookkeeping. Lift: stock robosuite, for scale.\n"
    )
    write_results("sim_throughput", payload, table)


if __name__ == "__main__":
    main()
