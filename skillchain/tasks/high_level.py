"""``HighLevelEnv``: the high level of the hierarchy, where one action runs one whole subtask.

Action ``i`` runs the ``i``-th subtask of the task (a skill bound to its objects) with its actor
(the skill's oracle or its shipped policy) until the skill terminates or the subtask's step
budget runs out. :meth:`HighLevelEnv.action_masks` says which subtasks may run now: those the
DAG makes available, not done, with tries left and whose skill's initiation set accepts the
state. That is the method sb3_contrib's ``MaskablePPO`` reads; plain PPO works too, since a
masked action only costs ``invalid_action_penalty`` and changes nothing.

Reward per decision: +1 per subtask that got done (the chosen one; with persistent subtasks
also one that came to hold by itself), −1 per subtask that came undone, ``completion_bonus``
when the task is complete after it, and ``-step_cost`` per low-level control step the skill
used. Done-ness is :meth:`~skillchain.graph.graph.TaskGraph.refresh`'s: persistent subtasks are
re-checked after every decision.

Importing :mod:`skillchain.tasks` registers every shipped task as ``skillchain/<Task>HL-v0``
(with the shipped skill policies as actors).
"""

from __future__ import annotations

import math
from collections import Counter
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any, SupportsFloat

import gymnasium as gym
import numpy as np

from skillchain.errors import SpecError, UsageError
from skillchain.graph.graph import TaskGraph
from skillchain.graph.spec import TaskSpec, load_task_spec
from skillchain.metrics import Attempt, Outcome
from skillchain.paths import SKILLS_DIR
from skillchain.seeding import RngCheckpoint
from skillchain.sim.catalogue import CATALOGUE
from skillchain.sim.placement import footprint_at, free_spot
from skillchain.sim.scene import Scene, SceneLike
from skillchain.sim.spec import ObjectSpec
from skillchain.sim.world_state import WorldState
from skillchain.skills.actors import Actor
from skillchain.skills.base import SKILLS, Skill
from skillchain.tasks.env import TASKS_DIR, binding_features, binding_pairs, task_features, task_info
from skillchain.tasks.executor import ActorKind, attempt_subtask, task_actors
from skillchain.tasks.prefix import PrefixPlayer


class HighLevelEnv(RngCheckpoint, gym.Env[np.ndarray, np.int64]):
    """A task whose actions are its subtasks.

    Args:
        task: A task spec, or the path of one.
        actors: ``"oracle"``, ``"skills"`` or ``"mixed"`` (see :data:`ActorKind`), or an
            actor per skill name.
        invalid_action_penalty: Reward of a masked-out action (which changes nothing).
        completion_bonus: Extra reward on the decision that completes the task; default 1 for
            a task done when all its subtasks are, and the number of subtasks for a task with a
            goal predicate, so that reaching the goal outweighs doing subtasks it does not need
            (a distractor's chain would otherwise pay as well as the goal's).
        step_cost: Cost per low-level control step (subtracted from the reward).
        max_decisions: Decisions (valid or not) before the episode is truncated; default the
            task's ``decisions``, else ``2 × subtasks + 2``.
        max_low_level_steps: Optional budget of control steps per episode: a skill never runs
            past it, and the episode is truncated when it is spent.
        skills_dir: Where ``<skill>.yaml`` give subtasks their default step budgets; default
            the repository's ``skills/``.
        library: The shipped policies; default ``<skills_dir>/library``.
        render: Build an offscreen renderer.
        scene: The scene to run in (default: built from the task's spec; a stand-in without
            physics tests the logic fast).
        check_start: Refuse a first reset at which no subtask may start (a task whose mask
            leaves nothing to do); later resets end such an episode as a dead end.
        end_when_impossible: End an episode as a dead end as soon as the task can no longer
            be completed (:meth:`~skillchain.graph.graph.TaskGraph.possible`: the particles its
            goal needs lie lost on the table). Without it, a choice that pays at once and
            spoils the goal (the faucet opened before the cup stands under it) is worth as
            much as the right one for as long as other subtasks still pay.

    Observation (float32, clipped to [-10, 10], fixed size per task; :attr:`feature_names`
    names every entry):

    1. gripper position above the table top (3) and finger opening (1),
    2. per object of the scene, in scene order: position relative to the gripper (3) and its
       up axis (3),
    3. articulation joint values (the drawer's slide),
    4. subtask completion flags (n),
    5. per object of 2.: whether both fingers pinch it (1),
    6. per distinct (object, target) pair the subtasks bind (``carry leg0 → top/socket3``):
       target position − object position (3),
    7. per subtask: tries used / tries allowed (``1 + retries``), so the mask is a function
       of the observation.

    1.–4. is :func:`~skillchain.tasks.env.task_features`, the flat task env's observation.
    ``info`` has :func:`~skillchain.tasks.env.task_info`'s ``subtasks``, ``completed``,
    ``is_success``, and per decision ``subtask`` (the chosen id), ``invalid``,
    ``outcome`` (an :class:`~skillchain.metrics.Attempt` outcome, or ``"invalid"``),
    ``actor`` (``"policy"``/``"oracle"``/``"custom"``), ``low_level_steps``,
    ``total_low_level_steps``, ``decisions``, ``dead_end`` and ``impossible``; the reset's
    ``info`` also has ``actors`` (:attr:`actor_sources`: where each skill's actor comes from).

    Episodes end ``terminated`` when the task is complete, and also at a dead end: when no
    subtask may run (each is done, out of tries, or refused by its initiation set) nothing can
    change any more, so the state is absorbing and its value is 0; and (``end_when_impossible``)
    when the task can no longer be completed. They end ``truncated`` at ``max_decisions`` or
    ``max_low_level_steps``.
    """

    metadata = {"render_modes": ["rgb_array"]}

    def __init__(
        self,
        task: TaskSpec | str | Path,
        *,
        actors: ActorKind | Mapping[str, Actor] = "skills",
        invalid_action_penalty: float = -0.1,
        completion_bonus: float | None = None,
        step_cost: float = 1e-3,
        max_decisions: int | None = None,
        max_low_level_steps: int | None = None,
        skills_dir: Path | None = None,
        library: Path | None = None,
        render: bool = False,
        scene: SceneLike | None = None,
        check_start: bool = True,
        end_when_impossible: bool = True,
    ) -> None:
        self.task = task if isinstance(task, TaskSpec) else load_task_spec(Path(task))
        skills_dir = SKILLS_DIR if skills_dir is None else Path(skills_dir)
        # Actors first: a missing policy fails before the scene is compiled.
        if isinstance(actors, str):
            lib = skills_dir / "library" if library is None else Path(library)
            self.actors, self.actor_sources = task_actors(self.task, actors, lib)
        else:
            self.actors = dict(actors)
            self.actor_sources = dict.fromkeys(self.actors, "custom")
        missing = sorted({s.skill for s in self.task.subtasks} - set(self.actors))
        if missing:
            raise ValueError(f"no actor for skill(s) {missing} of task {self.task.name!r}")
        self.graph = TaskGraph(self.task, skills_dir)
        self.subtask_ids = self.graph.ids
        self.invalid_action_penalty = invalid_action_penalty
        if completion_bonus is None:
            completion_bonus = 1.0 if self.task.goal_predicate is None else float(len(self.task.subtasks))
        self.completion_bonus = completion_bonus
        self.step_cost = step_cost
        self.end_when_impossible = end_when_impossible
        if max_decisions is None:
            max_decisions = self.task.decisions or 2 * len(self.subtask_ids) + 2
        self.max_decisions = max_decisions
        self.max_low_level_steps = max_low_level_steps
        self.render_mode = "rgb_array" if render else None
        self._params = {s.id: s.parsed_params() for s in self.task.subtasks}
        self._objects, self._pairs = self._layout()
        self.scene: SceneLike = scene if scene is not None else Scene(self.task.scene, render=render)
        self._rng = np.random.default_rng()
        self._done: set[str] = set()
        self._tries: Counter[str] = Counter()
        self._bound: dict[str, Skill] = {}
        self._mask = np.zeros(len(self.subtask_ids), dtype=bool)
        self._decisions = 0
        self._total_steps = 0
        self._check_start = check_start  # the first reset checks that some subtask may start
        self.attempts: list[Attempt] = []
        """Every skill run of the current episode, in order."""
        self.on_step: Callable[[WorldState], None] | None = None
        """Called with every low-level state while a skill runs (e.g. to film an episode)."""
        lib = skills_dir / "library" if library is None else Path(library)
        self._prefix = PrefixPlayer(self.task, self.graph, self._params, lib, default=self.actors)
        state = self.scene.reset(self._rng, reseeded=True)
        self._joints = [n for n in state.joints if "/" in n]  # articulations, as in TaskEnv
        self.feature_names = self._feature_names()
        self.observation_space = gym.spaces.Box(
            -10.0, 10.0, shape=(len(self.feature_names),), dtype=np.float32
        )
        self.action_space = gym.spaces.Discrete(len(self.subtask_ids))

    # -- observation -----------------------------------------------------------------------

    def _layout(self) -> tuple[list[str], list[tuple[str, str]]]:
        """Every object of the scene (scene order: one no subtask binds may still be in the
        way, as a box occupying a pad), and the distinct (object, target) pairs the subtasks
        bind (declaration order, skill role order)."""
        return [o.name for o in self.task.scene.objects], binding_pairs(self.task)

    def _feature_names(self) -> list[str]:
        names = ["gripper.x", "gripper.y", "gripper.z", "gripper.opening"]
        for o in self._objects:
            names += [f"{o}.rel.{a}" for a in "xyz"] + [f"{o}.up.{a}" for a in "xyz"]
        names += [f"joint:{j}" for j in self._joints]
        names += [f"done:{s}" for s in self.subtask_ids]
        names += [f"pinched:{o}" for o in self._objects]
        for a, b in self._pairs:
            names += [f"{a}->{b}.{c}" for c in "xyz"]
        names += [f"tries:{s}" for s in self.subtask_ids]
        return names

    def _observe(self, state: WorldState) -> np.ndarray:
        done = [s in self._done for s in self.subtask_ids]
        allowed = [1 + self.graph.subtask(s).retries for s in self.subtask_ids]
        extra = [
            *binding_features(state, self._objects, self._pairs),
            [self._tries[s] / n for s, n in zip(self.subtask_ids, allowed, strict=True)],
        ]
        base = task_features(state, self._objects, self._joints, done)
        return np.clip(np.concatenate([base, *extra]), -10.0, 10.0).astype(np.float32)

    # -- masks -----------------------------------------------------------------------------

    def _remaining(self) -> int | None:
        """Control steps left in the episode's budget (``None``: no budget)."""
        if self.max_low_level_steps is None:
            return None
        return max(0, self.max_low_level_steps - self._total_steps)

    def _prepare(self, state: WorldState) -> None:
        """Binds the skill of every subtask that may run next and computes the action mask.

        Binding happens here, once per decision state, and not in :meth:`action_masks`: a
        binding draws per-episode parameters from the env's RNG, so episodes must not depend
        on whether (or how often) a learner asks for masks. :meth:`step` runs the very skill
        instance the mask was computed with.
        """
        self._bound = {}
        self._mask = np.zeros(len(self.subtask_ids), dtype=bool)
        remaining = self._remaining()
        if remaining == 0:
            return
        available = set(self.graph.available(self._done))
        for i, sid in enumerate(self.subtask_ids):
            sub = self.graph.subtask(sid)
            if sid not in available or self._tries[sid] > sub.retries:
                continue
            if not self.graph.requirements_hold(sid, state):
                continue  # requires: joins the initiation set (checked first: it draws nothing)
            budget = self.graph.max_steps(sid)
            if remaining is not None:
                budget = min(budget, remaining)  # a skill never overruns the episode's budget
            skill = SKILLS.get(sub.skill).for_episode(sub.bind, self._params[sid], budget, state, self._rng)
            if skill.can_start(state):
                self._bound[sid] = skill
                self._mask[i] = True

    def refusals(self, state: WorldState) -> list[str]:
        """Why each subtask the mask refuses in ``state`` is refused, one line each (for
        error messages: call it after :meth:`_prepare` has run on ``state``)."""
        lines = []
        available = set(self.graph.available(self._done))
        for i, sid in enumerate(self.subtask_ids):
            sub = self.graph.subtask(sid)
            if self._mask[i]:
                continue
            if sid in self._done:
                why = "done"
            elif sid not in available:
                why = "after: " + ", ".join(d for d in sub.after if d not in self._done) + " not done"
            elif self._tries[sid] > sub.retries:
                why = "out of tries"
            elif not self.graph.requirements_hold(sid, state):
                why = "its requires: does not hold"
            else:
                why = f"{sub.skill}'s initiation set refuses the state"
            lines.append(f"{sid}: {why}")
        return lines

    def action_masks(self) -> np.ndarray:
        """Which subtasks may run now (bool per action), as ``MaskablePPO`` expects."""
        return self._mask.copy()

    # -- gymnasium API ---------------------------------------------------------------------

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        """Starts an episode from the scene's start distribution, or from a given start.

        Args:
            seed: Reseeds the env's generator (and through it robosuite's).
            options: ``{"start": TaskStart}`` starts from that snapshot with its subtasks done;
                ``{"prefix": (id, …)}`` first plays those subtasks in order from a fresh reset
                (each with its retries), by ``"prefix_actors"`` (``oracle``/``skills``/``mixed``;
                default: the env's own actors), trying up to ``"prefix_tries"`` times (default
                1). A backward curriculum starts its episodes this way.

        Returns:
            The observation and ``info``; after a prefix, ``info["start"]`` is the
            :class:`~skillchain.tasks.start.TaskStart` it reached and
            ``info["fast_forward_steps"]`` the control steps spent playing it.

        Raises:
            SimulationError: If no attempt at the prefix completes it.
            SpecError: If no subtask may start at the env's first reset (for a task whose mask
                is empty at the start for every layout; later resets end as a dead end).
        """
        super().reset(seed=seed)
        if seed is not None:
            self._rng = np.random.default_rng(seed)
        options = options or {}
        begun = self._prefix.begin(self.scene, options, self._rng, reseeded=seed is not None)
        state, self._done, start, played = begun.state, begun.done, begun.start, begun.played
        prefix = options.get("prefix")
        self._tries = Counter()
        self._decisions = 0
        self._extra_decisions = 0
        self._total_steps = 0
        self.attempts = []
        self._prepare(state)
        first, self._check_start = self._check_start, False
        if first and start is None and not self._mask.any() and not self.complete():
            raise SpecError(
                f"task {self.task.name!r}: no subtask may start at the first reset (seed {seed}):\n"
                + "\n".join(f"  {line}" for line in self.refusals(state))
                + "\nwiden a requires: or add the subtask that makes it hold (e.g. open the drawer)"
            )
        info = self._info(None, "reset", 0)
        info.update(dead_end=False, actors=dict(self.actor_sources))
        if prefix is not None:
            info.update(start=start, fast_forward_steps=played)
        return self._observe(state), info

    # -- starting after a prefix -----------------------------------------------------------

    def actors_of(self, kind: ActorKind | None) -> Mapping[str, Actor]:
        """The actors of ``kind`` (None: the env's own), built once per kind. A curriculum asks
        for the actors that play its prefixes up front, so a missing policy fails at once.

        Raises:
            CheckpointError: A shipped policy of ``kind`` is missing or stale.
        """
        return self._prefix.actors_of(kind)

    def step(self, action: int | np.integer) -> tuple[np.ndarray, SupportsFloat, bool, bool, dict[str, Any]]:
        """Runs subtask ``action`` (when the mask allows it) to its skill's termination."""
        a = int(action)
        if not 0 <= a < len(self.subtask_ids):
            raise UsageError(f"action {a} is not a subtask index (0…{len(self.subtask_ids) - 1})")
        self._decisions += 1
        sid = self.subtask_ids[a]
        if not self._mask[a]:
            reward, steps, outcome = self.invalid_action_penalty, 0, Outcome.INVALID
            state = self.scene.state
        else:
            skill = self._bound[sid]
            self._tries[sid] += 1
            actor = self.actors[skill.name]
            attempt = attempt_subtask(self.scene, self.graph, sid, skill, actor, self._rng, self.on_step)
            state, steps, ok, outcome = self.scene.state, attempt.steps, attempt.success, attempt.outcome
            self.attempts.append(attempt)
            self._total_steps += steps
            before = set(self._done)
            if ok:
                self._done.add(sid)
            self._done, _ = self.graph.refresh(self._done, state, ran=sid)
            # +1 per subtask done, -1 per subtask undone (a part knocked off): redoing earns
            # back what undoing lost, never more.
            gained, lost = len(self._done - before), len(before - self._done)
            bonus = self.completion_bonus if gained and self.graph.is_complete(self._done, state) else 0.0
            reward = float(gained - lost) + bonus - self.step_cost * steps
            self._prepare(state)
        complete = self.graph.is_complete(self._done, state)
        out_of_budget = self._remaining() == 0
        # A task that can no longer be completed (its water on the counter) ends here: the
        # choice that spoiled it then costs every reward after it, at once.
        impossible = self.end_when_impossible and not complete and not self.graph.possible(self._done, state)
        dead_end = not complete and not out_of_budget and (impossible or not self._mask.any())
        terminated = complete or dead_end
        budget = self.max_decisions + self._extra_decisions
        truncated = not terminated and (out_of_budget or self._decisions >= budget)
        info = self._info(sid, outcome, steps)
        info.update(dead_end=dead_end, impossible=impossible)
        return self._observe(state), reward, terminated, truncated, info

    # -- disturbances -----------------------------------------------------------------------

    def disturbance_targets(self) -> list[tuple[str, str]]:
        """What a scripted disturbance may do now: ``("knocked off", obj)`` for the free
        object of every done persistent subtask, ``("pulled out of the hand", obj)`` for a held
        object. A container still holding particles is left alone (moving it would leave them
        in the air)."""
        state = self.scene.state
        specs = {o.name: o for o in self.task.scene.objects}
        out: list[tuple[str, str]] = []
        for sid in self.graph.persistent:
            obj = self.graph.object_of(sid)
            if sid in self._done and not specs[obj].fixed and ("knocked off", obj) not in out:
                out.append(("knocked off", obj))
        out += [
            ("pulled out of the hand", o) for o in self._objects if state.pinched(o) and not specs[o].fixed
        ]
        hosts = {
            o
            for o, spec in specs.items()
            if CATALOGUE[spec.type].container
            and any(state.points_inside(pts, o).any() for pts in state.particles.values() if len(pts))
        }
        return [(k, o) for k, o in out if o not in hosts]

    def disturb(self, rng: np.random.Generator) -> tuple[np.ndarray, dict[str, Any]] | None:
        """Applies a scripted disturbance (one of :meth:`disturbance_targets`, drawn from
        ``rng``): the object is stood upright on a free spot of the table, in its own placement
        ranges if it starts on the table, else anywhere in the area the task's table-standing
        objects are drawn from. Done-ness is refreshed and the mask recomputed, as after a
        decision; each subtask that came undone gets one decision more in the episode's budget
        and its try back, so that redoing it is possible under a tight ``decisions:`` budget.

        Returns:
            The new observation and a record (``kind``, ``object``, ``undone``: the subtask ids
            that came undone), or None when there is nothing to disturb or no free spot.
        """
        targets = self.disturbance_targets()
        if not targets:
            return None
        kind, obj = targets[int(rng.integers(len(targets)))]
        spot = self._free_spot(obj, rng)
        if spot is None:
            return None
        state = self.scene.move_object(obj, *spot)
        self._done, undone = self.graph.moved(self._done, obj, state)
        # Redoing what the disturbance undid is not the policy's detour: its decisions are
        # granted (and its tries: the undone subtasks may run again).
        self._extra_decisions += len(undone)
        for sid in undone:
            self._tries[sid] = max(0, self._tries[sid] - 1)
        self._prepare(state)
        return self._observe(state), {"kind": kind, "object": obj, "undone": undone}

    def _free_spot(self, name: str, rng: np.random.Generator) -> tuple[float, float, float] | None:
        """A table spot (x, y, yaw in the table frame) where ``name`` overlaps no other object."""
        specs = {o.name: o for o in self.scene_objects()}
        own = specs[name].placement
        if own.on_table:
            xs, ys = own.x, own.y
        else:
            ranges = [o.placement for o in specs.values() if o.placement.on_table and not o.fixed]
            if not ranges:
                return None
            xs = (min(p.x[0] for p in ranges), max(p.x[1] for p in ranges))
            ys = (min(p.y[0] for p in ranges), max(p.y[1] for p in ranges))
        state = self.scene.state
        others = []
        for o, spec in specs.items():
            if o != name:
                at = state.objects[o].pos - state.table_top
                w, z = state.objects[o].quat[0], state.objects[o].quat[3]
                others += footprint_at(spec, float(at[0]), float(at[1]), 2.0 * math.atan2(z, w))
        return free_spot(xs, ys, own.yaw, specs[name].horizontal_radius, others, rng)

    def scene_objects(self) -> list[ObjectSpec]:
        """The objects as the scene built them (concrete variants), or as the spec has them."""
        built = getattr(self.scene, "objects", None)
        return list(built) if built is not None else list(self.task.scene.objects)

    def complete(self) -> bool:
        """Whether the task is complete in the current state."""
        return self.graph.is_complete(self._done, self.scene.state)

    def info_now(self) -> dict[str, Any]:
        """A step's ``info`` for the current state, as if a decision had just ended in it
        (after a disturbance)."""
        info = self._info(None, "disturbed", 0)
        info["dead_end"] = not self._mask.any() and not self.complete()
        return info

    def _info(self, sid: str | None, outcome: str, steps: int) -> dict[str, Any]:
        info = task_info(self.graph, self._done, self.scene.state)
        info.update(
            subtask=sid,
            invalid=outcome == "invalid",
            outcome=outcome,
            actor=None if sid is None or outcome == "invalid" else self.actor_sources[self._skill_of(sid)],
            low_level_steps=steps,
            total_low_level_steps=self._total_steps,
            decisions=self._decisions,
        )
        return info

    def _skill_of(self, sid: str) -> str:
        return self.graph.subtask(sid).skill

    def render(self) -> np.ndarray | None:
        return self.scene.render() if self.render_mode else None

    def close(self) -> None:
        self.scene.close()


def empty_start(task: TaskSpec, layouts: int = 5) -> list[str] | None:
    """Whether no subtask may start at the reset of any of ``layouts`` drawn layouts, checked
    on the kinematic stand-in scene (no physics): the refusals of the first layout if so, else
    None. ``skillchain validate`` runs it, so a task whose ``requires:`` and initiation sets
    leave nothing to do is refused before any training."""
    from skillchain.sim.kinematic import KinematicScene

    env = HighLevelEnv(task, actors="oracle", scene=KinematicScene(task.scene), check_start=False)
    first: list[str] | None = None
    for seed in range(layouts):
        env.reset(seed=seed)
        if env.action_masks().any() or env.complete():
            return None
        first = first if first is not None else env.refusals(env.scene.state)
    return first


def register_high_level() -> list[str]:
    """Registers every shipped task's high-level env as ``skillchain/<CamelName>HL-v0``, with
    the shipped skill policies as actors (override with ``gym.make(id, actors="mixed")``)."""
    ids = []
    for path in sorted(TASKS_DIR.glob("*.yaml")):
        env_id = "skillchain/" + "".join(p.capitalize() for p in path.stem.split("_")) + "HL-v0"
        if env_id not in gym.registry:
            gym.register(
                env_id,
                entry_point="skillchain.tasks.high_level:HighLevelEnv",
                kwargs={"task": str(path), "actors": "skills"},
            )
        ids.append(env_id)
    return ids
