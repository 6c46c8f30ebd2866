"""``place(object, on)``: lower a held object onto a target, release it, and leave it resting."""

from __future__ import annotations

import math
from collections.abc import Mapping

import numpy as np
from pydantic import Field

from skillchain.geometry import norm
from skillchain.sim.action import ACTION_SCALE
from skillchain.sim.catalogue import is_socket
from skillchain.sim.world_state import WorldState
from skillchain.skills.base import CLOSE, OPEN, PICKABLE, SKILLS, SUPPORTS, Skill, SkillParams, hand_features
from skillchain.skills.carry import support_point, target_top

_HOVER = 0.05  # the oracle brings the load's bottom this far above the target (m) as it moves over
_RIM_CLEAR = 0.03  # ... and at least this far above a container's rim
_NEAR = 0.05  # horizontal distance (m) within which the oracle's approach is the final one
_TIP_MARGIN = 0.5  # the oracle straightens a load tilted past this share of its tipping tan
_SWING = 0.05  # speed (m/s) of the load against the hand above which it counts as swinging


class PlaceParams(SkillParams):
    """Parameters of ``place``.

    Attributes:
        xy_tolerance: Horizontal distance (m) of the object's centre from the target's centre
            that still counts as on it.
        rest_gap: The object's bottom may be at most this far (m) above the target's top.
        release_height: The oracle opens the hand when the bottom is this close (m).
        max_speed: Object speed (m/s) below which it counts as resting.
        max_tilt_deg: Tilt beyond which the placed object counts as fallen over.
        foot: Measure the object's bottom along its own axis (its foot) instead of straight
            below its centre. A leg leaning 15° in the pinch has its foot ~2 cm to the side of
            its centre, and it is the foot that must go into a socket. ``None`` (the default):
            for a socket target only. The shipped policy was trained on a pad (False).
        clear: If set, the option ends only once the hand has also risen this far (m) above
            the released object's top, so that the next skill (a close, a reach) starts with
            open fingers clear of it instead of around it (a close would grip it again). ``None``:
            it ends on the release.
    """

    xy_tolerance: float = Field(0.03, gt=0.0)
    rest_gap: float = Field(0.01, gt=0.0)
    release_height: float = Field(0.008, ge=0.0)
    max_speed: float = Field(0.05, gt=0.0)
    max_tilt_deg: float = Field(20.0, gt=0.0, le=90.0)
    foot: bool | None = None
    clear: float | None = Field(0.02, ge=0.0)


@SKILLS.register("place")
class Place(Skill):
    """Set the held object down on the target and let go.

    Observation (14): target top − object bottom (3), object centre − grip site (3), object half
    extents (3), finger opening (1), left/right finger contact (2), object speed (1), the
    height of the target's rim over that support point (1; 0 but for a container). Action (4):
    grip-site displacement scaled by 5 cm, and the gripper command.
    """

    name = "place"
    roles = ("object", "on")
    site_roles = ("on",)
    accepts = {"object": PICKABLE, "on": SUPPORTS}
    initiation = "the object is pinched and not tilted"
    termination = (
        "succeeds with the object released, resting upright on the support (a container's floor) "
        "within `xy_tolerance` (with `clear` set, and the hand that far above its top); fails if "
        "it is released off the support or tilted"
    )
    params_model = PlaceParams
    obs_dim = 14
    action_dim = 4

    def __init__(self, bindings: Mapping[str, str], params: PlaceParams, max_steps: int) -> None:
        super().__init__(bindings, params, max_steps)
        self.p: PlaceParams = params
        self.obj, self.on = bindings["object"], bindings["on"]
        self.foot = params.foot if params.foot is not None else is_socket(self.on)

    def _gap(self, state: WorldState) -> np.ndarray:
        """Support point (the target's top, a container's floor) − object bottom centre (or its
        foot, see ``foot``)."""
        h = float(state.extents[self.obj][2])
        down = state.up_axis(self.obj) if self.foot else np.array([0.0, 0.0, 1.0])
        return support_point(state, self.on) - (state.objects[self.obj].pos - h * down)

    def _tilted(self, state: WorldState) -> bool:
        return not state.upright(self.obj, self.p.max_tilt_deg)

    def can_start(self, state: WorldState) -> bool:
        return state.pinched(self.obj) and not self._tilted(state)

    def _set_down(self, state: WorldState) -> bool:
        """Whether the load stands upright on the target (its bottom within ``rest_gap`` of the
        support, its centre within ``xy_tolerance``): all that is left is to let go."""
        g = self._gap(state)
        on = norm(g[:2]) < self.p.xy_tolerance and -self.p.rest_gap <= g[2] <= 0.005
        return bool(on and not self._tilted(state))

    def succeeded(self, state: WorldState) -> bool:
        released = not any(state.finger_contacts.get(self.obj, (False, False)))
        resting = norm(state.object_vel[self.obj]) < self.p.max_speed
        return bool(released and resting and self._set_down(state) and self._clear(state))

    def _clear(self, state: WorldState) -> bool:
        """Whether the hand is ``clear`` above the object's top (always, without ``clear``)."""
        if self.p.clear is None:
            return True
        top = state.objects[self.obj].pos[2] + float(state.extents[self.obj][2])
        return bool(state.eef.pos[2] >= top + self.p.clear)

    def failed(self, state: WorldState) -> bool:
        g = self._gap(state)
        released = not any(state.finger_contacts.get(self.obj, (False, False)))
        missed = released and norm(g[:2]) > 2 * self.p.xy_tolerance
        return bool(missed or (released and self._tilted(state)))

    def reward(self, state: WorldState) -> tuple[float, dict[str, float]]:
        g = self._gap(state)
        released = not any(state.finger_contacts.get(self.obj, (False, False)))
        terms = {
            "distance": -math.tanh(10.0 * norm(g)),
            "release": 0.0 if released else -0.5,
        }
        if self.p.clear is not None:
            terms["clear"] = -0.25 if released and not self._clear(state) else 0.0
        return self.with_outcome(state, terms)

    def observe(self, state: WorldState) -> np.ndarray:
        speed = norm(state.object_vel[self.obj])
        # Without the rim a bowl's floor looked like a pad: the policy brought a leg's foot in
        # low, caught the rim and pushed the bowl across the table.
        extra = np.array([speed, self._rim(state)])
        return np.concatenate([self._gap(state), hand_features(state, self.obj), extra]).astype(np.float32)

    def oracle(self, state: WorldState) -> np.ndarray:
        g = self._gap(state)
        touching = any(state.finger_contacts.get(self.obj, (False, False)))
        width = state.width(self.obj)
        # A wide cup swinging in a loose pinch loses finger contact for a step now and then; the
        # hand still closed around it means it is still held (opening there would drop it).
        held = touching or state.gripper_opening < width + 0.002
        # A load swinging in the pinch (its centre moving against the hand) is steered by the
        # hand: chasing its centre pumps the swing (a wide cup reached 77° that way).
        swinging = norm(state.object_vel[self.obj] - state.eef_vel) > _SWING
        if swinging:
            g = g.copy()
            g[:2] += state.objects[self.obj].pos[:2] - state.eef.pos[:2]
        off = norm(g[:2])
        far = off > _NEAR
        # A hand stopped at full reach near enough over the target goes down regardless.
        stuck = off < 0.5 * self.p.xy_tolerance and norm(state.eef_vel) < 0.01
        over = off < 0.01 or stuck
        # At the edge of the arm's reach the hand stalls a few mm short of release_height; without
        # this it would stay there, alternating between lowering and opening, until timeout.
        stalled = not far and -g[2] < 2 * self.p.release_height and state.eef_vel[2] > -0.01
        # Tilted in the pinch past half the angle at which it would tip over (a thin leg let go
        # at 9° falls), the load goes down until its lowest edge touches, then is pivoted upright
        # about that edge before the hand opens. Not a foot going into a socket: the socket's
        # weld sets that leg upright.
        up = state.up_axis(self.obj)
        lean = up[:2]  # the top's horizontal lead over the bottom
        sin_tilt = norm(lean)
        h, r = float(state.extents[self.obj][2]), float(max(state.extents[self.obj][:2]))
        tip = (r / h) * max(float(up[2]), 1e-6)  # sin_tilt > tip: tan(tilt) > r / h, it tips over
        leaning = sin_tilt > _TIP_MARGIN * tip and not self.foot
        drop = -g[2]  # how far the load still has to go down: its bottom, or tilted, its lowest edge
        if leaning:
            drop += h * (1.0 - float(up[2])) - r * sin_tilt
        if held and leaning and not far and (drop < 0.002 or stalled):
            step = np.clip(-lean * 2.0 * h / ACTION_SCALE, -0.15, 0.15)
            return np.array([step[0], step[1], -0.05, CLOSE])
        # Set down (or dragged while pivoted) off the target: lift it clear and move it over.
        # Only when nearly upright: lifting a tilted load swings it back (pivot, lift, repeat).
        misplaced = held and off > 0.9 * self.p.xy_tolerance and sin_tilt < 0.5 * _TIP_MARGIN * tip
        low = drop <= (0.002 if leaning else self.p.release_height)
        if held and (far or misplaced or not (low or stalled)):
            # Lower onto the target (xy first when off), still holding. Far off: at half speed
            # (a fast sideways move swings the load in the pinch) and at _HOVER above the
            # target, since a stretching arm rises or sinks unless told otherwise (20 cm up,
            # short of a far pad; down to the table beside the kitchen's counter). Near: the
            # height is held (a rise there sets a loosely pinched wide cup swinging).
            z = -drop if over else (g[2] + self._hover(state) if far else max(0.0, 0.01 - drop))
            step = np.clip(2 * np.array([g[0], g[1], z]) / ACTION_SCALE, -1, 1) * [1, 1, 0.5]
            step[:2] *= 0.5 if far else 1.0
            return np.concatenate([step, [CLOSE]])
        resting = -g[2] <= self.p.rest_gap
        if touching and swinging:
            return np.array([0.0, 0.0, 0.0, CLOSE])  # let go only once it hangs still
        if touching and (state.gripper_opening < width + 0.004 or not resting):
            return np.array([0.0, 0.0, 0.0, OPEN])  # let go
        # Released: back off upwards. Also when open wider than the object resting on the target
        # and a fingertip still rests against it (a wide cup at the gripper's limit): the finger
        # slides off as the hand rises.
        return np.array([0.0, 0.0, 0.3, OPEN])

    def _hover(self, state: WorldState) -> float:
        """Height (m) of the load's bottom over the support point while the oracle moves over.

        Over a container the support point is its floor: 5 cm over a bowl's floor is its rim,
        and a leg's foot brought in at that height caught the rim and was knocked out of the pinch.
        """
        return max(_HOVER, self._rim(state) + _RIM_CLEAR)  # a flat support (rim 0): _HOVER

    def _rim(self, state: WorldState) -> float:
        """Height (m) of the target's top over its support point: a container's rim over its
        floor, 0 for a flat support."""
        return max(0.0, float(target_top(state, self.on)[2] - support_point(state, self.on)[2]))

    def to_controller(self, action: np.ndarray) -> np.ndarray:
        return np.clip(action, -1.0, 1.0)

    def command(self, action: np.ndarray, state: WorldState) -> np.ndarray:
        """As :meth:`to_controller`, but with the load set down the hand only opens: the
        learned policy opened there and then closed again on a leg one finger still touched,
        which shot it out of a bowl at 2 m/s (the oracle never closes there). Not only at rest:
        a leg rubbed by one opening finger shook at 1 m/s where it stood."""
        out = self.to_controller(action)
        if self._set_down(state):
            out[3] = OPEN
        return out
