"""The skill commands: ``train-skill``, ``eval-skill``, ``bank`` and ``skills list|show|ship``."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Annotated, Any

import typer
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
    skills_app,
)
from skillchain.errors import SpecError
from skillchain.metrics import SkillEvalResult
from skillchain.paths import SKILLS_DIR, repo_path
from skillchain.registry import choice_hint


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
    progress: ProgressOption = True,
    force: ForceOption = False,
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
            command=command_line(),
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
        command=command_line(),
        force=force,
    )
    out.print(res.held_out.summary())
    out.print(f"{res.env_steps} env steps in {res.wall_time_s / 60:.1f} min; run folder {res.run_dir}")
    if ship:
        out.print(f"shipped to {ship_run(res.run_dir, spec.skill)}")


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
    progress: ProgressOption = True,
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
    parallel = parallel_of(workers, address)  # bad --workers / --address fail before any scene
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
    progress: ProgressOption = True,
) -> None:
    """Collect a start-state bank: terminal states of SKILL's preceding chain, as snapshots."""
    from skillchain.skills.bank import StartBank, collect
    from skillchain.skills.spec import resolve_skill_spec

    if policy not in ("library", "oracle"):
        raise SpecError(f"--policy {policy!r}: {choice_hint(policy, ['library', 'oracle'])}")
    spec, _ = resolve_skill_spec(skill)
    spec = spec.model_copy(update={"start": spec.start.model_copy(update={"bank": None, "type": "chain"})})
    snaps, failed = collect(spec, policy, episodes, seed, progress, parallel_of(workers, address))
    chain = " → ".join(c.skill for c in spec.start.chain)
    path = out_path or SKILLS_DIR / "banks" / f"{spec.skill}.npz"
    StartBank(tuple(snaps), spec.scene_hash(), f"{chain} by {policy}, seed {seed}").save(path)
    out.print(f"wrote {len(snaps)} start states to {path} ({failed} predecessor runs failed on the way)")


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


@skills_app.command("ship")
def skills_ship_cmd(
    run_dir: Annotated[Path, typer.Argument(help="A finished train-skill run folder.")],
) -> None:
    """Install a finished run's policy.zip + card.json (+ video.mp4) into skills/library/<skill>/."""
    from skillchain.skills.library import read_card, ship

    card = read_card(run_dir)
    out.print(f"shipped {card.skill} to {ship(run_dir, card.skill)}")
