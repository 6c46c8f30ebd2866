"""Typed success predicates of task subtasks, read from YAML as data (never ``eval``).

A predicate is a mapping with a ``type`` and that type's fields, e.g.
``{type: on, object: cup, support: counter}``; ``all_of``, ``any_of`` and ``not`` combine them.
Every predicate answers :meth:`~PredicateBase.evaluate` from a :class:`WorldState` alone, and
:meth:`~PredicateBase.references` names the scene objects, particle groups and joints it reads, so
a task spec can be checked against its scene before anything runs.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Iterator
from dataclasses import dataclass
from typing import Annotated, Any, ClassVar, Literal, get_args

from pydantic import ConfigDict, Field

from skillchain import geometry
from skillchain.sim.world_state import WorldState
from skillchain.specio import FrozenModel, Loc

RefKind = Literal["object", "container", "particles", "joint"]


@dataclass(frozen=True)
class Reference:
    """A name a predicate reads, and where it stands inside the predicate.

    Attributes:
        loc: Path of the field inside the predicate (``("of", 1, "object")``).
        kind: What the name must be: a scene ``object``, a ``container`` (an object that holds
            particles: a cup or bowl), a ``particles`` group, or a ``joint``.
        name: The name.
    """

    loc: Loc
    kind: RefKind
    name: str


def _bottom(state: WorldState, obj: str) -> float:
    return float(state.objects[obj].pos[2] - state.extents[obj][2])


def _top(state: WorldState, obj: str) -> float:
    return float(state.objects[obj].pos[2] + state.extents[obj][2])


def _require_type(schema: dict[str, Any]) -> None:
    # ``type`` has a default for Python callers, but a spec file must always say it (the union
    # is told apart by it), so editors should ask for it.
    schema["required"] = ["type", *(k for k in schema.get("required", []) if k != "type")]


class PredicateBase(FrozenModel, ABC):
    """Base of every predicate.

    Leaf predicates list the fields holding names in ``_object_fields`` (scene objects) and
    ``_particle_fields`` (particle groups); combinators override :meth:`references`.
    """

    model_config = ConfigDict(json_schema_extra=_require_type)

    _object_fields: ClassVar[tuple[str, ...]] = ()
    _particle_fields: ClassVar[tuple[str, ...]] = ()

    @abstractmethod
    def evaluate(self, state: WorldState) -> bool:
        """Whether the predicate holds in ``state``."""

    def possible(self, state: WorldState) -> bool:
        """Whether the predicate can still come to hold from ``state``: False only when it
        cannot (more of the particles it needs are lost for good than it can spare,
        :meth:`WorldState.lost`); True for every predicate that cannot tell."""
        del state
        return True

    def references(self) -> Iterator[Reference]:
        """Every name the predicate reads, with its place inside the predicate."""
        for f in self._object_fields:
            yield Reference((f,), "object", getattr(self, f))
        for f in self._particle_fields:
            yield Reference((f,), "particles", getattr(self, f))

    def leaves(self) -> Iterator[PredicateBase]:
        """The leaf predicates it is made of (itself, for a leaf)."""
        yield self

    def achievable_by(self, made_true: frozenset[PredicateBase]) -> bool:
        """Whether subtasks whose success predicates have the leaves ``made_true`` can make
        it hold (a leaf: it is one of them; ``not``: assumed so, it cannot be told)."""
        return self in made_true

    def lasting(self) -> PredicateBase | None:
        """What of the predicate tests lasting effects: its leaves of :data:`TRANSIENT_TYPES`
        (held, near, lifted) dropped, or None when nothing is left. A pour's ``particles_in
        and in_gripper`` lasts as its ``particles_in``; a grasp's ``in_gripper`` not at all."""
        return None if str(getattr(self, "type", "")) in TRANSIENT_TYPES else self

    def objects(self) -> set[str]:
        """Names of the scene objects the predicate reads (an articulation's joint
        ``cabinet/drawer`` counts as its object ``cabinet``; particle groups are not objects)."""
        names = set()
        for ref in self.references():
            if ref.kind in ("object", "container"):
                names.add(ref.name)
            elif ref.kind == "joint" and "/" in ref.name:
                names.add(ref.name.split("/", 1)[0])
        return names


class JointAbove(PredicateBase):
    """A named joint (``cabinet/drawer``, ``robot0_joint1``) is at least ``value``."""

    type: Literal["joint_above"] = "joint_above"
    joint: str
    value: float

    def evaluate(self, state: WorldState) -> bool:
        return bool(state.joints[self.joint] >= self.value)

    def references(self) -> Iterator[Reference]:
        yield Reference(("joint",), "joint", self.joint)


class JointBelow(PredicateBase):
    """A named joint (``faucet/valve``) is at most ``value`` (shut again)."""

    type: Literal["joint_below"] = "joint_below"
    joint: str
    value: float

    def evaluate(self, state: WorldState) -> bool:
        return bool(state.joints[self.joint] <= self.value)

    def references(self) -> Iterator[Reference]:
        yield Reference(("joint",), "joint", self.joint)


class InGripper(PredicateBase):
    """Both fingers touch ``object``."""

    type: Literal["in_gripper"] = "in_gripper"
    object: str
    _object_fields = ("object",)

    def evaluate(self, state: WorldState) -> bool:
        return state.pinched(self.object)


class On(PredicateBase):
    """``object``'s bottom rests on ``support``'s top, and the gripper does not hold it.

    Attributes:
        xy_tolerance: Largest horizontal distance of the two centres (m).
        z_tolerance: Largest gap between object bottom and support top, either way (m).
    """

    type: Literal["on"] = "on"
    object: str
    support: str
    xy_tolerance: float = Field(0.03, gt=0.0)
    z_tolerance: float = Field(0.01, gt=0.0)
    _object_fields = ("object", "support")

    def evaluate(self, state: WorldState) -> bool:
        a, b = state.objects[self.object].pos, state.objects[self.support].pos
        gap = _bottom(state, self.object) - _top(state, self.support)
        close = geometry.distance(a[:2], b[:2]) <= self.xy_tolerance and abs(gap) <= self.z_tolerance
        return close and not state.pinched(self.object)


_BOTTOM_UP = 0.005  # how far above its bottom face a load's point in a container is taken (m)


class Inside(PredicateBase):
    """``object`` stands in ``container``: the middle of its bottom face (5 mm up, along its own
    axis) is within the container's cylinder (footprint radius, bottom to top) or its drawer.
    The bottom, not the centre: a leg standing in a shallow bowl is in it, its centre above
    the rim; a box resting on the rim is not."""

    type: Literal["inside"] = "inside"
    object: str
    container: str
    _object_fields = ("object", "container")

    def evaluate(self, state: WorldState) -> bool:
        obj = self.object
        bottom = state.objects[obj].pos - (float(state.extents[obj][2]) - _BOTTOM_UP) * state.up_axis(obj)
        return bool(state.points_inside(bottom, self.container)[0])


class Near(PredicateBase):
    """The centres of ``object`` and ``to`` are at most ``distance`` apart (m)."""

    type: Literal["near"] = "near"
    object: str
    to: str
    distance: float = Field(gt=0.0)
    _object_fields = ("object", "to")

    def evaluate(self, state: WorldState) -> bool:
        d = geometry.distance(state.objects[self.object].pos, state.objects[self.to].pos)
        return d <= self.distance


class Lifted(PredicateBase):
    """``object``'s bottom is at least ``height`` (m) above the table top."""

    type: Literal["lifted"] = "lifted"
    object: str
    height: float = Field(ge=0.0)
    _object_fields = ("object",)

    def evaluate(self, state: WorldState) -> bool:
        return _bottom(state, self.object) - float(state.table_top[2]) >= self.height


class Upright(PredicateBase):
    """``object``'s own z axis is within ``max_tilt_deg`` of vertical."""

    type: Literal["upright"] = "upright"
    object: str
    max_tilt_deg: float = Field(gt=0.0, le=180.0)
    _object_fields = ("object",)

    def evaluate(self, state: WorldState) -> bool:
        return state.upright(self.object, self.max_tilt_deg)


class ParticlesIn(PredicateBase):
    """At least ``fraction`` of particle group ``group`` lies inside ``container``'s cylinder."""

    type: Literal["particles_in"] = "particles_in"
    group: str
    container: str
    fraction: float = Field(0.8, gt=0.0, le=1.0)
    _object_fields = ("container",)
    _particle_fields = ("group",)

    def evaluate(self, state: WorldState) -> bool:
        pts = state.particles[self.group]
        if not len(pts):
            return False
        return float(state.points_inside(pts, self.container).mean()) >= self.fraction

    def possible(self, state: WorldState) -> bool:
        n = len(state.particles[self.group])
        return n > 0 and (n - state.lost(self.group, self.container)) / n >= self.fraction


class Filled(PredicateBase):
    """Container ``container`` (a cup or bowl) is at least ``fraction`` full: the particles
    inside it (of ``group``, or of every group) over the count that fills it to the brim,
    computed from its volume (:meth:`WorldState.fill`), not from how many the scene holds."""

    type: Literal["filled"] = "filled"
    container: str
    fraction: float = Field(0.8, gt=0.0, le=1.0)
    group: str | None = None

    def evaluate(self, state: WorldState) -> bool:
        return state.fill(self.container, self.group) >= self.fraction

    def possible(self, state: WorldState) -> bool:
        return state.fill_within_reach(self.container, self.group) >= self.fraction

    def references(self) -> Iterator[Reference]:
        yield Reference(("container",), "container", self.container)
        if self.group is not None:
            yield Reference(("group",), "particles", self.group)


class Connected(PredicateBase):
    """Parts ``a`` and ``b`` are joined (``state.connections``: the welds the scene has made)."""

    type: Literal["connected"] = "connected"
    a: str
    b: str
    _object_fields = ("a", "b")

    def evaluate(self, state: WorldState) -> bool:
        return frozenset((self.a, self.b)) in state.connections


class AllOf(PredicateBase):
    """Every predicate in ``of`` holds."""

    type: Literal["all_of"] = "all_of"
    of: tuple[Predicate, ...] = Field(min_length=1)

    def evaluate(self, state: WorldState) -> bool:
        return all(p.evaluate(state) for p in self.of)

    def possible(self, state: WorldState) -> bool:
        return all(p.possible(state) for p in self.of)

    def references(self) -> Iterator[Reference]:
        for i, p in enumerate(self.of):
            for ref in p.references():
                yield Reference(("of", i, *ref.loc), ref.kind, ref.name)

    def leaves(self) -> Iterator[PredicateBase]:
        for p in self.of:
            yield from p.leaves()

    def achievable_by(self, made_true: frozenset[PredicateBase]) -> bool:
        return all(p.achievable_by(made_true) for p in self.of)

    def lasting(self) -> PredicateBase | None:
        kept = tuple(q for p in self.of if (q := p.lasting()) is not None)
        return None if not kept else kept[0] if len(kept) == 1 else AllOf(of=kept)


class AnyOf(PredicateBase):
    """At least one predicate in ``of`` holds."""

    type: Literal["any_of"] = "any_of"
    of: tuple[Predicate, ...] = Field(min_length=1)

    def evaluate(self, state: WorldState) -> bool:
        return any(p.evaluate(state) for p in self.of)

    def possible(self, state: WorldState) -> bool:
        return any(p.possible(state) for p in self.of)

    def references(self) -> Iterator[Reference]:
        for i, p in enumerate(self.of):
            for ref in p.references():
                yield Reference(("of", i, *ref.loc), ref.kind, ref.name)

    def leaves(self) -> Iterator[PredicateBase]:
        for p in self.of:
            yield from p.leaves()

    def achievable_by(self, made_true: frozenset[PredicateBase]) -> bool:
        return any(p.achievable_by(made_true) for p in self.of)

    def lasting(self) -> PredicateBase | None:
        kept = tuple(q for p in self.of if (q := p.lasting()) is not None)
        return None if not kept else kept[0] if len(kept) == 1 else AnyOf(of=kept)


class Not(PredicateBase):
    """The predicate ``of`` does not hold."""

    type: Literal["not"] = "not"
    of: Predicate

    def evaluate(self, state: WorldState) -> bool:
        return not self.of.evaluate(state)

    def references(self) -> Iterator[Reference]:
        for ref in self.of.references():
            yield Reference(("of", *ref.loc), ref.kind, ref.name)

    def leaves(self) -> Iterator[PredicateBase]:
        yield from self.of.leaves()

    def achievable_by(self, made_true: frozenset[PredicateBase]) -> bool:
        return True

    def lasting(self) -> PredicateBase | None:
        inner = self.of.lasting()
        return None if inner is None else Not(of=inner)


Predicate = Annotated[
    JointAbove
    | JointBelow
    | InGripper
    | On
    | Inside
    | Near
    | Lifted
    | Upright
    | ParticlesIn
    | Filled
    | Connected
    | AllOf
    | AnyOf
    | Not,
    Field(discriminator="type"),
]
"""Any predicate, told apart by its ``type`` field."""

PREDICATE_TYPES: tuple[str, ...] = tuple(
    m.model_fields["type"].default for m in get_args(get_args(Predicate)[0])
)
"""The ``type`` of every predicate (for messages)."""

TRANSIENT_TYPES: tuple[str, ...] = ("in_gripper", "near", "lifted")
"""Predicates that turn false by design once the next skill moves on (the hand lets go, or
leaves): a subtask marked ``persistent`` may not test them."""

for _model in (AllOf, AnyOf, Not):
    _model.model_rebuild()
