"""``open_hinge`` and ``close_hinge``: turn a door or a faucet's lever about its hinge.

Both articulations (:mod:`skillchain.sim.revolute`) turn about a vertical axis and carry a pin,
an upright post the hand pushes round the hinge with its closed fingers: ``open_hinge`` from the
pin's trailing side as it opens (anticlockwise seen from above), ``close_hinge`` from the other
side. Everything is read from the state: the pin (the ``handle`` site) and the axis (the
``hinge`` site) move with the joint, so one policy serves a door 22 cm from its hinge and a
lever 7 cm from its own. The option ends with the hand lifted clear of the pin.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import ClassVar

import numpy as np
from pydantic import Field

from skillchain.geometry import norm
from skillchain.sim.action import ACTION_SCALE
from skillchain.sim.catalogue import REVOLUTE_TYPES
from skillchain.sim.revolute import HINGE_TURN, PIN_HEIGHT, PIN_RADIUS
from skillchain.sim.world_state import WorldState
from skillchain.skills.base import CLOSE, SKILLS, Skill, SkillParams

FINGERS = (0.027, 0.010)
"""Half extents (m) of the closed fingers round the grip site, along the hand's x axis (the
axis they open along) and its y axis: from the Panda's finger meshes."""
PUSH_MARGIN = 0.004
"""Gap (m) between the fingers and the pin at the push point."""
CLEAR_SIDEWAYS = 0.12
"""A grip site this far from the pin horizontally (m) is clear of it, at any height."""
_ZONE = 0.015
"""The grip site is pushing once it is this close (m) to the push point, across and in height."""


class HingeParams(SkillParams):
    """Parameters of ``open_hinge`` and ``close_hinge``.

    Attributes:
        threshold: The joint angle (rad) to reach: at least it (open), at most it (close).
        clear: If set, at the end the grip site must be this far above the pin's top (m), or
            :data:`CLEAR_SIDEWAYS` from it: a next skill moving off low would catch the pin.
            ``None``: done once the angle is reached.
        oracle_lead: How far ahead on the arc (rad) the scripted controller aims while pushing.
    """

    threshold: float = Field(1.3, ge=0.0)
    clear: float | None = Field(0.02, ge=0.0)
    oracle_lead: float = Field(0.25, gt=0.0, le=1.0)


class CloseHingeParams(HingeParams):
    """Parameters of ``close_hinge`` (as :class:`HingeParams`, shut within 0.05 rad by default)."""

    threshold: float = Field(0.05, ge=0.0)


class HingeSkill(Skill):
    """What ``open_hinge`` and ``close_hinge`` share: the hinge's geometry seen from the pin,
    the option and its oracle; ``direction`` (+1 opens, −1 shuts) tells them apart.

    Observation (10): push point − grip site (3), the pin's direction of travel (2, xy), joint
    angle (1), angle still to go (1), grip-site height over the pin's middle (1), the grip
    site's distance from the hinge axis minus the pin's (1), the pin's distance from the axis
    (1). Action (3): grip-site displacement scaled by 5 cm; the gripper stays closed.
    """

    roles = ("articulated",)
    accepts: ClassVar[Mapping[str, tuple[str, ...]]] = {"articulated": REVOLUTE_TYPES}
    obs_dim = 10
    action_dim = 3
    params_model = HingeParams
    direction: ClassVar[float]

    def __init__(self, bindings: Mapping[str, str], params: HingeParams, max_steps: int) -> None:
        super().__init__(bindings, params, max_steps)
        self.p: HingeParams = params
        self.obj = bindings["articulated"]

    # -- geometry --------------------------------------------------------------------------

    def joint(self, state: WorldState) -> str | None:
        """The articulation's joint in ``state`` (``cabinet/door``), or None (a variant with
        none)."""
        prefix = f"{self.obj}/"
        return next((j for j in state.joints if j.startswith(prefix)), None)

    def angle(self, state: WorldState) -> float:
        """The joint's angle (rad)."""
        joint = self.joint(state)
        return float(state.joints[joint]) if joint is not None else 0.0

    def arm(self, state: WorldState) -> np.ndarray:
        """From the hinge axis to the pin, horizontal (m)."""
        d = state.sites[f"{self.obj}/handle"] - state.sites[f"{self.obj}/hinge"]
        return np.array([d[0], d[1], 0.0])

    def travel(self, state: WorldState, lead: float = 0.0) -> np.ndarray:
        """The unit direction the pin moves in as the skill turns it, ``lead`` rad on."""
        arm = _turn(self.arm(state), self.direction * lead)
        return self.direction * np.array([-arm[1], arm[0], 0.0]) / max(norm(arm), 1e-9)

    def push_offset(self, state: WorldState, lead: float = 0.0) -> float:
        """Distance (m) from the pin's axis to the grip site at the push point: the pin's
        radius, the closed fingers' extent along the pin's travel, and a margin."""
        travel, hand_x = self.travel(state, lead), state.eef.x_axis
        hand_y = np.cross([0.0, 0.0, 1.0], hand_x)
        reach = FINGERS[0] * abs(float(travel @ hand_x)) + FINGERS[1] * abs(float(travel @ hand_y))
        return PIN_RADIUS + reach + PUSH_MARGIN

    def push_point(self, state: WorldState, lead: float = 0.0) -> np.ndarray:
        """Where the grip site pushes from (``lead`` rad on): behind the pin as it travels."""
        axis = state.sites[f"{self.obj}/hinge"]
        pin = axis + _turn(self.arm(state), self.direction * lead)
        return pin - self.push_offset(state, lead) * self.travel(state, lead)

    def pushing(self, state: WorldState) -> bool:
        """Whether the closed fingers are against the pin's trailing side, at its height: near
        it, and behind it as it travels (the pin runs ahead of the push point as it turns)."""
        d = state.eef.pos - state.sites[f"{self.obj}/handle"]
        near = norm(d[:2]) < self.push_offset(state) + _ZONE and abs(d[2]) < _ZONE
        return bool(near and float(d @ self.travel(state)) < -PIN_RADIUS)

    def pin_top(self, state: WorldState) -> float:
        """Height of the pin's top (m, world)."""
        return float(state.sites[f"{self.obj}/handle"][2] + PIN_HEIGHT / 2)

    def clear_of(self, state: WorldState) -> bool:
        """Whether the hand is ``clear`` above the pin's top or away from it sideways."""
        if self.p.clear is None:
            return True
        eef, pin = state.eef.pos, state.sites[f"{self.obj}/handle"]
        return bool(eef[2] >= self.pin_top(state) + self.p.clear or norm((eef - pin)[:2]) >= CLEAR_SIDEWAYS)

    def to_go(self, state: WorldState) -> float:
        """The angle (rad) still to turn (negative once past ``threshold``)."""
        return self.direction * (self.p.threshold - self.angle(state))

    def turned(self, state: WorldState) -> bool:
        """Whether the joint has reached ``threshold``."""
        return self.to_go(state) <= 0.0

    # -- the option ------------------------------------------------------------------------

    def succeeded(self, state: WorldState) -> bool:
        return self.turned(state) and self.clear_of(state)

    def failed(self, state: WorldState) -> bool:
        return False  # nothing the hand does here cannot be undone within the episode

    def reward(self, state: WorldState) -> tuple[float, dict[str, float]]:
        turned = self.turned(state)
        to_push = norm(self.push_point(state) - state.eef.pos)
        span = max(self.p.threshold, HINGE_TURN - self.p.threshold, 0.1)  # the whole turn
        terms = {
            # Towards the push point until the joint is turned; then up and clear of the pin.
            "push": 0.0 if turned else -0.5 * math.tanh(10.0 * to_push),
            "angle": -min(1.0, max(0.0, self.to_go(state)) / span),
            "clear": 0.0 if not turned or self.clear_of(state) else -0.25,
        }
        return self.with_outcome(state, terms)

    def observe(self, state: WorldState) -> np.ndarray:
        axis = state.sites[f"{self.obj}/hinge"]
        radius = norm(self.arm(state))
        out = (
            self.push_point(state) - state.eef.pos,
            self.travel(state)[:2],
            [
                self.angle(state),
                self.to_go(state),
                state.eef.pos[2] - state.sites[f"{self.obj}/handle"][2],
                norm((state.eef.pos - axis)[:2]) - radius,
                radius,
            ],
        )
        return np.concatenate(out).astype(np.float32)

    def oracle(self, state: WorldState) -> np.ndarray:
        if self.turned(state):
            up = self.pin_top(state) + (self.p.clear or 0.0) + 0.01 - state.eef.pos[2]
            return np.clip(np.array([0.0, 0.0, up]) / ACTION_SCALE, -1.0, 1.0)
        if self.pushing(state):
            lead = min(self.p.oracle_lead, max(0.15, self.to_go(state) + 0.1))
            # Twice the error: half a step's worth hardly overcomes the joint's friction.
            return np.clip(2.0 * (self.push_point(state, lead) - state.eef.pos) / ACTION_SCALE, -1.0, 1.0)
        return self._approach(state)

    def _approach(self, state: WorldState) -> np.ndarray:
        """Over the push point first, so the fingers never land on the pin, then straight down."""
        target = self.push_point(state)
        across = norm((target - state.eef.pos)[:2])
        if across < 0.008:
            return np.clip((target - state.eef.pos) / ACTION_SCALE, -1.0, 1.0)
        above = target + np.array([0.0, 0.0, PIN_HEIGHT / 2 + 0.04])
        delta = above - state.eef.pos
        if state.eef.pos[2] < self.pin_top(state) + 0.01 and across > _ZONE:
            delta = np.array([0.0, 0.0, delta[2]])  # low beside the pin: rise before moving across
        return np.clip(delta / ACTION_SCALE, -1.0, 1.0)

    def to_controller(self, action: np.ndarray) -> np.ndarray:
        return np.concatenate([np.clip(action, -1.0, 1.0), [CLOSE]])


def _turn(v: np.ndarray, angle: float) -> np.ndarray:
    """``v`` turned by ``angle`` (rad) about the vertical."""
    c, s = math.cos(angle), math.sin(angle)
    return np.array([c * v[0] - s * v[1], s * v[0] + c * v[1], v[2]])


@SKILLS.register("open_hinge")
class OpenHinge(HingeSkill):
    """Open a door or a faucet's lever by pushing its pin round the hinge (see the module)."""

    name = "open_hinge"
    direction = 1.0
    initiation = "the object has a revolute joint in the scene"
    termination = (
        "succeeds once the joint is at `threshold` or more (with `clear` set, and the hand that far "
        "above the pin or away from it); never fails (the episode's steps run out)"
    )

    def can_start(self, state: WorldState) -> bool:
        return self.joint(state) is not None


@SKILLS.register("close_hinge")
class CloseHinge(HingeSkill):
    """Shut a door or a faucet's lever by pushing its pin back round the hinge."""

    name = "close_hinge"
    direction = -1.0
    params_model = CloseHingeParams
    initiation = "the joint is open past `threshold`"
    termination = (
        "succeeds once the joint is at `threshold` or less (with `clear` set, and the hand that far "
        "above the pin or away from it); never fails (the episode's steps run out)"
    )

    def can_start(self, state: WorldState) -> bool:
        return self.joint(state) is not None and not self.turned(state)
