"""``train-skill`` wall time under robosuite's controller and under ``fast``, where the time goes,
and what a cheaper SAC update schedule costs in success.

For each skill (reach, lift) the shipped spec's own settings are trained three ways, one run
after another in this process: ``robosuite`` and ``fast`` (the same settings), then
``fast`` with fewer gradient updates per env step (``train_freq`` / ``gradient_steps``). A run's
time is split by timers around SAC's ``train`` (gradient updates), the evaluations
(``run_episodes``: periodic validation and the final held-out and chain-start ones), the
warm start (oracle demonstrations and BC) and the training env's ``SkillEnv.step``; the rest is
policy inference, the replay buffer and bookkeeping. Success is the run's own final held-out
evaluation (200 episodes, held-out stream of the spec's seed). Rows are kept as they finish;
a rerun skips them.

Run: ``.venv/bin/python -m benchmarks.train_speed [--skills reach]``. Writes
``benchmarks/results/train_speed.{json,md}``; run folders under ``runs/bench/train_speed/``.
"""

from __future__ import annotations

import argparse
import functools
import json
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

from stable_baselines3 import SAC

from benchmarks.common import RESULTS, md_table, write_results
from skillchain.skills.env import SkillEnv
from skillchain.skills.spec import SkillSpec, load_skill_spec
from skillchain.training import callbacks, demo_sac
from skillchain.training import skill as skill_training

NAME = "train_speed"
RUNS = Path("runs/bench/train_speed")
CONDITIONS: dict[str, dict[str, Any]] = {
    "robosuite": {"controller_impl": "robosuite"},
    "fast": {"controller_impl": "fast"},
    "fast_half_updates": {"controller_impl": "fast", "train_freq": 2, "gradient_steps": 1},
    "fast_quarter_updates": {"controller_impl": "fast", "train_freq": 4, "gradient_steps": 1},
}
PLAN = {"reach": ["robosuite", "fast", "fast_half_updates"], "lift": ["robosuite", "fast"]}


def _variant(spec: SkillSpec, condition: dict[str, Any]) -> SkillSpec:
    scene = spec.scene.model_copy(update={"controller_impl": condition["controller_impl"]})
    sac = spec.train.sac.model_copy(
        update={k: condition[k] for k in ("train_freq", "gradient_steps") if k in condition}
    )
    return spec.model_copy(update={"scene": scene, "train": spec.train.model_copy(update={"sac": sac})})


@contextmanager
def _timers() -> Iterator[dict[str, float]]:
    """Seconds in updates, evaluations, the warm start and training env steps (outermost
    calls only, so nothing is counted twice)."""
    acc = {"updates": 0.0, "evaluation": 0.0, "warm_start": 0.0, "env_steps": 0.0}
    active: list[str] = []
    patched: list[tuple[Any, str, Any]] = []

    def wrap(owner: Any, attr: str, bucket: str) -> None:
        original = getattr(owner, attr)

        def timed(*args: Any, **kwargs: Any) -> Any:
            if active:  # inside another timed call: that one counts it
                return original(*args, **kwargs)
            active.append(bucket)
            t = time.perf_counter()
            try:
                return original(*args, **kwargs)
            finally:
                acc[bucket] += time.perf_counter() - t
                active.pop()

        patched.append((owner, attr, original))
        setattr(owner, attr, timed)

    wrap(SAC, "train", "updates")
    wrap(demo_sac.DemoSAC, "train", "updates")
    wrap(callbacks, "run_episodes", "evaluation")
    wrap(skill_training, "run_episodes", "evaluation")
    wrap(skill_training, "warm_start", "warm_start")
    wrap(SkillEnv, "step", "env_steps")
    try:
        yield acc
    finally:
        for owner, attr, original in reversed(patched):
            setattr(owner, attr, original)


def _row(skill: str, condition: str) -> dict[str, Any]:
    spec = _variant(load_skill_spec(Path(f"skills/{skill}.yaml")), CONDITIONS[condition])
    run_dir = RUNS / f"{skill}-{condition}"
    start = time.perf_counter()
    with _timers() as acc:
        out = skill_training.train_skill(
            spec, Path(f"skills/{skill}.yaml"), run_dir, progress=False, command="benchmarks.train_speed"
        )
    wall = time.perf_counter() - start
    card = json.loads((run_dir / "card.json").read_text())
    sac = spec.train.sac
    return {
        "row": f"{skill}/{condition}",
        "skill": skill,
        "condition": condition,
        "controller_impl": spec.scene.controller_impl,
        "train_freq": sac.train_freq,
        "gradient_steps": sac.gradient_steps,
        "env_steps": spec.train.timesteps,
        "wall_time_s": round(wall, 1),
        "split_s": {k: round(v, 1) for k, v in acc.items()} | {"rest": round(wall - sum(acc.values()), 1)},
        "held_out": card["held_out"],
        "stopped": str(getattr(out, "stopped_because", "")),
    }


def _table(rows: list[dict[str, Any]]) -> str:
    body = []
    for r in rows:
        s, w = r["split_s"], r["wall_time_s"]
        h = r["held_out"]
        body.append(
            [
                r["row"],
                f"{r['train_freq']}/{r['gradient_steps']}",
                r["env_steps"],
                f"{w:.0f}",
                *(f"{s[k] / w:.0%}" for k in ("updates", "env_steps", "evaluation", "warm_start", "rest")),
                f"{h['success_rate']:.3f} [{h['ci95'][0]:.3f}, {h['ci95'][1]:.3f}]",
            ]
        )
    header = [
        "skill/condition",
        "train_freq/grad steps",
        "env steps",
        "wall s",
        "updates",
        "env steps",
        "evaluation",
        "warm start",
        "rest",
        "held-out success (200 ep, 95% CI)",
    ]
    return (
        "## train-skill: robosuite vs fast controller, and cheaper update schedules\n\n"
        + md_table(header, body)
        + "\nShares of each run's wall time. The runs of a skill ran one after another in one process "
        "(the other core was busy with other benchmarks at times, as noted in the closing report).\n"
    )


def main() -> None:
    """Trains the rows not yet in the results file, rewriting it after each."""
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--skills", nargs="*", default=list(PLAN))
    args = ap.parse_args()
    path = RESULTS / f"{NAME}.json"
    rows: list[dict[str, Any]] = json.loads(path.read_text())["rows"] if path.exists() else []
    plan: list[tuple[str, Callable[[], dict[str, Any]]]] = [
        (f"{s}/{c}", functools.partial(_row, s, c)) for s in args.skills for c in PLAN[s]
    ]
    for name, run in plan:
        if name in {r["row"] for r in rows}:
            continue
        rows.append(run())
        print(name, rows[-1]["wall_time_s"], rows[-1]["held_out"]["success_rate"], flush=True)
        write_results(NAME, {"rows": rows}, _table(rows))


if __name__ == "__main__":
    main()
