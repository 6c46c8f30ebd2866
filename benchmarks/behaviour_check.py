"""Records what the CLI produces on fixed seeds, and compares two recordings.

A refactor that claims to change no behaviour proves it here: ``record`` runs the shipped
evaluations (every task with its oracle and its shipped skills, every skill's shipped policy)
and short training runs (a skill with SAC, one under ALP-GMM, a reset-free pair, the high level
with and without the backward curriculum, flat SAC) with fixed seeds, each writing its JSON or
``eval.jsonl``; ``compare`` then checks two recordings for equality, timing fields aside.

Usage::

    python -m benchmarks.behaviour_check record OUT [--code DIR] [--only evals|trainers] [--jobs 2]
    python -m benchmarks.behaviour_check compare BEFORE AFTER

``--code DIR`` runs the CLI of another checkout (a ``git worktree`` of the commit before a
change), so that the "before" side is recorded from the code as it was. Later work that changes
results on purpose records its own before and after with the same two commands.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import time
from collections.abc import Iterator
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from pathlib import Path
from typing import Annotated, Any

import typer
import yaml

REPO = Path(__file__).resolve().parents[1]
TASKS = ("kitchen", "table_assembly", "stool", "drawer_to_table")
SKILLS = ("reach", "grasp", "lift", "carry", "place", "open", "pour")
TASK_EPISODES = 20
SKILL_EPISODES = 50
TIMING_KEYS = frozenset({"wall_time_s", "created", "date"})
"""Keys whose values are clock readings, not behaviour; ``compare`` ignores them at any depth."""

app = typer.Typer(add_completion=False, no_args_is_help=True)


@dataclass(frozen=True)
class Case:
    """One CLI run and the files of its output folder that hold its behaviour."""

    name: str
    args: tuple[str, ...]
    outputs: tuple[str, ...]


def _tiny_reach(folder: Path) -> Path:
    """The shipped reach spec with a training recipe of a few hundred steps."""
    data = yaml.safe_load((REPO / "skills" / "reach.yaml").read_text())
    data["train"].update(
        timesteps=400, demos=2, eval_every=200, eval_episodes=2, checkpoint_every=200, final_eval_episodes=3
    )
    data["train"]["sac"].update(batch_size=32, net_arch=[32, 32])
    path = folder / "reach_tiny.yaml"
    path.write_text(yaml.safe_dump(data))
    return path


def _tiny_open(folder: Path) -> tuple[Path, Path]:
    """The shipped open spec and reset-free curriculum, shrunk to a run of 120 steps."""
    data = yaml.safe_load((REPO / "skills" / "open.yaml").read_text())
    data["train"].update(demos=1, bc_steps=20, eval_every=60, eval_episodes=1, final_eval_episodes=2)
    data["train"]["sac"].update(batch_size=32, net_arch=[32, 32])
    spec = folder / "open_tiny.yaml"
    spec.write_text(yaml.safe_dump(data))
    cur = yaml.safe_load((REPO / "curricula" / "reset_free_open.yaml").read_text())
    cur.update(switch_every=30, reset_horizon=20, reset_demos=1, forward_train={"critic_warmup": 10})
    curriculum = folder / "reset_free_tiny.yaml"
    curriculum.write_text(yaml.safe_dump(cur))
    return spec, curriculum


def _tiny_alp_gmm(folder: Path) -> Path:
    """An ALP-GMM curriculum over reach's tolerance that refits every 4 episodes."""
    path = folder / "alp_gmm_tiny.yaml"
    path.write_text(
        "type: alp_gmm\nskill: reach\nparams:\n  - {name: skill.tolerance, low: 0.005, high: 0.05}\n"
        "fit_rate: 4\nk_min: 2\nk_max: 3\n"
    )
    return path


def _cases(out: Path, only: str | None) -> Iterator[Case]:
    """The recorded runs (``only``: ``evals``, ``trainers`` or case names, comma-separated);
    each writes into ``out / case.name``."""
    names = set(only.split(",")) if only not in (None, "evals", "trainers") else None
    for case in _all_cases(out, None if names else only):
        if names is None or case.name in names:
            yield case


def _all_cases(out: Path, only: str | None) -> Iterator[Case]:
    if only in (None, "evals"):
        for task in TASKS:
            for policy in ("oracle", "skills"):
                name = f"evaluate_{task}_{policy}"
                args: tuple[str, ...] = ("evaluate", f"tasks/{task}.yaml", "--policy", policy)
                args += (
                    "--episodes",
                    str(TASK_EPISODES),
                    "--seed",
                    "0",
                    "--json",
                    str(out / name / "result.json"),
                )
                yield Case(name, args, ("result.json",))
        for task in ("kitchen", "table_assembly"):  # the shipped high levels (tasks/policies/)
            name = f"evaluate_{task}_shipped_hl"
            args = ("evaluate", f"tasks/{task}.yaml", "--policy", f"tasks/policies/{task}-maskable-ppo")
            args += ("--episodes", "10", "--seed", "0", "--json", str(out / name / "result.json"))
            yield Case(name, args, ("result.json",))
        extra: tuple[str, ...]
        for skill, extra in (
            ("place", ("--policy", "oracle")),
            ("pour", ("--policy", "oracle")),
            ("carry", ("--chain-start",)),
        ):
            name = f"eval_skill_{skill}_{extra[-1].strip('-').replace('-', '_')}"
            args = ("eval-skill", skill, *extra, "--episodes", "20", "--seed", "0")
            yield Case(name, (*args, "--json", str(out / name / "result.json")), ("result.json",))
        for skill in SKILLS:
            name = f"eval_skill_{skill}"
            args = ("eval-skill", skill, "--episodes", str(SKILL_EPISODES), "--seed", "0")
            yield Case(name, (*args, "--json", str(out / name / "result.json")), ("result.json",))
    if only in (None, "trainers"):
        specs = out / "specs"
        specs.mkdir(parents=True, exist_ok=True)
        reach = _tiny_reach(specs)
        open_spec, reset_free = _tiny_open(specs)
        skill_files = ("eval.jsonl", "card.json", "monitor.monitor.csv")
        yield Case(
            "train_skill_reach",
            ("train-skill", str(reach), "--run-dir", str(out / "train_skill_reach")),
            skill_files,
        )
        yield Case(
            "train_skill_reach_alp_gmm",
            (
                "train-skill",
                str(reach),
                "--curriculum",
                str(_tiny_alp_gmm(specs)),
                "--run-dir",
                str(out / "train_skill_reach_alp_gmm"),
            ),
            (*skill_files, "curriculum.jsonl"),
        )
        yield Case(
            "train_skill_open_reset_free",
            (
                "train-skill",
                str(open_spec),
                "--curriculum",
                str(reset_free),
                "--timesteps",
                "120",
                "--run-dir",
                str(out / "train_skill_open_reset_free"),
            ),
            ("eval.jsonl", "final.json"),
        )
        task_args = (
            "--actors",
            "oracle",
            "--eval-episodes",
            "2",
            "--final-episodes",
            "3",
            "--checkpoint-minutes",
            "1000",
        )
        for name, extra in (
            ("train_task_stool_ppo", ("--algo", "maskable-ppo", "--timesteps", "128", "--eval-every", "64")),
            (
                "train_task_stool_backward",
                (
                    "--algo",
                    "maskable-ppo",
                    "--timesteps",
                    "128",
                    "--eval-every",
                    "64",
                    "--curriculum",
                    "curricula/backward_stool.yaml",
                ),
            ),
            (
                "train_task_stool_flat_sac",
                ("--algo", "flat-sac", "--timesteps", "300", "--eval-every", "150"),
            ),
        ):
            args = ("train-task", "tasks/stool.yaml", *extra, *task_args, "--run-dir", str(out / name))
            yield Case(name, args, ("eval.jsonl", "final.json"))


def _run(case: Case, code: Path, out: Path) -> tuple[str, float, int, str]:
    """Runs one case with the CLI of ``code``; returns its name, wall time, exit code and stderr tail."""
    env = {**os.environ, "PYTHONPATH": str(code), "MUJOCO_GL": os.environ.get("MUJOCO_GL", "egl")}
    (out / case.name).mkdir(parents=True, exist_ok=True)
    t0 = time.monotonic()
    res = subprocess.run(
        [sys.executable, "-m", "skillchain", *case.args, "--no-progress"],
        cwd=code,
        env=env,
        capture_output=True,
        text=True,
    )
    (out / case.name / "stdout.txt").write_text(res.stdout)
    return case.name, time.monotonic() - t0, res.returncode, res.stderr[-2000:]


@app.command()
def record(
    out: Annotated[Path, typer.Argument(help="Folder for the recording.")],
    code: Annotated[Path, typer.Option(help="Checkout whose CLI runs (default: this one).")] = REPO,
    only: Annotated[str | None, typer.Option(help="'evals' or 'trainers' (default: both).")] = None,
    jobs: Annotated[int, typer.Option(help="Runs side by side.")] = 2,
) -> None:
    """Runs every case and writes its outputs under ``OUT/<case>/``."""
    out = out.resolve()
    out.mkdir(parents=True, exist_ok=True)
    cases = list(_cases(out, only))
    # A train-skill run refuses an existing run folder that is not its own resume; start clean.
    for c in cases:
        if c.name.startswith("train_") and (out / c.name).exists():
            subprocess.run(["rm", "-rf", str(out / c.name)], check=True)
    failed = 0
    with ThreadPoolExecutor(max_workers=jobs) as pool:
        for name, secs, rc, err in pool.map(lambda c: _run(c, code.resolve(), out), cases):
            print(f"{name}: exit {rc} in {secs:.0f} s", flush=True)
            if rc != 0:
                failed += 1
                print(err, file=sys.stderr)
    (out / "code.txt").write_text(str(code.resolve()) + "\n")  # paths into it are named <CODE>
    commit = subprocess.run(["git", "-C", str(code), "rev-parse", "HEAD"], capture_output=True, text=True)
    (out / "commit.txt").write_text(commit.stdout)
    kept = out / "manifest.json"  # a partial recording adds its cases to the ones already there
    manifest = json.loads(kept.read_text()) if kept.exists() else {}
    manifest |= {c.name: {"args": list(c.args), "outputs": list(c.outputs)} for c in cases}
    kept.write_text(json.dumps(manifest, indent=2) + "\n")
    raise typer.Exit(1 if failed else 0)


def _strip(value: Any, names: dict[str, str]) -> Any:
    """``value`` without timing fields (at any depth), with the paths ``names`` maps replaced
    in strings (run folders live in the recording, shipped policies in the checkout)."""
    if isinstance(value, dict):
        return {k: _strip(v, names) for k, v in value.items() if k not in TIMING_KEYS}
    if isinstance(value, list):
        return [_strip(v, names) for v in value]
    if isinstance(value, str):
        for path, name in names.items():
            value = value.replace(path, name)
    return value


def _load(path: Path, root: Path) -> list[Any]:
    """A JSON file as one record, a JSON-lines file as its records (paths named, timing
    fields dropped)."""
    text = path.read_text()
    if path.suffix == ".csv":  # SB3's monitor: a JSON comment line, then r,l,t per episode
        lines = text.splitlines()[1:]
        header = lines[0].split(",")
        return [{k: v for k, v in zip(header, ln.split(","), strict=True) if k != "t"} for ln in lines[1:]]
    rows = (
        [json.loads(line) for line in text.splitlines() if line.strip()]
        if path.suffix == ".jsonl"
        else [json.loads(text)]
    )
    names = {str(root.resolve()): "<REC>"}  # the recording first: it may lie inside the checkout
    if (root / "code.txt").exists():
        names[(root / "code.txt").read_text().strip()] = "<CODE>"
    return [_strip(r, names) for r in rows]


def _first_difference(a: Any, b: Any, where: str = "", new: frozenset[str] = frozenset()) -> str | None:
    """Where ``a`` and ``b`` first differ (a JSON path), or None when they are equal; keys in
    ``new`` may stand in ``b`` alone (a change adds them on purpose)."""
    if isinstance(a, dict) and isinstance(b, dict):
        for k in sorted(set(a) | set(b)):
            if k not in a and k in new:
                continue
            if k not in a or k not in b:
                return f"{where}.{k}: only in {'after' if k not in a else 'before'}"
            d = _first_difference(a[k], b[k], f"{where}.{k}", new)
            if d:
                return d
        return None
    if isinstance(a, list) and isinstance(b, list):
        if len(a) != len(b):
            return f"{where}: {len(a)} items before, {len(b)} after"
        for i, (x, y) in enumerate(zip(a, b, strict=True)):
            d = _first_difference(x, y, f"{where}[{i}]", new)
            if d:
                return d
        return None
    return None if a == b else f"{where}: {a!r} before, {b!r} after"


@app.command()
def compare(
    before: Annotated[Path, typer.Argument(help="The recording before the change.")],
    after: Annotated[Path, typer.Argument(help="The recording after it.")],
    write: Annotated[
        str | None, typer.Option(help="Also write benchmarks/results/<WRITE>.{json,md}.")
    ] = None,
    new_key: Annotated[
        list[str] | None, typer.Option(help="A key the change adds on purpose (may be repeated).")
    ] = None,
) -> None:
    """Checks that every output of ``BEFORE`` is equal in ``AFTER``, timing fields aside."""
    manifest = json.loads((before / "manifest.json").read_text())
    rows = []
    for name, entry in manifest.items():
        for output in entry["outputs"]:
            a, b = before / name / output, after / name / output
            added = frozenset(new_key or ())
            diff = (
                _first_difference(_load(a, before), _load(b, after), new=added)
                if b.exists()
                else "missing after"
            )
            verdict = "identical" if diff is None else f"DIFFERS at {diff}"
            print(f"{name}/{output}: {verdict}", flush=True)
            rows.append(
                {
                    "case": name,
                    "output": output,
                    "command": entry["args"],
                    "identical": diff is None,
                    "difference": diff,
                }
            )
    differing = sum(not r["identical"] for r in rows)
    print(f"{differing} of {len(rows)} outputs differ")
    if write is not None:
        from benchmarks.common import md_table, write_results

        table = md_table(
            ["case", "output", "before = after"],
            [
                [r["case"], f"`{r['output']}`", "identical" if r["identical"] else r["difference"]]
                for r in rows
            ],
        )
        commits = {
            k: (r / "commit.txt").read_text().strip() if (r / "commit.txt").exists() else None
            for k, r in (("before", before), ("after", after))
        }
        head = (
            f"# Behaviour check: {len(rows) - differing} of {len(rows)} outputs identical\n\n"
            f"Before: `{commits['before']}`; after: `{commits['after']}`. "
            + (
                f"Keys the change adds on purpose: {', '.join(f'`{k}`' for k in new_key)}. "
                if new_key
                else ""
            )
            + f"`python -m benchmarks.behaviour_check compare {before} {after}` (timing fields aside; "
            f"paths into the recordings and the checkouts named). Commands: see the JSON.\n\n"
        )
        payload = {
            "recordings": {"before": str(before), "after": str(after)},
            "commits": commits,
            "new_keys": sorted(new_key or []),
            "differing": differing,
            "outputs": rows,
        }
        write_results(write, payload, head + table)
    raise typer.Exit(1 if differing else 0)


if __name__ == "__main__":
    app()
