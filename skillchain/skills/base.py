"""The skill abstraction: an option ⟨initiation set, policy, termination⟩ bound to objects.

A skill class declares its binding roles (``target``, ``object``, …), its parameter model and
its observation and action sizes. An *instance* is bound to concrete objects of a scene and to
per-episode parameters, and answers every question from a :class:`WorldState` alone.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Mapping
from typing import Any, ClassVar

import gymnasium as gym
import numpy as np

from skillchain.geometry import norm
from skillchain.registry import Registry
from skillchain.sim.catalogue import site_kind
from skillchain.sim.spec import ObjectSpec, SceneSpec
from skillchain.sim.world_state import WorldState
from skillchain.specio import FrozenModel

OPEN, CLOSE = -1.0, 1.0  # gripper commands of robosuite's GRIP controller
PICKABLE = ("box", "cylinder", "cup")
"""Catalogue types the hand can pinch (what grasp, lift, carry and place were trained on)."""
SUPPORTS = ("box", "cylinder", "cup", "bowl", "table_top", "table_top/socket", "drawer_cabinet/inside")
"""What carry and place may take an object to: an object's top, a socket, the inside of a drawer."""


class SkillParams(FrozenModel):
    """Base of every skill's parameter model (validated from the spec's ``params:``).

    Attributes:
        success_bonus: Reward on the step that succeeds.
        failure_penalty: Reward on the step that fails (negative).
    """

    success_bonus: float = 10.0
    failure_penalty: float = -10.0


class Skill(ABC):
    """One skill bound to objects for one episode.

    Subclasses set the class attributes and implement the abstract methods. Every method is a
    function of the :class:`WorldState` it is given (and an explicit RNG where it samples).

    Attributes:
        name: Registry name (``"reach"``).
        roles: Binding roles, each bound to an object name of the scene.
        params_model: The pydantic model of this skill's parameters.
        obs_dim: Length of :meth:`observe`'s vector.
        action_dim: Length of the policy's action (mapped by :meth:`to_controller`).
    """

    name: ClassVar[str]
    roles: ClassVar[tuple[str, ...]]
    params_model: ClassVar[type[SkillParams]]
    obs_dim: ClassVar[int]
    action_dim: ClassVar[int]
    site_roles: ClassVar[tuple[str, ...]] = ()
    """Roles that may also bind a site of an object (``"top/socket0"``) instead of an object."""
    accepts: ClassVar[Mapping[str, tuple[str, ...]]] = {}
    """Per role, the kinds it may bind: catalogue types (``cup``) and, for a site role, site
    kinds (``table_top/socket``, :func:`~skillchain.sim.catalogue.site_kind`); a role not
    listed takes any object."""
    area_roles: ClassVar[tuple[str, ...]] = ()
    """Roles whose object must stand where the skill trained (its spec's placement ranges): the
    skill works nowhere else, its oracle included (``pour``'s target: tipping the cup needs the
    arm's reach). ``validate`` warns of a task that places one elsewhere."""
    scripted: ClassVar[bool] = False
    """A skill with nothing to learn (``fill`` waits): its policy is its oracle, and the
    library ships no network for it."""
    initiation: ClassVar[str] = ""
    """When it may start, in words (``skillchain skills show``)."""
    termination: ClassVar[str] = ""
    """When it succeeds and when it fails, in words."""

    def __init__(self, bindings: Mapping[str, str], params: SkillParams, max_steps: int) -> None:
        self.bindings = dict(bindings)
        self.params = params
        self.max_steps = max_steps

    @classmethod
    def for_episode(
        cls,
        bindings: Mapping[str, str],
        params: SkillParams,
        max_steps: int,
        state: WorldState,
        rng: np.random.Generator,
    ) -> Skill:
        """Binds the skill for one episode, sampling its per-episode parameters from ``rng``.

        The default draws nothing: skills with per-episode parameters override it.
        """
        if not isinstance(params, cls.params_model):
            raise TypeError(f"{cls.name} takes {cls.params_model.__name__}, got {type(params).__name__}")
        return cls(bindings, params, max_steps)

    @classmethod
    def check_bindings(cls, bindings: Mapping[str, str], scene: SceneSpec) -> None:
        """Raises ValueError if ``bindings`` do not name one scene object per role."""
        missing = [r for r in cls.roles if r not in bindings]
        extra = [r for r in bindings if r not in cls.roles]
        if missing or extra:
            raise ValueError(
                f"skill {cls.name!r} binds roles {list(cls.roles)}; missing {missing}, unknown {extra}"
            )
        for role, name in bindings.items():
            _check_kind(cls.name, role, name, cls.accepts.get(role), role in cls.site_roles, scene)

    # -- the option ------------------------------------------------------------------------

    @abstractmethod
    def can_start(self, state: WorldState) -> bool:
        """Initiation set: whether the skill may start from ``state``."""

    @abstractmethod
    def succeeded(self, state: WorldState) -> bool:
        """Termination on success."""

    @abstractmethod
    def failed(self, state: WorldState) -> bool:
        """Termination on failure."""

    @abstractmethod
    def reward(self, state: WorldState) -> tuple[float, dict[str, float]]:
        """Dense shaped reward and its named terms (which sum to it).

        Implementations end with :meth:`with_outcome`, which adds a ``success`` or ``failure``
        term exactly when the state succeeds or fails; SkillEnv terminates on those terms.
        """

    @abstractmethod
    def observe(self, state: WorldState) -> np.ndarray:
        """Skill-centric, object-relative observation of length ``obs_dim``."""

    @abstractmethod
    def oracle(self, state: WorldState) -> np.ndarray:
        """A scripted policy action (in the skill's action space) that solves the skill."""

    @abstractmethod
    def to_controller(self, action: np.ndarray) -> np.ndarray:
        """Maps a policy action to the robot controller's ``[dx, dy, dz, gripper]``."""

    def command(self, action: np.ndarray, state: WorldState) -> np.ndarray:
        """The controller command for ``action`` taken in ``state``: :meth:`to_controller`,
        unless a skill rules out a command in some states (``place`` keeps the hand opening
        once its load stands on the target)."""
        return self.to_controller(action)

    def with_outcome(self, state: WorldState, terms: dict[str, float]) -> tuple[float, dict[str, float]]:
        """Adds the success bonus or the failure penalty to shaping ``terms``; returns the sum."""
        if self.succeeded(state):
            terms["success"] = self.params.success_bonus
        elif self.failed(state):
            terms["failure"] = self.params.failure_penalty
        return sum(terms.values()), terms

    def describe(self) -> dict[str, Any]:
        """Per-episode facts worth logging (bindings and sampled parameters)."""
        return {"skill": self.name, "bindings": self.bindings}


def _kinds_in_words(kinds: tuple[str, ...]) -> str:
    """``a box, cylinder or table_top/socket site``."""
    words = [f"{k} site" if "/" in k else k for k in kinds]
    return "a " + (f"{', '.join(words[:-1])} or {words[-1]}" if len(words) > 1 else words[0])


def _fitting_sites(owner: ObjectSpec, kinds: tuple[str, ...]) -> list[str]:
    """The sites of ``owner`` whose kind is one of ``kinds``."""
    return [s for s in owner.site_names() if site_kind(owner.type, s.split("/", 1)[1]) in kinds]


def _check_kind(
    skill: str, role: str, name: str, kinds: tuple[str, ...] | None, site_role: bool, scene: SceneSpec
) -> None:
    """Raises ValueError unless ``name`` (an object, or a site ``object/site``) exists in
    ``scene`` and is of a kind ``role`` accepts; the message says what would fit."""
    owner = scene.object(name.split("/", 1)[0])  # raises UnknownNameError with a suggestion
    if "/" in name:
        if name not in owner.site_names():
            sites = list(owner.site_names()) or "none"
            raise ValueError(f"{name!r} is not a site of {owner.name!r}; its sites: {sites}")
        kind = site_kind(owner.type, name.split("/", 1)[1])
        if site_role and (kinds is None or kind in kinds):
            return
        siblings = [
            s for s in owner.site_names() if site_kind(owner.type, s.split("/", 1)[1]) in (kinds or ())
        ]
        if kinds is None or owner.type in kinds:
            hint = f"; did you mean {owner.name!r}?"
        elif site_role and siblings:
            hint = f"; did you mean {' or '.join(repr(x) for x in siblings[:4])}?"
        else:
            hint = ""
        what = "an object, not a site" if kinds is None else _kinds_in_words(kinds)
        raise ValueError(f"{skill} binds {role}: to {what}; {name!r} is a {kind} site{hint}")
    if kinds is None or owner.type in kinds:
        return
    sites = _fitting_sites(owner, kinds)
    if site_role and sites:
        hint = f"; did you mean {' or '.join(repr(x) for x in sites[:4])}?"
    else:
        fitting = [o.name for o in scene.objects if o.type in kinds]
        hint = f" (here: {', '.join(repr(x) for x in fitting[:4])})" if fitting else ""
    raise ValueError(f"{skill} binds {role}: to {_kinds_in_words(kinds)}; {name!r} is a {owner.type}{hint}")


class GoalSkill(Skill):
    """A skill with a goal, so hindsight relabelling (SB3's HerReplayBuffer) applies.

    Attributes:
        goal_obs_dim: Length of :meth:`observe_goal_free`.
        goal_dim: Length of the achieved and desired goals.
    """

    goal_obs_dim: ClassVar[int]
    goal_dim: ClassVar[int]

    @abstractmethod
    def achieved_goal(self, state: WorldState) -> np.ndarray:
        """What the robot has achieved, in goal space."""

    @abstractmethod
    def desired_goal(self, state: WorldState) -> np.ndarray:
        """The goal of this episode, in goal space."""

    @abstractmethod
    def observe_goal_free(self, state: WorldState) -> np.ndarray:
        """Observation without anything that depends on the desired goal (for relabelling)."""

    @classmethod
    @abstractmethod
    def goal_reward(cls, achieved: np.ndarray, desired: np.ndarray, params: SkillParams) -> np.ndarray:
        """Sparse reward for batches of goals, shape ``(B,)``: 0 on success, −1 otherwise."""


NEAR = 0.05
"""Horizontal distance (m) to a target within which reach and carry may descend onto it."""
CLIMB = 0.02
"""Height (m) under the target beyond which reach and carry, still far from it, climb first."""
_SPEED = 0.5  # hand speed (m/s) off the travel path that costs a full unit of reward per step


def hold_height(error: np.ndarray, descend_far: bool = False) -> np.ndarray:
    """The scripted travel of reach and carry from a displacement ``error`` to their target.

    While farther than :data:`NEAR` horizontally, the hand climbs at least as fast as it
    travels while it is more than :data:`CLIMB` under the target's height (a hand starting
    low would otherwise sweep through the object it reaches for, a 14 cm leg), and does not
    descend (unless ``descend_far``), so that it passes over what stands between (a
    pulled-out drawer's walls) instead of cutting a straight line through it.
    """
    if norm(error[:2]) <= NEAR:
        return error
    if error[2] > CLIMB:
        xy = error[:2] * min(1.0, error[2] / norm(error[:2]))
        return np.array([xy[0], xy[1], error[2]])
    if error[2] < 0.0 and not descend_far:
        return np.array([error[0], error[1], 0.0])
    return error


def travel_cost(state: WorldState, error: np.ndarray, descend_far: bool = False) -> float:
    """Reward term (<= 0) that makes a learned reach or carry travel as :func:`hold_height`
    does (the distance term alone is shortest along a straight line): while the target is
    farther than :data:`NEAR` horizontally, the hand's horizontal speed beyond its climbing
    speed when more than :data:`CLIMB` under the target, and its downward speed when over it
    (unless ``descend_far``)."""
    if norm(error[:2]) <= NEAR:
        return 0.0
    vel = state.eef_vel
    if error[2] > CLIMB:
        off = norm(vel[:2]) - max(0.0, float(vel[2]))
    elif error[2] < 0.0 and not descend_far:
        off = -float(vel[2])
    else:
        return 0.0
    return -min(1.0, max(0.0, off) / _SPEED)


def hand_features(state: WorldState, obj: str) -> np.ndarray:
    """What a skill holding ``obj`` sees of it in the hand (9 values, in this order): object
    centre − grip site (3), the object's half extents (3), finger opening (1), and whether the
    left and the right finger touch it (2)."""
    left, right = state.finger_contacts.get(obj, (False, False))
    return np.concatenate(
        [
            state.objects[obj].pos - state.eef.pos,
            state.extents[obj],
            [state.gripper_opening, float(left), float(right)],
        ]
    )


def skill_spaces(skill_cls: type[Skill], goal_obs: bool = False) -> tuple[gym.Space[Any], gym.spaces.Box]:
    """Observation and action spaces of a skill's policy (Dict observations for HER)."""
    action = gym.spaces.Box(-1.0, 1.0, shape=(skill_cls.action_dim,), dtype=np.float32)
    if not goal_obs:
        return gym.spaces.Box(-10.0, 10.0, shape=(skill_cls.obs_dim,), dtype=np.float32), action
    assert issubclass(skill_cls, GoalSkill)
    g = gym.spaces.Box(-10.0, 10.0, shape=(skill_cls.goal_dim,), dtype=np.float32)
    obs = gym.spaces.Box(-10.0, 10.0, shape=(skill_cls.goal_obs_dim,), dtype=np.float32)
    return gym.spaces.Dict({"observation": obs, "achieved_goal": g, "desired_goal": g}), action


def skill_observation(skill: Skill, state: WorldState, goal_obs: bool) -> Any:
    """The observation a skill policy sees (a dict of goal parts for HER policies)."""
    if not goal_obs:
        return skill.observe(state)
    assert isinstance(skill, GoalSkill)
    return {
        "observation": skill.observe_goal_free(state),
        "achieved_goal": skill.achieved_goal(state),
        "desired_goal": skill.desired_goal(state),
    }


SKILLS: Registry[type[Skill]] = Registry("skill")
