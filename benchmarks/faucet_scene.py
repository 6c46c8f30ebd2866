"""The faucet scene: simulation speed against the water's particle count and the timestep, where
the water lands, and MuJoCo's warnings over many episodes.

Run: ``.venv/bin/python -m benchmarks.faucet_scene [--episodes 1000] [--workers 2]``. Writes
``benchmarks/results/faucet_scene.{json,md,png}``.

1. **Speed.** The ``fill`` skill's scene (skills/fill.yaml: a faucet, the counter under its
   spout, a cup on it) with ``count`` particles of 1 cm in its reservoir (0, 8, 16, 24, 32) at
   two timesteps (0.002 and 0.005 s; 20 control steps per second either way): the valve is
   turned open at the start and held there, the hand at rest, for 8 s of simulated time
   (160 control steps: the reservoir empties at 6 per second and the water settles). Control
   steps per second of wall time over the whole run, side by side in one process.
2. **Landing.** In the same runs, every released particle is followed: *in the cup* once inside
   its cylinder; *tunnelled* if it leaves the cup while below its rim (through a wall or the
   floor); *missed* if it ends outside.
3. **Stability.** ``--episodes`` episodes of the fill skill env as its oracle plays them (the
   faucet opened by open_hinge's oracle, then the wait until the cup is 80% full): MuJoCo's
   warnings of every kind counted, the episodes the scene found unstable, and fill's success.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from benchmarks.common import RESULTS, md_table, write_results

ROOT = Path(__file__).resolve().parents[1]
SPEC = ROOT / "skills" / "fill.yaml"
COUNTS = (0, 8, 16, 24, 32)
TIMESTEPS = (0.002, 0.005)
SIM_SECONDS = 8.0


def _scene_spec(count: int, timestep: float) -> Any:
    from skillchain.skills.spec import load_skill_spec

    scene = load_skill_spec(SPEC).scene
    water = scene.particles[0].model_copy(update={"count": max(count, 1)})
    return scene.model_copy(
        update={"sim_timestep": timestep, "particles": (water,) if count else (), "robot_init_noise": 0.0}
    )


def speed_run(count: int, timestep: float, seed: int = 0) -> dict[str, Any]:
    """One run of the speed and landing measurement (see the module)."""
    from skillchain.sim.scene import Scene

    scene = Scene(_scene_spec(count, timestep))
    try:
        state = scene.reset(np.random.default_rng(seed), reseeded=True)
        model = scene.env.sim.model
        valve = model.get_joint_qpos_addr("faucet_valve")
        data = scene.env.sim.data._data
        data.qpos[valve] = 1.3
        steps = round(SIM_SECONDS * scene.spec.control_freq)
        was_in = np.zeros(count, dtype=bool)
        entered = np.zeros(count, dtype=bool)
        tunnelled = 0
        contacts = []
        rim = float(state.objects["mug"].pos[2] + state.extents["mug"][2])
        start = time.perf_counter()
        for _ in range(steps):
            state = scene.step(np.zeros(4))
            contacts.append(int(data.ncon))
            if count:
                pts = state.particles["water"]
                inside = state.points_inside(pts, "mug")
                rim = float(state.objects["mug"].pos[2] + state.extents["mug"][2])
                left_low = was_in & ~inside & (pts[:, 2] < rim)
                tunnelled += int(left_low.sum())
                entered |= inside
                was_in = inside
        wall = time.perf_counter() - start
        released = scene._flows[0].released if count else 0
        return {
            "count": count,
            "timestep": timestep,
            "control_steps": steps,
            "steps_per_s": steps / wall,
            "mean_contacts": float(np.mean(contacts)),
            "released": int(released),
            "in_cup": int(was_in.sum()),
            "entered": int(entered.sum()),
            "tunnelled": tunnelled,
            "missed": int(released - was_in.sum()),
            "fill": float(state.fill("mug")) if count else 0.0,
            "warnings": int(sum(w.number for w in data.warning)),
        }
    finally:
        scene.close()


class StabilityWorker:
    """Plays the fill skill env's episodes with its oracle and counts MuJoCo's warnings."""

    def __init__(self) -> None:
        from skillchain.skills.env import SkillEnv
        from skillchain.skills.spec import load_skill_spec

        self.env = SkillEnv(load_skill_spec(SPEC))

    def run(self, seed: int) -> dict[str, Any]:
        """One episode: success, steps, warnings by kind, whether the scene found it unstable."""
        from skillchain.sim.scene import Scene

        env = self.env
        env.reset(seed=seed)
        scene = env.scene
        assert isinstance(scene, Scene)  # built by the env itself, with MuJoCo
        data = scene.env.sim.data._data
        before = np.array([w.number for w in data.warning])
        unstable = False
        for _ in range(env.skill_spec.max_steps):
            _, _, term, trunc, _ = env.step(env.active_skill.oracle(env.state))
            unstable |= bool(env.state.sim_unstable)
            if term or trunc:
                break
        after = np.array([w.number for w in data.warning])
        return {
            "seed": seed,
            "success": bool(env.active_skill.succeeded(env.state)),
            "warnings": (after - before).tolist(),
            "unstable": unstable,
        }

    def close(self) -> None:
        """Frees the env."""
        self.env.close()


def stability(episodes: int, workers: int) -> dict[str, Any]:
    """Runs :class:`StabilityWorker` on ``episodes`` held-out seeds (``workers`` at a time)."""
    import mujoco

    from skillchain.parallel import Parallel, map_seeds
    from skillchain.seeding import Stream
    from skillchain.seeding import seeds as stream_seeds

    seeds = stream_seeds(Stream.HELD_OUT, 0, episodes)
    start = time.perf_counter()
    mapped = map_seeds(StabilityWorker, seeds, Parallel(workers=workers).check(), desc="faucet episodes")
    rows = mapped.results
    names = [mujoco.mjtWarning(i).name for i in range(len(rows[0]["warnings"]))]
    totals = np.sum([r["warnings"] for r in rows], axis=0)
    return {
        "episodes": episodes,
        "workers": workers,
        "seed_stream": "HELD_OUT 0",
        "success_rate": float(np.mean([r["success"] for r in rows])),
        "unstable_episodes": int(sum(r["unstable"] for r in rows)),
        "warnings": {n: int(t) for n, t in zip(names, totals, strict=True) if t},
        "warnings_total": int(totals.sum()),
        "wall_time_s": round(time.perf_counter() - start, 1),
    }


def _plot(runs: list[dict[str, Any]], path: Path) -> None:
    fig, ax = plt.subplots(figsize=(6, 4))
    for dt in TIMESTEPS:
        pts = [r for r in runs if r["timestep"] == dt]
        ax.plot([r["count"] for r in pts], [r["steps_per_s"] for r in pts], "o-", label=f"timestep {dt:g} s")
    ax.set_xlabel("water particles in the reservoir")
    ax.set_ylabel("control steps / s (wall)")
    ax.set_yscale("log")
    ax.set_title("Faucet scene: speed against the water")
    ax.grid(True, alpha=0.3)
    ax.legend()
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def main() -> None:
    """Runs the benchmark and writes its results."""
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--episodes", type=int, default=1000, help="episodes of the stability count")
    ap.add_argument("--workers", type=int, default=1, help="parallel workers for the stability count")
    ap.add_argument("--results", type=Path, default=RESULTS)
    args = ap.parse_args()
    runs = [speed_run(c, dt) for dt in TIMESTEPS for c in COUNTS]
    for r in runs:
        print(r)
    stable = stability(args.episodes, args.workers)
    print(stable)
    base = {
        dt: next(r["steps_per_s"] for r in runs if r["timestep"] == dt and r["count"] == 0)
        for dt in TIMESTEPS
    }
    rows = [
        [
            f"{r['timestep']:g}",
            r["count"],
            f"{r['steps_per_s']:.0f}",
            f"{r['steps_per_s'] / base[r['timestep']]:.2f}",
            f"{r['mean_contacts']:.0f}",
            f"{r['in_cup']} / {r['released']}",
            r["tunnelled"],
            r["missed"],
            f"{r['fill']:.2f}",
            r["warnings"],
        ]
        for r in runs
    ]
    table = (
        "## Faucet scene: speed, landing, stability\n\n"
        + md_table(
            [
                "timestep (s)",
                "particles",
                "control steps / s",
                "vs no water",
                "contacts (mean)",
                "in the cup / released",
                "tunnelled",
                "missed",
                "fill",
                "warnings",
            ],
            rows,
        )
        + f"\n\nEach run: the valve held open for {SIM_SECONDS:g} s of simulated time "
        "(20 control steps per second) into the cup under the spout, the hand at rest; the same "
        "process, one run after another. *Tunnelled*: left the cup below its rim; *missed*: "
        "released and not in the cup at the end.\n\n"
        f"**Stability**: {stable['episodes']} episodes of the fill skill env (open_hinge's and fill's "
        f"oracles, seed stream {stable['seed_stream']}): {stable['warnings_total']} MuJoCo warnings"
        f"{' ' + str(stable['warnings']) if stable['warnings'] else ''}, {stable['unstable_episodes']} "
        "unstable episodes; fill succeeded in "
        f"{stable['success_rate']:.1%}.\n\n![speed against the water](faucet_scene.png)\n"
    )
    args.results.mkdir(parents=True, exist_ok=True)
    _plot(runs, args.results / "faucet_scene.png")
    write_results("faucet_scene", {"speed": runs, "stability": stable}, table, args.results)


if __name__ == "__main__":
    main()
