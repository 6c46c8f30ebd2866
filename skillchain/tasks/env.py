"""``TaskEnv``: a whole task as one low-level gymnasium env (the flat baseline's env).

Actions are the scene's controller commands (``[dx, dy, dz, gripper]``, or with OSC_POSE
``[dx, dy, dz, rx, ry, rz, gripper]``); the observation is what the high level sees of the task
plus the arm's joint positions; the reward is +1 for each newly completed subtask and a bonus
when all are done. Subtasks complete in DAG order: one is checked only once its ``after``
subtasks are done, by its success predicate (or its skill's own test, with the skill bound
when the subtask becomes available). An episode may start late in the task (a backward
curriculum's start), as the high level's do.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence, Set
from pathlib import Path
from typing import Any, SupportsFloat

import gymnasium as gym
import numpy as np

from skillchain.graph.graph import TaskGraph
from skillchain.graph.spec import TaskSpec, load_task_spec
from skillchain.paths import SKILLS_DIR, TASKS_DIR
from skillchain.seeding import RngCheckpoint
from skillchain.sim.scene import Scene
from skillchain.sim.world_state import WorldState
from skillchain.skills.actors import Actor
from skillchain.skills.base import SKILLS, Skill
from skillchain.tasks.executor import ActorKind
from skillchain.tasks.prefix import PrefixPlayer


def task_features(
    state: WorldState, objects: Sequence[str], joints: Sequence[str], done: Sequence[bool]
) -> np.ndarray:
    """Task-level state: gripper (position above the table, opening), each of ``objects``
    relative to the gripper (position and up axis), the values of ``joints`` (articulations)
    and the subtask completion flags ``done``; float32, clipped to [-10, 10].

    Shared by :class:`TaskEnv` and :class:`~skillchain.tasks.high_level.HighLevelEnv`.
    """
    parts = [state.eef.pos - state.table_top, [state.gripper_opening]]
    for name in objects:
        parts += [state.objects[name].pos - state.eef.pos, state.up_axis(name)]
    parts.append([state.joints[j] for j in joints])
    parts.append([float(d) for d in done])
    return np.clip(np.concatenate(parts), -10.0, 10.0).astype(np.float32)


def binding_pairs(task: TaskSpec) -> list[tuple[str, str]]:
    """The distinct (object, target) pairs the subtasks of ``task`` bind (declaration order,
    skill role order): ``carry leg0 → top/socket3`` gives ``("leg0", "top/socket3")``."""
    pairs: list[tuple[str, str]] = []
    for sub in task.subtasks:
        bound = [sub.bind[r] for r in SKILLS.get(sub.skill).roles]
        pairs += [(bound[0], b) for b in bound[1:] if (bound[0], b) not in pairs]
    return pairs


def _point(state: WorldState, name: str) -> np.ndarray:
    """World position of a bound name: a site (``"top/socket3"``) or an object's centre."""
    site = state.sites.get(name)
    return site if site is not None else state.objects[name].pos


def binding_features(
    state: WorldState, objects: Sequence[str], pairs: Sequence[tuple[str, str]]
) -> list[np.ndarray | list[float]]:
    """What the high level sees beyond :func:`task_features`, save its tries: per object,
    whether both fingers pinch it (1), and per pair of :func:`binding_pairs`, target position
    − object position (3)."""
    return [
        [float(state.pinched(o)) for o in objects],
        *(_point(state, b) - _point(state, a) for a, b in pairs),
    ]


def task_info(graph: TaskGraph, done: Set[str], state: WorldState | None = None) -> dict[str, Any]:
    """The progress part of a task env's ``info``: ``subtasks`` (completion flag per subtask
    id, in declaration order), ``completed`` (their count) and ``is_success`` (all done; with a
    goal predicate: it holds in ``state``, and ``goal_met`` says so too)."""
    flags = graph.flags(done)
    info: dict[str, Any] = {
        "subtasks": flags,
        "completed": sum(flags.values()),
        "is_success": all(flags.values()),
    }
    if graph.goal_predicate is not None and state is not None:
        info["is_success"] = info["goal_met"] = graph.is_complete(done, state)
    return info


class TaskEnv(RngCheckpoint, gym.Env[np.ndarray, np.ndarray]):
    """One task, stepped with low-level controller actions.

    Args:
        task: A task spec, or the path of one.
        completion_bonus: Extra reward when every subtask is done.
        step_cost: Reward per control step (negative: a small cost).
        reward_scale: Multiplies every reward (the flat learner's tuned scale).
        library: The skill library whose policies play a prefix with ``skills`` actors.
        render: Build an offscreen renderer.

    Observation: :func:`task_features` and :func:`binding_features` over every object (what the
    high level sees, but its tries, which have no meaning here), then the arm's joint
    positions. ``info`` carries ``subtasks`` (completion flag per subtask id), ``completed``
    (their count) and ``is_success`` (all done, or the goal predicate holds). Reward per step:
    +1 per subtask done, −1 per persistent subtask undone (and the transients it takes along),
    the bonus on completion, plus ``step_cost``; all times ``reward_scale``.
    """

    metadata = {"render_modes": ["rgb_array"]}

    def __init__(
        self,
        task: TaskSpec | str | Path,
        *,
        completion_bonus: float = 5.0,
        step_cost: float = 0.0,
        reward_scale: float = 1.0,
        library: Path | None = None,
        render: bool = False,
    ) -> None:
        self.task = task if isinstance(task, TaskSpec) else load_task_spec(Path(task))
        self.graph = TaskGraph(self.task)
        self.scene = Scene(self.task.scene, render=render)
        self.render_mode = "rgb_array" if render else None
        self.completion_bonus = completion_bonus
        self.step_cost = step_cost
        self.reward_scale = reward_scale
        self.horizon = sum(self.graph.max_steps(s) for s in self.graph.ids)
        self._params = {s.id: s.parsed_params() for s in self.task.subtasks}
        self._objects = [o.name for o in self.task.scene.objects]
        self._pairs = binding_pairs(self.task)
        self.prefix = PrefixPlayer(self.task, self.graph, self._params, library or SKILLS_DIR / "library")
        """Plays a start's prefix (and the flat learner's oracle demonstrations)."""
        self._rng = np.random.default_rng()
        self._done: set[str] = set()
        self._bound: dict[str, Skill] = {}
        self._steps = 0
        state = self.scene.reset(self._rng, reseeded=True)
        self._joint_names = [n for n in state.joints if "/" in n]
        self._arm_joints = [n for n in state.joints if "/" not in n]  # robot0_joint1…
        dim = len(self._features(state))
        self.observation_space = gym.spaces.Box(-10.0, 10.0, shape=(dim,), dtype=np.float32)
        self.action_space = gym.spaces.Box(-1.0, 1.0, shape=(self.scene.action_dim,), dtype=np.float32)

    # -- observation -----------------------------------------------------------------------

    def _features(self, state: WorldState) -> np.ndarray:
        """See the class docstring."""
        done = [s in self._done for s in self.graph.ids]
        parts = [
            task_features(state, self._objects, self._joint_names, done),
            *binding_features(state, self._objects, self._pairs),
            [state.joints[j] for j in self._arm_joints],
        ]
        return np.clip(np.concatenate(parts), -10.0, 10.0).astype(np.float32)

    def actors_of(self, kind: ActorKind | None) -> Mapping[str, Actor]:
        """The actors that play a start's prefix (None: the oracles); a curriculum asks for
        them up front, so a missing policy fails at once."""
        return self.prefix.actors_of(kind)

    # -- gymnasium API ---------------------------------------------------------------------

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        """Starts an episode from the scene's start distribution, or later in the task.

        Args:
            seed: Reseeds the env's generator.
            options: As :meth:`~skillchain.tasks.high_level.HighLevelEnv.reset`'s: ``{"start":
                TaskStart}`` starts from that snapshot with its subtasks done; ``{"prefix": (id,
                …), "prefix_actors": kind, "prefix_tries": n}`` first plays those subtasks
                (oracles by default). After a prefix, ``info`` has the ``start`` reached and
                the ``fast_forward_steps`` it took.

        Raises:
            SimulationError: If no attempt at the prefix completes it.
        """
        super().reset(seed=seed)
        if seed is not None:
            self._rng = np.random.default_rng(seed)
        options = options or {}
        begun = self.prefix.begin(self.scene, options, self._rng, reseeded=seed is not None)
        state, self._done, start, played = begun.state, begun.done, begun.start, begun.played
        prefix = options.get("prefix")
        self._bound = {}
        self._steps = 0
        self._bind_available(state)
        info = self._info(state)
        if prefix is not None:
            info.update(start=start, fast_forward_steps=played)
        return self._features(state), info

    def step(self, action: np.ndarray) -> tuple[np.ndarray, SupportsFloat, bool, bool, dict[str, Any]]:
        state = self.scene.step(np.clip(np.asarray(action, dtype=np.float64), -1.0, 1.0))
        self._steps += 1
        if state.sim_unstable:  # MuJoCo reset a diverged simulation: the episode ends here
            return (
                self._features(state),
                self.step_cost * self.reward_scale,
                False,
                True,
                {**self._info(state), "sim_unstable": True},
            )
        before = set(self._done)
        self._done.update(
            sid for sid, skill in self._bound.items() if self.graph.succeeded(sid, state, skill)
        )
        self._done, undone = self.graph.refresh(self._done, state)
        # Done ones leave the bound set; undone ones are bound again, with fresh parameters.
        self._bound = {
            sid: b for sid, b in self._bound.items() if sid not in self._done and sid not in undone
        }
        self._bind_available(state)
        complete = self.graph.is_complete(self._done, state)
        # +1 per subtask done, -1 per subtask undone: knocking a part off and redoing it earns nothing.
        gained, lost = len(self._done - before), len(before - self._done)
        reward = gained - lost + (self.completion_bonus if complete and gained else 0.0) + self.step_cost
        reward *= self.reward_scale
        truncated = not complete and self._steps >= self.horizon
        return self._features(state), reward, complete, truncated, self._info(state)

    def _bind_available(self, state: WorldState) -> None:
        """Binds the skills of subtasks that just became available (their default success test
        needs the per-episode parameters a skill draws when it starts)."""
        for sid in self.graph.available(self._done):
            if sid not in self._bound:
                sub = self.graph.subtask(sid)
                self._bound[sid] = SKILLS.get(sub.skill).for_episode(
                    sub.bind, self._params[sid], self.graph.max_steps(sid), state, self._rng
                )

    def _info(self, state: WorldState | None = None) -> dict[str, Any]:
        return task_info(self.graph, self._done, state)

    def render(self) -> np.ndarray | None:
        return self.scene.render() if self.render_mode else None

    def close(self) -> None:
        self.scene.close()


def register_tasks() -> list[str]:
    """Registers every shipped task with gymnasium as ``skillchain/<CamelName>-v0``."""
    ids = []
    for path in sorted(TASKS_DIR.glob("*.yaml")):
        env_id = "skillchain/" + "".join(p.capitalize() for p in path.stem.split("_")) + "-v0"
        if env_id not in gym.registry:
            gym.register(env_id, entry_point="skillchain.tasks.env:TaskEnv", kwargs={"task": str(path)})
        ids.append(env_id)
    return ids
