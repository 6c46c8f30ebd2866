"""Commands that read specs and the catalogue without physics: ``validate`` and ``objects``."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Annotated

import typer
from rich.table import Table

from skillchain.cli.app import app, out
from skillchain.cli.task_commands import uncovered_warnings
from skillchain.errors import SpecError

LAYOUTS_CHECKED = 200
"""Resets whose placements ``validate`` draws."""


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
    for line in uncovered_warnings(file, spec, marks):  # a policy asked for a turn it never saw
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
