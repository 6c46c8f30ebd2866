"""Whether a task asks a shipped skill policy for what it was trained on, judged at validation
from the skills' own specs (``skills/<skill>.yaml``, the scenes their policies trained in).

A bolted object's turn is the check: a cabinet's or a faucet's yaw turns its handle's direction,
and the policies see it in the table's frame, so a turn outside the trained range is out of
their distribution. Measured: the shipped ``open`` (trained on drawer cabinets turned ±0.25
rad) opened 1 of 10 drawers turned 0.35-0.45 rad; ``open_hinge`` (faucets ±0.25 rad) opened
none of 8 faucets turned 1.57 rad. The oracles opened all of them. A free object's turn and
every object's position are not judged: the policies observe those relative to the hand, and
the reach check (:mod:`~skillchain.graph.reach_check`) judges positions.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from skillchain.graph.spec import TaskSpec
from skillchain.paths import SKILLS_DIR
from skillchain.sim.spec import ObjectSpec
from skillchain.skills.spec import load_skill_spec
from skillchain.specio import Loc

YAW_SLACK = 0.05
"""Turn (rad) past a trained range still counted inside it."""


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


def _trained_kinds(obj: ObjectSpec) -> list[tuple[str, tuple[float, float]]]:
    """``(type, yaw range)`` of every shape the skill scene's object takes."""
    if not obj.variants:
        return [(obj.type, obj.placement.yaw)]
    return [(v.type, (v.placement or obj.placement).yaw) for v in obj.variants]


def uncovered(spec: TaskSpec, skills_dir: Path = SKILLS_DIR) -> list[Uncovered]:
    """Every subtask binding a bolted object of a type, or turned by a yaw, that its skill's
    spec did not train on.

    Args:
        spec: The task.
        skills_dir: Where the skills' specs are.
    """
    index = {o.name: i for i, o in enumerate(spec.scene.objects)}
    out = []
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
            if not obj.fixed:
                continue
            kinds = _trained_kinds(skill.scene.object(trained_name))
            yaws = tuple(y for t, y in kinds if t == obj.type)
            lo, hi = obj.placement.yaw
            if any(a - YAW_SLACK <= lo and hi <= b + YAW_SLACK for a, b in yaws):
                continue
            where = ("scene", "objects", index[name], "placement")
            types = tuple(dict.fromkeys(t for t, _ in kinds))
            out.append(Uncovered(sub.id, sub.skill, name, where, (lo, hi), yaws, types))
    return out


def words(u: Uncovered) -> str:
    """What :func:`uncovered` found, and what to do, in words."""
    if not u.trained:
        return (
            f"subtask {u.subtask!r}: the shipped {u.skill} policy trained on {', '.join(u.trained_types)} "
            f"in this role, not on {u.obj!r}'s type, so it may fail here (its oracle does not): check "
            f"with `skillchain evaluate FILE --policy skills`, or retrain {u.skill} with a variant of "
            f"this type (skills/{u.skill}.yaml: variants)"
        )
    ranges = " and ".join(f"[{a:+.2f}, {b:+.2f}]" for a, b in u.trained)
    return (
        f"subtask {u.subtask!r}: the shipped {u.skill} policy trained with this kind of object "
        f"turned (yaw) within {ranges} rad; {u.obj!r} turns [{u.asked[0]:+.2f}, {u.asked[1]:+.2f}] rad, "
        f"so the policy may fail here (its oracle does not): turn it within the trained range, check "
        f"with `skillchain evaluate FILE --policy skills`, or retrain {u.skill} with the range widened "
        f"(skills/{u.skill}.yaml: placement.yaw)"
    )
