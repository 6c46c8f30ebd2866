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
from skillchain.skills.env import SkillEnv
from skillchain.skills.evaluate import oracle_policy, run_episodes, sb3_policy
from skillchain.skills.library import LIBRARY, load_policy
from skillchain.skills.spec import SkillSpec, load_skill_spec

SPEC = Path("skills/reach.yaml")


def _with_timestep(spec: SkillSpec, ts: float) -> SkillSpec:
    return spec.model_copy(update={"scene": spec.scene.model_copy(update={"sim_timestep": ts})})


def _rate(step: Any, n: int, rng: np.random.Generator, dim: int) -> float:
    actions = rng.uniform(-1, 1, (n, dim))
    t = time.perf_counter()
    for a in actions:
        step(a)
    return n / (time.perf_counter() - t)


def _skill_env_rate(env: SkillEnv, n: int, rng: np.random.Generator) -> float:
    """Steps/s of SkillEnv.step alone (resets excluded, as the raw envs never reset)."""
    env.reset(seed=int(rng.integers(1 << 30)))
    busy, done = 0.0, 0
    while done < n:
        a = rng.uniform(-1, 1, 3).astype(np.float32)
        t = time.perf_counter()
        _, _, term, trunc, _ = env.step(a)
        busy += time.perf_counter() - t
        done += 1
        if term or trunc:
            env.reset(seed=int(rng.integers(1 << 30)))
    return n / busy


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
    lift.reset()
    env = SkillEnv(s)
    env.reset(seed=0)
    rng = np.random.default_rng(0)
    res: dict[str, list[float]] = {"robosuite_lift": [], "robosuite_scene": [], "skill_env": []}
    for _ in range(rounds):  # interleaved so drift in machine load hits all three alike
        res["robosuite_lift"].append(_rate(lift.step, steps, rng, 4))
        res["robosuite_scene"].append(_rate(env.scene.env.step, steps, rng, 4))
        res["skill_env"].append(_skill_env_rate(env, steps, rng))
    lift.close()
    env.close()
    return {k: statistics.median(v) for k, v in res.items()}


def success(spec: SkillSpec, ts: float, episodes: int) -> dict[str, Any]:
    """Reach success (oracle and shipped policy) at sim timestep ``ts``."""
    env = SkillEnv(_with_timestep(spec, ts))
    ep_seeds = seeds(Stream.HELD_OUT, 0, episodes)
    out: dict[str, Any] = {
        "oracle": run_episodes(env, oracle_policy, ep_seeds, name="oracle", seed=0).success_rate
    }
    if (LIBRARY / "reach" / "policy.zip").exists():
        model, _ = load_policy(LIBRARY / "reach", spec, env)
        out["policy"] = run_episodes(env, sb3_policy(model), ep_seeds, name="policy", seed=0).success_rate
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
        "20 Hz. Overhead is SkillEnv vs the same robosuite env stepped directly; SkillEnv also "
        "computes the WorldState, reward and observation.\n"
    )
    write_results("sim_throughput", payload, table)


if __name__ == "__main__":
    main()
