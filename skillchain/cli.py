"""The ``skillchain`` command line (typer).

Errors a user can cause (:class:`SkillchainError`) print one line and exit non-zero; ``--debug``
shows the traceback instead.
"""

from __future__ import annotations

import dataclasses
import inspect
import json
import shlex
import sys
from enum import StrEnum
from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Any, NoReturn

import typer
from rich.console import Console
from rich.table import Table
from typer._click.exceptions import NoArgsIsHelpError, UsageError  # typer 0.29 vendors click

from skillchain.errors import SkillchainError, SpecError
from skillchain.metrics import SkillEvalResult
from skillchain.paths import SKILLS_DIR, repo_path
from skillchain.registry import choice_hint

if TYPE_CHECKING:  # loaded lazily where it runs: the CLI starts without the task layer
    from skillchain.graph.spec import TaskSpec


class ControllerChoice(StrEnum):
    """``--controller-impl``: who computes the arm's control (``SceneSpec.controller_impl``)."""

    fast = "fast"
    robosuite = "robosuite"


WorkersOption = Annotated[
    int, typer.Option(min=1, help="Parallel workers (Ray, one CPU each); 1 runs in this process.")
]
AddressOption = Annotated[
    str | None,
    typer.Option(help="Ray cluster to run the workers on (host:port or 'auto'; default RAY_ADDRESS)."),
]


def _parallel(workers: int, address: str | None, log_dir: Path | None = None) -> Any:
    """The :class:`~skillchain.parallel.Parallel` of ``--workers`` and ``--address``."""
    from skillchain.parallel import Parallel

    return Parallel(workers, address, log_dir).check()


app = typer.Typer(
    add_completion=False,
    no_args_is_help=True,
    pretty_exceptions_enable=False,
    help="Long-horizon robot manipulation by skill chaining.",
)
skills_app = typer.Typer(no_args_is_help=True, help="The skill library.")
app.add_typer(skills_app, name="skills")
out = Console(markup=False, highlight=False)
LAYOUTS_CHECKED = 200
"""Resets whose placements ``validate`` draws."""


@app.callback()
def _main(
    debug: Annotated[bool, typer.Option("--debug", help="Show tracebacks of errors.")] = False,
) -> None:
    """Long-horizon robot manipulation by skill chaining."""
    # --debug is read by main() before the app runs (it decides how errors are shown).


@app.command("train-skill")
def train_skill_cmd(
    skill: Annotated[str, typer.Argument(help="Skill name (skills/<name>.yaml) or a spec path.")],
    timesteps: Annotated[
        int | None, typer.Option(min=1, help="Total env steps (default: the spec's).")
    ] = None,
    seed: Annotated[int | None, typer.Option(min=0, help="Training seed (default: the spec's).")] = None,
    demos: Annotated[int | None, typer.Option(min=0, help="Oracle demo episodes; 0 turns them off.")] = None,
    n_envs: Annotated[
        int | None,
        typer.Option(
            min=1,
            help="Envs collecting in parallel (subprocesses; default: the spec's train.n_envs). "
            "train_freq/gradient_steps then count steps of all of them (docs/training.md).",
        ),
    ] = None,
    resume: Annotated[bool, typer.Option("--resume", help="Continue from the last checkpoint.")] = False,
    run_dir: Annotated[
        Path | None, typer.Option(help="Run folder (default runs/skills/<skill>-s<seed>).")
    ] = None,
    ship: Annotated[bool, typer.Option("--ship", help="Install the result into skills/library/.")] = False,
    video: Annotated[bool, typer.Option("--video", help="Render one held-out episode to video.mp4.")] = False,
    curriculum: Annotated[
        Path | None,
        typer.Option(
            exists=True,
            dir_okay=False,
            help="An ALP-GMM spec (curricula/*.yaml) choosing each episode's parameters.",
        ),
    ] = None,
    episodic: Annotated[
        bool,
        typer.Option(
            "--episodic",
            help="With a reset_free --curriculum: train its forward policy with resets instead "
            "(the baseline it is compared with).",
        ),
    ] = False,
    progress: Annotated[bool, typer.Option(help="Show a progress bar.")] = True,
    force: Annotated[
        bool, typer.Option("--force", help="Take over the run folder's lock left by another host.")
    ] = False,
) -> None:
    """Train one skill with SAC (oracle demos, checkpoints, evaluation, card)."""
    from skillchain.skills.spec import resolve_skill_spec

    # The specs first: a bad name or file fails before torch and the simulator are imported.
    spec, path = resolve_skill_spec(skill)
    reset_free = _reset_free_curriculum(spec, curriculum)
    from skillchain.skills.library import ship as ship_run
    from skillchain.training.reset_free import is_reset_free_run, train_reset_free
    from skillchain.training.skill import train_skill

    if episodic and reset_free is None:
        raise SpecError("--episodic: give a reset_free --curriculum (its forward policy is what trains)")
    if reset_free is not None or (resume and run_dir is not None and is_reset_free_run(run_dir)):
        if (n_envs or 1) > 1:
            raise SpecError(
                f"--n-envs {n_envs}: a reset-free run has one env (it never resets); use --n-envs 1"
            )
        rf_dir = run_dir or repo_path(f"runs/skills/{spec.skill}-reset-free-s{seed or 0}")
        counters = train_reset_free(
            spec,
            None if resume else reset_free,
            rf_dir,
            steps=timesteps or spec.train.timesteps,
            mode="episodic" if episodic else "reset_free",
            seed=seed if seed is not None else spec.train.seed,
            demos=demos if demos is not None else spec.train.demos,
            resume=resume,
            progress=progress,
            command=_command_line(),
            force=force,
        )
        last = counters.curve[-1]
        out.print(
            f"{'episodic' if episodic else 'reset-free'} {spec.skill}: forward success "
            f"{last['success_rate']:.0%} after "
            f"{counters.env_steps} env steps, {counters.hard_resets} hard resets, "
            f"{counters.aborts} early aborts; run folder {rf_dir}"
        )
        return
    res = train_skill(
        spec,
        path,
        run_dir,
        timesteps=timesteps,
        seed=seed,
        demos=demos,
        n_envs=n_envs,
        resume=resume,
        progress=progress,
        video=video,
        curriculum=curriculum,
        command=_command_line(),
        force=force,
    )
    out.print(res.held_out.summary())
    out.print(f"{res.env_steps} env steps in {res.wall_time_s / 60:.1f} min; run folder {res.run_dir}")
    if ship:
        out.print(f"shipped to {ship_run(res.run_dir, spec.skill)}")


def _command_line() -> str:
    """This invocation as a shell command (recorded in run folders and cards)."""
    # The console script, or ``python -m skillchain``; anything else (an in-process test runner)
    # has no command line of ours.
    if not sys.argv[0].endswith(("skillchain", "skillchain/__main__.py")):
        return "skillchain (in-process)"
    return shlex.join(["skillchain", *sys.argv[1:]])


def _reset_free_curriculum(spec: Any, curriculum: Path | None) -> Any:
    """The ``reset_free`` curriculum spec at ``curriculum`` (None for another kind or none).

    Raises:
        SpecError: If its forward skill is not the skill being trained.
    """
    if curriculum is None:
        return None
    from skillchain.curricula.spec import ResetFreeSpec, load_curriculum_spec

    cur = load_curriculum_spec(curriculum)
    if not isinstance(cur, ResetFreeSpec):
        return None
    if cur.forward_skill != spec.skill:
        raise SpecError(f"{curriculum}: its forward_skill is {cur.forward_skill!r}, not {spec.skill!r}")
    return cur


@app.command("eval-skill")
def eval_skill_cmd(
    skill: Annotated[str, typer.Argument(help="Skill name or spec path.")],
    episodes: Annotated[int, typer.Option(min=1, help="Held-out episodes.")] = 200,
    seed: Annotated[int, typer.Option(help="Seed of the held-out episode stream.")] = 0,
    policy: Annotated[str, typer.Option(help="'library', 'oracle', or a policy folder/zip.")] = "library",
    video: Annotated[Path | None, typer.Option(help="Write an mp4 of the first episodes.")] = None,
    video_episodes: Annotated[int, typer.Option(min=1, help="Episodes in the video.")] = 3,
    json_path: Annotated[Path | None, typer.Option("--json", help="Write the result as JSON.")] = None,
    sim_timestep: Annotated[
        float | None, typer.Option(min=1e-5, max=0.05, help="Override the scene's sim timestep (s).")
    ] = None,
    controller_impl: Annotated[
        ControllerChoice | None, typer.Option(help="Override the scene's controller_impl.")
    ] = None,
    chain_start: Annotated[
        bool, typer.Option("--chain-start", help="Start from the shipped predecessors' terminal states.")
    ] = False,
    record_chain_start: Annotated[
        bool, typer.Option("--record-chain-start", help="Write the chain-start result into the card.")
    ] = False,
    record_held_out: Annotated[
        bool, typer.Option("--record-held-out", help="Write the held-out result into the card.")
    ] = False,
    off_spec: Annotated[
        bool,
        typer.Option(
            "--off-spec",
            help="Run a policy trained on another spec of the skill (e.g. the library's on a spec of "
            "harder starts): its spaces must match, its card's spec hash need not.",
        ),
    ] = False,
    workers: WorkersOption = 1,
    address: AddressOption = None,
    progress: Annotated[bool, typer.Option(help="Show a progress bar.")] = True,
) -> None:
    """Evaluate a skill on held-out seeds: success rate with a 95% Wilson interval."""
    from skillchain.seeding import Stream, seeds
    from skillchain.skills.evaluate import evaluate_skill
    from skillchain.skills.spec import resolve_skill_spec

    # Checked before the episodes run: a card records only what it claims.
    if record_chain_start and not (chain_start and policy == "library"):
        raise SpecError("--record-chain-start needs --chain-start and the library policy")
    if record_held_out and (chain_start or policy != "library" or sim_timestep is not None or off_spec):
        raise SpecError("--record-held-out needs the library policy in its own start distribution")
    if record_chain_start and off_spec:
        raise SpecError("--record-chain-start records a policy on its own spec; drop --off-spec")
    spec, _ = resolve_skill_spec(skill)
    names_a_kind = "/" not in policy and not policy.endswith(".zip") and not Path(policy).exists()
    if names_a_kind and policy not in ("library", "oracle"):
        raise SpecError(
            f"--policy {policy!r}: no such policy folder; {choice_hint(policy, ['library', 'oracle'])}"
        )
    if record_chain_start or record_held_out:  # before the episodes run, not after
        from skillchain.skills.library import check_recordable

        check_recordable(spec.skill, "chain_start" if record_chain_start else "held_out", episodes)
    from skillchain.sim.spec import with_controller_impl

    env_spec = with_controller_impl(spec, controller_impl.value if controller_impl else None)
    if sim_timestep is not None:
        scene = env_spec.scene.model_copy(update={"sim_timestep": sim_timestep})
        env_spec = env_spec.model_copy(update={"scene": scene})
    parallel = _parallel(workers, address)  # bad --workers / --address fail before any scene
    res = evaluate_skill(
        env_spec,
        policy,
        seeds(Stream.HELD_OUT, seed, episodes),
        seed=seed,
        chain_start=chain_start,
        off_spec=off_spec,
        parallel=parallel,
        progress=progress,
        video=video,
        video_episodes=video_episodes,
    )
    _print_eval_table(res)
    from skillchain.skills.library import record_eval

    if record_chain_start:
        out.print(f"recorded chain-start success in {record_eval(spec.skill, res, 'chain_start')}")
    if record_held_out:
        out.print(f"recorded held-out success in {record_eval(spec.skill, res, 'held_out')}")
    if json_path is not None:
        res.to_json(json_path)
        out.print(f"wrote {json_path}")
    if video is not None:
        out.print(f"wrote {video}")


@app.command("bank")
def bank_cmd(
    skill: Annotated[str, typer.Argument(help="Skill whose predecessors' terminal states to collect.")],
    episodes: Annotated[int, typer.Option(min=1, help="Number of start states.")] = 500,
    seed: Annotated[int, typer.Option(help="Seed of the bank's episode stream.")] = 0,
    policy: Annotated[
        str, typer.Option(help="Run predecessors by 'library' policies or 'oracle'.")
    ] = "library",
    out_path: Annotated[Path | None, typer.Option("--out", help="Default skills/banks/<skill>.npz.")] = None,
    workers: WorkersOption = 1,
    address: AddressOption = None,
    progress: Annotated[bool, typer.Option(help="Show a progress bar.")] = True,
) -> None:
    """Collect a start-state bank: terminal states of SKILL's preceding chain, as snapshots."""
    from skillchain.skills.bank import StartBank, collect
    from skillchain.skills.spec import resolve_skill_spec

    if policy not in ("library", "oracle"):
        raise SpecError(f"--policy {policy!r}: {choice_hint(policy, ['library', 'oracle'])}")
    spec, _ = resolve_skill_spec(skill)
    spec = spec.model_copy(update={"start": spec.start.model_copy(update={"bank": None, "type": "chain"})})
    snaps, failed = collect(spec, policy, episodes, seed, progress, _parallel(workers, address))
    chain = " → ".join(c.skill for c in spec.start.chain)
    path = out_path or SKILLS_DIR / "banks" / f"{spec.skill}.npz"
    StartBank(tuple(snaps), spec.scene_hash(), f"{chain} by {policy}, seed {seed}").save(path)
    out.print(f"wrote {len(snaps)} start states to {path} ({failed} predecessor runs failed on the way)")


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
    progress: Annotated[bool, typer.Option(help="Show a progress bar.")] = True,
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
        for line in _uncovered_warnings(task, load_task_spec(task), marks):  # before the run
            err.print(line, soft_wrap=True)
    res = evaluate_named(
        task,
        policy,
        seeds(Stream.HELD_OUT, seed, episodes),
        video=video,
        progress=progress,
        controller_impl=controller_impl.value if controller_impl else None,
        parallel=_parallel(workers, address),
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


def _uncovered_warnings(file: Path, spec: TaskSpec, marks: dict[Any, tuple[int, int]]) -> list[str]:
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
    summary = run_sweep(spec, parallel=_parallel(workers, address, folder), progress=progress)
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
    progress: Annotated[bool, typer.Option(help="Show a progress bar.")] = True,
    force: Annotated[
        bool, typer.Option("--force", help="Take over the run folder's lock left by another host.")
    ] = False,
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
            command=_command_line(),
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
        res = train_task(config, run_dir, options=options, command=_command_line(), force=force)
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


@app.command("validate")
def validate_cmd(
    file: Annotated[
        Path,
        typer.Argument(help="A task spec, a skill spec (top-level skill: key) or a curriculum (type: key)."),
    ],
) -> None:
    """Check a task, skill or curriculum spec without physics; report the first problem.

    A task's placements are drawn for 200 resets (each object must find a free spot in every
    one), and a task with a requires: key is also reset on the kinematic stand-in scene: some
    subtask must be able to start in one of 5 drawn layouts.
    """
    import numpy as np

    from skillchain.curricula.spec import BackwardSpec, check_backward_references, load_curriculum_spec
    from skillchain.graph.graph import TaskGraph
    from skillchain.graph.reach_check import FINGER_ROOM, crowding, reachability
    from skillchain.graph.spec import load_task_spec
    from skillchain.sim.placement import crowded_layouts
    from skillchain.skills.spec import load_skill_spec
    from skillchain.specio import location, read_yaml

    data, marks = read_yaml(file)
    if isinstance(data, dict) and "type" in data and "subtasks" not in data:
        cur = load_curriculum_spec(file)
        if isinstance(cur, BackwardSpec):  # what it names must exist, as train-task will check
            task = check_backward_references(cur, file)
            out.print(f"{file}: ok (curriculum backward over task {task.name!r})")
            return
        out.print(f"{file}: ok (curriculum {cur.type})")
        return
    if isinstance(data, dict) and "skill" in data:
        skill = load_skill_spec(file)
        out.print(f"{file}: ok (skill {skill.skill}, {len(skill.start.chain)} chain steps)")
        return
    spec = load_task_spec(file)
    graph = TaskGraph(spec)
    for r in reachability(spec):  # out of reach everywhere is an error, raised by the loader
        if r.share < 1.0:
            where = location(file, r.loc, marks)
            msg = f"{where}: warning: {r.what}: {r.share:.0%} of its range is within reach; {r.hint}"
            out.print(msg, soft_wrap=True)
    for line in _uncovered_warnings(file, spec, marks):  # a policy asked for a turn it never saw
        out.print(line, soft_wrap=True)
    for c in crowding(spec):  # a fixed object where the fingers must go: some layouts fail
        where = location(file, c.loc, marks)
        msg = (
            f"{where}: warning: {c.what}: {c.other!r} stands within {FINGER_ROOM * 100:.0f} cm of it, "
            f"higher than the grasp, in {c.share:.0%} of the sampled layouts (closest "
            f"{c.closest * 100:.1f} cm); the fingers need room round it: move one of them"
        )
        out.print(msg, soft_wrap=True)
    # A crowded table fails a reset mid-run (an evaluation or a night's training): find it now.
    crowded = crowded_layouts(spec.scene.objects, LAYOUTS_CHECKED, np.random.default_rng(0))
    for i, obj in enumerate(spec.scene.objects):
        if obj.name in crowded:
            n, why = crowded[obj.name]
            where = location(file, ("scene", "objects", i, "placement"), marks)
            raise SpecError(f"{where}: {n} of {LAYOUTS_CHECKED} drawn layouts fail: {why}")
    if any(s.requires is not None for s in spec.subtasks):  # the mask may leave nothing to do
        from skillchain.tasks.high_level import empty_start

        refused = empty_start(spec)
        if refused is not None:
            raise SpecError(
                f"{file}: no subtask may start at the reset of any of 5 drawn layouts:\n"
                + "\n".join(f"  {line}" for line in refused)
                + "\nwiden a requires: or add the subtask that makes it hold"
            )
    out.print(f"{file}: ok ({len(graph.ids)} subtasks, DAG depth {graph.depth})", soft_wrap=True)


def _print_eval_table(res: SkillEvalResult) -> None:
    from skillchain.report import skill_table

    out.print(skill_table(res))


@skills_app.command("list")
def skills_list_cmd(
    as_json: Annotated[bool, typer.Option("--json", help="Print JSON instead of a table.")] = False,
) -> None:
    """List the shipped skills with their cards."""
    from skillchain.skills.library import list_cards

    cards = list_cards()
    if as_json:
        print(json.dumps([c.model_dump(mode="json") for c in cards], indent=2))
        return
    t = Table(title="skill library")
    for col in (
        "skill",
        "success (held-out)",
        "95% CI",
        "episodes",
        "env steps",
        "wall time",
        "algo",
    ):
        t.add_column(col)
    for c in cards:
        h = c.held_out
        t.add_row(
            c.skill,
            f"{h.success_rate:.1%}",
            f"{h.ci95[0]:.1%}–{h.ci95[1]:.1%}",
            str(h.episodes),
            f"{c.env_steps:,}",
            f"{c.wall_time_s / 60:.1f} min",
            c.algorithm,
        )
    out.print(t)


@skills_app.command("show")
def skills_show_cmd(
    skill: Annotated[str, typer.Argument(help="A skill name (see: skillchain skills list).")],
    as_json: Annotated[bool, typer.Option("--json", help="Print JSON instead of text.")] = False,
) -> None:
    """Show a skill: its roles' bindings, params (defaults, ranges), start and stop, and card."""
    from skillchain.skills.describe import describe_skill

    d = describe_skill(skill)
    if as_json:
        print(json.dumps(d, indent=2))
        return
    out.print(f"{d['skill']}: {d['summary']}\n")
    for r in d["roles"]:
        kinds = ", ".join(r["accepts"]) if r["accepts"] is not None else "any object"
        sites = "  (a site may be named: object/site)" if r["sites"] else ""
        area = " or ".join(f"x {a['x']}, y {a['y']}" for a in r["area"] or [])
        where = f"  (standing within {area} m: where it trained, and works)" if area else ""
        out.print(f"  bind {r['role']}: {kinds}{sites}{where}")
    out.print(f"\n  starts when: {d['initiation']}\n  stops when: {d['termination']}\n")
    t = Table(title=f"{skill} params")
    for col in ("param", "default", "range", "what it does"):
        t.add_column(col, overflow="fold")
    for p in d["params"]:
        t.add_row(p["name"], json.dumps(p["default"]), p["range"], p["description"])
    out.print(t)
    card = d["card"]
    if card is None:
        out.print(f"no policy shipped in skills/library/{skill}/")
        return
    h = card["held_out"]
    out.print(
        f"shipped: {h['success_rate']:.1%} held-out over {h['episodes']} episodes; "
        f"{card['algorithm']}, {card['env_steps']:,} env steps, {card['wall_time_s'] / 60:.1f} min; "
        f"trained by: {card['command']}"
    )


@app.command("objects")
def objects_cmd(
    as_json: Annotated[bool, typer.Option("--json", help="Print JSON instead of a table.")] = False,
) -> None:
    """List the object catalogue: each type's sizes, sites, joints and the skill roles taking it."""
    from skillchain.skills.describe import describe_objects

    rows = describe_objects()
    if as_json:
        print(json.dumps(rows, indent=2))
        return
    t = Table(title="object catalogue (type: in a scene's objects)")
    for col in ("type", "size: [...]", "sites (object/site)", "joints (object/joint)", "bound by"):
        t.add_column(col, overflow="fold")
    for r in rows:
        joints = [f"{j['name']} ({j['kind']}: {j['range']})" for j in r["joints"]]
        fixed = " (bolted to the table)" if r["fixed"] else ""
        t.add_row(
            f"{r['type']}{fixed}",
            ", ".join(r["size"]),
            ", ".join(r["sites"]) or "—",
            ", ".join(joints) or "—",
            ", ".join(r["bound_by"]) or "—",
        )
    out.print(t)


@skills_app.command("ship")
def skills_ship_cmd(
    run_dir: Annotated[Path, typer.Argument(help="A finished train-skill run folder.")],
) -> None:
    """Install a finished run's policy.zip + card.json (+ video.mp4) into skills/library/<skill>/."""
    from skillchain.skills.library import read_card, ship

    card = read_card(run_dir)
    out.print(f"shipped {card.skill} to {ship(run_dir, card.skill)}")


def _unwrapped(doc: str | None) -> str | None:
    """A docstring as help text: each paragraph one line (typer keeps a docstring's line breaks
    past its first paragraph, so the terminal would show the source's wrapping)."""
    if doc is None:
        return None
    return "\n\n".join(" ".join(p.split()) for p in inspect.cleandoc(doc).split("\n\n"))


for _typer in (app, skills_app):
    for _command in _typer.registered_commands:
        if _command.help is None and _command.callback is not None:
            _command.help = _unwrapped(_command.callback.__doc__)


def _fail(message: str, code: int) -> NoReturn:
    Console(stderr=True).print(f"[bold red]error:[/] {message}", highlight=False, soft_wrap=True)
    sys.exit(code)


def main() -> None:
    """Entry point: runs the app and turns user errors (bad options included) into one-line
    messages with exit code 2 (1 for a missing or damaged saved file)."""
    debug = "--debug" in sys.argv
    try:
        code = app(standalone_mode=False)
    except NoArgsIsHelpError as exc:  # a bare command: its help, as without standalone mode
        print(exc.ctx.get_help() if exc.ctx is not None else exc.format_message(), file=sys.stderr)
        sys.exit(2)
    except UsageError as exc:  # an unknown option, a bad value, a missing argument
        command = exc.ctx.command_path if exc.ctx is not None else "skillchain"
        _fail(f"{exc.format_message()} (see: {command} --help)", 2)
    except typer.Abort:
        _fail("interrupted", 130)
    except SkillchainError as exc:
        if debug:
            raise
        _fail(str(exc), exc.exit_code)
    sys.exit(code if isinstance(code, int) else 0)
