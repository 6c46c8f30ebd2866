"""ALP-GMM vs uniform task sampling on reach's success radius, at the same env-step budget.

Run: ``.venv/bin/python -m benchmarks.alp_gmm_reach [--seeds 0 1 2] [--timesteps 15000]``.
Each (condition, seed) is a ``train_skill`` run of reach with ``--curriculum`` (ALP-GMM, or the
same spec with ``random_fraction: 1.0``: uniform sampling) in ``runs/bench/alp_gmm/``, resumed
if interrupted. Final success is measured on held-out episodes over a fixed grid of
tolerances spanning the task space. Writes ``benchmarks/results/alp_gmm_reach.{json,md}``.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import Any

import yaml

from benchmarks.common import RESULTS, md_table, write_results
from skillchain import checkpoints
from skillchain.seeding import Stream, seeds
from skillchain.skills.env import SkillEnv
from skillchain.skills.evaluate import run_episodes, sb3_policy
from skillchain.skills.library import load_policy
from skillchain.skills.spec import load_skill_spec
from skillchain.skills.train import train_skill

ROOT = Path(__file__).resolve().parents[1]
GRID = (0.003, 0.005, 0.01, 0.02, 0.03)


def _spec_file(out: Path, timesteps: int) -> Path:
    """reach.yaml with a short final evaluation (the grid evaluation below is the measure)."""
    data = yaml.safe_load((ROOT / "skills" / "reach.yaml").read_text())
    data["train"].update(timesteps=timesteps, final_eval_episodes=20, eval_every=timesteps // 4)
    path = out / "reach_bench.yaml"
    out.mkdir(parents=True, exist_ok=True)
    path.write_text(yaml.safe_dump(data))
    return path


def _curriculum_file(out: Path, uniform: bool) -> Path:
    data = yaml.safe_load((ROOT / "curricula" / "alp_gmm_reach_bench.yaml").read_text())
    if uniform:
        data["random_fraction"] = 1.0
    path = out / ("uniform.yaml" if uniform else "alp_gmm.yaml")
    path.write_text(yaml.safe_dump(data))
    return path


def _grid_success(run: Path, spec_path: Path, episodes: int) -> dict[str, float]:
    base = yaml.safe_load(spec_path.read_text())
    # The policy's card matches the training spec; the grid specs differ only in the tolerance.
    train_env = SkillEnv(load_skill_spec(spec_path))
    model, _ = load_policy(run, load_skill_spec(spec_path), train_env)
    train_env.close()
    out = {}
    for k, tol in enumerate(GRID):
        data = {**base, "params": {**base.get("params", {}), "tolerance": tol}}
        path = run / f"eval_tol{k}.yaml"
        path.write_text(yaml.safe_dump(data))
        spec = load_skill_spec(path)
        env = SkillEnv(spec)
        res = run_episodes(env, sb3_policy(model), seeds(Stream.HELD_OUT, 0, episodes), name=str(run), seed=0)
        env.close()
        out[f"{tol:g}"] = res.success_rate
    return out


def main() -> None:
    """Trains each (condition, seed) and measures success over the tolerance grid."""
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2])
    ap.add_argument("--timesteps", type=int, default=15_000)
    ap.add_argument("--episodes", type=int, default=40, help="held-out episodes per grid tolerance")
    ap.add_argument("--out", type=Path, default=ROOT / "runs" / "bench" / "alp_gmm")
    ap.add_argument("--table-only", action="store_true", help="rewrite the table from the JSON, run nothing")
    args = ap.parse_args()
    if args.table_only:
        data = json.loads((RESULTS / "alp_gmm_reach.json").read_text())
        demos = data.get("demos", load_skill_spec(ROOT / "skills" / "reach.yaml").train.demos)
        _write(data["results"], data["timesteps"], data.get("episodes", args.episodes), demos)
        return
    spec_path = _spec_file(args.out, args.timesteps)
    results: list[dict[str, Any]] = []
    for seed in args.seeds:
        for cond in ("alp_gmm", "uniform"):
            run = args.out / f"{cond}-s{seed}"
            if not (run / "card.json").exists():
                resume = bool(checkpoints.candidates(run / "checkpoints"))
                train_skill(
                    load_skill_spec(spec_path),
                    spec_path,
                    run,
                    seed=seed,
                    resume=resume,
                    curriculum=None if resume else _curriculum_file(args.out, cond == "uniform"),
                    progress=False,
                )
            grid = _grid_success(run, spec_path, args.episodes)
            card = json.loads((run / "card.json").read_text())
            results.append(
                {
                    "condition": cond,
                    "seed": seed,
                    "grid_success": grid,
                    "mean_success": sum(grid.values()) / len(grid),
                    "env_steps": card["env_steps"],
                    "wall_time_s": card["wall_time_s"],
                    "run": str(run),
                }
            )
            print(cond, seed, results[-1]["mean_success"], grid, flush=True)
    _write(results, args.timesteps, args.episodes, load_skill_spec(spec_path).train.demos)


def _mean_training_tolerance(run: Path) -> float | None:
    """Mean tolerance the teacher gave over the whole run (from its ``curriculum.jsonl``)."""
    log = run / "curriculum.jsonl"
    if not log.exists():
        return None
    rows = [json.loads(x) for x in log.read_text().splitlines() if x]
    vals = [r["task_mean/skill.tolerance"] for r in rows if "task_mean/skill.tolerance" in r]
    return sum(vals) / len(vals) if vals else None


def _write(results: list[dict[str, Any]], timesteps: int, episodes: int, demos: int) -> None:
    for r in results:
        if r.get("mean_training_tolerance") is None and Path(r["run"]).exists():
            r["mean_training_tolerance"] = _mean_training_tolerance(Path(r["run"]))
    rows = []
    for r in results:
        tol = r.get("mean_training_tolerance")
        rows.append(
            [
                r["condition"],
                r["seed"],
                *(f"{v:.0%}" for v in r["grid_success"].values()),
                f"{r['mean_success']:.1%}",
                f"{tol * 1000:.1f} mm" if tol is not None else "—",
            ]
        )
    means = {}
    for cond in ("alp_gmm", "uniform"):
        mine = [r["mean_success"] for r in results if r["condition"] == cond]
        means[cond] = sum(mine) / len(mine)
        rows.append(
            [f"**{cond} mean**", f"{len(mine)} seeds", *[""] * len(GRID), f"**{means[cond]:.1%}**", ""]
        )
    by_seed = {(r["condition"], r["seed"]): r["mean_success"] for r in results}
    paired = [by_seed[("alp_gmm", s)] - by_seed[("uniform", s)] for c, s in by_seed if c == "alp_gmm"]
    wins = sum(d > 0 for d in paired)
    table = "## ALP-GMM vs uniform sampling of reach's tolerance\n\n" + md_table(
        [
            "teacher",
            "seed",
            *(f"tol {t * 1000:g} mm" for t in GRID),
            "mean over grid",
            "mean training tolerance",
        ],
        rows,
    )
    table += (
        f"\nALP-GMM − uniform, paired by seed: {', '.join(f'{d:+.1%}' for d in paired)} "
        f"(mean {sum(paired) / len(paired):+.1%}; ALP-GMM higher on {wins} of {len(paired)} seeds).\n"
        f"\n{timesteps:,} env steps per run (SAC + {demos} oracle demos); held-out success, "
        f"{episodes} episodes per tolerance. Spec: `curricula/alp_gmm_reach_bench.yaml` "
        "(uniform: the same with `random_fraction: 1.0`).\n"
    )
    write_results(
        "alp_gmm_reach",
        {
            "grid": list(GRID),
            "timesteps": timesteps,
            "episodes": episodes,
            "demos": demos,
            "results": results,
        },
        table,
    )


if __name__ == "__main__":
    main()
