"""The task graph at run time: which subtasks may run next, and when the task is done.

Subtasks form a DAG through their ``after`` lists (a :class:`TaskSpec` is checked to be
acyclic when it is validated). Every ordering the graph gives is stable: among subtasks that
are equally ready, declaration order wins, so runs are reproducible.

Done-ness. A subtask is done once an attempt at it succeeded, and stays done, unless it is
``persistent``: then it is done exactly while its success predicate holds *now*, checked after
every reset and every attempt (:meth:`TaskGraph.refresh`), whoever made it hold. So a leg
knocked out of its socket, or a box that fell out of the drawer, makes its subtask available
again (within the subtask's tries, one budget per episode). Transient subtasks (``reach``,
``grasp``, ``lift``, ``carry``: their predicates turn false by design once the next skill lets
go) are not re-checked; when a persistent subtask comes undone, the done transient subtasks on
the same object (the first object each binds) come undone with it, so the chain that made it
can run again. And on an object that has persistent subtasks, a done transient subtask comes
undone when a skill runs on another object (the hand went elsewhere: reach it again), unless
every persistent subtask on its object holds (the object is where it must be: its chain is
moot). While they all hold, the transient subtasks on that object count as done too, run or
not: a leg placed straight from the grasp into its socket needs no lift or carry, and lifting
a leg that stands welded in its socket would pull the table top up with it. On such an
object, a failed attempt that left it out of the hand (a place that missed, a carry that
dropped it) also undoes the done transient subtasks on it: wherever the object
ended up, the chain must run again to move it. One that kept it in the hand (a place that met
something in the way and timed out holding it) keeps them: the hand still has it. Objects
without persistent subtasks (every ordered task shipped) keep sticky flags, except after a
scripted disturbance moved the object (:meth:`TaskGraph.moved`): then those of its done
transient subtasks whose lasting effect does not hold come undone.
A goal predicate (``goal:`` as a predicate) is evaluated on the state: the task
is complete while it holds.
"""

from __future__ import annotations

from collections.abc import Set
from pathlib import Path

from skillchain.graph.predicates import PredicateBase
from skillchain.graph.spec import SubtaskSpec, TaskSpec
from skillchain.paths import SKILLS_DIR
from skillchain.registry import Registry
from skillchain.sim.world_state import WorldState
from skillchain.skills.base import SKILLS, Skill


class TaskGraph:
    """The runtime view of a :class:`TaskSpec`.

    The graph holds no progress itself: callers pass the set of done subtask ids, so one graph
    serves any number of episodes.

    Args:
        spec: The validated task.
        skills_dir: Where ``<skill>.yaml`` files give default step budgets.
    """

    def __init__(self, spec: TaskSpec, skills_dir: Path = SKILLS_DIR) -> None:
        self.spec = spec
        self.ids: tuple[str, ...] = tuple(s.id for s in spec.subtasks)
        self.goal: frozenset[str] = frozenset(spec.goal_ids)
        self._subtasks: Registry[SubtaskSpec] = Registry("subtask")
        for s in spec.subtasks:
            self._subtasks.add(s.id, s)
        self._max_steps = {s.id: s.resolved_max_steps(skills_dir) for s in spec.subtasks}
        self.goal_predicate: PredicateBase | None = spec.goal_predicate
        self.persistent: tuple[str, ...] = tuple(s.id for s in spec.subtasks if s.persistent)
        self._object = {s.id: _primary_object(s) for s in spec.subtasks}
        keepers: dict[str, set[str]] = {}  # object -> its persistent subtasks
        for sid in self.persistent:
            keepers.setdefault(self._object[sid], set()).add(sid)
        self._keepers = {obj: frozenset(ids) for obj, ids in keepers.items()}
        transient: dict[str, set[str]] = {}  # object -> its transient subtasks
        for sid in self.ids:
            if sid not in self.persistent:
                transient.setdefault(self._object[sid], set()).add(sid)
        self._transient = {obj: frozenset(ids) for obj, ids in transient.items()}
        self.order: tuple[str, ...] = self._topological_order()
        self.depth: int = self._depth()

    def _topological_order(self) -> tuple[str, ...]:
        done: set[str] = set()
        order: list[str] = []
        while len(order) < len(self.ids):
            ready = self.available(done)
            if not ready:  # unreachable for a validated spec (it is acyclic)
                raise ValueError(f"task {self.spec.name!r} has a dependency cycle")
            order.append(ready[0])
            done.add(ready[0])
        return tuple(order)

    def _depth(self) -> int:
        level: dict[str, int] = {}
        for sid in self.order:  # dependencies come first in a topological order
            level[sid] = 1 + max((level[d] for d in self.subtask(sid).after), default=0)
        return max(level.values())

    def subtask(self, sid: str) -> SubtaskSpec:
        """The subtask with id ``sid``.

        Raises:
            UnknownNameError: If there is none (suggesting close ids).
        """
        return self._subtasks.get(sid)

    def _check(self, done: Set[str]) -> None:
        for sid in done:
            self._subtasks.get(sid)  # raises on an id that is not in the task

    def available(self, done: Set[str]) -> list[str]:
        """Subtasks not done whose dependencies are all done, in declaration order.

        Raises:
            UnknownNameError: If ``done`` holds an id that is not in the task.
        """
        self._check(done)
        return [
            sid for sid in self.ids if sid not in done and all(d in done for d in self.subtask(sid).after)
        ]

    def is_complete(self, done: Set[str], state: WorldState | None = None) -> bool:
        """Whether the task is done: every goal subtask is, or the goal predicate holds in
        ``state`` (which a goal predicate needs).

        Raises:
            ValueError: A goal predicate and no ``state``.
        """
        self._check(done)
        if self.goal_predicate is not None:
            if state is None:
                raise ValueError(
                    f"task {self.spec.name!r} has a goal predicate: its completion needs a state"
                )
            return self.goal_predicate.evaluate(state)
        return self.goal <= done

    def possible(self, done: Set[str], state: WorldState) -> bool:
        """Whether the task can still be completed from ``state``: False only when its goal
        predicate, or the success predicate of a goal subtask not yet done, can no longer come
        to hold (:meth:`~skillchain.graph.predicates.PredicateBase.possible`: the water it needs
        lies on the counter). A subtask without a predicate is judged by its skill, which cannot
        tell."""
        self._check(done)
        if self.goal_predicate is not None:
            return self.goal_predicate.possible(state)
        successes = (self.subtask(sid).success for sid in self.goal - done)
        return all(pred.possible(state) for pred in successes if pred is not None)

    def refresh(
        self, done: Set[str], state: WorldState, ran: str | None = None
    ) -> tuple[set[str], list[str]]:
        """Done-ness after ``state`` changed (see the module's docstring): every persistent
        subtask is done iff its success holds now, one that came undone takes the done
        transient subtasks on its object with it, and while every persistent subtask on an
        object holds, the transient ones on it count as done.

        Args:
            done: The subtasks done before the change.
            state: The state now.
            ran: The subtask whose skill just ran (None after a reset): done transient subtasks
                on other objects with persistent subtasks come undone, unless those hold; and
                if ``ran`` failed (is not in the new done set) on an object with persistent
                subtasks and the hand does not hold that object, those on its own object.

        Returns:
            The new done set and the ids that came undone, in declaration order.
        """
        out = set(done)
        if not self.persistent:  # sticky flags only (every ordered task): nothing to re-check
            return out, []
        undone: set[str] = set()
        for sid in self.persistent:
            pred = self.subtask(sid).success
            assert pred is not None  # a persistent subtask has one (checked by the spec)
            if pred.evaluate(state):
                out.add(sid)
            elif sid in out:
                out.discard(sid)
                undone.add(sid)
                undone.update(self._chain_on(out, self._object[sid]))
        here = self._object[ran] if ran is not None else None
        if here is not None and ran not in out and here in self._keepers and not state.pinched(here):
            # Its attempt failed and let go: the object is wherever that left it, so its chain
            # reruns. (Still in the hand, the chain holds: reaching a held object would fail.)
            undone.update(self._chain_on(out, here))
        out -= undone
        for obj, holding in self._keepers.items():
            if holding <= out:  # the object is where it must be: the chain that moves it is moot
                out.update(self._transient.get(obj, frozenset()))
        if here is not None:
            for t in list(out):
                keeps = self._keepers.get(self._object[t])
                if t in self.persistent or keeps is None or self._object[t] == here or keeps <= out:
                    continue
                out.discard(t)  # the hand left its object, which is not yet where it must be
                undone.add(t)
        return out, [sid for sid in self.ids if sid in undone]

    def moved(self, done: Set[str], obj: str, state: WorldState) -> tuple[set[str], list[str]]:
        """Done-ness after something other than a skill moved ``obj`` (a scripted
        disturbance): :meth:`refresh`; then if ``obj`` has persistent subtasks the done
        transient subtasks on it come undone, as after a failed attempt on it; if it has none,
        those of them whose lasting effect does not hold (:meth:`lasts`) do: a cup pulled out
        of the hand is no longer grasped, lifted or carried, while beads already poured out of
        it stay poured. Either way the chain that moved it can run again.

        Returns:
            The new done set and the ids that came undone, in declaration order.
        """
        out, undone = self.refresh(done, state)
        chain = self._chain_on(out, obj)
        if obj not in self._keepers:
            chain = {sid for sid in chain if not self.lasts(sid, state)}
        out -= chain
        return out, [sid for sid in self.ids if sid in chain or sid in undone]

    def lasts(self, sid: str, state: WorldState) -> bool:
        """Whether what subtask ``sid`` achieved still holds in ``state``, as far as its
        ``success`` says: its lasting part (:meth:`~skillchain.graph.predicates.PredicateBase.lasting`).
        A subtask without a ``success`` (its skill's own test), or whose success is all held,
        near or lifted, leaves nothing that lasts: it moved its object, and that is all."""
        pred = self.subtask(sid).success
        kept = pred.lasting() if pred is not None else None
        return kept is not None and kept.evaluate(state)

    def _chain_on(self, done: Set[str], obj: str) -> set[str]:
        """The done transient subtasks acting on ``obj``: the chain that moved it."""
        return set(self._transient.get(obj, frozenset()) & done)

    def object_of(self, sid: str) -> str:
        """The object subtask ``sid`` acts on (its skill's first role; a site's object)."""
        self.subtask(sid)
        return self._object[sid]

    def requirements_hold(self, sid: str, state: WorldState) -> bool:
        """Whether subtask ``sid``'s ``requires`` holds in ``state`` (True without one)."""
        pred = self.subtask(sid).requires
        return pred is None or pred.evaluate(state)

    def flags(self, done: Set[str]) -> dict[str, bool]:
        """Completion flag of every subtask, in declaration order."""
        self._check(done)
        return {sid: sid in done for sid in self.ids}

    def levels(self) -> list[list[str]]:
        """Subtasks by depth: those with no dependencies first, then those needing only them…"""
        out: list[list[str]] = []
        done: set[str] = set()
        while len(done) < len(self.ids):
            ready = self.available(done)
            out.append(ready)
            done.update(ready)
        return out

    def max_steps(self, sid: str) -> int:
        """The step budget of subtask ``sid`` (its ``max_steps``, or its skill's default)."""
        self.subtask(sid)
        return self._max_steps[sid]

    def succeeded(self, sid: str, state: WorldState, skill: Skill) -> bool:
        """Whether subtask ``sid`` is done in ``state``: its ``success`` predicate, or else the
        bound ``skill``'s own :meth:`~skillchain.skills.base.Skill.succeeded`."""
        pred = self.subtask(sid).success
        return pred.evaluate(state) if pred is not None else skill.succeeded(state)


def _primary_object(sub: SubtaskSpec) -> str:
    """The object a subtask acts on: the object (or a site's object) bound to its skill's first
    role."""
    role = SKILLS.get(sub.skill).roles[0]
    return sub.bind[role].split("/", 1)[0]
