"""Whether a task asks a shipped skill policy for what it was trained on, judged at validation
from the skills' own specs (``skills/<skill>.yaml``, the scenes their policies trained in).

A bolted object's turn is the check: a cabinet's or a faucet's yaw turns its handle's direction,
and the policies see it in the table's frame, so a turn outside the trained range is out of
their distribution. And a skill may declare roles whose object must stand where it trained
(:attr:`~skillchain.skills.base.Skill.area_roles`: ``pour``'s target, where tipping the cup
keeps within the arm's reach; there its oracle fails too: 0 of 6 with the bowl at x 0.05-0.12 m,
0 of 6 at y -0.05-0.02 m). Measured: the shipped ``open`` (trained on drawer cabinets turned ±0.25
rad) opened 1 of 10 drawers turned 0.35-0.45 rad; ``open_hinge`` (faucets ±0.25 rad) opened
none of 8 faucets turned 1.57 rad. The oracles opened all of them. A free object's turn and other
positions are not judged: the policies observe those relative to the hand, and the reach check
(:mod:`~skillchain.graph.reach_check`) judges positions.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from skillchain.graph.spec import TaskSpec
from skillchain.paths import SKILLS_DIR
from skillchain.skills.base import SKILLS
from skillchain.skills.spec import load_skill_spec
from skillchain.specio import Loc

YAW_SLACK = 0.05
"""Turn (rad) past a trained range still counted inside it."""
AREA_SLACK = 0.01
"""Distance (m) past a trained placement range still counted inside it."""


@dataclass(frozen=True)
class Uncovered:
    """A subtask that binds a bolted object its skill's policy was not trained on.

    Attributes:
        subtask: The subtask's id.
        skill: Its skill.
        obj: The task's object.
        loc: That object's placement.
        asked: The task's yaw range (rad).
        trained: The yaw ranges the skill trained on for this type of object (none: the type
            was not trained on).
        trained_types: The types of object the skill trained on in this role.
    """

    subtask: str
    skill: str
    obj: str
    loc: Loc
    asked: tuple[float, float]
    trained: tuple[tuple[float, float], ...]
    trained_types: tuple[str, ...]


@dataclass(frozen=True)
class OutsideArea:
    """A subtask that places an object of one of its skill's area roles outside the placement
    ranges the skill trained on.

    Attributes:
        subtask: The subtask's id.
        skill: Its skill.
        role: The role.
        obj: The task's object.
        loc: That object's placement.
        asked: The task's ``(x range, y range)`` (m).
        trained: The trained ``(x range, y range)`` of each shape of the skill's object.
    """

    subtask: str
    skill: str
    role: str
    obj: str
    loc: Loc
    asked: tuple[tuple[float, float], tuple[float, float]]
    trained: tuple[tuple[tuple[float, float], tuple[float, float]], ...]


def _within(asked: tuple[float, float], trained: tuple[float, float], slack: float) -> bool:
    return trained[0] - slack <= asked[0] and asked[1] <= trained[1] + slack


def uncovered(spec: TaskSpec, skills_dir: Path = SKILLS_DIR) -> list[Uncovered | OutsideArea]:
    """Every subtask binding a bolted object of a type, or turned by a yaw, that its skill's
    spec did not train on, or an object of an area role outside the trained ranges.

    Args:
        spec: The task.
        skills_dir: Where the skills' specs are.
    """
    index = {o.name: i for i, o in enumerate(spec.scene.objects)}
    out: list[Uncovered | OutsideArea] = []
    for sub in spec.subtasks:
        path = skills_dir / f"{sub.skill}.yaml"
        if not path.exists():  # a skill without a spec of its own (e.g. scripted)
            continue
        skill = load_skill_spec(path)
        for role, name in sub.bind.items():
            trained_name = skill.bind.get(role)
            if name not in index or trained_name is None:  # a site, or a role it does not train
                continue
            obj = spec.scene.objects[index[name]]
            where = ("scene", "objects", index[name], "placement")
            trained_obj = skill.scene.object(trained_name)
            if role in SKILLS.get(sub.skill).area_roles and obj.placement.on_table:
                areas = tuple((p.x, p.y) for _, p in trained_obj.shapes())
                p = obj.placement
                if not any(_within(p.x, ax, AREA_SLACK) and _within(p.y, ay, AREA_SLACK) for ax, ay in areas):
                    out.append(OutsideArea(sub.id, sub.skill, role, name, where, (p.x, p.y), areas))
            if not obj.fixed:
                continue
            kinds = trained_obj.shapes()
            yaws = tuple(p.yaw for t, p in kinds if t == obj.type)
            lo, hi = obj.placement.yaw
            if any(a - YAW_SLACK <= lo and hi <= b + YAW_SLACK for a, b in yaws):
                continue
            types = tuple(dict.fromkeys(t for t, _ in kinds))
            out.append(Uncovered(sub.id, sub.skill, name, where, (lo, hi), yaws, types))
    return out


def _span(r: tuple[float, float]) -> str:
    return f"[{r[0]:+.2f}, {r[1]:+.2f}]"


def words(u: Uncovered | OutsideArea) -> str:
    """What :func:`uncovered` found, and what to do, in words."""
    if isinstance(u, OutsideArea):
        areas = " or ".join(f"x {_span(x)}, y {_span(y)}" for x, y in dict.fromkeys(u.trained))
        return (
            f"subtask {u.subtask!r}: {u.skill} works with its {u.role!r} object standing where it "
            f"trained, {areas} m (its oracle too; docs/skills.md); {u.obj!r} stands "
            f"at x {_span(u.asked[0])}, y {_span(u.asked[1])} m, so the subtask will likely fail: "
            f"place {u.obj!r} within that area"
        )
    if not u.trained:
        return (
            f"subtask {u.subtask!r}: the shipped {u.skill} policy trained on {', '.join(u.trained_types)} "
            f"in this role, not on {u.obj!r}'s type, so it may fail here, and its oracle may as well: check "
            f"with `skillchain evaluate FILE --policy oracle` and `--policy skills`, or retrain {u.skill} "
            f"with a variant of this type (skills/{u.skill}.yaml: variants) once its oracle holds there"
        )
    ranges = " and ".join(f"[{a:+.2f}, {b:+.2f}]" for a, b in u.trained)
    return (
        f"subtask {u.subtask!r}: the shipped {u.skill} policy trained with this kind of object "
        f"turned (yaw) within {ranges} rad; {u.obj!r} turns [{u.asked[0]:+.2f}, {u.asked[1]:+.2f}] rad, "
        f"so the policy may fail here, and its oracle may as well (docs/skills.md): turn it within the "
        f"trained range, check with `skillchain evaluate FILE --policy oracle` and `--policy skills`, "
        f"or retrain {u.skill} with the range widened (skills/{u.skill}.yaml: placement.yaw) once its "
        f"oracle holds there"
    )
