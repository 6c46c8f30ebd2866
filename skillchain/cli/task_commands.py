"""The task commands: ``evaluate``, ``train-task``, ``ship-task`` and ``sweep``."""

from __future__ import annotations

import dataclasses
from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Any

import typer
from rich.console import Console
from rich.table import Table

from skillchain.cli.app import (
    AddressOption,
    ControllerChoice,
    ForceOption,
    ProgressOption,
    WorkersOption,
    app,
    command_line,
    out,
    parallel_of,
)
from skillchain.errors import SkillchainError, SpecError
from skillchain.registry import choice_hint

if TYPE_CHECKING:  # loaded lazily where it runs: the CLI starts without the task layer
    from skillchain.graph.spec import TaskSpec


@app.command("evaluate")
def evaluate_cmd(
    task: Annotated[Path, typer.Argument(help="Task spec (tasks/<name>.yaml).")],
    policy: Annotated[
        str,
        typer.Option(
            help="'oracle', 'skills' (the chain executor with oracles or the shipped library), "
            "'first-valid', 'random-valid' (scripted high levels) or a train-task run folder / model.zip."
        ),
    ] = "skills",
    actors: Annotated[
        str, typer.Option(help="Who runs the skills of a scripted high level: skills, mixed or oracle.")
    ] = "skills",
    disturb: Annotated[
        float | None,
        typer.Option(
            min=0.0,
            max=1.0,
            help="Recovery evaluation of a high level: disturb this share of the episodes once "
            "(a placed part knocked off, a held object pulled out of the hand).",
        ),
    ] = None,
    episodes: Annotated[int, typer.Option(min=1, help="Number of episodes.")] = 50,
    seed: Annotated[int, typer.Option(help="Seed of the held-out episode stream.")] = 0,
    video: Annotated[Path | None, typer.Option(help="Write an mp4 of the first episode.")] = None,
    json_path: Annotated[Path | None, typer.Option("--json", help="Write the result as JSON.")] = None,
    markdown: Annotated[Path | None, typer.Option(help="Write the per-subtask table as markdown.")] = None,
    plot: Annotated[Path | None, typer.Option(help="Write a per-subtask bar chart (PNG).")] = None,
    controller_impl: Annotated[
        ControllerChoice | None, typer.Option(help="Override the task scene's controller_impl.")
    ] = None,
    workers: WorkersOption = 1,
    address: AddressOption = None,
    progress: ProgressOption = True,
) -> None:
    """Run a task (oracles, learned skills or a trained high level); print success per subtask.

    Columns: reached, succeeded, success when reached, cumulative; then the full task's success.
    """
    from skillchain.report import plot_subtasks, subtask_console_table, subtask_table
    from skillchain.seeding import Stream, seeds
    from skillchain.tasks.evaluate import evaluate_named
    from skillchain.tasks.executor import ACTOR_KINDS
    from skillchain.tasks.recovery import Disturbance

    if actors not in ACTOR_KINDS:
        raise SpecError(f"--actors {actors!r}: {choice_hint(actors, list(ACTOR_KINDS))}")
    if policy != "oracle" and actors != "oracle" and task.suffix in (".yaml", ".yml") and task.exists():
        err = Console(stderr=True, markup=False, highlight=False)
        from skillchain.graph.spec import load_task_spec
        from skillchain.specio import read_yaml

        _, marks = read_yaml(task)
        for line in uncovered_warnings(task, load_task_spec(task), marks):  # before the run
            err.print(line, soft_wrap=True)
    res = evaluate_named(
        task,
        policy,
        seeds(Stream.HELD_OUT, seed, episodes),
        video=video,
        progress=progress,
        controller_impl=controller_impl.value if controller_impl else None,
        parallel=parallel_of(workers, address),
        actors=actors,  # type: ignore[arg-type]
        disturbance=Disturbance(disturb) if disturb is not None else None,
    )
    out.print(subtask_console_table(res, seed))
    out.print(
        f"mean subtasks completed {res.mean_completed:.2f} of {len(res.subtask_success)}; "
        f"mean steps {res.mean_steps:.0f}"
    )
    if res.mean_decisions is not None:
        out.print(
            f"mean decisions {res.mean_decisions:.1f}; valid actions per decision "
            f"{res.mean_valid_actions:.2f} (lowest episode mean {res.min_episode_valid_actions:.2f})"
        )
    if res.recovery is not None:
        r = res.recovery
        out.print(
            f"disturbed {r['disturbed']} of {res.episodes} episodes: success "
            f"{_share(r['success_disturbed'])} disturbed, {_share(r['success_undisturbed'])} not; "
            "redone and succeeded in "
            f"{r['redone_and_succeeded']}"
        )
    if json_path is not None:
        res.write_json(json_path)
    if markdown is not None:
        markdown.parent.mkdir(parents=True, exist_ok=True)
        markdown.write_text(
            f"## {res.task} — {res.policy} ({res.episodes} episodes)\n\n" + subtask_table(res)
        )
    if plot is not None:
        plot_subtasks([res], plot)
    for path in (json_path, markdown, plot, video):
        if path is not None and path.exists():
            out.print(f"wrote {path}")


def uncovered_warnings(file: Path, spec: TaskSpec, marks: dict[Any, tuple[int, int]]) -> list[str]:
    """``file:line:col: warning: …`` for each subtask of ``spec`` (read from ``file``, with its
    key ``marks``) asking a shipped policy for a bolted object's turn, or type, it did not train
    on (:mod:`skillchain.graph.coverage_check`)."""
    from skillchain.graph.coverage_check import uncovered, words
    from skillchain.specio import location

    return [f"{location(file, u.loc, marks)}: warning: {words(u)}" for u in uncovered(spec)]


def _share(x: float | None) -> str:
    return "n/a" if x is None else f"{100 * x:.1f}%"


@app.command("sweep")
def sweep_cmd(
    path: Annotated[Path, typer.Argument(help="A sweep file (see docs/training.md#sweeps).")],
    workers: WorkersOption = 1,
    address: AddressOption = None,
    progress: Annotated[bool, typer.Option(help="Show a progress bar over runs.")] = True,
) -> None:
    """Run a grid of runs (command × overrides × seeds), resumable; a metric per grid point.

    Finished runs are skipped, unfinished ones resume from their checkpoints; prints each grid
    point's metric over the seeds.
    """
    from skillchain.sweep import check_sweep, load_sweep, run_sweep

    spec = load_sweep(path)
    check_sweep(spec, path)
    folder = Path(spec.root) / spec.name
    summary = run_sweep(spec, parallel=parallel_of(workers, address, folder), progress=progress)
    table = Table(title=f"{spec.name} — {spec.command}, {spec.metric or 'no metric'} over seeds {spec.seeds}")
    for col in ("grid point", "finished", "per seed", "mean", "95% CI"):
        table.add_column(col)
    for row in summary["grid"]:
        values = ", ".join("—" if v is None else f"{v:.3g}" for v in row["values"].values())
        ci = row["ci95"]
        table.add_row(
            ", ".join(f"{k}={v}" for k, v in row["point"].items()) or "(base)",
            f"{row['finished']}/{len(spec.seeds)}",
            values,
            "—" if row["mean"] is None else f"{row['mean']:.3g}",
            "—" if ci is None else f"{ci[0]:.3g}–{ci[1]:.3g}",
        )
    out.print(table)
    out.print(f"wrote {folder / 'sweep.json'}")
    if summary["failed"]:
        raise SkillchainError(
            f"{len(summary['failed'])} run(s) failed: {', '.join(summary['failed'])}; see <run>/sweep.log "
            "in " + str(folder) + ", fix, and rerun the sweep (finished runs are skipped)"
        )


@app.command("train-task")
def train_task_cmd(
    task: Annotated[
        Path | None, typer.Argument(help="Task spec (tasks/<name>.yaml); omit with --resume.")
    ] = None,
    algo: Annotated[
        str, typer.Option(help="maskable-ppo, ppo (high level) or flat-sac (low level).")
    ] = "maskable-ppo",
    hours: Annotated[
        float | None, typer.Option(min=1e-4, help="Wall-time budget, counted across resumes.")
    ] = None,
    timesteps: Annotated[
        int | None,
        typer.Option(min=1, help="Budget in the algorithm's steps (decisions; control steps for flat-sac)."),
    ] = None,
    low_level_steps: Annotated[
        int | None,
        typer.Option(
            min=1,
            help="Budget in low-level control steps, whatever acts (a high level's skills, flat SAC); "
            "a curriculum's fast-forward steps count in.",
        ),
    ] = None,
    actors: Annotated[
        str, typer.Option(help="Who runs a chosen skill: 'skills' (shipped policies), 'mixed', 'oracle'.")
    ] = "skills",
    curriculum: Annotated[
        Path | None, typer.Option(exists=True, dir_okay=False, help="A curricula/*.yaml spec.")
    ] = None,
    seed: Annotated[int, typer.Option(help="Training seed.")] = 0,
    n_envs: Annotated[
        int,
        typer.Option(min=1, help="Training envs, one process each (ppo, maskable-ppo; n_steps is per env)."),
    ] = 1,
    target_success: Annotated[
        float | None,
        typer.Option(
            min=0.0, max=1.0, help="Stop once a validation evaluation reaches this full-task success."
        ),
    ] = None,
    resume: Annotated[Path | None, typer.Option(help="Continue the run in this folder.")] = None,
    run_dir: Annotated[
        Path | None, typer.Option(help="Run folder (default runs/tasks/<task>-<algo>-s<seed>).")
    ] = None,
    checkpoint_minutes: Annotated[
        float | None,
        typer.Option(min=1e-4, help="Minutes between checkpoints [default: 10; a resume: the run's]."),
    ] = None,
    eval_every: Annotated[
        int | None, typer.Option(min=1, help="Steps between validation evaluations.")
    ] = None,
    eval_episodes: Annotated[
        int | None,
        typer.Option(min=1, help="Episodes per validation evaluation [default: 10; a resume: the run's]."),
    ] = None,
    final_episodes: Annotated[
        int | None,
        typer.Option(min=1, help="Held-out episodes of the final report [default: 50; a resume: the run's]."),
    ] = None,
    hparams: Annotated[
        Path | None,
        typer.Option(
            exists=True,
            dir_okay=False,
            help="A YAML of the algorithm's hyperparameters that differ from its defaults.",
        ),
    ] = None,
    init_from: Annotated[
        Path | None,
        typer.Option(
            help="Start from the network weights of this policy (a train-task run folder or model.zip "
            "of the same task and algorithm, e.g. one trained with --actors oracle)."
        ),
    ] = None,
    progress: ProgressOption = True,
    force: ForceOption = False,
) -> None:
    """Train a task-level policy overnight (checkpoints, --resume, per-subtask evaluation, report).

    The run folder gets config.json, checkpoints/, eval.jsonl, tb/ and at the end model.zip,
    report.md, final.json and curve.png.
    """
    from skillchain.graph.spec import load_task_spec
    from skillchain.specio import load_spec
    from skillchain.tasks.algorithms import ALGORITHMS, TaskRunConfig

    if algo not in ALGORITHMS:
        raise SpecError(f"--algo {algo!r}: {choice_hint(algo, list(ALGORITHMS))}")
    overrides = {}
    if hparams is not None:  # validated now, with file:line errors, before any simulation
        overrides = load_spec(hparams, ALGORITHMS[algo].params).model_dump(mode="json", exclude_unset=True)
    if actors not in ("skills", "mixed", "oracle"):
        raise SpecError(f"--actors {actors!r}: {choice_hint(actors, ['skills', 'mixed', 'oracle'])}")
    if curriculum is not None:
        from skillchain.curricula.spec import BackwardSpec, check_backward_references, load_curriculum_spec

        if not isinstance(cur := load_curriculum_spec(curriculum), BackwardSpec):
            raise SpecError(
                f"{curriculum}: train-task runs backward curricula (type: backward), not {cur.type}"
            )
        if task is not None:  # its task and stages, before any scene or run folder exists
            check_backward_references(cur, curriculum, load_task_spec(task))
    if init_from is not None and not init_from.exists():
        raise SpecError(f"--init-from {init_from}: no such run folder or model.zip")
    if resume is None:  # the request is checked before torch and the simulator are imported
        if task is None:
            raise SpecError("give a task spec (tasks/<name>.yaml) or --resume RUN")
        task_spec = load_task_spec(task)
        if timesteps is None and hours is None and low_level_steps is None:
            raise SpecError("give a budget: --timesteps N, --hours H or --low-level-steps N")
        if n_envs > 1 and (curriculum is not None or algo == "flat-sac"):
            raise SpecError(
                f"--n-envs {n_envs}: for ppo and maskable-ppo without --curriculum (the backward "
                "curriculum and flat-sac run one env); use --n-envs 1"
            )
    from skillchain.training.task import RunOptions, train_task

    given: dict[str, Any] = {
        "checkpoint_minutes": checkpoint_minutes,
        "eval_every": eval_every,
        "eval_episodes": eval_episodes,
        "final_episodes": final_episodes,
    }
    chosen = frozenset(k for k, v in given.items() if v is not None)
    options = dataclasses.replace(RunOptions(progress=progress), **{k: given[k] for k in chosen})
    if resume is not None:
        res = train_task(
            None,
            resume,
            resume=True,
            options=options,
            options_given=chosen,
            extend={
                "timesteps": timesteps,
                "hours": hours,
                "low_level_steps": low_level_steps,
                "target_success": target_success,
            },
            command=command_line(),
            force=force,
        )
    else:
        assert task is not None
        config = TaskRunConfig(
            task=str(task.resolve()),
            algo=algo,
            actors=actors,
            seed=seed,
            timesteps=timesteps,
            hours=hours,
            target_success=target_success,
            low_level_steps=low_level_steps,
            curriculum=str(curriculum.resolve()) if curriculum is not None else None,
            hparams=overrides,
            controller_impl=task_spec.scene.controller_impl,
            n_envs=n_envs,
            init_from=str(init_from.resolve()) if init_from is not None else None,
        )
        res = train_task(config, run_dir, options=options, command=command_line(), force=force)
    out.print(
        f"{res.run_dir}: {res.steps:,} steps ({res.low_level_steps:,} low-level), "
        f"{res.wall_time_s / 60:.1f} min, stopped: {res.stopped_because}; "
        f"held-out full-task success {res.final['full_success']:.1%} — see {res.run_dir / 'report.md'}"
    )


@app.command("ship-task")
def ship_task_cmd(
    run_dir: Annotated[Path, typer.Argument(help="A finished train-task run folder.")],
) -> None:
    """Install a finished train-task run's policy and report into tasks/policies/<task>-<algo>/."""
    from skillchain.tasks.task_policy import ship_task_policy

    out.print(f"shipped {run_dir} to {ship_task_policy(run_dir)}")
