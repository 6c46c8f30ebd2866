"""ALP-GMM vs uniform task sampling on a reach parameter, at the same env-step budget.

Run: ``.venv/bin/python -m benchmarks.alp_gmm_reach [--experiment {tolerance,height}]
[--seeds 0 1 2] [--timesteps 15000] [--workers 2]``. Each (condition, seed) is a ``train-skill``
run of reach with ``--curriculum`` (ALP-GMM, or the same spec with ``random_fraction: 1.0``:
uniform sampling), run as a ``skillchain sweep`` (``--workers`` at a time, on Ray) in
``runs/bench/alp_gmm[_<experiment>]/curriculum=<condition>-s<seed>``: a finished run is skipped,
an interrupted one resumes. Final success is measured on held-out
episodes over a fixed grid spanning the task space, next to the oracle's on the same grid.

Experiments: ``tolerance`` (the success radius, 3-30 mm; every value learnable) writes
``benchmarks/results/alp_gmm_reach.{json,md}``; ``height`` (the target raised 0-1.2 m above its
usual range: the top third lies outside the arm's workspace, the bottom is easy, the setting
ALP-GMM is for) writes ``alp_gmm_reach_height.{json,md}``.
"""

from __future__ import annotations

import argparse
import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import yaml

from benchmarks.common import RESULTS, md_table, repo_relative, sweep, write_results
from skillchain.seeding import Stream, seeds
from skillchain.skills.actors import Actor, oracle_actor, policy_actor
from skillchain.skills.env import SkillEnv
from skillchain.skills.evaluate import run_episodes
from skillchain.skills.library import load_policy
from skillchain.skills.spec import load_skill_spec
from skillchain.sweep import interval

ROOT = Path(__file__).resolve().parents[1]


@dataclass(frozen=True)
class Experiment:
    """One task dimension of reach that the teachers sample.

    Attributes:
        name: The experiment's ``--experiment`` name.
        curriculum: The ALP-GMM spec (``curricula/``); uniform is it with ``random_fraction: 1``.
        dimension: The curriculum's task dimension (``skill.<param>[.<i>]``).
        grid: The values the final policies are evaluated at.
        unit: ``(label, scale)`` of the grid's column headers (``mm``, 1000).
        results: Name of the results files.
        title: What the table compares.
    """

    name: str
    curriculum: str
    dimension: str
    grid: tuple[float, ...]
    unit: tuple[str, float]
    results: str
    title: str

    def params(self, base: dict[str, Any], value: float) -> dict[str, Any]:
        """``base`` (a skill's params) with this dimension set to ``value``."""
        _, field, *index = self.dimension.split(".")
        if not index:
            return {**base, field: value}
        vector = list(base.get(field, (0.0, 0.0, 0.0)))
        vector[int(index[0])] = value
        return {**base, field: vector}

    def label(self, value: float) -> str:
        """A grid column's header."""
        unit, scale = self.unit
        return f"{value * scale:g} {unit}"


EXPERIMENTS = {
    "tolerance": Experiment(
        "tolerance",
        "alp_gmm_reach_bench.yaml",
        "skill.tolerance",
        (0.003, 0.005, 0.01, 0.02, 0.03),
        ("mm", 1000.0),
        "alp_gmm_reach",
        "reach's tolerance",
    ),
    "height": Experiment(
        "height",
        "alp_gmm_reach_height.yaml",
        "skill.offset_shift.2",
        (0.0, 0.2, 0.4, 0.6, 0.8, 1.0, 1.2),
        ("m", 1.0),
        "alp_gmm_reach_height",
        "reach's target height (partly out of reach)",
    ),
}


def _spec_file(out: Path, timesteps: int) -> Path:
    """reach.yaml with a short final evaluation (the grid evaluation below is the measure)."""
    data = yaml.safe_load((ROOT / "skills" / "reach.yaml").read_text())
    data["train"].update(timesteps=timesteps, final_eval_episodes=20, eval_every=timesteps // 4)
    path = out / "reach_bench.yaml"
    out.mkdir(parents=True, exist_ok=True)
    path.write_text(yaml.safe_dump(data))
    return path


def _curriculum_file(exp: Experiment, out: Path, uniform: bool) -> Path:
    data = yaml.safe_load((ROOT / "curricula" / exp.curriculum).read_text())
    if uniform:
        data["random_fraction"] = 1.0
    path = out / ("uniform.yaml" if uniform else "alp_gmm.yaml")
    path.write_text(yaml.safe_dump(data))
    return path


def _grid_success(
    exp: Experiment, folder: Path, spec_path: Path, episodes: int, policy: Actor | None
) -> dict[str, float]:
    """Held-out success at each grid value, of ``policy`` (None: the oracle)."""
    base = yaml.safe_load(spec_path.read_text())
    out = {}
    for k, value in enumerate(exp.grid):
        data = {**base, "params": exp.params(base.get("params", {}), value)}
        path = folder / f"eval_{exp.name}{k}.yaml"
        path.write_text(yaml.safe_dump(data))
        env = SkillEnv(load_skill_spec(path))
        res = run_episodes(
            env, policy or oracle_actor, seeds(Stream.HELD_OUT, 0, episodes), name=str(folder), seed=0
        )
        env.close()
        out[f"{value:g}"] = res.success_rate
    return out


def _policy(run: Path, spec_path: Path) -> Actor:
    # The policy's card matches the training spec; the grid specs differ only in one parameter.
    train_env = SkillEnv(load_skill_spec(spec_path))
    model, _ = load_policy(run, load_skill_spec(spec_path), train_env)
    train_env.close()
    return policy_actor(model)


def main() -> None:
    """Trains each (condition, seed) and measures success over the experiment's grid."""
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--experiment", choices=sorted(EXPERIMENTS), default="tolerance")
    ap.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2])
    ap.add_argument("--timesteps", type=int, default=15_000)
    ap.add_argument("--episodes", type=int, default=40, help="held-out episodes per grid value")
    ap.add_argument("--out", type=Path, help="run folders (default runs/bench/alp_gmm[_<experiment>])")
    ap.add_argument("--table-only", action="store_true", help="rewrite the table from the JSON, run nothing")
    ap.add_argument("--workers", type=int, default=1, help="training runs at a time (Ray)")
    ap.add_argument("--address", help="a Ray cluster to run them on")
    args = ap.parse_args()
    exp = EXPERIMENTS[args.experiment]
    if args.table_only:
        data = json.loads((RESULTS / f"{exp.results}.json").read_text())
        demos = data.get("demos", load_skill_spec(ROOT / "skills" / "reach.yaml").train.demos)
        _write(exp, data, data.get("episodes", args.episodes), demos)
        return
    suffix = "" if exp.name == "tolerance" else f"_{exp.name}"
    out = args.out or ROOT / "runs" / "bench" / f"alp_gmm{suffix}"
    spec_path = _spec_file(out, args.timesteps)
    files = {c: _curriculum_file(exp, out, c == "uniform") for c in ("alp_gmm", "uniform")}
    runs = sweep(
        out.name,
        "train-skill",
        {"skill": repo_relative(spec_path)},
        {"curriculum": [repo_relative(f) for f in files.values()]},
        args.seeds,
        root=out.parent,
        workers=args.workers,
        address=args.address,
    )
    results: list[dict[str, Any]] = []
    for seed in args.seeds:
        for cond, file in files.items():
            run = next(
                r.folder for r in runs if r.seed == seed and r.point["curriculum"] == repo_relative(file)
            )
            grid = _grid_success(exp, run, spec_path, args.episodes, _policy(run, spec_path))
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
    oracle = _grid_success(exp, out, spec_path, args.episodes, None)
    earlier = RESULTS / f"{exp.results}.json"
    previous = _previous(json.loads(earlier.read_text())) if earlier.exists() else None
    data = {
        "experiment": exp.name,
        "dimension": exp.dimension,
        "grid": list(exp.grid),
        "timesteps": args.timesteps,
        "episodes": args.episodes,
        "demos": load_skill_spec(spec_path).train.demos,
        "oracle_grid_success": oracle,
        "results": results,
        "how": f"skillchain sweep, --workers {args.workers}",
        "previous": previous,
    }
    _write(exp, data, args.episodes, data["demos"])


def _mean_training_task(exp: Experiment, run: Path) -> float | None:
    """Mean value of the dimension the teacher gave over the whole run (``curriculum.jsonl``)."""
    log = run / "curriculum.jsonl"
    if not log.exists():
        return None
    rows = [json.loads(x) for x in log.read_text().splitlines() if x]
    key = f"task_mean/{exp.dimension}"
    vals = [r[key] for r in rows if key in r]
    return sum(vals) / len(vals) if vals else None


def _write(exp: Experiment, data: dict[str, Any], episodes: int, demos: int) -> None:
    results = data["results"]
    unit, scale = exp.unit
    for r in results:
        r.setdefault("mean_training_task", r.pop("mean_training_tolerance", None))
        if r["mean_training_task"] is None and Path(r["run"]).exists():
            r["mean_training_task"] = _mean_training_task(exp, Path(r["run"]))
    rows = []
    for r in results:
        task = r.get("mean_training_task")
        rows.append(
            [
                r["condition"],
                r["seed"],
                *(f"{v:.0%}" for v in r["grid_success"].values()),
                f"{r['mean_success']:.1%}",
                f"{task * scale:.{1 if scale > 1 else 2}f} {unit}" if task is not None else "—",
            ]
        )
    means = {}
    for cond in ("alp_gmm", "uniform"):
        mine = [r["mean_success"] for r in results if r["condition"] == cond]
        means[cond] = sum(mine) / len(mine)
        rows.append(
            [f"**{cond} mean**", f"{len(mine)} seeds", *[""] * len(exp.grid), f"**{means[cond]:.1%}**", ""]
        )
    oracle = data.get("oracle_grid_success")
    if oracle:
        values = list(oracle.values())
        rows.append(["oracle", "", *(f"{v:.0%}" for v in values), f"{sum(values) / len(values):.1%}", ""])
    by_seed = {(r["condition"], r["seed"]): r["mean_success"] for r in results}
    paired = [by_seed[("alp_gmm", s)] - by_seed[("uniform", s)] for c, s in by_seed if c == "alp_gmm"]
    wins = sum(d > 0 for d in paired)
    name = exp.dimension.removeprefix("skill.")
    table = f"## ALP-GMM vs uniform sampling of {exp.title}\n\n" + md_table(
        [
            "teacher",
            "seed",
            *(f"{name} {exp.label(v)}" if i == 0 else exp.label(v) for i, v in enumerate(exp.grid)),
            "mean over grid",
            "mean training value",
        ],
        rows,
    )
    table += (
        f"\nALP-GMM − uniform, paired by seed: {', '.join(f'{d:+.1%}' for d in paired)} "
        f"(mean {sum(paired) / len(paired):+.1%}; ALP-GMM higher on {wins} of {len(paired)} seeds).\n"
        f"\n{data['timesteps']:,} env steps per run (SAC + {demos} oracle demos); held-out success, "
        f"{episodes} episodes per grid value. Spec: `curricula/{exp.curriculum}` (uniform: the "
        "same with `random_fraction: 1.0`).\n"
    )
    if oracle:
        table += (
            "\nThe oracle row is the scripted controller on the same episodes: where it fails, the "
            "target is out of the arm's reach.\n"
        )
    table += _against_previous(data)
    write_results(exp.results, data, table)


def _previous(old: dict[str, Any]) -> dict[str, Any] | None:
    """What of the last results file this run is compared with (None if it is this run's own
    earlier write: the same run folders)."""
    if old.get("previous") and old.get("how", "").startswith("skillchain sweep"):
        return dict(old["previous"])  # a rewrite of the sweep's results keeps its reference
    how = old.get("how", "one process, runs one after another (before sweeps)")
    return {"date": old.get("date", "?"), "how": how, "results": old["results"]}


def _against_previous(data: dict[str, Any]) -> str:
    """A table of each condition's mean now against the run this one repeats (``previous``):
    its mean and 95% Student-t interval over seeds."""
    prev = data.get("previous")
    if not prev:
        return ""
    rows = []
    for cond in ("alp_gmm", "uniform"):
        old = [r["mean_success"] for r in prev["results"] if r["condition"] == cond]
        new = [r["mean_success"] for r in data["results"] if r["condition"] == cond]
        (m_old, ci_old), (m_new, ci_new) = interval(old), interval(new)
        if m_old is None or m_new is None or ci_old is None or ci_new is None:
            continue
        inside = ci_old[0] <= m_new <= ci_old[1] and ci_new[0] <= m_old <= ci_new[1]
        rows.append(
            [
                cond,
                f"{m_old:.1%} [{ci_old[0]:.1%}, {ci_old[1]:.1%}]",
                f"{m_new:.1%} [{ci_new[0]:.1%}, {ci_new[1]:.1%}]",
                "yes" if inside else "**no**",
            ]
        )
    return (
        f"\n### Reproduced: this run against the previous one ({prev['date']}, {prev['how']})\n\n"
        + md_table(
            ["teacher", "previous mean [95% CI over seeds]", "now", "each mean inside the other's interval"],
            rows,
        )
    )


if __name__ == "__main__":
    main()
