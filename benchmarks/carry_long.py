"""Long carries: the shipped carry against the one it replaced, on carries 36-50 cm long only.

Run: ``.venv/bin/python -m benchmarks.carry_long [--before REV] [--episodes 200] [--seed 1]
[--workers 2]``. Writes ``benchmarks/results/carry_long.{json,md}``.

The spec (``benchmarks/specs/carry_long.yaml``) is carry's skill env with the load at the +y edge
of the pick-and-place area and the target at the -y edge, as the write-up's kitchen carries its
cup from the cabinet to the counter. Neither policy was trained on it (``eval-skill --off-spec``:
their spaces match, their cards' spec hashes do not): the library's, and the policy shipped at
git revision ``--before`` (default: the last one before ``carry-far-s0``), both on the same
held-out episodes (stream HELD_OUT, ``--seed``).
"""

from __future__ import annotations

import argparse
import subprocess
import tempfile
import time
from pathlib import Path
from typing import Any

from benchmarks.common import md_table, write_results

ROOT = Path(__file__).resolve().parents[1]
SPEC = ROOT / "benchmarks" / "specs" / "carry_long.yaml"
BEFORE = "fa72d0b"
"""The last commit that shipped carry-auto-s0."""


def _policy_at(rev: str, folder: Path) -> Path:
    """Writes the carry policy and card shipped at git revision ``rev`` into ``folder``."""
    folder.mkdir(parents=True, exist_ok=True)
    for name in ("policy.zip", "card.json"):
        blob = subprocess.run(
            ["git", "show", f"{rev}:skills/library/carry/{name}"], cwd=ROOT, check=True, capture_output=True
        ).stdout
        (folder / name).write_bytes(blob)
    return folder


def evaluate(policy: str, episodes: int, seed: int, workers: int) -> dict[str, Any]:
    """One policy on the long-carry spec: success with its interval, its failures, wall time."""
    from skillchain.parallel import Parallel
    from skillchain.seeding import Stream, seeds
    from skillchain.skills.evaluate import evaluate_skill
    from skillchain.skills.spec import load_skill_spec

    start = time.perf_counter()
    res = evaluate_skill(
        load_skill_spec(SPEC),
        policy,
        seeds(Stream.HELD_OUT, seed, episodes),
        seed=seed,
        off_spec=True,
        parallel=Parallel(workers),
        progress=True,
    )
    lo, hi = res.ci95
    return {
        "episodes": res.episodes,
        "successes": res.successes,
        "success_rate": res.success_rate,
        "ci95": [lo, hi],
        "predecessor_failures": res.predecessor_failures,
        "wall_time_s": round(time.perf_counter() - start, 1),
    }


def main() -> None:
    """Evaluates both policies and writes the table."""
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--before", default=BEFORE, help="git revision whose shipped carry to compare")
    ap.add_argument("--episodes", type=int, default=200)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--workers", type=int, default=1, help="parallel workers (Ray when > 1)")
    args = ap.parse_args()
    from skillchain.skills.library import LIBRARY, read_card

    with tempfile.TemporaryDirectory() as tmp:
        old = _policy_at(args.before, Path(tmp) / "carry")
        policies = {
            read_card(old).run_dir or args.before: str(old),
            read_card(LIBRARY / "carry").run_dir or "library": "library",
        }
        rows = {label: evaluate(p, args.episodes, args.seed, args.workers) for label, p in policies.items()}
    table = "## Long carries: the shipped carry against the one before\n\n" + md_table(
        ["policy", "success (95% CI)", "episodes", "start chains redrawn (not counted)"],
        [
            [
                f"`{Path(label).name}`",
                f"{r['success_rate']:.1%} ({r['ci95'][0]:.1%}–{r['ci95'][1]:.1%})",
                r["episodes"],
                r["predecessor_failures"],
            ]
            for label, r in rows.items()
        ],
    )
    table += (
        f"\n`benchmarks/specs/carry_long.yaml`: the load at the +y edge, the target at the -y edge "
        f"(36-50 cm); neither policy trained on it. Held-out stream, seed {args.seed}; the older "
        f"policy as shipped at `{args.before}`.\n"
    )
    write_results(
        "carry_long",
        {"spec": "benchmarks/specs/carry_long.yaml", "seed": args.seed, "before": args.before, "rows": rows},
        table,
    )
    print(table)


if __name__ == "__main__":
    main()
