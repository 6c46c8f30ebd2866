"""Sweeps: a grid of ordinary runs (command × overrides × seeds), resumable, on Ray.

A sweep file names one ``skillchain`` command, the options every run shares, a grid of
overrides (their product) and the seeds::

    name: reach-demos
    root: runs/sweeps              # every node must reach it (a shared disk on a cluster)
    command: train-skill           # train-skill | train-task | eval-skill | evaluate
    args: {skill: reach, timesteps: 3000}
    grid: {demos: [0, 30]}
    seeds: [0, 1, 2]
    metric: held_out.success_rate  # a dotted path into each run's result JSON

A grid value ``null`` leaves its option out (e.g. ``curriculum: [null, curricula/x.yaml]``: a run
without a curriculum and one with it).

Each run is an ordinary run folder, ``<root>/<name>/<point>-s<seed>``, and runs the command's
own CLI in a subprocess (a Ray task with one CPU, or ``--n-envs`` CPUs). A finished run is
skipped; an unfinished one resumes from its own checkpoint (``--resume``), so a killed sweep,
rerun, loses at most what its runs had not checkpointed. At the end a summary table and
``<root>/<name>/sweep.json`` give each grid point's metric over the seeds: mean and a 95%
Student-t interval.

Ray Tune is not used: its trials keep their own folders, checkpoints and restore logic, which
would duplicate :class:`~skillchain.training.run.Run`'s (and the evaluations', which have
none); a grid needs no search algorithm or scheduler; and it installs pandas and pyarrow.
"""

from __future__ import annotations

import ctypes
import functools
import itertools
import json
import math
import os
import signal
import subprocess
import sys
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Annotated, Any, Literal

from pydantic import Field, model_validator

from skillchain import checkpoints
from skillchain.errors import SpecError
from skillchain.parallel import SERIAL, Parallel
from skillchain.specio import FrozenModel, load_spec

Command = Literal["train-skill", "train-task", "eval-skill", "evaluate"]

POSITIONAL: dict[str, str] = {
    "train-skill": "skill",
    "train-task": "task",
    "eval-skill": "skill",
    "evaluate": "task",
}
"""Each command's positional argument, given in ``args`` by this name."""
RESULT: dict[str, tuple[str, ...]] = {
    "train-skill": ("card.json", "final.json"),  # final.json: a reset-free run
    "train-task": ("final.json",),
    "eval-skill": ("result.json",),
    "evaluate": ("result.json",),
}
"""The files a finished run of each command leaves in its folder, one of them (also what
``metric`` reads)."""
OWN_OPTIONS = {"seed", "run-dir", "resume", "json"}
"""Options the sweep sets itself."""

Scalar = str | int | float | bool
Value = Scalar | None
"""A grid value; None leaves the option out."""


class SweepSpec(FrozenModel):
    """A sweep file (see the module's docstring)."""

    name: Annotated[str, Field(pattern=r"^[\w.-]+$")]
    root: str = "runs/sweeps"
    command: Command
    args: dict[str, Scalar] = Field(default_factory=dict)
    grid: dict[str, list[Value]] = Field(default_factory=dict)
    seeds: Annotated[list[Annotated[int, Field(ge=0)]], Field(min_length=1)] = [0]
    metric: str | None = None

    @model_validator(mode="after")
    def _check(self) -> SweepSpec:
        if POSITIONAL[self.command] not in {**self.args, **self.grid}:
            raise ValueError(f"args: {self.command} needs {POSITIONAL[self.command]!r} (in args or grid)")
        if None in self.grid.get(POSITIONAL[self.command], []):
            raise ValueError(f"grid: {POSITIONAL[self.command]!r} cannot be left out (null)")
        for key in [*self.args, *self.grid]:
            if key.replace("_", "-") in OWN_OPTIONS:
                raise ValueError(f"{key!r}: the sweep sets {sorted(OWN_OPTIONS)} itself")
        for key, values in self.grid.items():
            if not values:
                raise ValueError(f"grid: {key!r} lists no values")
            if key in self.args:
                raise ValueError(f"grid: {key!r} is also in args; give it in one place")
        if len(set(self.seeds)) != len(self.seeds):
            raise ValueError("seeds: each seed once")
        return self

    def points(self) -> list[dict[str, Value]]:
        """The grid's points (its product), in file order."""
        keys = list(self.grid)
        return [dict(zip(keys, values, strict=True)) for values in itertools.product(*self.grid.values())]


def load_sweep(path: Path) -> SweepSpec:
    """Reads and validates a sweep file (errors name the file and line)."""
    return load_spec(path, SweepSpec)


def point_name(point: dict[str, Value]) -> str:
    """A grid point as a folder name (``base`` without overrides; a file's path by its name
    without the suffix, a left-out option as ``none``)."""
    if not point:
        return "base"

    def short(v: Value) -> str:
        if v is None:
            return "none"
        if isinstance(v, str) and ("/" in v or v.endswith((".yaml", ".yml"))):
            return Path(v).stem
        return str(v)

    return ",".join(f"{k}={short(v)}" for k, v in point.items())


@dataclass(frozen=True)
class SweepRun:
    """One run of a sweep: a grid point and a seed, and its folder."""

    point: dict[str, Value]
    seed: int
    folder: Path
    command: Command
    options: dict[str, Value]

    @property
    def result(self) -> Path | None:
        """The result file it left, if it ran to its end."""
        return next((self.folder / f for f in RESULT[self.command] if (self.folder / f).exists()), None)

    @property
    def finished(self) -> bool:
        """Its result file exists (the command ran to its end)."""
        return self.result is not None

    @property
    def started(self) -> bool:
        """A training run with a checkpoint to resume from (one killed before its first
        checkpoint starts afresh: its run folder lets it)."""
        return self.command.startswith("train-") and bool(checkpoints.candidates(self.folder / "checkpoints"))

    @property
    def cpus(self) -> int:
        """CPUs it asks Ray for: ``n_envs`` if it has one, else 1."""
        return int(self.options.get("n_envs") or 1)

    def argv(self) -> list[str]:
        """The ``skillchain`` command line that runs (or resumes) it."""
        opts = dict(self.options)
        positional = str(opts.pop(POSITIONAL[self.command]))
        if self.command == "train-task" and self.started:
            return ["train-task", "--resume", str(self.folder), "--no-progress"]
        argv: list[str] = [self.command, positional]
        for key, value in opts.items():
            flag = "--" + key.replace("_", "-")
            if value is None:
                continue
            if isinstance(value, bool):
                argv += [flag] if value else [f"--no-{key.replace('_', '-')}"]
            else:
                argv += [flag, str(value)]
        argv += ["--seed", str(self.seed), "--no-progress"]
        if self.command.startswith("train-"):
            argv += ["--run-dir", str(self.folder)] + (["--resume"] if self.started else [])
        else:
            argv += ["--json", str(self.folder / RESULT[self.command][0])]
        return argv

    def metric(self, path: str) -> float | None:
        """The value at the dotted ``path`` of its result file (None if it has none)."""
        if self.result is None:
            return None
        try:
            value: Any = json.loads(self.result.read_text())
            for part in path.split("."):
                value = value[part]
            return float(value)
        except (FileNotFoundError, KeyError, TypeError, ValueError):
            return None


def plan(spec: SweepSpec, base: Path = Path(".")) -> list[SweepRun]:
    """Every run of the sweep, grid point by grid point, seed by seed."""
    root = base / spec.root / spec.name
    return [
        SweepRun(point, seed, root / f"{point_name(point)}-s{seed}", spec.command, {**spec.args, **point})
        for point in spec.points()
        for seed in spec.seeds
    ]


_PR_SET_PDEATHSIG = 1  # linux/prctl.h


def _die_with(prctl: Any, parent: int) -> None:
    """In a run's process before it starts: the kernel sends it SIGTERM when ``parent`` dies.

    Without it a killed sweep leaves its runs going, holding their folders' locks, so that the
    rerun finds them "in use" (Linux only; elsewhere the child outlives its sweep).
    """
    prctl(_PR_SET_PDEATHSIG, signal.SIGTERM)
    if os.getppid() != parent:  # the sweep died before prctl: nobody would signal us
        os.kill(os.getpid(), signal.SIGTERM)


def call_tied(cmd: Sequence[str], *, cwd: str, log: Any) -> int:
    """Runs ``cmd`` to its end, output into ``log``; the command dies if this process dies.

    Args:
        cmd: The command line.
        cwd: Its working folder.
        log: An open file for its stdout and stderr.

    Returns:
        Its exit code.
    """
    tie = None
    if sys.platform.startswith("linux"):
        # libc is looked up here: between fork and exec the child only calls it (no dlopen).
        tie = functools.partial(_die_with, ctypes.CDLL(None).prctl, os.getpid())
    return subprocess.call(list(cmd), cwd=cwd, stdout=log, stderr=log, preexec_fn=tie)


def _run(argv: list[str], folder: str, cwd: str) -> int:
    """Runs one ``skillchain`` command line, its output into ``<folder>/sweep.log``."""
    with open(Path(folder) / "sweep.log", "a") as log:
        log.write("$ skillchain " + " ".join(argv) + "\n")
        log.flush()
        return call_tied([sys.executable, "-m", "skillchain", *argv], cwd=cwd, log=log)


def run_sweep(
    spec: SweepSpec,
    *,
    parallel: Parallel = SERIAL,
    base: Path = Path("."),
    progress: bool = True,
    runner: Callable[[list[str], str, str], int] = _run,
) -> dict[str, Any]:
    """Runs the sweep's unfinished runs (resuming those with a checkpoint) and summarises.

    Args:
        spec: The sweep.
        parallel: Where runs go: one after another here, or Ray tasks of ``cpus`` CPUs each.
        base: The folder ``root`` is relative to (and the commands' working folder).
        progress: Show a progress bar over runs.
        runner: Runs one command line (a test may replace the subprocess).

    Returns:
        The summary (also written to ``<root>/<name>/sweep.json``).
    """
    from tqdm import tqdm

    runs = plan(spec, base)
    todo = [r for r in runs if not r.finished]
    widest = max((r.cpus for r in todo), default=1)
    if not parallel.serial and parallel.cluster_address() is None and widest > parallel.workers:
        raise SpecError(
            f"a run of {spec.name} asks for {widest} CPUs (n_envs) but --workers {parallel.workers} gives "
            f"Ray {parallel.workers}; use --workers {widest} or more"
        )
    failed: list[str] = []
    cwd = str(base.resolve())
    for r in todo:
        r.folder.mkdir(parents=True, exist_ok=True)
    bar = tqdm(
        total=len(runs), initial=len(runs) - len(todo), desc=f"sweep {spec.name}", disable=not progress
    )
    if parallel.serial:
        for r in todo:
            if runner(r.argv(), str(r.folder), cwd) != 0:
                failed.append(r.folder.name)
            bar.update(1)
    else:
        import ray

        from skillchain.parallel import ray_session

        with ray_session(parallel):
            remote = ray.remote(runner)
            pending = {remote.options(num_cpus=r.cpus).remote(r.argv(), str(r.folder), cwd): r for r in todo}
            while pending:
                done, _ = ray.wait(list(pending), num_returns=1)
                r = pending.pop(done[0])
                if ray.get(done[0]) != 0:
                    failed.append(r.folder.name)
                bar.update(1)
    bar.close()
    summary = summarise(spec, runs)
    summary["failed"] = failed
    out = base / spec.root / spec.name / "sweep.json"
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(summary, indent=2) + "\n")
    return summary


def summarise(spec: SweepSpec, runs: list[SweepRun]) -> dict[str, Any]:
    """Per grid point: the metric of each seed, its mean and a 95% Student-t interval."""
    rows = []
    for point in spec.points():
        mine = [r for r in runs if r.point == point]
        values = {r.seed: r.metric(spec.metric) for r in mine} if spec.metric else {}
        got = [v for v in values.values() if v is not None]
        mean, ci = interval(got)
        rows.append(
            {
                "point": point,
                "runs": [str(r.folder) for r in mine],
                "finished": sum(r.finished for r in mine),
                "values": values,
                "mean": mean,
                "ci95": ci,
            }
        )
    return {
        "name": spec.name,
        "command": spec.command,
        "metric": spec.metric,
        "seeds": spec.seeds,
        "grid": rows,
    }


def interval(values: list[float]) -> tuple[float | None, tuple[float, float] | None]:
    """Mean and 95% Student-t interval over seeds (no interval for fewer than two)."""
    if not values:
        return None, None
    n = len(values)
    mean = sum(values) / n
    if n < 2:
        return mean, None
    from scipy.stats import t

    sd = math.sqrt(sum((v - mean) ** 2 for v in values) / (n - 1))
    half = float(t.ppf(0.975, n - 1)) * sd / math.sqrt(n)
    return mean, (mean - half, mean + half)


def check_sweep(spec: SweepSpec, path: Path) -> None:
    """Fails (naming the file) when a run's folder would collide with another's."""
    folders = [r.folder for r in plan(spec)]
    if len(set(folders)) != len(folders):
        raise SpecError(f"{path}: two grid points give the same run folder name; make their values distinct")
