"""The task spec (``tasks/<name>.yaml``): a scene and a partial order of skill subtasks.

A task binds skills of the library to the objects of one scene. Each subtask names the subtasks
it must run ``after``; together they form a DAG, so independent subtasks (four table legs) may
run in any order. A goal-only task gives no ``after`` at all: its ``goal`` (subtask ids, or a
predicate over the scene) says what must hold, ``requires`` states a subtask's physical
precondition, and ``persistent`` subtasks are done only while their success holds (see
:mod:`skillchain.graph.graph` for how done-ness works). :func:`load_task_spec` checks
everything a task can get wrong without running it and reports the first problem as one line
``file:line:col: key: message``.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Iterator
from pathlib import Path
from typing import Annotated, Any, get_args

from pydantic import BaseModel, Field, ValidationError, field_validator, model_validator
from pydantic_core import InitErrorDetails

import skillchain.skills  # noqa: F401  (registers the skills)
from skillchain.errors import SkillchainError
from skillchain.graph.predicates import (
    PREDICATE_TYPES,
    TRANSIENT_TYPES,
    Connected,
    Filled,
    Predicate,
    PredicateBase,
    Reference,
)
from skillchain.paths import SKILLS_DIR
from skillchain.registry import Registry
from skillchain.sim.catalogue import joint_names, socket_index
from skillchain.sim.spec import MAX_PARTICLES, SceneSpec
from skillchain.sim.world_state import FILL_PACKING
from skillchain.skills.base import SKILLS, SkillParams
from skillchain.specio import (
    FrozenModel,
    Loc,
    LocatedError,
    describe_located,
    format_validation_error,
    load_spec,
    located_problem,
    plain,
    plain_details,
    read_yaml,
)

ID_PATTERN = r"^[a-z][a-z0-9_]*$"
DEFAULT_MAX_STEPS = 100
"""Step budget of a subtask whose skill has no spec file with ``max_steps``."""
ARM_JOINTS = tuple(f"robot0_joint{i}" for i in range(1, 8))
"""Joint names of the Panda arm, as :class:`~skillchain.sim.world_state.WorldState` has them."""


def default_max_steps(skill: str, skills_dir: Path = SKILLS_DIR) -> int:
    """The ``max_steps`` of the skill's own spec ``<skills_dir>/<skill>.yaml``, else 100.

    Only that one key is read (the skill spec is not validated here), so a task stays loadable
    while a skill spec is being edited.

    Raises:
        SpecError: If the skill's spec file exists but is not valid YAML.
    """
    path = skills_dir / f"{skill}.yaml"
    if not path.exists():
        return DEFAULT_MAX_STEPS
    data, _ = read_yaml(path)
    value = data.get("max_steps") if isinstance(data, dict) else None
    return value if isinstance(value, int) and value > 0 else DEFAULT_MAX_STEPS


class SubtaskSpec(FrozenModel):
    """One skill run on bound objects, with its success test and dependencies.

    Attributes:
        id: Name of the subtask within the task.
        skill: Registered skill name.
        bind: The skill's roles → scene object names.
        params: The skill's parameters (validated by its ``params_model``).
        max_steps: Step budget; ``None``: the skill spec's ``max_steps`` (:func:`default_max_steps`).
        success: When the subtask is done; ``None``: the bound skill's own ``succeeded()``.
        after: Ids of the subtasks that must be done before this one may start.
        retries: How often the subtask may be tried again after it fails or times out (one
            budget per episode: a persistent subtask that comes undone and is redone spends it).
        requires: A physical precondition on the subtask's own objects (a drawer open before
            reaching into it), checked on the state with the skill's initiation set.
        persistent: Done only while ``success`` holds now (a lasting effect: ``connected``,
            ``on``, ``inside``, ``joint_above``, ``particles_in``, ``upright``); when it stops
            holding the subtask, and the done transient subtasks on its object, may run again.
    """

    id: str = Field(pattern=ID_PATTERN)
    skill: str
    bind: dict[str, str]
    params: dict[str, Any] = Field(default_factory=dict)
    max_steps: int | None = Field(
        None, gt=0, description="default: max_steps of skills/<skill>.yaml, else 100"
    )
    success: Predicate | None = Field(None, description="default: the skill's own success test")
    after: tuple[str, ...] = ()
    retries: int = Field(2, ge=0)
    requires: Predicate | None = Field(None, description="a physical precondition, checked with can_start")
    persistent: bool = Field(False, description="done only while success holds (a lasting effect)")

    @field_validator("skill")
    @classmethod
    def _known_skill(cls, v: str) -> str:
        if v not in SKILLS:
            raise ValueError(SKILLS.unknown_message(v))
        return v

    def parsed_params(self) -> SkillParams:
        """``params`` validated by the skill's parameter model."""
        return SKILLS.get(self.skill).params_model.model_validate(self.params)

    def resolved_max_steps(self, skills_dir: Path = SKILLS_DIR) -> int:
        """``max_steps``, or the default of the skill (:func:`default_max_steps`)."""
        return self.max_steps if self.max_steps is not None else default_max_steps(self.skill, skills_dir)


class TaskSpec(FrozenModel):
    """A long-horizon task: one scene and the subtasks that solve it.

    Attributes:
        name: Task name.
        description: What the task is, for people.
        scene: The scene every subtask runs in.
        subtasks: The subtasks, in declaration order (the tie-break of every ordering).
        goal: Ids of the subtasks that must all be done for the task to be done (default: all),
            or a predicate over the scene that must hold (``any_of`` for a choice).
        decisions: The high level's budget of decisions per episode (default: twice the
            subtasks plus two). A tight budget makes a wrong choice cost the episode, not only
            time; the chain executor is not bound by it.
    """

    name: str = Field(pattern=ID_PATTERN)
    description: str = ""
    scene: SceneSpec
    subtasks: tuple[SubtaskSpec, ...] = Field(min_length=1)
    goal: Annotated[tuple[str, ...], Field(min_length=1)] | Predicate | None = Field(
        None, description="subtask ids, or a predicate; default: every subtask"
    )
    decisions: int | None = Field(None, ge=1, description="the high level's decisions per episode")

    @model_validator(mode="after")
    def _consistent(self) -> TaskSpec:
        problem = next(task_problems(self), None)
        if problem is not None:
            raise problem
        return self

    @property
    def goal_ids(self) -> tuple[str, ...]:
        """The subtasks that must be done (``goal``'s ids, or every subtask; none for a goal
        predicate)."""
        if isinstance(self.goal, PredicateBase):
            return ()
        return self.goal if self.goal is not None else tuple(s.id for s in self.subtasks)

    @property
    def goal_predicate(self) -> PredicateBase | None:
        """The goal, when it is a predicate over the scene."""
        return self.goal if isinstance(self.goal, PredicateBase) else None

    @property
    def dependencies(self) -> dict[str, tuple[str, ...]]:
        """Each subtask's ``after`` list, by id."""
        return {s.id: tuple(s.after) for s in self.subtasks}

    def subtask(self, sid: str) -> SubtaskSpec:
        """The subtask with id ``sid``.

        Raises:
            UnknownNameError: If there is none (suggesting close ids).
        """
        reg: Registry[SubtaskSpec] = Registry("subtask")
        for s in self.subtasks:
            reg.add(s.id, s)
        return reg.get(sid)


# -- checks that need the whole task -------------------------------------------------------------


def _registry(kind: str, names: Iterable[str]) -> Registry[None]:
    """A registry of bare names, for "did you mean" messages."""
    reg: Registry[None] = Registry(kind)
    for n in names:
        if n not in reg:
            reg.add(n, None)
    return reg


def _binding_problems(i: int, sub: SubtaskSpec, scene: SceneSpec) -> Iterator[LocatedError]:
    where: Loc = ("subtasks", i, "bind")
    objects = _registry("object", [o.name for o in scene.objects])
    groups = {p.name for p in scene.particles}
    for role, obj in sub.bind.items():
        if "/" in obj and obj.split("/", 1)[0] in objects:
            continue  # a site ("top/socket0"): the skill's check_bindings below checks it
        if obj not in objects:
            hint = f"; {obj!r} is a particle group" if obj in groups else ""
            yield LocatedError((*where, role), objects.unknown_message(obj) + hint)
            return
    try:
        SKILLS.get(sub.skill).check_bindings(sub.bind, scene)
    except (SkillchainError, ValueError) as exc:
        # Point at the binding the message is about: a role the skill does not have, else one
        # whose object the message quotes (the skills' messages do), else the whole bind:.
        text = str(exc)
        roles = SKILLS.get(sub.skill).roles
        extra = [r for r in sub.bind if r not in roles]
        blamed = extra[0] if extra else next((r for r, o in sub.bind.items() if repr(o) in text), None)
        yield LocatedError(where if blamed is None else (*where, blamed), text)


def _reference_problem(ref: Reference, scene: SceneSpec) -> str | None:
    objects = [o.name for o in scene.objects]
    groups = [p.name for p in scene.particles]
    if ref.kind in ("object", "container") and ref.name not in objects:
        hint = f"; {ref.name!r} is a particle group (particles_in takes it)" if ref.name in groups else ""
        return _registry("object", objects).unknown_message(ref.name) + hint
    if ref.kind == "container":
        kind = scene.object(ref.name).type
        if kind not in ("cup", "bowl"):
            return f"{ref.name!r} is a {kind}, not a container that particles fill: name a cup or bowl"
        opening = scene.object(ref.name).inner_radius
        if scene.particles and all(p.radius >= opening for p in scene.particles):
            radii = ", ".join(f"{p.name} {p.radius:g} m" for p in scene.particles)
            return (
                f"no particle group fits in {ref.name!r} (its opening's radius is {opening:.3f} m; "
                f"radii: {radii}), so it never fills: give the particles a smaller radius"
            )
    if ref.kind == "particles" and ref.name not in groups:
        hint = f"; {ref.name!r} is an object, not a particle group" if ref.name in objects else ""
        return _registry("particle group", groups).unknown_message(ref.name) + hint
    if ref.kind == "joint":
        joints = [*ARM_JOINTS, *(j for o in scene.objects for j in joint_names(o.name, o.type))]
        if ref.name not in joints:
            return _registry("joint", joints).unknown_message(ref.name)
    return None


def _predicate_problems(pred: PredicateBase, scene: SceneSpec, where: Loc) -> Iterator[LocatedError]:
    """The names ``pred`` reads that the scene lacks, then its ``filled`` leaves that all the
    scene's water could not make hold; ``where``: the predicate's place in the file."""
    for ref in pred.references():
        if (problem := _reference_problem(ref, scene)) is not None:
            yield LocatedError((*where, *ref.loc), problem)
            continue
        leaf = _node_at(pred, ref.loc[:-1]) if ref.kind == "container" else None
        if isinstance(leaf, Filled) and (problem := _fill_problem(leaf, scene)) is not None:
            yield LocatedError((*where, *ref.loc[:-1], "fraction"), problem)


def _node_at(pred: PredicateBase, loc: Loc) -> Any:
    """The part of ``pred`` at path ``loc`` (``("of", 1)``: the second predicate of its ``of``)."""
    node: Any = pred
    for key in loc:
        node = node[key] if isinstance(key, int) else getattr(node, key)
    return node


def _fill_problem(leaf: Filled, scene: SceneSpec) -> str | None:
    """Why ``leaf`` can never hold, if so: every ball of the scene (of its group) inside the
    container would still fill it less than ``leaf.fraction`` (:meth:`WorldState.fill`)."""
    groups = [p for p in scene.particles if leaf.group in (None, p.name)]
    if not groups:
        return (
            f"filled({leaf.container}, {leaf.fraction:g}) can never hold: the scene has no particles; "
            "add a group to scene.particles (water from a faucet: source: <faucet>)"
        )
    volume = scene.object(leaf.container).inner_volume
    most = sum(p.count * p.ball_volume for p in groups) / (FILL_PACKING * volume)
    if most >= leaf.fraction:
        return None
    balls = ", ".join(f"{p.name}: {p.count} of radius {p.radius:g} m" for p in groups)
    need = math.ceil(leaf.fraction * FILL_PACKING * volume / groups[0].ball_volume) if len(groups) == 1 else 0
    if 0 < need <= MAX_PARTICLES:
        fix = f"give {groups[0].name} count: {need} or more, or a fraction of at most {most:.2f}"
    else:
        fix = (
            f"give the balls a larger radius (a group holds at most {MAX_PARTICLES}), "
            f"or a fraction of at most {most:.2f}"
        )
    return (
        f"filled({leaf.container}, {leaf.fraction:g}) can never hold: all the scene's balls ({balls}) "
        f"inside {leaf.container!r} fill it to {most:.0%} of its brim ({volume * 1e6:.0f} cm³, "
        f"{FILL_PACKING:g} of it taken by balls when full); {fix}"
    )


def _cycle(subtasks: tuple[SubtaskSpec, ...]) -> tuple[list[str], Loc] | None:
    """A dependency cycle in execution order (``[a, b, c, a]``: b after a, c after b, a after c)
    and the ``after`` entry that closes it, or ``None`` for a DAG.

    The search follows dependents from the first declared subtask, so the entry blamed is one
    where a subtask waits for a later-declared one: usually the mistake, as tasks tend to be
    written in execution order.
    """
    index = {s.id: i for i, s in enumerate(subtasks)}
    dependents: dict[str, list[str]] = {s.id: [] for s in subtasks}
    for s in subtasks:
        for dep in s.after:
            if dep in dependents:  # unknown ids are reported on their own
                dependents[dep].append(s.id)
    state: dict[str, int] = {}  # 1: on the DFS stack, 2: finished
    stack: list[str] = []

    def visit(sid: str) -> tuple[list[str], Loc] | None:
        state[sid] = 1
        stack.append(sid)
        for nxt in dependents[sid]:
            if state.get(nxt) == 1:
                k = subtasks[index[nxt]].after.index(sid)
                return [*stack[stack.index(nxt) :], nxt], ("subtasks", index[nxt], "after", k)
            if nxt not in state and (found := visit(nxt)) is not None:
                return found
        stack.pop()
        state[sid] = 2
        return None

    for s in subtasks:
        if s.id not in state and (found := visit(s.id)) is not None:
            return found
    return None


def _persistent_problems(i: int, sub: SubtaskSpec) -> Iterator[LocatedError]:
    """A persistent subtask needs a success predicate, of lasting effects only."""
    if sub.success is None:
        yield LocatedError(
            ("subtasks", i, "persistent"),
            "a persistent subtask is done while its success holds: give it a success predicate",
        )
        return
    types = {str(getattr(leaf, "type", "")) for leaf in sub.success.leaves()}
    transient = sorted(types & set(TRANSIENT_TYPES))
    if transient:
        yield LocatedError(
            ("subtasks", i, "success"),
            f"a persistent subtask's success must last, but {', '.join(transient)} turns false once the "
            "next skill lets go or moves on; test where the object ends up (on, inside, connected) or "
            "drop persistent",
        )


def _goal_problems(spec: TaskSpec, goal: PredicateBase) -> Iterator[LocatedError]:
    """The goal predicate names what the scene has, and some subtasks can make it hold."""
    problems = list(_predicate_problems(goal, spec.scene, ("goal",)))
    if problems:
        yield problems[0]
        return
    made_true = frozenset(leaf for s in spec.subtasks if s.success is not None for leaf in s.success.leaves())
    if not goal.achievable_by(made_true):
        missing = [leaf for leaf in goal.leaves() if leaf not in made_true]
        shown = missing[0].model_dump(mode="json") if missing else {}
        yield LocatedError(
            ("goal",),
            f"no subtask can make this goal true: no subtask's success has {shown}; give a subtask that "
            "success predicate (the same type and names)",
        )


def _connection_problems(i: int, sub: SubtaskSpec, scene: SceneSpec) -> Iterator[LocatedError]:
    """A ``connected`` success the scene can never make: no weld joins the two, or the subtask
    puts the part at a socket the weld is not at (the weld waits at its own socket)."""
    if sub.success is None:
        return
    for leaf in sub.success.leaves():
        if not isinstance(leaf, Connected):
            continue
        welds = [c for c in scene.connections if {c.part, c.to} == {leaf.a, leaf.b}]
        if not welds:
            yield LocatedError(
                ("subtasks", i, "success"),
                f"connected({leaf.a}, {leaf.b}) can never hold: the scene joins no {leaf.a!r} to "
                f"{leaf.b!r}; add {{part: {leaf.a}, to: {leaf.b}, socket: K}} to scene.connections",
            )
            continue
        at = sorted({c.socket for c in welds})
        for role, name in sub.bind.items():
            host, index = name.partition("/")[0], socket_index(name)
            if host not in (leaf.a, leaf.b) or index is None:
                continue
            if index not in at:
                part = next(c.part for c in welds)
                yield LocatedError(
                    ("subtasks", i, "bind", role),
                    f"{sub.id} puts {part!r} at {name!r}, but the scene welds it to {host!r} only at "
                    f"socket {', '.join(map(str, at))} (scene.connections), so connected({leaf.a}, "
                    f"{leaf.b}) never holds: bind {host}/socket{at[0]}, or move the weld",
                )


def task_problems(spec: TaskSpec) -> Iterator[LocatedError]:
    """Every inconsistency of a parsed task, in a fixed order: duplicate ids, then per subtask
    its bindings, params, success predicate and ``after``, then ``goal``, then cycles."""
    first: dict[str, int] = {}
    for i, s in enumerate(spec.subtasks):
        if s.id in first:
            msg = f"duplicate subtask id {s.id!r} (also subtasks.{first[s.id]}); give each subtask its own id"
            yield LocatedError(("subtasks", i, "id"), msg)
            return  # the checks below look subtasks up by id
        first[s.id] = i
    ids = _registry("subtask", first)
    for i, s in enumerate(spec.subtasks):
        yield from _binding_problems(i, s, spec.scene)
        params_model = SKILLS.get(s.skill).params_model
        try:
            params_model.model_validate(s.params)
        except ValidationError as exc:
            yield LocatedError(("subtasks", i, "params"), str(exc), cause=exc, model=params_model)
        if s.success is not None:
            yield from _predicate_problems(s.success, spec.scene, ("subtasks", i, "success"))
            yield from _connection_problems(i, s, spec.scene)
        if s.requires is not None:
            yield from _predicate_problems(s.requires, spec.scene, ("subtasks", i, "requires"))
        if s.persistent:
            yield from _persistent_problems(i, s)
        for k, dep in enumerate(s.after):
            if dep not in ids:
                yield LocatedError(("subtasks", i, "after", k), ids.unknown_message(dep))
    goal = spec.goal_predicate
    if goal is not None:
        yield from _goal_problems(spec, goal)
    for k, gid in enumerate(spec.goal_ids if spec.goal is not None else ()):
        if gid not in ids:
            yield LocatedError(("goal", k), ids.unknown_message(gid))
    found = _cycle(spec.subtasks)
    if found is not None:
        loop, loc = found
        msg = f"dependency cycle {' -> '.join(loop)}; remove one of these after: entries"
        yield LocatedError(loc, msg)
    yield from _reach_problems(spec)


def _reach_problems(spec: TaskSpec) -> Iterator[LocatedError]:
    """A bound target that the hand reaches nowhere in its placement range."""
    from skillchain.graph.reach_check import reachability

    for r in reachability(spec):
        if r.share == 0.0:
            msg = f"{r.what} is out of the arm's reach (hand pointing down) everywhere in its range; {r.hint}"
            yield LocatedError(r.loc, msg)


# -- turning pydantic's errors into one precise line ----------------------------------------------


def _models_in(annotation: Any) -> list[type[BaseModel]]:
    """The model classes an annotation holds (through Optional, tuple, Annotated, unions)."""
    if isinstance(annotation, type) and issubclass(annotation, BaseModel):
        return [annotation]
    return [m for arg in get_args(annotation) for m in _models_in(arg)]


def _pick(candidates: list[type[BaseModel]], node: Any) -> type[BaseModel] | None:
    """The one model among ``candidates`` for the mapping ``node`` (by its tag, in a union)."""
    if len(candidates) > 1 and isinstance(node, dict):
        candidates = [m for m in candidates if "type" in m.model_fields]
        candidates = [m for m in candidates if m.model_fields["type"].default == node.get("type")]
    return candidates[0] if len(candidates) == 1 else None


def _model_at(loc: Loc, data: Any) -> type[BaseModel] | None:
    """The model that validates the mapping at ``loc`` of the task ``data`` (for suggestions)."""
    candidates: list[type[BaseModel]] = [TaskSpec]
    node = data
    for part in loc:
        if isinstance(part, str):
            current = _pick(candidates, node)
            field = current.model_fields.get(part) if current is not None else None
            if field is None:
                return None
            candidates = _models_in(field.annotation)
        node = _child(node, part)
    return _pick(candidates, node)


def _child(node: Any, part: str | int) -> Any:
    """``node[part]`` of parsed YAML, or ``None`` where there is no such item."""
    if isinstance(node, dict):
        return node.get(part)
    if isinstance(node, list) and isinstance(part, int) and 0 <= part < len(node):
        return node[part]
    return None


def _untagged(loc: Loc, data: Any) -> Loc:
    """``loc`` without the tags pydantic inserts for tagged unions (``success.on.object`` →
    ``success.object``), so that it matches the file's keys."""
    out: list[str | int] = []
    node = data
    for part in loc:
        if isinstance(node, dict) and part not in node and node.get("type") == part:
            continue
        out.append(part)
        node = _child(node, part)
    return tuple(out)


def _rewrite(err: Any, data: Any) -> InitErrorDetails:
    """One pydantic error with a file-shaped loc and a plain message."""
    loc = _untagged(tuple(err["loc"]), data)
    types = _registry("predicate type", PREDICATE_TYPES)
    if err["type"] == "union_tag_invalid":
        return {"type": plain(types.unknown_message(err["ctx"]["tag"])), "loc": (*loc, "type"), "input": {}}
    if err["type"] == "union_tag_not_found":
        known = ", ".join(PREDICATE_TYPES)
        return {"type": plain(f"a predicate needs a type: key, one of {known}"), "loc": loc, "input": {}}
    return plain_details(err, loc)


def describe_validation_error(
    exc: ValidationError, data: Any, path: Path, marks: dict[Loc, tuple[int, int]]
) -> str:
    """The one-line message of a failed :class:`TaskSpec` validation of ``data`` read from ``path``.

    An unknown key is reported before a missing one (it is usually the same typo), with a
    suggestion from the model that owns the key, however deep it stands.
    """
    errors = exc.errors()
    problem = located_problem(exc)
    if problem is not None:  # raised by the validator of the model at the error's loc
        return describe_located(problem, path, marks, TaskSpec, at=_untagged(tuple(errors[0]["loc"]), data))
    details = sorted((_rewrite(e, data) for e in errors), key=lambda e: e["type"] != "extra_forbidden")
    model: type[BaseModel] = TaskSpec
    prefix: Loc = ()
    first = details[0]
    if first["type"] == "extra_forbidden":
        owner = _model_at(first["loc"][:-1], data)
        if owner is not None:
            model, prefix = owner, tuple(first["loc"][:-1])
            details[0] = {**first, "loc": tuple(first["loc"][-1:])}
    rebuilt = ValidationError.from_exception_data("TaskSpec", details)
    return format_validation_error(rebuilt, path, marks, model, prefix=prefix)


def load_task_spec(path: str | Path) -> TaskSpec:
    """Reads and validates a task spec, including every subtask's ``params`` and predicates.

    Raises:
        SpecError: Naming file, line and key of the first problem, what is wrong and how to fix it.
    """
    return load_spec(path, TaskSpec, describe_validation_error)
