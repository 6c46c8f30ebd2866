"""Success under ``controller_impl: fast`` against what was measured under robosuite's controller.

Every shipped skill on 200 held-out episodes (and from its chain start where its card has one)
is compared with its card's 95% interval; every shipped task's oracle and learned-skill chains
(100 episodes) with ``benchmarks/results/task_chains_<policy>.json``. The seeds are those of the
cards and tables (held-out stream, seed 0), so a trajectory that does not diverge gives the same
outcome. Rows are kept as they finish; a rerun skips the rows already in the JSON.

Run: ``.venv/bin/python -m benchmarks.fast_control_success [--only reach kitchen]``.
Writes ``benchmarks/results/fast_control_success.{json,md}``.
"""

from __future__ import annotations

import argparse
import functools
import json
import time
from pathlib import Path
from typing import Any, Literal

from benchmarks.common import RESULTS, md_table, write_results
from skillchain.graph.spec import load_task_spec
from skillchain.metrics import wilson_interval
from skillchain.parallel import Parallel
from skillchain.seeding import Stream, seeds
from skillchain.sim.spec import with_controller_impl
from skillchain.skills.actors import policy_actor
from skillchain.skills.env import SkillEnv
from skillchain.skills.evaluate import SkillWorker, chain_start_env, run_episodes
from skillchain.skills.library import LIBRARY, load_policy, read_card
from skillchain.skills.spec import load_skill_spec
from skillchain.tasks.evaluate import evaluate_task

SKILLS = ("reach", "grasp", "lift", "carry", "place", "open", "pour")
TASKS = ("kitchen", "table_assembly", "stool", "drawer_to_table")
NAME = "fast_control_success"


def _within(rate: float, ci: tuple[float, float] | list[float]) -> bool:
    """``rate`` inside the interval (its ends computed in floating point: 200/200 has an upper
    end a hair under 1)."""
    return ci[0] - 1e-9 <= rate <= ci[1] + 1e-9


def _skill_row(skill: str, kind: str, episodes: int, parallel: Parallel) -> dict[str, Any]:
    spec = with_controller_impl(load_skill_spec(Path("skills") / f"{skill}.yaml"), "fast")
    card = read_card(LIBRARY / skill)
    before = card.held_out if kind == "held_out" else card.chain_start
    assert before is not None
    env = chain_start_env(spec) if kind == "chain_start" else SkillEnv(spec)
    model, _ = load_policy(LIBRARY / skill, spec, env)
    start = time.perf_counter()
    factory = functools.partial(SkillWorker.build, spec, "library", kind == "chain_start")
    res = run_episodes(
        env,
        policy_actor(model),
        seeds(Stream.HELD_OUT, 0, episodes),
        name="library",
        seed=0,
        parallel=parallel,
        factory=factory,
    )
    wall = time.perf_counter() - start
    env.close()
    lo, hi = before.ci95
    return {
        "row": f"{skill}/{kind}",
        "episodes": episodes,
        "robosuite": before.success_rate,
        "robosuite_ci95": [lo, hi],
        "fast": res.success_rate,
        "fast_ci95": list(wilson_interval(round(res.success_rate * episodes), episodes)),
        "within": _within(res.success_rate, (lo, hi)),
        "sim_unstable": res.sim_unstable,
        "wall_time_s": round(wall, 1),
    }


def _task_row(
    task: str, policy: Literal["oracle", "skills"], episodes: int, parallel: Parallel
) -> dict[str, Any]:
    spec = with_controller_impl(load_task_spec(Path("tasks") / f"{task}.yaml"), "fast")
    table = json.loads((RESULTS / f"task_chains_{policy}.json").read_text())
    before = next(r for r in table["results"] if r["task"] == task)
    start = time.perf_counter()
    res = evaluate_task(spec, policy, seeds(Stream.HELD_OUT, 0, episodes), progress=False, parallel=parallel)
    wall = time.perf_counter() - start
    lo, hi = before["chain_ci95"]
    return {
        "row": f"{task}/{policy}",
        "episodes": episodes,
        "robosuite": before["chain_success"],
        "robosuite_ci95": [lo, hi],
        "robosuite_wall_time_s": before.get("wall_time_s"),
        "fast": res.chain_success,
        "fast_ci95": list(res.chain_ci95),
        "within": _within(res.chain_success, (lo, hi)),
        "mean_completed": res.mean_completed,
        "wall_time_s": round(wall, 1),
    }


def _table(rows: list[dict[str, Any]]) -> str:
    def ci(c: list[float]) -> str:
        return f"[{c[0]:.3f}, {c[1]:.3f}]"

    body = [
        [
            r["row"],
            r["episodes"],
            f"{r['robosuite']:.3f} {ci(r['robosuite_ci95'])}",
            f"{r['fast']:.3f} {ci(r['fast_ci95'])}",
            "yes" if _within(r["fast"], r["robosuite_ci95"]) else "**no**",
            r["wall_time_s"],
            r.get("robosuite_wall_time_s") or "",
        ]
        for r in rows
    ]
    header = [
        "row",
        "episodes",
        "robosuite (card/table, 95% CI)",
        "fast (95% CI)",
        "within",
        "wall s",
        "robosuite wall s",
    ]
    return (
        "# Success under controller_impl: fast\n\n"
        "Held-out stream, seed 0 (the cards' and tables' own episodes). Wall times: this run's, and "
        "the robosuite table's own (measured on another day, under another load: a rough ratio).\n\n"
        + md_table(header, body)
    )


def main() -> None:
    """Measures the rows not yet in the results file and rewrites it after each."""
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--skill-episodes", type=int, default=200)
    ap.add_argument("--task-episodes", type=int, default=100)
    ap.add_argument("--only", nargs="*", default=None, help="skills or tasks to run (default: all)")
    ap.add_argument("--fresh", action="store_true", help="forget rows measured before")
    ap.add_argument("--workers", type=int, default=1, help="parallel workers per row (Ray when > 1)")
    ap.add_argument("--table-only", action="store_true", help="rewrite the table from the JSON, run nothing")
    args = ap.parse_args()
    parallel = Parallel(args.workers)
    path = RESULTS / f"{NAME}.json"
    rows: list[dict[str, Any]] = (
        [] if args.fresh or not path.exists() else json.loads(path.read_text())["rows"]
    )
    plan: list[tuple[str, Any]] = []
    for skill in SKILLS:
        card = read_card(LIBRARY / skill)
        plan.append(
            (f"{skill}/held_out", lambda s=skill: _skill_row(s, "held_out", args.skill_episodes, parallel))
        )
        if card.chain_start is not None:
            plan.append(
                (
                    f"{skill}/chain_start",
                    lambda s=skill: _skill_row(s, "chain_start", args.skill_episodes, parallel),
                )
            )
    policies: tuple[Literal["oracle", "skills"], ...] = ("oracle", "skills")
    for task in TASKS:
        for policy in policies:
            plan.append(
                (f"{task}/{policy}", lambda t=task, p=policy: _task_row(t, p, args.task_episodes, parallel))
            )
    if args.table_only:
        for r in rows:
            r["within"] = _within(r["fast"], r["robosuite_ci95"])
        write_results(NAME, {"seed": 0, "stream": "HELD_OUT", "rows": rows}, _table(rows))
        return
    done = {r["row"] for r in rows}
    for name, run in plan:
        if name in done or (args.only is not None and name.split("/")[0] not in args.only):
            continue
        row = run()
        rows.append(row)
        print(f"{name}: fast {row['fast']:.3f} vs robosuite {row['robosuite']:.3f}", flush=True)
        order = [n for n, _ in plan]
        rows.sort(key=lambda r: order.index(r["row"]) if r["row"] in order else len(order))
        write_results(NAME, {"seed": 0, "stream": "HELD_OUT", "rows": rows}, _table(rows))


if __name__ == "__main__":
    main()
