"""``reach(target)``: bring the grip site within a tolerance of a point on or near an object."""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Literal

import numpy as np
from pydantic import Field

from skillchain.geometry import norm
from skillchain.sim.action import displacement_action
from skillchain.sim.world_state import WorldState
from skillchain.skills.base import OPEN, SKILLS, GoalSkill, SkillParams, hold_height, travel_cost

Vec3 = tuple[float, float, float]


class ReachParams(SkillParams):
    """Parameters of ``reach``.

    Attributes:
        offset_low: Lowest target offset from the object's reference point (m), per axis.
        relative_to: The reference point: the object's ``center`` or the centre of its ``top``.
        offset_high: Highest target offset; each episode draws uniformly in between.
        offset_shift: Added to the drawn offset: moves the whole target range (a curriculum
            dimension for target distance; far enough it leaves the arm's workspace).
        tolerance: Success radius (m).
        max_speed: The hand must also be slower than this (m/s) to succeed: the next skill
            (a grasp) starts from a hand that has nearly stopped, as the scripted reach leaves
            it (~0.17 m/s); a learned reach that sped through its target at 0.3 m/s left the
            grasp to overshoot into a leg's top. ``None``: no limit.
        max_displacement: The object moving farther than this (m) is a failure: reaching must
            not disturb the scene.
        oracle_gain: Proportional gain of the scripted controller.
        oracle_descends_far: Whether the hand may descend while still more than 5 cm from the
            target horizontally (a straight line). False (the default): the scripted controller
            holds the height until over the target, and the reward charges a descent there (a
            straight line from a drawer's handle down to an object beside it catches the
            pulled-out drawer and shoves it shut). Either way a hand far under the target's
            height climbs first (see :func:`~skillchain.skills.base.hold_height`).
    """

    # The default is the approach a grasp starts from, 2-6 cm over the middle of the object's
    # top, whatever its height: a target at the centre would push the object away.
    offset_low: Vec3 = (-0.01, -0.01, 0.02)
    offset_high: Vec3 = (0.01, 0.01, 0.06)
    offset_shift: Vec3 = (0.0, 0.0, 0.0)
    relative_to: Literal["center", "top"] = "top"
    tolerance: float = Field(0.02, gt=0.0)
    max_speed: float | None = Field(0.2, gt=0.0)
    max_displacement: float = Field(0.03, gt=0.0)
    oracle_gain: float = Field(1.0, gt=0.0)
    oracle_descends_far: bool = False


@SKILLS.register("reach")
class Reach(GoalSkill):
    """Reach a point given relative to the bound object's top (or centre).

    Observation (object-relative, 7): target − grip site (3), grip site − table top (3),
    gripper opening (1). Action (3): grip-site displacement, scaled by 5 cm; the gripper is
    held open and the orientation fixed by the controller.
    """

    name = "reach"
    roles = ("target",)
    accepts = {"target": ("box", "cylinder", "ball", "cup", "bowl", "table_top")}
    initiation = "its target is in the scene and the hand holds nothing (reach opens the hand)"
    termination = (
        "succeeds with the hand within `tolerance` of a point drawn by offset_low..offset_high "
        "from the target's centre or top, slower than `max_speed`; fails if the target is pushed "
        "more than `max_displacement`"
    )
    params_model = ReachParams
    obs_dim = 7
    action_dim = 3
    goal_obs_dim = 4
    goal_dim = 3

    def __init__(
        self,
        bindings: Mapping[str, str],
        params: ReachParams,
        max_steps: int,
        offset: np.ndarray,
        object_start: np.ndarray,
    ) -> None:
        super().__init__(bindings, params, max_steps)
        self.p: ReachParams = params
        self.offset = offset
        self.object_start = object_start

    @classmethod
    def for_episode(
        cls,
        bindings: Mapping[str, str],
        params: SkillParams,
        max_steps: int,
        state: WorldState,
        rng: np.random.Generator,
    ) -> Reach:
        assert isinstance(params, ReachParams)
        offset = rng.uniform(params.offset_low, params.offset_high) + np.asarray(params.offset_shift)
        start = state.objects[bindings["target"]].pos.copy()
        return cls(bindings, params, max_steps, offset=offset, object_start=start)

    # -- geometry --------------------------------------------------------------------------

    def target(self, state: WorldState) -> np.ndarray:
        """The point to reach, in the world frame (moves with the object)."""
        obj = self.bindings["target"]
        point = state.objects[obj].pos + self.offset
        if self.p.relative_to == "top":
            point[2] += state.extents[obj][2]
        return point

    def _distance(self, state: WorldState) -> float:
        return state.distance(self.target(state), state.eef.pos)

    # -- the option ------------------------------------------------------------------------

    def can_start(self, state: WorldState) -> bool:
        # The hand opens as it moves: reaching with a load would drop it wherever it is.
        return self.bindings["target"] in state.objects and not state.held()

    def succeeded(self, state: WorldState) -> bool:
        slow = self.p.max_speed is None or norm(state.eef_vel) < self.p.max_speed
        return self._distance(state) < self.p.tolerance and slow

    def failed(self, state: WorldState) -> bool:
        moved = state.objects[self.bindings["target"]].pos - self.object_start
        return norm(moved) > self.p.max_displacement

    def reward(self, state: WorldState) -> tuple[float, dict[str, float]]:
        # Shaping stays <= 0 so that finishing beats hovering near the target.
        delta = self.target(state) - state.eef.pos
        terms = {
            "distance": -math.tanh(10.0 * norm(delta)),
            "travel": travel_cost(state, delta, self.p.oracle_descends_far),
        }
        return self.with_outcome(state, terms)

    def observe(self, state: WorldState) -> np.ndarray:
        rel = self.target(state) - state.eef.pos
        return np.concatenate([rel, state.eef.pos - state.table_top, [state.gripper_opening]]).astype(
            np.float32
        )

    def oracle(self, state: WorldState) -> np.ndarray:
        delta = self.target(state) - state.eef.pos
        delta = hold_height(delta, self.p.oracle_descends_far)
        return displacement_action(self.p.oracle_gain * delta)

    def to_controller(self, action: np.ndarray) -> np.ndarray:
        return np.concatenate([np.clip(action, -1.0, 1.0), [OPEN]])

    def describe(self) -> dict[str, object]:
        return {**super().describe(), "offset": self.offset.round(4).tolist()}

    # -- goals (HER) -----------------------------------------------------------------------

    def achieved_goal(self, state: WorldState) -> np.ndarray:
        return (state.eef.pos - state.table_top).astype(np.float32)

    def desired_goal(self, state: WorldState) -> np.ndarray:
        return (self.target(state) - state.table_top).astype(np.float32)

    def observe_goal_free(self, state: WorldState) -> np.ndarray:
        return np.concatenate([state.eef.pos - state.table_top, [state.gripper_opening]]).astype(np.float32)

    @classmethod
    def goal_reward(cls, achieved: np.ndarray, desired: np.ndarray, params: SkillParams) -> np.ndarray:
        assert isinstance(params, ReachParams)
        d = np.linalg.norm(np.asarray(achieved) - np.asarray(desired), axis=-1)
        return -(d >= params.tolerance).astype(np.float32)
