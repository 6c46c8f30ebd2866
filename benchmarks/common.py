"""Helpers shared by the benchmark scripts: where results go and what to record with them."""

from __future__ import annotations

import datetime as dt
import json
from pathlib import Path
from typing import Any

from skillchain.checkpoints import write_atomic  # a crash mid-write leaves the old file
from skillchain.report import Curve, markdown_table, plot_curves
from skillchain.versions import machine, package_versions

RESULTS = Path(__file__).resolve().parent / "results"


def write_results(name: str, payload: dict[str, Any], table: str, folder: Path | None = None) -> None:
    """Writes ``<folder>/<name>.json`` (payload plus machine and versions) and
    ``<folder>/<name>.md`` (``folder``: :data:`RESULTS`, read when called, so that a test can
    point it elsewhere)."""
    folder = RESULTS if folder is None else folder
    folder.mkdir(parents=True, exist_ok=True)
    date = dt.datetime.now(dt.UTC).isoformat(timespec="seconds")
    m, versions = machine(), package_versions()
    meta = {"benchmark": name, "date": date, "machine": m, "versions": versions}
    write_atomic(folder / f"{name}.json", json.dumps({**meta, **payload}, indent=2) + "\n")
    footer = (
        f"\n_Machine: {m['platform']}, {m['cpus']} CPUs; "
        + ", ".join(f"{k} {v}" for k, v in versions.items())
        + f"; {date}._\n"
    )
    write_atomic(folder / f"{name}.md", table.rstrip() + "\n" + footer)


def md_table(header: list[str], rows: list[list[Any]]) -> str:
    """A GitHub markdown table."""
    return markdown_table(header, rows)


def plot_success_curves(series: list[tuple[str, list[dict[str, Any]]]], title: str, path: Path) -> None:
    """Validation success vs env steps, one line per ``(label, eval.jsonl rows)``, as a PNG."""
    counts = sorted({int(p["episodes"]) for _, c in series for p in c if "episodes" in p})
    span = "-".join(str(n) for n in sorted({counts[0], counts[-1]})) if counts else ""
    curves = [Curve(label, [p["step"] for p in c], [p["success_rate"] for p in c]) for label, c in series]
    ylabel = f"validation success ({span} episodes)" if span else "validation success"
    plot_curves(curves, path, title=title, xlabel="env steps", ylabel=ylabel)


def plot_task_curves(
    series: list[tuple[str, list[dict[str, Any]], str | None]], title: str, path: Path
) -> None:
    """Validation full-task success vs learner low-level steps, one line per ``(label,
    eval.jsonl rows of a train-task run, colour or None)``, as a PNG."""
    curves = [
        Curve(label, [r["low_level_steps"] for r in rows], [r["full_success"] for r in rows], color)
        for label, rows, color in series
    ]
    plot_curves(
        curves,
        path,
        title=title,
        xlabel="low-level control steps (learner)",
        ylabel="validation full-task success",
    )


def repo_relative(path: Path) -> str:
    """``path`` relative to the repository if it is inside it (sweeps run there), else absolute.

    Inside means as given or with links followed: a ``runs/`` linked to a bigger disk stays
    ``runs/...``.
    """
    base = Path(__file__).resolve().parents[1]
    for full in (path.absolute(), path.resolve()):
        if full.is_relative_to(base):
            return str(full.relative_to(base))
    return str(path.resolve())


def sweep(
    name: str,
    command: str,
    args: dict[str, Any],
    grid: dict[str, list[Any]],
    seeds: list[int],
    *,
    root: Path,
    workers: int = 1,
    address: str | None = None,
) -> list[Any]:
    """Runs a benchmark's conditions as a ``skillchain sweep`` (resumable; on Ray with
    ``workers`` > 1) and returns its runs (``skillchain.sweep.SweepRun``), grid point by grid
    point, seed by seed.

    Args:
        name: The sweep's name: its runs go to ``root/name/<point>-s<seed>``.
        command: ``train-skill``, ``train-task``, ``eval-skill`` or ``evaluate``.
        args: Options every run shares (CLI names; paths relative to the repository).
        grid: Overrides, their product; ``None`` leaves an option out.
        seeds: The seeds of every grid point.
        root: Where the sweep's folder goes (under the repository).
        workers: Runs at a time (Ray tasks of one CPU, or ``n_envs``).
        address: A Ray cluster to join.

    Raises:
        SystemExit: A run failed (its ``sweep.log`` is named).
    """
    from skillchain.parallel import Parallel
    from skillchain.sweep import SweepSpec, plan, run_sweep

    base = Path(__file__).resolve().parents[1]
    spec = SweepSpec.model_validate(
        {
            "name": name,
            "root": repo_relative(root),
            "command": command,
            "args": args,
            "grid": grid,
            "seeds": seeds,
        }
    )
    summary = run_sweep(spec, parallel=Parallel(workers, address).check(), base=base)
    if summary["failed"]:
        logs = ", ".join(str(base / spec.root / name / f / "sweep.log") for f in summary["failed"])
        raise SystemExit(f"{len(summary['failed'])} run(s) of {name} failed; see {logs}")
    return plan(spec, base)


def cached_evaluation(
    task: str,
    policy: str,
    episodes: int,
    path: Path,
    *,
    workers: int = 1,
    seed: int = 0,
    disturb: float | None = None,
) -> dict[str, Any]:
    """``skillchain evaluate tasks/<task>.yaml --policy POLICY --seed SEED --episodes N
    [--disturb P] --json PATH``, read from ``path`` when it already holds ``episodes`` of them."""
    if path.exists():
        data: dict[str, Any] = json.loads(path.read_text())
        if data["episodes"] == episodes:
            return data
    from skillchain.parallel import Parallel
    from skillchain.paths import REPO
    from skillchain.seeding import Stream, seeds
    from skillchain.tasks.evaluate import evaluate_named
    from skillchain.tasks.recovery import Disturbance

    res = evaluate_named(
        REPO / "tasks" / f"{task}.yaml",
        policy,
        seeds(Stream.HELD_OUT, seed, episodes),
        parallel=Parallel(workers),
        disturbance=Disturbance(disturb) if disturb is not None else None,
    )
    res.write_json(path)
    return json.loads(path.read_text())
