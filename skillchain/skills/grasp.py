"""``grasp(object)``: close the fingers on the object so that it stays in the hand as it rises."""

from __future__ import annotations

import math
from collections.abc import Mapping

import numpy as np
from pydantic import Field, model_validator

from skillchain.geometry import norm
from skillchain.sim.action import ACTION_SCALE
from skillchain.sim.world_state import WorldState
from skillchain.skills.base import CLOSE, OPEN, PICKABLE, SKILLS, Skill, SkillParams
from skillchain.specio import Range

Vec3 = tuple[float, float, float]


RIM_DEPTH = 0.012
"""Default pinch depth below the top of a wide object (m): a cup's rim."""
RIM_MIN_WIDTH = 0.05
"""Objects at least this wide (m) are pinched by their rim by default: the catalogue's cups."""
DEEP_DEPTH = 0.03
"""Default pinch depth below the top of a narrower object (m): legs and boxes."""


class GraspParams(SkillParams):
    """Parameters of ``grasp``.

    Attributes:
        grasp_offset: Added to the grasp point (m).
        depth: The grip site closes this far below the object's top, but never below its
            centre (m): the centre of a small cube, near the top of a tall leg. ``None`` (the
            default): :data:`RIM_DEPTH` for objects at least :data:`RIM_MIN_WIDTH` wide (a
            cup's rim, so that ``pour`` tips it with the palm clear of its opening), else
            :data:`DEEP_DEPTH` (a leg pinched nearer its top swings in the fingers and tips).
        depth_range: If set, each episode draws its ``depth`` uniformly from this range, so
            that one policy serves a task's shallow rim pinch and a deep leg grasp (the grasp
            point it observes moves with it).
        depth_range_min_width: If set, ``depth_range`` applies only to objects at least this
            wide (m, twice their largest horizontal half extent): the cups whose rims the tasks
            pinch. Narrower ones (legs, small boxes) close at ``depth``; a tall leg pinched
            1.2 cm from its top swings in the fingers and tips over.
        depth_tolerance: If set, the pinch must hold within this vertical distance of the grasp
            point (m): rising with the object pinched elsewhere is a failure, since the next
            skill was planned for that pinch (``pour`` tips a cup held by its rim).
        lift: The object must rise this far (m) while both fingers touch it.
        max_push: Horizontal displacement of the object (m) that counts as a failure.
        max_tilt_deg: Tilt of the object's up axis that counts as a failure (knocked over).
        min_opening: A finger opening below this without both fingers touching is a miss.
        hover: Height above the grasp point at which the oracle travels horizontally (m).
        xy_tolerance: Horizontal error under which the oracle descends (m).
        xy_gain: Gain of the oracle's horizontal corrections (1: the error in one step).
        start_radius: Initiation: the hand within this horizontal distance of the object's
            centre (m). Grasp follows reach; from a hand elsewhere, reach must run again.
        start_height: Initiation: the hand at most this far above the object's top (m).
    """

    grasp_offset: Vec3 = (0.0, 0.0, 0.0)
    depth: float | None = Field(None, ge=0.0)
    depth_range: Range | None = None
    depth_range_min_width: float | None = Field(None, gt=0.0)
    depth_tolerance: float | None = Field(None, gt=0.0)
    lift: float = Field(0.02, gt=0.0)
    max_push: float = Field(0.05, gt=0.0)
    max_tilt_deg: float = Field(30.0, gt=0.0, le=90.0)
    min_opening: float = Field(0.004, ge=0.0)
    hover: float = Field(0.04, ge=0.0)
    xy_tolerance: float = Field(0.005, gt=0.0)
    xy_gain: float = Field(2.0, gt=0.0)
    start_radius: float = Field(0.06, gt=0.0)
    start_height: float = Field(0.12, gt=0.0)

    @model_validator(mode="after")
    def _ordered(self) -> GraspParams:
        if self.depth_range is not None and not 0.0 <= self.depth_range[0] <= self.depth_range[1]:
            raise ValueError(f"depth_range {list(self.depth_range)}: want [low, high], 0 <= low <= high")
        return self


@SKILLS.register("grasp")
class Grasp(Skill):
    """Grasp the bound object from above and raise it by ``lift``.

    Observation (object-relative, 12): grasp point − grip site (3), object half extents (3),
    finger opening (1), left/right finger contact (2), object rise since the start (1), cosine
    of the object's tilt (1), grip-site height above the table (1). Action (4): grip-site
    displacement scaled by 5 cm, and the gripper command (−1 open … +1 close).
    """

    name = "grasp"
    roles = ("object",)
    accepts = {"object": PICKABLE}
    initiation = (
        "the hand is open, not holding the object, and above it (within `start_radius` sideways, "
        "at most `start_height` over its top): where reach leaves it"
    )
    termination = (
        "succeeds with the object pinched at `depth` below its top and raised by `lift`; fails if "
        "it is pushed or tipped, the fingers close on nothing, or it is pinched elsewhere"
    )
    params_model = GraspParams
    obs_dim = 12
    action_dim = 4

    def __init__(
        self, bindings: Mapping[str, str], params: GraspParams, max_steps: int, object_start: np.ndarray
    ) -> None:
        super().__init__(bindings, params, max_steps)
        self.p: GraspParams = params
        self.obj = bindings["object"]
        self.object_start = object_start

    @classmethod
    def for_episode(
        cls,
        bindings: Mapping[str, str],
        params: SkillParams,
        max_steps: int,
        state: WorldState,
        rng: np.random.Generator,
    ) -> Grasp:
        assert isinstance(params, GraspParams)
        if params.depth is None:
            wide = state.width(bindings["object"]) >= RIM_MIN_WIDTH
            params = params.model_copy(update={"depth": RIM_DEPTH if wide else DEEP_DEPTH})
        if params.depth_range is not None:
            depth = float(rng.uniform(*params.depth_range))  # drawn for every object: one stream
            wide = params.depth_range_min_width is None or (
                state.width(bindings["object"]) >= params.depth_range_min_width
            )
            if wide:
                params = params.model_copy(update={"depth": depth})
        return cls(bindings, params, max_steps, object_start=state.objects[bindings["object"]].pos.copy())

    # -- geometry --------------------------------------------------------------------------

    def grasp_point(self, state: WorldState) -> np.ndarray:
        """Where the grip site should close (world frame; follows the object)."""
        assert self.p.depth is not None  # resolved by for_episode
        up = max(0.0, float(state.extents[self.obj][2]) - self.p.depth)
        return state.objects[self.obj].pos + np.array([0.0, 0.0, up]) + np.asarray(self.p.grasp_offset)

    def _rise(self, state: WorldState) -> float:
        return float(state.objects[self.obj].pos[2] - self.object_start[2])

    def _tilt_cos(self, state: WorldState) -> float:
        return float(state.up_axis(self.obj)[2])

    # -- the option ------------------------------------------------------------------------

    def depth_error(self, state: WorldState) -> float:
        """Vertical distance between the grip site and the grasp point (m)."""
        return abs(float(self.grasp_point(state)[2] - state.eef.pos[2]))

    def _on_depth(self, state: WorldState) -> bool:
        return self.p.depth_tolerance is None or self.depth_error(state) <= self.p.depth_tolerance

    def _raised(self, state: WorldState) -> bool:
        """Pinched and up by ``lift``: success if on depth, else a failure (see depth_tolerance)."""
        return state.pinched(self.obj) and self._rise(state) >= self.p.lift

    def can_start(self, state: WorldState) -> bool:
        # An open hand, not already holding the object, near it: above it, where reach leaves it.
        if self.obj not in state.objects or state.gripper_opening <= 0.02 or state.pinched(self.obj):
            return False
        offset = state.eef.pos - state.objects[self.obj].pos
        above_top = float(offset[2] - state.extents[self.obj][2])
        return bool(norm(offset[:2]) <= self.p.start_radius and above_top <= self.p.start_height)

    def succeeded(self, state: WorldState) -> bool:
        return self._raised(state) and self._on_depth(state)

    def failed(self, state: WorldState) -> bool:
        push = norm((state.objects[self.obj].pos - self.object_start)[:2])
        tipped = not state.upright(self.obj, self.p.max_tilt_deg)
        missed = state.gripper_opening < self.p.min_opening and not state.pinched(self.obj)
        pinched_elsewhere = self._raised(state) and not self._on_depth(state)
        return bool(push > self.p.max_push or tipped or missed or pinched_elsewhere)

    def reward(self, state: WorldState) -> tuple[float, dict[str, float]]:
        # Every shaping term is <= 0, so finishing always beats lingering.
        d = state.distance(self.grasp_point(state), state.eef.pos)
        pinched = state.pinched(self.obj)
        terms = {
            "approach": -math.tanh(10.0 * d),
            "pinch": 0.0 if pinched else -0.5,
            "rise": -0.5 * (1.0 - float(np.clip(self._rise(state) / self.p.lift, 0.0, 1.0))),
        }
        return self.with_outcome(state, terms)

    def observe(self, state: WorldState) -> np.ndarray:
        left, right = state.finger_contacts.get(self.obj, (False, False))
        return np.concatenate(
            [
                self.grasp_point(state) - state.eef.pos,
                state.extents[self.obj],
                [state.gripper_opening, float(left), float(right), self._rise(state)],
                [self._tilt_cos(state), state.eef.pos[2] - state.table_top[2]],
            ]
        ).astype(np.float32)

    def oracle(self, state: WorldState) -> np.ndarray:
        d = self.grasp_point(state) - state.eef.pos
        if state.pinched(self.obj):
            return np.array([0.0, 0.0, 1.0, CLOSE])  # holding: raise
        gain = np.array([self.p.xy_gain, self.p.xy_gain, 1.0]) / ACTION_SCALE
        if any(state.finger_contacts.get(self.obj, (False, False))):
            if d[2] >= -0.01:
                return np.array([0.0, 0.0, 0.0, CLOSE])  # one finger touches: keep still, finish closing
            # A fingertip landed on the rim of a wide object on the way down: back off and re-centre.
            move = np.array([d[0] * gain[0], d[1] * gain[1], 0.3])
            return np.concatenate([np.clip(move, -1, 1), [OPEN]])
        if norm(d[:2]) > self.p.xy_tolerance:
            # Align above the grasp point first, at hover height, so the fingers clear the object.
            dz = d[2] + self.p.hover if norm(d[:2]) > 2 * self.p.xy_tolerance else 0.0
            move = np.array([d[0], d[1], dz])
            return np.concatenate([np.clip(move * gain, -1, 1), [OPEN]])
        if d[2] < -0.01:
            return np.concatenate([np.clip(d * gain, -1, 1), [OPEN]])  # descend
        return np.concatenate([np.clip(d * gain, -1, 1), [CLOSE]])  # close

    def to_controller(self, action: np.ndarray) -> np.ndarray:
        return np.clip(action, -1.0, 1.0)
