"""Success of every skill's scripted oracle on held-out episodes (the demonstrator's quality).

Run: ``.venv/bin/python -m benchmarks.oracles [--episodes 200] [--skills open pour]``.
Writes ``benchmarks/results/oracles.{json,md}``; with ``--skills`` only those are rerun and the
other skills' earlier results are kept.
"""

from __future__ import annotations

import argparse
import functools
import json
from dataclasses import asdict
from pathlib import Path
from typing import Any

from benchmarks.common import RESULTS, md_table, write_results
from skillchain.parallel import Parallel
from skillchain.seeding import Stream, seeds
from skillchain.skills import SKILLS
from skillchain.skills.actors import oracle_actor
from skillchain.skills.env import SkillEnv
from skillchain.skills.evaluate import SkillWorker, run_episodes
from skillchain.skills.spec import load_skill_spec


def main() -> None:
    """Evaluates each registered skill's oracle and writes the table."""
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--episodes", type=int, default=200)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--skills", nargs="*", help="only these skills (default: every registered skill)")
    ap.add_argument("--table-only", action="store_true", help="rewrite the table from the JSON, run nothing")
    ap.add_argument("--workers", type=int, default=1, help="parallel workers (Ray when > 1)")
    args = ap.parse_args()
    parallel = Parallel(args.workers)
    names = [] if args.table_only else (args.skills or SKILLS.names())
    earlier = RESULTS / "oracles.json"
    kept: dict[str, dict[str, object]] = {}
    if (args.skills or args.table_only) and earlier.exists():
        kept = {r["skill"]: r for r in json.loads(earlier.read_text())["results"]}
    fresh: dict[str, dict[str, Any]] = {}
    for name in names:
        spec = load_skill_spec(Path("skills") / f"{name}.yaml")
        env = SkillEnv(spec)
        res = run_episodes(
            env,
            oracle_actor,
            seeds(Stream.HELD_OUT, args.seed, args.episodes),
            name="oracle",
            seed=args.seed,
            progress=True,
            parallel=parallel,
            factory=functools.partial(SkillWorker.build, spec, "oracle", False),
        )
        env.close()
        fresh[name] = {k: v for k, v in asdict(res).items() if k != "episode_success"}
        print(name, f"{res.success_rate:.1%}", flush=True)
    results = [r for _, r in sorted({**kept, **fresh}.items())]
    rows = []
    for r in results:
        lo, hi = r["ci95"]
        rows.append(
            [
                f"`{r['skill']}`",
                f"{r['success_rate']:.1%}",
                f"{lo:.1%}–{hi:.1%}",
                r["episodes"],
                r["failures"],
                f"{r['mean_length']:.1f}",
            ]
        )
    table = "## Oracles (scripted controllers) on held-out episodes\n\n" + md_table(
        ["skill", "success", "95% CI", "episodes", "failures", "mean length"], rows
    )
    table += (
        f"\nHeld-out seed stream, seed {args.seed}; each skill's training start distribution (predecessor "
        "chains run by oracles; `place` and `pour` draw 70% / 80% of their starts from banks of the "
        "shipped predecessors' end states).\n"
    )
    write_results("oracles", {"episodes": args.episodes, "seed": args.seed, "results": results}, table)


if __name__ == "__main__":
    main()
