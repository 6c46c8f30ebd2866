"""The vocabulary a task author writes with: a skill in words and numbers (``skillchain skills
show``: what it binds, what it takes, when it starts and stops, its shipped card) and the
object catalogue (``skillchain objects``).

Everything here is read off the skill class (its roles, ``accepts``, parameter model and the
``Attributes:`` of that model's docstring) and the library, so it cannot drift from the code.
"""

from __future__ import annotations

import dataclasses
import inspect
import re
from pathlib import Path
from typing import Any

from annotated_types import Ge, Gt, Le, Lt
from pydantic.fields import FieldInfo

from skillchain.errors import CheckpointError
from skillchain.paths import SKILLS_DIR
from skillchain.sim.catalogue import CATALOGUE, site_kind
from skillchain.skills.base import SKILLS, Skill, SkillParams
from skillchain.skills.library import LIBRARY, read_card
from skillchain.skills.spec import SkillSpec, load_skill_spec

_BOUNDS = ((Ge, "ge", ">="), (Gt, "gt", ">"), (Le, "le", "<="), (Lt, "lt", "<"))


def attribute_docs(model: type[Any]) -> dict[str, str]:
    """The ``Attributes:`` (or ``Args:``) entries of ``model``'s Google docstring, by name,
    each joined into one line; also those of its bases (a subclass's own win)."""
    out: dict[str, str] = {}
    for cls in reversed(model.__mro__):
        doc = inspect.getdoc(cls) if cls.__doc__ else None
        if not doc:
            continue
        section = re.split(r"^(?:Attributes|Args):\s*$", doc, maxsplit=1, flags=re.M)
        if len(section) < 2:
            continue
        name, lines = None, []
        for line in section[1].splitlines():
            if line and not line.startswith(" "):
                break  # the next section
            m = re.match(r"^    (\w+)(?: \([^)]*\))?: (.*)$", line)
            if m:
                if name:
                    out[name] = " ".join(lines)
                name, lines = m.group(1), [m.group(2).strip()]
            elif name and line.strip():
                lines.append(line.strip())
        if name:
            out[name] = " ".join(lines)
    return out


def _bounds(info: FieldInfo) -> str:
    """``> 0, <= 90`` from a field's constraints; empty without."""
    parts = []
    for meta in info.metadata:
        for kind, attr, sign in _BOUNDS:
            if isinstance(meta, kind):
                parts.append(f"{sign} {getattr(meta, attr)}")
    return ", ".join(parts)


def describe_params(model: type[SkillParams]) -> list[dict[str, Any]]:
    """Every parameter of ``model``: name, default, allowed range and what it does."""
    docs = attribute_docs(model)
    rows = []
    for name, info in model.model_fields.items():
        default = info.get_default(call_default_factory=True)
        rows.append(
            {
                "name": name,
                "default": list(default) if isinstance(default, tuple) else default,
                "range": _bounds(info),
                "description": info.description or docs.get(name, ""),
            }
        )
    return rows


def describe_skill(name: str, library: Path = LIBRARY) -> dict[str, Any]:
    """A skill's roles (and the kinds each accepts), parameters, initiation and termination in
    words, and its shipped card (``None`` when none is shipped).

    Raises:
        UnknownNameError: No skill of that name (the message suggests one).
    """
    cls: type[Skill] = SKILLS.get(name)
    try:
        card = read_card(library / name).model_dump(mode="json")
    except CheckpointError:
        card = None
    doc = inspect.getdoc(cls) or ""
    trained = load_skill_spec(SKILLS_DIR / f"{name}.yaml") if cls.area_roles else None
    return {
        "skill": name,
        "summary": doc.split("\n\n", 1)[0].replace("\n", " "),
        "roles": [
            {
                "role": role,
                "accepts": list(cls.accepts[role]) if role in cls.accepts else None,
                "sites": role in cls.site_roles,
                # Where its object must stand (the ranges it trained on), for an area role.
                "area": _area(trained, role) if trained is not None and role in cls.area_roles else None,
            }
            for role in cls.roles
        ],
        "params": describe_params(cls.params_model),
        "initiation": cls.initiation,
        "termination": cls.termination,
        "card": card,
    }


def _area(spec: SkillSpec, role: str) -> list[dict[str, list[float]]]:
    """The ``x``/``y`` placement ranges of the object bound to ``role`` in the skill's own
    scene, one per shape it takes."""
    places = [p for _, p in spec.scene.object(spec.bind[role]).shapes()]
    return [{"x": list(p.x), "y": list(p.y)} for p in dict.fromkeys(places)]


def describe_objects() -> list[dict[str, Any]]:
    """Every catalogue type (:data:`~skillchain.sim.catalogue.CATALOGUE`): its size fields,
    sites and joints, and the skill roles that accept it or its sites (``grasp.object``)."""
    rows = []
    for kind in CATALOGUE.values():
        site_kinds = {site_kind(kind.type, s) for s in kind.sites}
        taken = []
        for name in SKILLS:
            for role, kinds in SKILLS.get(name).accepts.items():
                if kind.type in kinds:
                    taken.append(f"{name}.{role}")
                if sites := sorted(site_kinds & set(kinds)):
                    taken.append(f"{name}.{role} ({', '.join(sites)})")
        rows.append({**dataclasses.asdict(kind), "bound_by": taken})
    return rows
