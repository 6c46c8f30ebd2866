"""``carry(object, to)``: move a held object over a target, at a given clearance above it."""

from __future__ import annotations

import math
from collections.abc import Mapping

import numpy as np
from pydantic import Field, model_validator

from skillchain.geometry import norm
from skillchain.sim.action import displacement_action
from skillchain.sim.catalogue import FLOOR_SITE
from skillchain.sim.world_state import WorldState
from skillchain.skills.base import (
    CLOSE,
    PICKABLE,
    SKILLS,
    SUPPORTS,
    Skill,
    SkillParams,
    hand_features,
    hold_height,
    travel_cost,
)
from skillchain.skills.lift import top_z
from skillchain.specio import Range


class CarryParams(SkillParams):
    """Parameters of ``carry``.

    Attributes:
        clearance_low: Lowest clearance (m) of the object's bottom above the target's top.
        clearance_high: Highest clearance; each episode draws one uniformly in between.
        xy_tolerance: Horizontal distance (m) to the point above the target that counts as there.
        z_tolerance: Vertical distance (m) to the carrying height that counts as there.
        max_tilt_deg: The object turning further than this in the hand is a failure.
        oracle_speed: Largest action of the scripted controller (1 = 5 cm per step).
        oracle_descends_far: Whether the load may descend while still more than 5 cm from the
            target horizontally (a straight line). False (the default): the scripted controller
            holds the height until over the target, and the reward charges a descent there: a
            straight line catches a drawer's wall, going into the drawer or out of it.
        aim_offset: If set, a share ``aim_fraction`` of episodes carry to a point this far (m,
            drawn uniformly from the range) from the target in a random horizontal direction.
            Only for making the start states of a successor that must first bring its load
            over the target itself (``place`` after ``pour``, which leaves the cup 10–20 cm
            from the counter).
        aim_fraction: The share of episodes that aim off the target (with ``aim_offset``).
        aim_angle_deg: Directions of the aim offset (degrees counter-clockwise from +x, which
            points away from the robot), drawn uniformly in between. Aiming outward from a far
            target leaves the arm stretched straight, where it can neither lower nor retract
            the load; no task asks a successor to start there.
        rise_over_parts: Carry at ``clearance_high`` when the way to the target passes a free
            object standing higher than the drawn carrying height (:func:`crossed_parts`): a
            leg carried to a far socket over the legs standing in the near ones. The policy
            sees only the carry point, not what stands on the way; its highest trained point
            lets the load pass (the chair mirrored, its legs carried past the standing ones:
            12% → 99% with the shipped skills, ``benchmarks/carry_crossing.py``).
    """

    clearance_low: float = Field(0.05, ge=0.0)
    clearance_high: float = Field(0.10, ge=0.0)
    xy_tolerance: float = Field(0.03, gt=0.0)
    z_tolerance: float = Field(0.03, gt=0.0)
    max_tilt_deg: float = Field(45.0, gt=0.0, le=90.0)
    oracle_speed: float = Field(1.0, gt=0.0, le=1.0)
    oracle_descends_far: bool = False
    aim_offset: tuple[float, float] | None = None
    aim_fraction: float = Field(1.0, ge=0.0, le=1.0)
    aim_angle_deg: Range = (0.0, 360.0)
    rise_over_parts: bool = True

    @model_validator(mode="after")
    def _ordered(self) -> CarryParams:
        if self.aim_offset is not None and not 0.0 <= self.aim_offset[0] <= self.aim_offset[1]:
            raise ValueError(f"aim_offset {list(self.aim_offset)}: want [low, high], 0 <= low <= high")
        lo, hi = self.aim_angle_deg
        if not (lo <= hi <= lo + 360.0):
            raise ValueError(f"aim_angle_deg {[lo, hi]}: want [low, high], low <= high <= low + 360")
        return self


def target_top(state: WorldState, obj: str) -> np.ndarray:
    """The centre of the top face of object ``obj`` (upright), or the point itself when ``obj``
    names a site (``"top/socket0"``: a table top's leg socket)."""
    if "/" in obj:
        return state.sites[obj]
    return state.objects[obj].pos + np.array([0.0, 0.0, float(state.extents[obj][2])])


def support_point(state: WorldState, obj: str) -> np.ndarray:
    """Where a load set down on ``obj`` comes to stand: the middle of the floor of a container
    (a cup, a bowl: its ``floor`` site), otherwise :func:`target_top` (a carry passes over the
    rim; a place goes down into the container)."""
    floor = state.sites.get(f"{obj}/{FLOOR_SITE}")
    return floor if floor is not None else target_top(state, obj)


CROSS_MARGIN = 0.01
"""Horizontal room (m) beyond the load's and a part's half sizes that still counts as passing it."""

_PATH_STEP = 0.005
"""Spacing (m) of the points along the way at which :func:`crossed_parts` looks."""


def footprint(state: WorldState, obj: str) -> tuple[np.ndarray, np.ndarray]:
    """The horizontal bounding box (lower and upper corner, world x and y) of object ``obj``,
    turned and tilted as it stands."""
    pose = state.objects[obj]
    x, z = pose.x_axis, pose.z_axis
    rot = np.stack([x, np.cross(z, x), z], axis=1)  # columns: the object's axes in the world
    half = np.abs(rot[:2]) @ state.extents[obj]
    return pose.pos[:2] - half, pose.pos[:2] + half


def _box_distance(points: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    """Horizontal distance of each of ``points`` ``(n, 2)`` to the box ``lo``..``hi`` (0 inside)."""
    gap = np.maximum(np.maximum(lo - points, points - hi), 0.0)
    return np.asarray(np.hypot(gap[:, 0], gap[:, 1]))


def crossed_parts(state: WorldState, load: str, to: str, bottom: float) -> list[str]:
    """The free objects that the held ``load`` passes on its way over ``to`` and that stand
    higher than ``bottom`` (world z of the load's bottom at the carry point).

    The way is the straight horizontal line from the load to the target; a part is passed when
    the load's footprint (its largest horizontal half size, plus :data:`CROSS_MARGIN`) meets the
    part's bounding box somewhere on it, but not at either end: what the load starts in or
    beside (the rack it was lifted from) and what it is set down beside (a shelf's sides, a
    board's neighbours) are the task's own geometry, not something on the way. Articulated
    objects (cabinets, faucets) and the target's own object are not counted.
    """
    start = state.objects[load].pos[:2]
    end = target_top(state, to)[:2]
    reach = float(np.max(state.extents[load][:2])) + CROSS_MARGIN
    n = max(2, math.ceil(norm(end - start) / _PATH_STEP) + 1)
    path = start + np.linspace(0.0, 1.0, n)[:, None] * (end - start)
    skip = {load, to.split("/", 1)[0], *state.articulated()}
    passed = []
    for obj in state.objects:
        if obj in skip or top_z(state, obj) <= bottom:
            continue
        lo, hi = footprint(state, obj)
        near = _box_distance(path, lo, hi) < reach
        if near.any() and not (near[0] or near[-1]):
            passed.append(obj)
    return passed


@SKILLS.register("carry")
class Carry(Skill):
    """Carry the held object until its centre is over the target at the carrying height.

    Observation (12): carry point − object centre (3), object centre − grip site (3), object
    half extents (3), finger opening (1), left/right finger contact (2). Action (3): grip-site
    displacement scaled by 5 cm; the gripper stays closed.
    """

    name = "carry"
    roles = ("object", "to")
    site_roles = ("to",)
    accepts = {"object": PICKABLE, "to": SUPPORTS}
    initiation = "the object is pinched and upright"
    termination = (
        "succeeds with the object held within `xy_tolerance` over the target at the clearance "
        "drawn in clearance_low..clearance_high; fails if it drops out of the hand or tips"
    )
    params_model = CarryParams
    obs_dim = 12
    action_dim = 3

    def __init__(
        self,
        bindings: Mapping[str, str],
        params: CarryParams,
        max_steps: int,
        clearance: float,
        aim: tuple[float, float] = (0.0, 0.0),
    ) -> None:
        super().__init__(bindings, params, max_steps)
        self.p: CarryParams = params
        self.obj, self.to = bindings["object"], bindings["to"]
        self.clearance = clearance
        self.aim = aim  # horizontal offset of the carry point from the target (m)

    @classmethod
    def for_episode(
        cls,
        bindings: Mapping[str, str],
        params: SkillParams,
        max_steps: int,
        state: WorldState,
        rng: np.random.Generator,
    ) -> Carry:
        assert isinstance(params, CarryParams)
        clearance = float(rng.uniform(params.clearance_low, params.clearance_high))
        aim = (0.0, 0.0)
        # Drawn only when asked for, so that specs without aim_offset keep their random streams.
        if params.aim_offset is not None and rng.random() < params.aim_fraction:
            r, phi = rng.uniform(*params.aim_offset), math.radians(rng.uniform(*params.aim_angle_deg))
            aim = (float(r * math.cos(phi)), float(r * math.sin(phi)))
        obj, to = bindings["object"], bindings["to"]
        if params.rise_over_parts and clearance < params.clearance_high:
            bottom = float(target_top(state, to)[2]) + clearance
            if crossed_parts(state, obj, to, bottom):
                clearance = params.clearance_high
        return cls(bindings, params, max_steps, clearance, aim)

    def carry_point(self, state: WorldState) -> np.ndarray:
        """Where the object's centre should be: over the target (moved by ``aim``), its bottom
        ``clearance`` above."""
        lift = self.clearance + float(state.extents[self.obj][2])
        return target_top(state, self.to) + np.array([self.aim[0], self.aim[1], lift])

    def _error(self, state: WorldState) -> np.ndarray:
        return self.carry_point(state) - state.objects[self.obj].pos

    def can_start(self, state: WorldState) -> bool:
        return state.pinched(self.obj) and state.upright(self.obj, self.p.max_tilt_deg)

    def succeeded(self, state: WorldState) -> bool:
        e = self._error(state)
        near = norm(e[:2]) < self.p.xy_tolerance and abs(e[2]) < self.p.z_tolerance
        return bool(near and state.pinched(self.obj))

    def failed(self, state: WorldState) -> bool:
        return not (state.pinched(self.obj) and state.upright(self.obj, self.p.max_tilt_deg))

    def reward(self, state: WorldState) -> tuple[float, dict[str, float]]:
        e = self._error(state)
        terms = {
            "distance": -math.tanh(10.0 * norm(e)),
            "travel": travel_cost(state, e, self.p.oracle_descends_far),
        }
        return self.with_outcome(state, terms)

    def observe(self, state: WorldState) -> np.ndarray:
        return np.concatenate([self._error(state), hand_features(state, self.obj)]).astype(np.float32)

    def oracle(self, state: WorldState) -> np.ndarray:
        e = self._error(state)
        e = hold_height(e, self.p.oracle_descends_far)
        return displacement_action(e, self.p.oracle_speed)

    def to_controller(self, action: np.ndarray) -> np.ndarray:
        return np.concatenate([np.clip(action, -1.0, 1.0), [CLOSE]])
