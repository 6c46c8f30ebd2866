"""The ablation table: flat vs hierarchical, with and without the backward curriculum.

Run: ``.venv/bin/python -m benchmarks.ablation [--tasks kitchen_goal table_assembly_goal]
[--conditions ...] [--seeds 0 1 2] [--budget 200000] [--workers 2]``. For each goal task, four
conditions with the same budget of low-level control steps per run (the backward curriculum's
fast-forward steps counted in), each a ``skillchain sweep`` of ``train-task`` runs under
``runs/ablation/`` (resumable seed by seed: a seed already in the results file is not run again,
even with its run folder gone, unless finished before ``--rerun-before``; a finished run is
skipped, an unfinished one resumes from its checkpoint; the results are written after every
seed, or every condition on Ray):

- ``flat_sac``: SAC on the task's flat env (one action per control step, +1 per subtask done);
- ``flat_sac_backward``: the same with the task's backward curriculum;
- ``hl``: the MaskablePPO high level, the shipped skills as actors;
- ``hl_backward``: the same with the backward curriculum.

The flat learner gets a fair chance: the high level's observation plus the arm's joints; as
many oracle transitions as the hierarchy's skills were trained with (their cards'
demonstrations and DAgger labels), of whole tasks played by the oracles, in its replay buffer,
cloned before training and in a Q-filtered BC term; and a reward scale tuned first
(``--reward-scales``: one short run per scale, seed 0, a quarter of the budget, the scale with
the most subtasks done on held-out episodes kept). The hierarchy's skill-training steps are
listed apart. Each run's policy is evaluated on ``--final-episodes`` held-out episodes.

Writes ``benchmarks/results/ablation.{json,md,png}``: per (task, condition) each seed's full
success, mean subtasks, low-level steps and wall time; success vs low-level steps per condition
(mean and band over seeds), a panel per task; the published numbers of the reference write-up
beside ours; and the compute to the solved furniture task, from the cards and the shipped
high level's report.
"""

from __future__ import annotations

import argparse
import datetime
import fcntl
import functools
import json
import re
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from benchmarks.common import RESULTS, md_table, repo_relative, sweep, write_results

ROOT = Path(__file__).resolve().parents[1]
TASKS = (
    "kitchen_goal",
    "table_assembly_goal",
    "kitchen_faucet_goal",
    "chair_assembly_goal",
    "shelf_assembly_goal",
)
THEIRS = {"table_assembly_goal": "table LACK", "chair_assembly_goal": "chair", "shelf_assembly_goal": "shelf"}
"""Our furniture tasks and the published rows they stand beside (theirs are on their tasks)."""
CONDITIONS = ("flat_sac", "flat_sac_backward", "hl", "hl_backward")
PUBLISHED = {
    "source": "the reference write-up's multi-step post (IKEA furniture assembly, full-task success)",
    "conditions": ["flat SAC", "SAC + curriculum", "hierarchical", "hierarchical + curriculum", "+ HER"],
    "rows": {"table LACK": [5, 32, 58, 71, 78], "chair": [1, 18, 42, 55, 62], "shelf": [0, 8, 25, 38, 45]},
    "t_star": "T-STAR: 0.90 ± 0.07 on a four-leg table, ~200M env steps on 16 workers, 200 demos per subtask",
}
SOLVED = 0.95
"""Held-out full success at which a task counts as solved (the ablation's target for ``hl_backward``)."""
FLAT_BC = {"bc_steps": 5000, "bc_weight": 1.0, "demo_noise": 0.1}
"""The flat learner's use of its demonstrations, as the skills' (their cards: 5,000-10,000 BC
steps, BC weight 1-2)."""


def skills_of(task: str) -> list[str]:
    """The distinct skills a task's subtasks use."""
    from skillchain.graph.spec import load_task_spec

    return sorted({s.skill for s in load_task_spec(ROOT / "tasks" / f"{task}.yaml").subtasks})


def cards(task: str) -> dict[str, dict[str, Any]]:
    """The library cards of a task's learned skills (a scripted one, ``fill``, has none)."""
    paths = {s: ROOT / "skills" / "library" / s / "card.json" for s in skills_of(task)}
    return {s: json.loads(p.read_text()) for s, p in paths.items() if p.exists()}


def oracle_transitions(task: str) -> int:
    """The oracle transitions the hierarchy's skills were trained with: demonstrations and
    DAgger labels, from their cards."""
    return sum(
        int(c["demo_transitions"]) + int(c.get("dagger_transitions") or 0) for c in cards(task).values()
    )


def skill_steps(task: str) -> int:
    """The env steps the shipped skills of a task trained for (their cards)."""
    return sum(int(c["env_steps"]) for c in cards(task).values())


def curriculum_order(task: str) -> str:
    """Where the task's backward curriculum reads its play order (an evaluation JSON of
    successes): the flat learner's oracle demonstrations play the subtasks in the same order."""
    from skillchain.curricula.spec import BackwardSpec, load_curriculum_spec

    path = ROOT / "curricula" / f"backward_{task}.yaml"
    spec = load_curriculum_spec(path)
    if not isinstance(spec, BackwardSpec) or spec.order_from is None:
        raise ValueError(f"{path}: the ablation needs a backward curriculum with a recorded order_from")
    return spec.order_from


def flat_hparams(task: str, scale: float, root: Path, demos: int | None = None) -> Path:
    """Writes the flat learner's hyperparameters for ``task`` at reward ``scale`` (``demos``
    oracle transitions; None: :func:`oracle_transitions`); returns the file.

    An existing file is kept unless ``demos`` is given: every seed and condition of a task gets
    the same oracle transitions as its first run did, even if a card changed since (the table
    states both; :func:`first_demos` reads that count from the results file)."""
    path = root / "hparams" / f"{task}-flat-r{scale:g}.yaml"
    path.parent.mkdir(parents=True, exist_ok=True)
    if path.exists() and demos is None:
        return path
    fields = {
        "demo_transitions": oracle_transitions(task) if demos is None else demos,
        "demo_order_from": curriculum_order(task),
        "reward_scale": scale,
        **FLAT_BC,
    }
    path.write_text("".join(f"{k}: {v}\n" for k, v in fields.items()))
    return path


def first_demos(kept: dict[tuple[str, str], dict[str, Any]], task: str) -> int | None:
    """The oracle transitions of the task's first flat run in the results file (its first flat
    condition's first seed), so that later runs get as many even if the cards changed since and
    the run folders (with their hyperparameters file) are gone; None before any flat run."""
    for condition in CONDITIONS:
        row = kept.get((task, condition))
        if condition.startswith("flat") and row is not None:
            counts = [int(x["demo_transitions"]) for x in row["seeds"] if x.get("demo_transitions")]
            if counts:
                return counts[0]
    return None


def condition_args(
    task: str, condition: str, args: argparse.Namespace, flat: Path | None = None
) -> dict[str, Any]:
    """The ``train-task`` options of one condition (every run of it shares them); ``flat``:
    the flat learner's hyperparameters file (the flat conditions need one)."""
    common = {
        "task": f"tasks/{task}.yaml",
        "low_level_steps": args.budget,
        "final_episodes": args.final_episodes,
        "checkpoint_minutes": 5.0,
        "eval_episodes": args.eval_episodes,
    }
    if condition.startswith("flat_sac"):
        assert flat is not None, "the flat conditions need their hyperparameters file"
        out = {**common, "algo": "flat-sac", "hparams": repo_relative(flat), "eval_every": args.budget // 8}
    else:
        out = {
            **common,
            "algo": "maskable-ppo",
            "actors": "skills",
            "hparams": "tasks/hparams/completion_bonus_1.yaml",
            "eval_every": args.hl_eval_every,
        }
    if condition.endswith("_backward"):
        out["curriculum"] = f"curricula/backward_{task}.yaml"
    return out


def _rows(run_dir: Path) -> list[dict[str, Any]]:
    path = run_dir / "eval.jsonl"
    return [json.loads(ln) for ln in path.read_text().splitlines() if ln] if path.exists() else []


def seed_result(run: Any) -> dict[str, Any]:
    """One finished run's row: held-out full success, mean subtasks, the low-level steps it
    spent (fast-forward included), its wall time, its validation curve and, for a high level
    over the shipped skills, which of their trainings acted (the cards' run folders)."""
    from skillchain import checkpoints

    final = json.loads((run.folder / "final.json").read_text())
    config = json.loads((run.folder / "config.json").read_text())
    state = checkpoints.candidates(run.folder / "checkpoints")[0].state
    curriculum = state.get("curriculum") or {}
    ff = int(curriculum.get("fast_forward_steps", 0))
    curve = [
        {
            "low_level_steps": r["low_level_steps"] + r.get("fast_forward_steps", 0),
            "full_success": r["full_success"],
            "mean_completed": r["mean_completed"],
        }
        for r in _rows(run.folder)
    ]
    row: dict[str, Any] = {
        "seed": run.seed,
        "full_success": final["chain_success"],
        "mean_subtasks": final["mean_completed"],
        "episodes": final["episodes"],
        "low_level_steps": int(state["low_level_steps"]) + ff,
        "fast_forward_steps": ff,
        "wall_time_s": round(float(state.get("wall_time_s", 0.0)), 1),
        "demo_transitions": int((config.get("hparams") or {}).get("demo_transitions") or 0),
        "run_dir": repo_relative(run.folder),
        "finished": datetime.date.fromtimestamp((run.folder / "final.json").stat().st_mtime).isoformat(),
        "curve": curve,
    }
    if config.get("actors") == "skills" and config.get("algo") != "flat-sac":
        # Which trainings acted: the library is retrained over time, a row keeps its own.
        task = Path(config["task"]).stem
        row["skills"] = {k: Path(str(c.get("run_dir", "?"))).name for k, c in cards(task).items()}
    return row


def tune_reward_scale(task: str, args: argparse.Namespace, root: Path) -> dict[str, Any]:
    """Short flat runs (seed 0, a quarter of the budget), one per reward scale; the scale with
    the most held-out subtasks done (ties: full success, then the smaller scale) is kept."""
    files = {s: flat_hparams(task, s, root, args.demos) for s in args.reward_scales}
    quarter = argparse.Namespace(**{**vars(args), "budget": args.budget // 4})
    base = condition_args(task, "flat_sac", quarter, files[args.reward_scales[0]])
    base.pop("hparams")
    runs = sweep(
        f"{task}-flat_sac-tune",
        "train-task",
        base,
        {"hparams": [repo_relative(f) for f in files.values()]},
        [0],
        root=root,
        workers=args.workers,
    )
    tried = []
    for scale, f in files.items():
        run = next(r for r in runs if r.point["hparams"] == repo_relative(f))
        res = seed_result(run)
        tried.append({"reward_scale": scale, **{k: res[k] for k in ("full_success", "mean_subtasks")}})
    best = max(tried, key=lambda t: (t["mean_subtasks"], t["full_success"], -t["reward_scale"]))
    return {
        "budget": quarter.budget,
        "scales": list(args.reward_scales),
        "tried": tried,
        "chosen": best["reward_scale"],
    }


def summary(seeds: list[dict[str, Any]]) -> dict[str, Any]:
    """Mean and spread over seeds."""
    full = [s["full_success"] for s in seeds]
    return {
        "mean_full_success": float(np.mean(full)) if full else None,
        "std_full_success": float(np.std(full)) if full else None,
        "mean_subtasks": float(np.mean([s["mean_subtasks"] for s in seeds])) if seeds else None,
    }


def plot(rows: list[dict[str, Any]], path: Path) -> None:
    """Validation success vs low-level steps: mean and band (min-max) over seeds, one curve
    per condition, a panel per task."""
    tasks = sorted({r["task"] for r in rows}, key=lambda t: TASKS.index(t) if t in TASKS else 99)
    cols = min(3, max(1, len(tasks)))
    nrows = -(-len(tasks) // cols)
    fig, axes = plt.subplots(nrows, cols, figsize=(6.0 * cols, 4.2 * nrows), squeeze=False)
    for ax in axes.flat[len(tasks) :]:
        ax.set_visible(False)
    colors = dict(zip(CONDITIONS, ("tab:gray", "tab:orange", "tab:blue", "tab:green"), strict=True))
    for ax, task in zip(axes.flat, tasks, strict=False):
        for row in (r for r in rows if r["task"] == task):
            curves = [s["curve"] for s in row["seeds"] if s["curve"]]
            if not curves:
                continue
            grid = np.linspace(0, max(c[-1]["low_level_steps"] for c in curves), 60)
            # Each seed's curve held at its last value (a run evaluated less often, or stopped).
            ys = np.array(
                [
                    np.interp(grid, [p["low_level_steps"] for p in c], [p["full_success"] for p in c])
                    for c in curves
                ]
            )
            color = colors.get(row["condition"], "k")
            n = len(curves)
            ax.plot(grid, ys.mean(axis=0), color=color, label=f"{row['condition']} ({n} seed{'s' * (n > 1)})")
            ax.fill_between(grid, ys.min(axis=0), ys.max(axis=0), color=color, alpha=0.15)
        ax.set_title(task)
        ax.set_xlabel("low-level control steps (fast-forward included)")
        ax.set_ylim(-0.02, 1.02)
        ax.legend(loc="center right", fontsize=8)
    for row_axes in axes:
        row_axes[0].set_ylabel("validation full-task success")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


@functools.cache
def file_versions(path: Path) -> list[tuple[str, str]]:
    """Every version of a file in the repository's history, newest first, as (commit date, ISO
    8601; text); without git, the file as it is (dated now). Read once per process: every
    results write counts the compute."""
    import subprocess

    rel = str(path.relative_to(ROOT))
    log = subprocess.run(
        ["git", "log", "--format=%H %cI", "--", rel], cwd=ROOT, capture_output=True, text=True, check=False
    )
    versions = []
    for line in log.stdout.splitlines() if log.returncode == 0 else []:
        commit, date = line.split()
        shown = subprocess.run(
            ["git", "show", f"{commit}:{rel}"], cwd=ROOT, capture_output=True, text=True, check=False
        )
        if shown.returncode == 0:
            versions.append((date, shown.stdout))
    if not versions and path.exists():
        versions = [(datetime.datetime.now(datetime.UTC).isoformat(), path.read_text())]
    return versions


def file_history(path: Path) -> list[str]:
    """The text of every version of a file in the repository's history, newest first."""
    return [text for _, text in file_versions(path)]


def card_history(path: Path) -> list[dict[str, Any]]:
    """Every distinct training behind a JSON card's versions in the repository's history
    (newest first): each was shipped at some point. A card re-recorded (chain-start, held-out)
    keeps its run's identity and counts once."""
    seen: set[tuple[Any, ...]] = set()
    out = []
    for v in map(json.loads, file_history(path)):
        key = (v.get("created"), v.get("run_dir"), v.get("wall_time_s"), v.get("env_steps"))
        if key not in seen:
            seen.add(key)
            out.append(v)
    return out


def _report_hours(text: str) -> float:
    """A train-task report's wall time (its ``- wall time: N min`` line), in hours."""
    line = next(ln for ln in text.splitlines() if ln.startswith("- wall time:"))
    return float(line.split(":")[1].split("min")[0]) / 60


def _report_success(text: str) -> float | None:
    """A train-task report's held-out full-task success (``full-task success N%``), if any."""
    found = re.search(r"full-task success ([0-9.]+)%", text)
    return float(found.group(1)) / 100 if found else None


def _when(iso: str) -> datetime.datetime:
    return datetime.datetime.fromisoformat(iso)


def _trainings(
    task: str, skills: list[str], until: datetime.datetime | None = None
) -> tuple[dict[str, float], float]:
    """CPU-hours of every shipped training of ``skills`` (their cards' versions in git history,
    by ``created``) and of the task's shipped high level and its warm start (their reports'
    versions, by commit date; a text committed twice is one training), up to ``until`` (None:
    all of them)."""

    def kept(when: str) -> bool:
        return until is None or _when(when) <= until

    per_skill = {
        s: sum(
            float(v["wall_time_s"])
            for v in card_history(ROOT / "skills" / "library" / s / "card.json")
            if kept(str(v["created"]))
        )
        / 3600
        for s in skills
    }
    hl_dir = ROOT / "tasks" / "policies" / f"{task}-maskable-ppo"
    hl = 0.0
    for folder in (hl_dir, hl_dir / "init"):
        first_seen: dict[str, str] = {}
        for d, t in reversed(file_versions(folder / "report.md")):
            first_seen.setdefault(t, d)
        hl += sum(_report_hours(t) for t, d in first_seen.items() if kept(d))
    return per_skill, hl


def first_solve(
    task: str, skills: list[str], banks: dict[str, float], solved: float = SOLVED
) -> dict[str, Any] | None:
    """The compute spent before the task was first solved: the first version of its shipped
    high level's report at ``solved`` held-out success or more dates the solve; every skill
    training shipped before that date (the cards' ``created``), and every high-level training
    committed up to it, count; ``banks`` count as they are. Trainings after it (retrains for
    other tasks, or of a solved task) do not. None if no version reached ``solved``."""
    hl_dir = ROOT / "tasks" / "policies" / f"{task}-maskable-ppo"
    oldest_first = reversed(file_versions(hl_dir / "report.md"))
    hit = next(((d, t) for d, t in oldest_first if (_report_success(t) or 0.0) >= solved), None)
    if hit is None:
        return None
    per_skill, hl = _trainings(task, skills, until=_when(hit[0]))
    return {
        "solved_at": hit[0],
        "success": _report_success(hit[1]),
        "skills_cpu_h": {k: round(v, 3) for k, v in per_skill.items()},
        "high_level_cpu_h": round(hl, 3),
        "total_cpu_h": round(sum(per_skill.values()) + hl + sum(banks.values()), 2),
    }


def banks_of(task: str) -> dict[str, str]:
    """The start-state banks the task's skills train from (skill -> bank file)."""
    from skillchain.skills.spec import load_skill_spec

    out = {}
    for skill in cards(task):
        start = load_skill_spec(ROOT / "skills" / f"{skill}.yaml").start
        if start.type == "bank" and start.bank is not None:
            out[skill] = start.bank
    return out


def time_banks(skills: list[str]) -> dict[str, float]:
    """Rebuilds each skill's start-state bank into a temporary file (``skillchain bank SKILL
    --out TMP``, the shipped bank untouched) and returns the CPU-hours each took (the child's
    user + system time, so other work on the machine does not inflate it)."""
    import resource
    import subprocess
    import sys
    import tempfile

    out = {}
    with tempfile.TemporaryDirectory() as tmp:
        for skill in skills:
            before = resource.getrusage(resource.RUSAGE_CHILDREN)
            cmd = [sys.executable, "-m", "skillchain", "bank", skill, "--out", f"{tmp}/{skill}.npz"]
            subprocess.run(cmd, cwd=ROOT, check=True, capture_output=True)
            after = resource.getrusage(resource.RUSAGE_CHILDREN)
            cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
            out[skill] = round(cpu / 3600, 4)
    return out


def compute_to_solved(task: str, bank_cpu_h: dict[str, float] | None = None) -> dict[str, Any]:
    """CPU-hours to the solved task, skills plus high level: each shipped skill's training
    (its card's wall time, one process on this machine) and the shipped high level's (its
    report's wall time, and its oracle-actor warm start's when the folder has one); then the
    same with every earlier training of those skills and high levels that was shipped and later
    replaced (the cards' and reports' versions in git history). The start banks its skills
    train from count as re-timed (``bank_cpu_h``, :func:`time_banks`) when given. Run folders
    are not kept in the repository, so trainings that were never shipped and oracle checks are
    not counted. :func:`first_solve` gives the compute up to the task's first solve."""
    per_skill = {s: float(c["wall_time_s"]) / 3600 for s, c in cards(task).items()}
    history, hl_history = _trainings(task, list(per_skill))
    hl_dir = ROOT / "tasks" / "policies" / f"{task}-maskable-ppo"
    hl: dict[str, float] = {}
    for name, folder in (("high level", hl_dir), ("high level warm start (oracle actors)", hl_dir / "init")):
        if (folder / "report.md").exists():
            hl[name] = _report_hours((folder / "report.md").read_text())
    banks = {f"bank {k}": v for k, v in (bank_cpu_h or {}).items() if k in banks_of(task)}
    shipped = sum(per_skill.values()) + sum(hl.values()) + sum(banks.values())
    return {
        "task": task,
        "skills_cpu_h": {k: round(v, 3) for k, v in per_skill.items()},
        "high_level_cpu_h": {k: round(v, 3) for k, v in hl.items()},
        "banks_cpu_h": {k: round(v, 3) for k, v in banks.items()},
        "total_cpu_h": round(shipped, 2),
        "skills_with_replaced_cpu_h": {k: round(v, 3) for k, v in history.items()},
        "high_level_with_replaced_cpu_h": round(hl_history, 3),
        "total_with_replaced_cpu_h": round(sum(history.values()) + hl_history + sum(banks.values()), 2),
        "to_first_solve": first_solve(task, list(per_skill), banks),
        "not_counted": (
            "trainings that were never shipped and the oracle checks: their run folders are not kept "
            "in the repository (runs/ is not committed)"
            + ("" if banks else "; the start banks (not re-timed: --time-banks)")
        ),
    }


def beside_theirs(payload: dict[str, Any]) -> str:
    """Our furniture rows beside the published ones, condition by condition: ours (mean full
    success over seeds, on our task) · theirs (on theirs)."""
    pub = payload["published"]
    ours = {(r["task"], r["condition"]): r for r in payload["rows"]}
    rows = []
    for task, name in THEIRS.items():
        cells = []
        for i, condition in enumerate(CONDITIONS):
            row = ours.get((task, condition))
            mine = "—"
            if row is not None and row["seeds"]:
                n = len(row["seeds"])
                mine = f"{row['summary']['mean_full_success']:.0%} ({n} seed{'s' if n > 1 else ''})"
            cells.append(f"{mine} · {pub['rows'][name][i]}%")
        rows.append([f"`{task}` · {name}", *cells, f"— · {pub['rows'][name][len(CONDITIONS)]}%"])
    header = ["ours · theirs", *(f"`{c}` · {p}" for c, p in zip(CONDITIONS, pub["conditions"], strict=False))]
    return md_table([*header, f"— · {pub['conditions'][len(CONDITIONS)]}"], rows)


def _tally(pairs: list[tuple[float, float]]) -> tuple[int, int, int]:
    """Seeds where the second value is higher, lower, equal."""
    better, worse = sum(y > x for x, y in pairs), sum(y < x for x, y in pairs)
    return better, worse, len(pairs) - better - worse


def curriculum_effect(rows: list[dict[str, Any]]) -> list[str]:
    """Whether the backward curriculum helps, seed by seed: for each task and learner with both
    rows, each shared seed's full success without and with it, and the verdict. Where full
    success is the same on every seed (e.g. 0% for both), the subtasks done per held-out episode
    say whether the curriculum got the learner further along the task."""
    by = {(r["task"], r["condition"]): {x["seed"]: x for x in r["seeds"]} for r in rows}
    out = []
    for task in TASKS:
        for plain, learner in (("hl", "the hierarchy"), ("flat_sac", "the flat learner")):
            a, b = by.get((task, plain)), by.get((task, f"{plain}_backward"))
            shared = sorted(set(a or {}) & set(b or {}))
            if not a or not b or not shared:
                continue
            pairs = [(a[k]["full_success"], b[k]["full_success"]) for k in shared]
            seeds = ", ".join(f"seed {k}: {x:.0%} → {y:.0%}" for k, (x, y) in zip(shared, pairs, strict=True))
            better, worse, equal = _tally(pairs)
            verdict = (
                "helps on every seed"
                if better == len(pairs)
                else "makes no difference"
                if better == worse == 0
                else f"better on {better}, worse on {worse}, equal on {equal} of {len(pairs)} seeds"
            )
            line = f"- `{task}`, {learner}: the curriculum {verdict} ({seeds})"
            done = [(a[k].get("mean_subtasks"), b[k].get("mean_subtasks")) for k in shared]
            if better == worse == 0 and all(x is not None and y is not None for x, y in done):
                more, fewer, _ = _tally(done)
                each = ", ".join(f"{x:.2f} → {y:.2f}" for x, y in done)
                line += (
                    f" in full success; in subtasks done per episode, more on {more}, fewer on {fewer} "
                    f"of {len(done)} seeds ({each})"
                )
            out.append(line + ".")
    return out


def table(payload: dict[str, Any]) -> str:
    """The markdown of the results."""
    out = ["## Ablation: flat vs hierarchical, with and without the backward curriculum", ""]
    header = ["task", "condition", "seeds", "full success (mean ± std)", "per seed", "mean subtasks",
              "low-level steps / run", "wall time / run", "skill-training steps (apart)"]  # fmt: skip
    rows = []
    for r in payload["rows"]:
        s = r["summary"]
        per = ", ".join(f"{x['full_success']:.0%}" for x in r["seeds"])
        steps = max((x["low_level_steps"] for x in r["seeds"]), default=0)
        wall = np.mean([x["wall_time_s"] for x in r["seeds"]]) / 60 if r["seeds"] else 0.0
        mean = (
            "—"
            if s["mean_full_success"] is None
            else f"{s['mean_full_success']:.1%} ± {s['std_full_success']:.1%}"
        )
        subtasks = "—" if s["mean_subtasks"] is None else f"{s['mean_subtasks']:.2f}"
        skill = f"{r['skill_steps']:,}" if r["skill_steps"] else "—"
        cells = [r["task"], f"`{r['condition']}`", len(r["seeds"]), mean, per, subtasks]
        rows.append([*cells, f"{steps:,}", f"{wall:.0f} min", skill])
    out += [md_table(header, rows), ""]
    effect = curriculum_effect(payload["rows"])
    if effect:
        out += ["**Does the backward curriculum help?** Full success without → with it, seed by seed:", ""]
        out += [*effect, ""]
    for task, t in payload.get("tuning", {}).items():
        tried = ", ".join(
            f"{x['reward_scale']:g}: {x['mean_subtasks']:.2f} subtasks, {x['full_success']:.0%}"
            for x in t["tried"]
        )
        at = f"{t['budget']:,} steps (seed 0)"
        out.append(f"- `{task}` flat reward scale tried at {at}: {tried}; kept {t['chosen']:g}.")
    for task, n in payload.get("oracle_transitions", {}).items():
        used = sorted(
            {x["demo_transitions"] for r in payload["rows"] if r["task"] == task
             for x in r["seeds"] if x.get("demo_transitions")}
        )  # fmt: skip
        runs = ", ".join(f"{u:,}" for u in used) if used else "—"
        out.append(
            f"- `{task}`: the flat learner's oracle transitions: {runs} (its runs); "
            f"the skills' cards now: {n:,} (demos + DAgger)."
        )
    pub = payload["published"]
    out += [
        "",
        f"**Ours beside theirs** (ours: mean over seeds, on our tasks; theirs: {pub['source']}, "
        "on their tasks):",
        "",
        beside_theirs(payload),
        "",
        pub["t_star"] + ".",
        "",
        "**Compute to the solved furniture task** (CPU-hours on this machine):",
        "",
    ]
    for c in payload["compute"]:
        spent = {**c["skills_cpu_h"], **c["high_level_cpu_h"], **c.get("banks_cpu_h", {})}
        parts = ", ".join(f"{k} {v:.2f}" for k, v in spent.items())
        out.append(
            f"- `{c['task']}`: **{c['total_cpu_h']:.2f} CPU-h** ({parts}); with every earlier training "
            f"of those skills that was shipped and then replaced (the cards' git history): "
            f"**{c['total_with_replaced_cpu_h']:.2f} CPU-h**; not counted: {c['not_counted']}."
        )
        first = c.get("to_first_solve")
        if first:
            out.append(
                f"  - up to its first solve ({first['success']:.0%} held-out, committed "
                f"{first['solved_at'][:10]}): **{first['total_cpu_h']:.2f} CPU-h**, every training of "
                "its skills and high level shipped before that date (replaced ones too), and the banks; "
                "the trainings after it were retrains for other tasks or of a solved one."
            )
    out += ["", "![success vs low-level steps](ablation.png)", "", payload["cost"]]
    return "\n".join(out) + "\n"


def main() -> None:
    """Runs (or resumes) every condition's sweep and writes the table and plot."""
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--tasks", nargs="+", default=list(TASKS), choices=list(TASKS))
    ap.add_argument("--conditions", nargs="+", default=list(CONDITIONS), choices=list(CONDITIONS))
    ap.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2])
    ap.add_argument("--budget", type=int, default=200_000, help="low-level control steps per run")
    ap.add_argument("--reward-scales", type=float, nargs="+", default=[1.0, 10.0])
    ap.add_argument("--final-episodes", type=int, default=100, help="held-out episodes per run")
    ap.add_argument("--eval-episodes", type=int, default=5, help="validation episodes per evaluation")
    ap.add_argument(
        "--hl-eval-every", type=int, default=500, help="decisions between a high level's evaluations"
    )
    ap.add_argument("--workers", type=int, default=1, help="training runs at a time (Ray)")
    ap.add_argument("--root", type=Path, default=ROOT / "runs" / "ablation")
    ap.add_argument("--demos", type=int, help="the flat learner's oracle transitions (default: the cards')")
    ap.add_argument("--results", type=Path, default=RESULTS, help="where ablation.{json,md,png} go")
    ap.add_argument(
        "--time-banks", action="store_true", help="rebuild the furniture skills' start banks to time them"
    )
    ap.add_argument(
        "--rerun-before",
        type=datetime.date.fromisoformat,
        metavar="YYYY-MM-DD",
        help="run --seeds again whose results were finished before this date (after a change to "
        "what they measure): the new results replace the old, the old run folders move to "
        "<root>/<task>-<condition>/replaced-<date>/; a rerun cut short resumes",
    )
    args = ap.parse_args()
    args.ran = set()  # (task, condition, seed) run by this invocation: its own win on writing
    path = args.results / "ablation.json"
    earlier = json.loads(path.read_text()) if path.exists() else {}
    args.bank_cpu_h = dict(earlier.get("bank_cpu_h", {}))
    # Nothing run, nothing written: a rewrite would only move the file's date (and so make the
    # committed results page stale).
    changed = not path.exists()
    if args.time_banks:
        args.bank_cpu_h = time_banks(sorted({s for t in THEIRS for s in banks_of(t)}))
        changed = True
    kept = {
        (r["task"], r["condition"]): r
        for r in earlier.get("rows", [])
        if earlier.get("budget") == args.budget
    }
    tuning: dict[str, Any] = dict(earlier.get("tuning", {}))
    for task in args.tasks:
        flat = None
        if any(c.startswith("flat_sac") for c in args.conditions):
            if len(args.reward_scales) > 1:
                same = tuning.get(task, {}).get("scales") == args.reward_scales
                if not same:  # tuned once per scale list (run folders may be gone by now)
                    tuning[task] = tune_reward_scale(task, args, args.root)
                    write(args, kept, tuning)
                    changed = True
                scale = tuning[task]["chosen"]
            else:
                scale = args.reward_scales[0]
            demos = args.demos if args.demos is not None else first_demos(kept, task)
            flat = flat_hparams(task, scale, args.root, demos)
        for condition in args.conditions:
            row = kept.get((task, condition))
            have = {s["seed"]: s for s in row["seeds"]} if row is not None else {}
            todo = [s for s in args.seeds if s not in have or stale(have[s], args.rerun_before)]
            if args.rerun_before is not None:
                set_aside(args.root / f"{task}-{condition}", [s for s in todo if s in have])
            # One run at a time: a sweep per seed, so each finished seed is written at once (a
            # session cut short keeps it even if its run folder is lost); on Ray, all at once.
            batches = [[s] for s in todo] if args.workers == 1 else [todo] if todo else []
            for batch in batches:  # seeds already in the results file are not run again
                runs = sweep(
                    f"{task}-{condition}",
                    "train-task",
                    condition_args(task, condition, args, flat),
                    {},
                    batch,
                    root=args.root,
                    workers=args.workers,
                )
                have |= {r.seed: seed_result(r) for r in runs}
                args.ran |= {(task, condition, r.seed) for r in runs}
                keep_row(kept, task, condition, have)
                write(args, kept, tuning)
                changed = True
            if not batches:  # every seed was in the results file: its row, summary refreshed
                keep_row(kept, task, condition, have)
            print(task, condition, kept[(task, condition)]["summary"], flush=True)
    if changed:
        write(args, kept, tuning)


def stale(seed: dict[str, Any], before: datetime.date | None) -> bool:
    """Whether a seed's result was finished before ``before`` (one with no date is older than
    any: the field came with ``--rerun-before``)."""
    return before is not None and datetime.date.fromisoformat(seed.get("finished", "0001-01-01")) < before


def set_aside(folder: Path, seeds: list[int]) -> None:
    """Moves the finished run folders of ``seeds`` in a condition's sweep ``folder`` to
    ``folder/replaced-<date>/``: a finished run would be read, not run again. An unfinished one
    (the rerun itself, cut short) stays and resumes."""
    aside = folder / f"replaced-{datetime.date.today().isoformat()}"
    for seed in seeds:
        run = folder / f"base-s{seed}"
        if (run / "final.json").exists():
            aside.mkdir(parents=True, exist_ok=True)
            run.rename(aside / run.name)


def keep_row(
    kept: dict[tuple[str, str], dict[str, Any]], task: str, condition: str, have: dict[int, dict[str, Any]]
) -> None:
    """Puts a condition's seeds so far into the rows, with their summary."""
    seeds = [have[s] for s in sorted(have)]
    kept[(task, condition)] = {
        "task": task,
        "condition": condition,
        "seeds": seeds,
        "summary": summary(seeds),
        "skill_steps": skill_steps(task) if condition.startswith("hl") else 0,
    }


def write(
    args: argparse.Namespace, kept: dict[tuple[str, str], dict[str, Any]], tuning: dict[str, Any]
) -> None:
    """Writes ``ablation.{json,md,png}`` from the rows so far, merged with the seeds another
    invocation wrote into the file meanwhile (two may run side by side, a core each)."""
    with results_lock(args.results):
        _merge_and_write(args, kept, tuning)


@contextmanager
def results_lock(folder: Path) -> Iterator[None]:
    """Holds ``<folder>/.ablation.lock`` from reading ``ablation.json`` to writing it: two
    invocations finishing a seed at once would otherwise each write the file without the
    other's seed."""
    folder.mkdir(parents=True, exist_ok=True)
    with (folder / ".ablation.lock").open("w") as handle:
        fcntl.flock(handle, fcntl.LOCK_EX)  # released when the handle closes, or the process dies
        yield


def _merge_and_write(
    args: argparse.Namespace, kept: dict[tuple[str, str], dict[str, Any]], tuning: dict[str, Any]
) -> None:
    """The body of :func:`write`, under its lock."""
    path = args.results / "ablation.json"
    if path.exists():
        on_disk = json.loads(path.read_text())
        ran: set[tuple[str, str, int]] = getattr(args, "ran", set())
        for r in on_disk.get("rows", []) if on_disk.get("budget") == args.budget else []:
            mine = kept.setdefault((r["task"], r["condition"]), r)
            # The file's seeds win but for those this invocation ran: what it read at its start
            # may since have been rerun by another (--rerun-before).
            seeds = {s["seed"]: s for s in mine["seeds"]} | {
                s["seed"]: s for s in r["seeds"] if (r["task"], r["condition"], s["seed"]) not in ran
            }
            mine["seeds"] = [seeds[k] for k in sorted(seeds)]
            mine["summary"] = summary(mine["seeds"])
        for task, t in on_disk.get("tuning", {}).items():
            tuning.setdefault(task, t)
        if not getattr(args, "bank_cpu_h", None):  # timed by another invocation
            args.bank_cpu_h = dict(on_disk.get("bank_cpu_h", {}))
    rows = sorted(kept.values(), key=lambda r: (TASKS.index(r["task"]), CONDITIONS.index(r["condition"])))
    # The seeds in the table (several invocations may have written it), not this one's.
    all_seeds = sorted({s["seed"] for r in rows for s in r["seeds"]})
    payload = {
        "budget": args.budget,
        "seeds": all_seeds,
        "final_episodes": args.final_episodes,
        "rows": rows,
        "tuning": tuning,
        "oracle_transitions": {
            t: oracle_transitions(t) if args.demos is None else args.demos
            for t in TASKS
            if any(r["task"] == t and r["condition"].startswith("flat") for r in rows)
        },
        "published": PUBLISHED,
        "bank_cpu_h": getattr(args, "bank_cpu_h", {}),
        "compute": [
            compute_to_solved(t, getattr(args, "bank_cpu_h", {}))
            for t in THEIRS
            if (ROOT / "tasks" / "policies" / f"{t}-maskable-ppo").exists()
        ],
        "cost": (
            f"{args.budget:,} low-level control steps per run (the backward curriculum's fast-forward "
            f"steps counted in), seeds {all_seeds}, full success over {args.final_episodes} held-out "
            f"episodes (seed stream HELD_OUT 0); validation every {args.budget // 8:,} control steps (flat) "
            f"or {args.hl_eval_every} decisions (high level) on {args.eval_episodes} episodes. Run folders: "
            f"`{repo_relative(args.root)}/<task>-<condition>/base-s<seed>`."
        ),
    }
    args.results.mkdir(parents=True, exist_ok=True)
    plot(rows, args.results / "ablation.png")
    write_results("ablation", payload, table(payload), args.results)


if __name__ == "__main__":
    main()
