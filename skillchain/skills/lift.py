"""``lift(object)``: raise a held object until it is well above its support, still held."""

from __future__ import annotations

import math
from collections.abc import Mapping

import numpy as np
from pydantic import Field

from skillchain.sim.action import ACTION_SCALE
from skillchain.sim.revolute import SPOUT_SITE
from skillchain.sim.world_state import WorldState
from skillchain.skills.base import CLOSE, PICKABLE, SKILLS, Skill, SkillParams, hand_features


class LiftParams(SkillParams):
    """Parameters of ``lift``.

    Attributes:
        height: How far above its support (its resting height at the start of grasping, m)
            the object must be. Unset (the default): automatic, at least 15 cm (over a drawer's
            walls and a 14 cm leg standing in its socket) and higher where something taller
            stands on the table: the object's bottom 5 cm over the highest top of every other
            free object, so that the carry after it passes over them (at most 30 cm); under a
            faucet's spout only as high as keeps the wrist below it (:func:`headroom_height`).
        lifted: How far the object is already up when lift starts (grasp raises it by this
            much); the support is taken to be that far below the object's starting height.
        max_tilt_deg: The object turning further than this in the hand is a failure.
    """

    height: float | None = Field(None, gt=0.0)
    lifted: float = Field(0.02, ge=0.0)
    max_tilt_deg: float = Field(45.0, gt=0.0, le=90.0)


MIN_HEIGHT = 0.15
"""The least height (m) of an automatic lift."""

MIN_RISE = 0.02
"""The least an automatic lift raises the load above where grasp left it (m), even under a spout."""

OVER = 0.05
"""How far (m) an automatic lift takes the load's bottom over the highest other top."""

MAX_HEIGHT = 0.30
"""The most an automatic lift raises the load (m): higher, the arm stretches out of reach."""


WRIST_RISE = 0.30
"""How far (m) the Panda's wrist reaches above its grip site, the hand pointing down: what has
to pass under an overhang such as a faucet's spout."""

UNDER_SPOUT = 0.08
"""A load this close (m, horizontally) to a spout's arm, from its column to its outlet, is under
it: the wrist's links are about this wide."""

HEADROOM_MARGIN = 0.03
"""Gap (m) kept between the wrist and the spout above it."""


def _to_segment(p: np.ndarray, a: np.ndarray, b: np.ndarray) -> float:
    """Horizontal distance (m) from ``p`` to the segment ``a``-``b``."""
    ab, ap = (b - a)[:2], (p - a)[:2]
    t = min(1.0, max(0.0, float(ap @ ab) / max(float(ab @ ab), 1e-12)))
    return float(np.linalg.norm(ap - t * ab))


def headroom_height(state: WorldState, load: str, lifted: float) -> float | None:
    """The highest lift (m above the support) that keeps the wrist :data:`HEADROOM_MARGIN`
    under every faucet's spout the load stands under (within :data:`UNDER_SPOUT` of its arm),
    or None when none overhangs it. A cup filled under a spout and lifted the automatic 15 cm
    drove the wrist into the spout's arm."""
    pos, eef_z = state.objects[load].pos, float(state.eef.pos[2])
    caps = [
        float(spout[2]) - HEADROOM_MARGIN - WRIST_RISE - eef_z + lifted
        for name, spout in state.sites.items()
        if name.endswith(f"/{SPOUT_SITE}")
        and _to_segment(pos, state.objects[name.split("/", 1)[0]].pos, spout) < UNDER_SPOUT
    ]
    return min(caps) if caps else None


def top_z(state: WorldState, obj: str) -> float:
    """The highest point (world z, m) of object ``obj``, upright or tilted (its bounding box)."""
    up = state.up_axis(obj)
    half = state.extents[obj]
    lean = math.sqrt(max(0.0, 1.0 - float(up[2]) ** 2))
    return float(state.objects[obj].pos[2] + abs(up[2]) * half[2] + lean * max(half[:2]))


def clearing_height(state: WorldState, load: str, lifted: float) -> float:
    """The automatic lift height of ``load`` (m, above its support): its bottom :data:`OVER`
    above the highest top of every other free object (not an articulation such as a drawer
    cabinet, whose walls :data:`MIN_HEIGHT` clears), at least :data:`MIN_HEIGHT`, at most
    :data:`MAX_HEIGHT`, and under a spout at most its :func:`headroom_height` (but 2 cm over
    ``lifted``, so that it still lifts). A skill cannot see the carry's path, so it clears the
    whole table."""
    fixed = state.articulated()
    tops = [top_z(state, o) for o in state.objects if o != load and o not in fixed]
    rest_bottom = float(state.objects[load].pos[2] - state.extents[load][2]) - lifted
    need = max(tops, default=-math.inf) + OVER - rest_bottom
    height = min(MAX_HEIGHT, max(MIN_HEIGHT, need))
    headroom = headroom_height(state, load, lifted)
    return height if headroom is None else min(height, max(headroom, lifted + MIN_RISE))


@SKILLS.register("lift")
class Lift(Skill):
    """Raise the held object; the gripper stays closed.

    Observation (object-relative, 11): object centre − grip site (3), object half extents (3),
    finger opening (1), left/right finger contact (2), height still to go (1), grip-site height
    above the table (1). Action (3): grip-site displacement scaled by 5 cm; gripper held closed.
    """

    name = "lift"
    roles = ("object",)
    accepts = {"object": PICKABLE}
    initiation = "the object is pinched and upright"
    termination = (
        "succeeds with the object still pinched and raised to `height` (by default high enough "
        "that its bottom clears everything standing on the table); fails if it drops out of "
        "the hand or tips"
    )
    params_model = LiftParams
    obs_dim = 11
    action_dim = 3

    def __init__(
        self,
        bindings: Mapping[str, str],
        params: LiftParams,
        max_steps: int,
        support_z: float,
        start_xy: np.ndarray,
        height: float,
    ) -> None:
        super().__init__(bindings, params, max_steps)
        self.p: LiftParams = params
        self.obj = bindings["object"]
        self.support_z = support_z
        self.height = height  # params.height, or the automatic one for this scene
        self.start_xy = start_xy  # the oracle rises straight up from here

    @classmethod
    def for_episode(
        cls,
        bindings: Mapping[str, str],
        params: SkillParams,
        max_steps: int,
        state: WorldState,
        rng: np.random.Generator,
    ) -> Lift:
        assert isinstance(params, LiftParams)
        obj = bindings["object"]
        support = float(state.objects[obj].pos[2]) - params.lifted
        height = params.height
        if height is None:
            height = clearing_height(state, obj, params.lifted)
        start_xy = state.eef.pos[:2].copy()
        return cls(bindings, params, max_steps, support_z=support, start_xy=start_xy, height=height)

    def _to_go(self, state: WorldState) -> float:
        return float(self.support_z + self.height - state.objects[self.obj].pos[2])

    def can_start(self, state: WorldState) -> bool:
        return state.pinched(self.obj) and state.upright(self.obj, self.p.max_tilt_deg)

    def succeeded(self, state: WorldState) -> bool:
        return state.pinched(self.obj) and self._to_go(state) <= 0.0

    def failed(self, state: WorldState) -> bool:
        return not (state.pinched(self.obj) and state.upright(self.obj, self.p.max_tilt_deg))

    def reward(self, state: WorldState) -> tuple[float, dict[str, float]]:
        terms = {"height": -math.tanh(10.0 * max(0.0, self._to_go(state)))}
        return self.with_outcome(state, terms)

    def observe(self, state: WorldState) -> np.ndarray:
        height = state.eef.pos[2] - state.table_top[2]
        return np.concatenate([hand_features(state, self.obj), [self._to_go(state), height]]).astype(
            np.float32
        )

    def oracle(self, state: WorldState) -> np.ndarray:
        up = np.clip((self._to_go(state) + 0.02) / ACTION_SCALE, 0.3, 1.0)
        # Hold the hand's xy: robosuite's OSC takes each delta from where the hand is, so a pure
        # "up" drifts sideways (9 cm over a 14 cm lift in the kitchen, into the drawer's wall).
        xy = (self.start_xy - state.eef.pos[:2]) / ACTION_SCALE
        return np.concatenate([np.clip(xy, -1.0, 1.0), [up]])

    def to_controller(self, action: np.ndarray) -> np.ndarray:
        return np.concatenate([np.clip(action, -1.0, 1.0), [CLOSE]])
