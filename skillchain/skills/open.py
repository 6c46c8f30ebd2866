"""``open(articulated)``: pull a cabinet's drawer out past a threshold.

The hand hooks its closed fingers into the gap behind the drawer's handle bar and pulls the
drawer towards the robot; no grasp is needed, so position control with a fixed gripper
orientation suffices.
"""

from __future__ import annotations

import math
from collections.abc import Mapping

import numpy as np
from pydantic import Field

from skillchain.geometry import norm
from skillchain.sim.action import ACTION_SCALE
from skillchain.sim.objects import DRAWER_JOINT, HANDLE_RADIUS
from skillchain.sim.world_state import WorldState
from skillchain.skills.base import CLOSE, SKILLS, Skill, SkillParams

_HOOK = HANDLE_RADIUS + 0.012  # where the closed fingers sit: just behind the handle bar
CLEAR_SIDEWAYS = 0.12
"""A grip site this far from the handle horizontally (m) is clear of the drawer, at any height."""


class OpenParams(SkillParams):
    """Parameters of ``open``.

    Attributes:
        threshold: How far (m) the drawer must be out for success.
        clear: If set, at the end the grip site must be this far above the cabinet's top
            (m), or :data:`CLEAR_SIDEWAYS` from the handle: from behind the bar any next skill
            would catch the bar or the drawer's front wall on its way (a reach to a low box
            pushed the drawer 4 cm back in). ``None``: done once the drawer is out.
        oracle_speed: Largest action of the scripted controller while pulling (1 = 5 cm/step).
    """

    threshold: float = Field(0.15, gt=0.0)
    clear: float | None = Field(0.02, ge=0.0)
    oracle_speed: float = Field(1.0, gt=0.0, le=1.0)


def drawer_frame(state: WorldState, cabinet: str) -> tuple[np.ndarray, np.ndarray]:
    """The cabinet's depth axis (into the drawer) and lateral axis, in the world's xy plane."""
    w, _, _, z = state.objects[cabinet].quat  # cabinets only turn about the vertical
    inward = np.array([1 - 2 * z * z, 2 * w * z, 0.0])
    inward /= norm(inward)
    return inward, np.array([-inward[1], inward[0], 0.0])


class DrawerSkill(Skill):
    """What ``open`` and ``close`` share: a drawer's geometry, seen from its handle, and the
    approach that brings the closed fingers down behind the handle bar.

    Subclasses set the option (initiation, success, reward, observation) and the oracle; the
    gripper stays closed (closed fingers fit the gap behind the bar).
    """

    roles = ("articulated",)
    accepts = {"articulated": ("drawer_cabinet",)}
    obs_dim = 9
    action_dim = 3

    def __init__(self, bindings: Mapping[str, str], params: SkillParams, max_steps: int) -> None:
        super().__init__(bindings, params, max_steps)
        self.cab = bindings["articulated"]
        self.joint = f"{self.cab}/{DRAWER_JOINT}"

    # -- geometry --------------------------------------------------------------------------

    def opening(self, state: WorldState) -> float:
        """How far the drawer is out (m)."""
        return state.joints[self.joint]

    def hook_point(self, state: WorldState) -> np.ndarray:
        """Where the closed fingers pull from: just behind the handle bar, at its height."""
        inward, _ = drawer_frame(state, self.cab)
        return state.sites[f"{self.cab}/handle"] + _HOOK * inward

    def local_offset(self, state: WorldState) -> tuple[float, float, float]:
        """Grip site relative to the hook point: along the depth axis, lateral, and height."""
        inward, lateral = drawer_frame(state, self.cab)
        d = state.eef.pos - self.hook_point(state)
        return float(d @ inward), float(d @ lateral), float(d[2])

    def hooked(self, state: WorldState) -> bool:
        """Whether the closed fingers are behind the bar, at its height and near its middle."""
        depth, lateral, dz = self.local_offset(state)
        return abs(lateral) < 0.03 and abs(dz) < 0.02 and -0.02 < depth < 0.03

    def approach(self, state: WorldState) -> np.ndarray:
        """The scripted approach: to the point above the gap first, so the fingers never land
        on the bar, then straight down behind it."""
        depth, lateral, _ = self.local_offset(state)
        hook = self.hook_point(state)
        if abs(lateral) < 0.01 and abs(depth) < 0.006:
            return np.clip((hook - state.eef.pos) / ACTION_SCALE, -1.0, 1.0)  # straight down
        target = hook + np.array([0.0, 0.0, 0.06])
        delta = target - state.eef.pos
        if state.eef.pos[2] < hook[2] + 0.03:
            delta = np.array([0.0, 0.0, delta[2]])  # too low: rise before moving sideways
        return np.clip(delta / ACTION_SCALE, -1.0, 1.0)

    def along(self, state: WorldState, direction: float, speed: float) -> np.ndarray:
        """Hooked: move along the drawer's axis (+1 into the cabinet, −1 out of it), keeping
        the fingers at the bar's height and at its middle."""
        inward, lateral_axis = drawer_frame(state, self.cab)
        _, lateral, dz = self.local_offset(state)
        move = direction * speed * ACTION_SCALE * inward - lateral * lateral_axis
        move[2] = -dz
        return np.clip(move / ACTION_SCALE, -1.0, 1.0)

    def clear_of(self, state: WorldState, clear: float | None) -> bool:
        """Whether the hand is ``clear`` above the cabinet's top, or away from the handle
        sideways (always, for ``None``)."""
        if clear is None:
            return True
        eef, handle = state.eef.pos, state.sites[f"{self.cab}/handle"]
        return bool(eef[2] >= self.cabinet_top(state) + clear or norm((eef - handle)[:2]) >= CLEAR_SIDEWAYS)

    def cabinet_top(self, state: WorldState) -> float:
        """Height of the cabinet's top (m, world frame)."""
        return float(state.objects[self.cab].pos[2] + state.extents[self.cab][2])

    def rise(self, state: WorldState, clear: float) -> np.ndarray:
        """Straight up to ``clear`` (and 1 cm) above the cabinet's top: moving off sideways
        from behind the bar would catch it."""
        up = self.cabinet_top(state) + clear + 0.01 - state.eef.pos[2]
        return np.clip(np.array([0.0, 0.0, up]) / ACTION_SCALE, -1.0, 1.0)

    def to_controller(self, action: np.ndarray) -> np.ndarray:
        return np.concatenate([np.clip(action, -1.0, 1.0), [CLOSE]])


@SKILLS.register("open")
class Open(DrawerSkill):
    """Open a drawer by hooking behind its handle and pulling.

    Observation (9): hook point − grip site (3), the direction the drawer opens in (2, xy),
    drawer opening (1), opening still to go (1), grip-site height above the table (1), grip
    site's lateral offset from the handle's middle (1). Action (3): grip-site displacement
    scaled by 5 cm; the gripper stays closed (closed fingers fit the gap behind the bar).
    """

    name = "open"
    initiation = "the drawer's joint is in the scene"
    termination = (
        "succeeds once the drawer is out by `threshold` (with `clear` set, and the hand that far above "
        "the cabinet's top or away from the handle); never fails (the episode's steps run out)"
    )
    params_model = OpenParams

    def __init__(self, bindings: Mapping[str, str], params: OpenParams, max_steps: int) -> None:
        super().__init__(bindings, params, max_steps)
        self.p: OpenParams = params

    # -- the option ------------------------------------------------------------------------

    def can_start(self, state: WorldState) -> bool:
        return self.joint in state.joints

    def _opened(self, state: WorldState) -> bool:
        return self.opening(state) >= self.p.threshold

    def succeeded(self, state: WorldState) -> bool:
        return self._opened(state) and self.clear_of(state, self.p.clear)

    def failed(self, state: WorldState) -> bool:
        return False  # nothing the hand does here cannot be undone within the episode

    def reward(self, state: WorldState) -> tuple[float, dict[str, float]]:
        progress = min(1.0, max(0.0, self.opening(state)) / self.p.threshold)
        opened = self._opened(state)
        to_bar = norm(self.hook_point(state) - state.eef.pos)
        terms = {
            # Towards the bar (with `clear`, until the drawer is out: then up and clear of it).
            "hook": 0.0 if opened and self.p.clear is not None else -0.5 * math.tanh(10.0 * to_bar),
            "opening": -(1.0 - progress),
        }
        if self.p.clear is not None:
            terms["clear"] = 0.0 if not opened or self.clear_of(state, self.p.clear) else -0.25
        return self.with_outcome(state, terms)

    def observe(self, state: WorldState) -> np.ndarray:
        inward, _ = drawer_frame(state, self.cab)
        q = self.opening(state)
        _, lateral, _ = self.local_offset(state)
        height = state.eef.pos[2] - state.table_top[2]
        return np.concatenate(
            [self.hook_point(state) - state.eef.pos, -inward[:2], [q, self.p.threshold - q, height, lateral]]
        ).astype(np.float32)

    def oracle(self, state: WorldState) -> np.ndarray:
        if self._opened(state) and self.p.clear is not None:
            return self.rise(state, self.p.clear)
        if self.hooked(state):
            return self.along(state, -1.0, self.p.oracle_speed)  # pull it out
        return self.approach(state)
