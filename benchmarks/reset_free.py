"""Reset-free (forward + reset policy, Leave No Trace) vs episodic training of ``open``.

Run: ``.venv/bin/python -m benchmarks.reset_free [--seeds 0 1 2] [--steps 20000]``. Each
(mode, seed) trains for the same env-step budget (both policies' steps count) and evaluates the
forward policy every 2,500 steps on 10 validation episodes from the skill's own start
distribution (deployed success). Each run is a ``train-skill open --curriculum SPEC
[--episodic]`` run folder, all of them a ``skillchain sweep`` (``--workers`` at a time, on Ray)
in ``runs/bench/reset_free/episodic=<True|False>-s<seed>`` (checkpointed, resumed if
interrupted, skipped if finished). Writes ``benchmarks/results/reset_free.{json,md,png}``.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import Any

from benchmarks.common import RESULTS, md_table, repo_relative, sweep, write_results
from skillchain.curricula.spec import ResetFreeSpec, load_curriculum_spec
from skillchain.skills.spec import SkillSpec, load_skill_spec

ROOT = Path(__file__).resolve().parents[1]
EVAL_EPISODES = 10
"""Validation episodes of a reset-free run's evaluations (every 2,500 env steps; the defaults of
``train_reset_free``, which ``train-skill`` runs)."""


def main() -> None:
    """Trains each (mode, seed) and compares deployed success and hard resets."""
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2])
    ap.add_argument("--steps", type=int, default=20_000)
    ap.add_argument("--demos", type=int, default=30)
    modes = ["reset_free", "episodic"]
    ap.add_argument("--modes", nargs="+", default=modes, choices=modes, help="run only these")
    ap.add_argument("--spec", type=Path, default=ROOT / "curricula" / "reset_free_open.yaml")
    ap.add_argument("--out", type=Path, default=ROOT / "runs" / "bench" / "reset_free")
    ap.add_argument("--note", default="", help="a caveat about these runs, printed under the table")
    ap.add_argument(
        "--held-out", type=int, default=100, help="held-out episodes for each final forward policy (0: none)"
    )
    ap.add_argument("--workers", type=int, default=1, help="training runs at a time (Ray)")
    ap.add_argument("--address", help="a Ray cluster to run them on")
    args = ap.parse_args()
    spec = load_curriculum_spec(args.spec)
    assert isinstance(spec, ResetFreeSpec)
    skill = load_skill_spec(ROOT / "skills" / f"{spec.forward_skill}.yaml")
    runs = sweep(
        args.out.name,
        "train-skill",
        {
            "skill": spec.forward_skill,
            "curriculum": repo_relative(args.spec),
            "timesteps": args.steps,
            "demos": args.demos,
        },
        {"episodic": [mode == "episodic" for mode in args.modes]},
        args.seeds,
        root=args.out.parent,
        workers=args.workers,
        address=args.address,
    )
    results: list[dict[str, Any]] = []
    for seed in args.seeds:
        for mode in args.modes:
            episodic = mode == "episodic"
            run = next(r.folder for r in runs if r.seed == seed and r.point["episodic"] == episodic)
            curve = [json.loads(x) for x in (run / "eval.jsonl").read_text().splitlines() if x]
            # Runs made before q_min was discounted (final.json without it) used the undiscounted one.
            final = json.loads((run / "final.json").read_text())
            q_min = final.get("q_min", spec.q_min)
            held_out = _held_out(run, skill, args.held_out) if args.held_out else None
            results.append(
                {
                    "mode": mode,
                    "seed": seed,
                    "curve": curve,
                    "run": str(run),
                    "q_min": q_min,
                    "held_out": held_out,
                    # Runs made before `select` existed shipped their final model.
                    "selected_step": final.get("selected_step", final["env_steps"]),
                }
            )
            last = curve[-1]
            print(mode, seed, last["success_rate"], last["hard_resets"], flush=True)
    if set(args.modes) != set(modes):
        print("trained; rerun without --modes to write the comparison table", flush=True)
        return
    means = {}  # mode -> (mean deployed success, mean hard resets) over the seeds
    rows = []
    for mode in ("reset_free", "episodic"):
        mine = [r for r in results if r["mode"] == mode]
        lasts = [r["curve"][-1] for r in mine]
        # Deployed success: the held-out evaluation of the final policy when there is one.
        finals = [
            r["held_out"] if r["held_out"] is not None else m["success_rate"]
            for r, m in zip(mine, lasts, strict=True)
        ]
        means[mode] = (sum(finals) / len(finals), sum(m["hard_resets"] for m in lasts) / len(lasts))
        validation = sum(m["success_rate"] for m in lasts) / len(lasts)
        for r, last in zip(mine, lasts, strict=True):
            rows.append(
                [
                    mode,
                    r["seed"],
                    f"{last['success_rate']:.0%}",
                    f"{r['held_out']:.0%}" if r["held_out"] is not None else "—",
                    f"{r['selected_step']:,}",
                    last["hard_resets"],
                    f"{last['aborts']} (q_min {r['q_min']:.1f})" if mode == "reset_free" else "—",
                    last["forward_episodes"],
                    last["env_steps"],
                ]
            )
        rows.append(
            [
                f"**{mode} mean**",
                "",
                f"**{validation:.0%}**",
                f"**{means[mode][0]:.0%}**" if args.held_out else "—",
                "",
                f"**{means[mode][1]:.0f}**",
                "",
                "",
                "",
            ]
        )
    table = "## Reset-free vs episodic training of `open`\n\n" + md_table(
        [
            "mode",
            "seed",
            "deployed success (last validation)",
            f"held-out success ({args.held_out} ep.)",
            "shipped model (env step)",
            "hard resets",
            "LNT aborts",
            "forward episodes",
            "env steps",
        ],
        rows,
    )
    (rf_success, rf_resets), (ep_success, ep_resets) = means["reset_free"], means["episodic"]
    fewer = ep_resets / rf_resets if rf_resets else float("inf")
    share = rf_success / ep_success if ep_success else float("nan")
    label = f"{args.held_out} held-out episodes per policy" if args.held_out else "last validation"
    fewer_text = f"{fewer:.1f}× fewer hard resets"
    if not rf_resets:
        fewer_text = f"no hard resets (episodic: {ep_resets:.0f})"
    table += (
        f"\nMeans over {len(args.seeds)} seeds: reset-free needs **{fewer_text}** "
        f"than episodic training for **{share:.0%} of its deployed success** ({label}; target: ≥ 10× fewer "
        "for ≥ 80%).\n"
    )
    if all(r["curve"][-1]["aborts"] == 0 for r in results if r["mode"] == "reset_free"):
        table += (
            "\nLeave No Trace's early abort never fired in these runs (0 aborts at the q_min shown; "
            "a critic discounting with gamma reports no Q below -1/(1 - gamma)).\n"
        )
    table += (
        f"\n{args.steps:,} env steps per run (forward + reset), {args.demos} oracle demos of the "
        f"forward skill; deployed success on {EVAL_EPISODES} validation episodes during the run "
        f"(the curves), and of the final forward policy on {args.held_out} held-out episodes (the "
        "means compared). "
        f"Spec: `{args.spec.resolve().relative_to(ROOT)}`.\n"
    )
    if spec.reset_demos:
        table += (
            f"\nThe reset policy starts from {spec.reset_demos} noisy demonstrations of the scripted "
            f"`{spec.reset_oracle}` reset (each after a forward-oracle episode, in the training scene; "
            "their steps are not in the budget, like the forward demos, and a failed one counts as "
            f"a hard reset). A reset succeeds when the drawer is within "
            f"{spec.reset_joint_tolerance * 100:g} cm and the hand within {spec.reset_tolerance * 100:g} cm "
            "of a state the scene started in.\n"
        )
    if spec.share_data:
        table += (
            "\nWith `share_data`, the reset policy's transitions also go into the forward policy's "
            "replay buffer, relabelled with the forward reward (SAC is off-policy), so it learns from "
            "as many transitions as the episodic one.\n"
        )
    if spec.forward_train:
        settings = ", ".join(f"`{k}: {v}`" for k, v in spec.forward_train.items())
        table += (
            f"\nThe forward policy's train settings, in both modes: the skill's, with {settings}"
            + (
                " (the shipped forward model is the one with the best validation success, as "
                "`train-skill` ships with `select: best`)"
                if spec.forward_train.get("select") == "best"
                else ""
            )
            + ".\n"
        )
    if args.note:
        table += f"\nNote: {args.note}\n"
    _plot(results, RESULTS / "reset_free.png")
    summary = {"hard_resets_ratio": fewer, "success_share": share}
    data = {
        "steps": args.steps,
        "spec": str(args.spec.resolve().relative_to(ROOT)),
        "summary": summary,
        "note": args.note,
        "results": results,
    }
    write_results("reset_free", data, table)


def _held_out(run: Path, skill: SkillSpec, episodes: int) -> float:
    """Success of the run's final forward policy on held-out episodes (cached in the run)."""
    cache = run / f"held_out_{episodes}.json"
    if cache.exists():
        return float(json.loads(cache.read_text())["success_rate"])
    from stable_baselines3 import SAC

    from skillchain.seeding import Stream, seeds
    from skillchain.skills.actors import policy_actor
    from skillchain.skills.env import SkillEnv
    from skillchain.skills.evaluate import run_episodes

    env = SkillEnv(skill)
    model = SAC.load(run / "forward.zip", device="cpu")
    res = run_episodes(env, policy_actor(model), seeds(Stream.HELD_OUT, 0, episodes), name=str(run), seed=0)
    env.close()
    cache.write_text(json.dumps({"episodes": episodes, "success_rate": res.success_rate}) + "\n")
    return res.success_rate


def _plot(results: list[dict[str, Any]], path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (a, b) = plt.subplots(1, 2, figsize=(9.0, 3.6), dpi=120)
    colors = {"reset_free": "tab:blue", "episodic": "tab:gray"}
    for r in results:
        xs = [c["env_steps"] for c in r["curve"]]
        ys = [c["success_rate"] for c in r["curve"]]
        a.plot(xs, ys, color=colors[r["mode"]], alpha=0.8, label=f"{r['mode']} s{r['seed']}")
        b.plot([c["hard_resets"] for c in r["curve"]], ys, color=colors[r["mode"]], alpha=0.8)
    a.set_xlabel("env steps")
    b.set_xlabel("hard resets (interventions)")
    a.set_ylabel("deployed success")
    b.set_xscale("symlog")
    for ax in (a, b):
        ax.set_ylim(-0.02, 1.02)
        ax.grid(alpha=0.3)
    a.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)


if __name__ == "__main__":
    main()
