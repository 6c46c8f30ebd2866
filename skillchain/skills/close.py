"""``close(articulated)``: push a cabinet's drawer shut, then lift the hand clear of the handle.

The mirror of ``open``: the closed fingers go behind the handle bar (between the bar and the
drawer's front) and push towards the cabinet until the drawer is shut. The option ends with the
hand above the bar, so that whatever runs next can move off in any direction without catching
it: a skill's termination leaves what any next skill's initiation needs.
"""

from __future__ import annotations

import math
from collections.abc import Mapping

import numpy as np
from pydantic import Field

from skillchain.geometry import norm
from skillchain.sim.objects import HANDLE_REACH
from skillchain.sim.world_state import WorldState
from skillchain.skills.base import SKILLS, SkillParams
from skillchain.skills.open import DrawerSkill, drawer_frame


class CloseParams(SkillParams):
    """Parameters of ``close``.

    Attributes:
        threshold: The drawer counts as shut once it is out by at most this much (m).
        clear: At the end the grip site must be this far above the cabinet's top (m), or away
            from the handle sideways (as ``open`` ends): from behind the bar a next skill would
            catch it.
        oracle_speed: Largest action of the scripted controller while pushing (1 = 5 cm/step).
    """

    threshold: float = Field(0.01, gt=0.0)
    clear: float = Field(0.02, ge=0.0)
    oracle_speed: float = Field(1.0, gt=0.0, le=1.0)


@SKILLS.register("close")
class Close(DrawerSkill):
    """Close a drawer by pushing from behind its handle bar, then rise clear of it.

    Observation (9): hook point − grip site (3), the direction the drawer opens in (2, xy),
    drawer opening (1), opening still to close (1), grip-site height above the handle (1),
    grip site's lateral offset from the handle's middle (1). Action (3): grip-site displacement
    scaled by 5 cm; the gripper stays closed.
    """

    name = "close"
    initiation = "the drawer is out by more than `threshold`"
    termination = (
        "succeeds once the drawer is out by at most `threshold` and the hand `clear` above the "
        "cabinet's top (or away from the handle); never fails (the episode's steps run out)"
    )
    params_model = CloseParams

    def __init__(self, bindings: Mapping[str, str], params: CloseParams, max_steps: int) -> None:
        super().__init__(bindings, params, max_steps)
        self.p: CloseParams = params

    def _clear(self, state: WorldState) -> bool:
        return self.clear_of(state, self.p.clear)

    def _shut(self, state: WorldState) -> bool:
        return self.opening(state) <= self.p.threshold

    # -- the option ------------------------------------------------------------------------

    def can_start(self, state: WorldState) -> bool:
        return self.joint in state.joints and not self._shut(state)

    def succeeded(self, state: WorldState) -> bool:
        return self._shut(state) and self._clear(state)

    def reward(self, state: WorldState) -> tuple[float, dict[str, float]]:
        q = max(0.0, self.opening(state) - self.p.threshold)
        shut = self._shut(state)
        to_bar = norm(self.hook_point(state) - state.eef.pos)
        terms = {
            # Towards the bar while the drawer is out; once it is shut, up and clear of it.
            "hook": 0.0 if shut else -0.5 * math.tanh(10.0 * to_bar),
            "opening": -math.tanh(10.0 * q),
            "clear": 0.0 if self._clear(state) or not shut else -0.25,
        }
        return self.with_outcome(state, terms)

    def observe(self, state: WorldState) -> np.ndarray:
        inward, _ = drawer_frame(state, self.cab)
        q = self.opening(state)
        _, lateral, dz = self.local_offset(state)
        return np.concatenate(
            [self.hook_point(state) - state.eef.pos, -inward[:2], [q, q - self.p.threshold, dz, lateral]]
        ).astype(np.float32)

    def failed(self, state: WorldState) -> bool:
        return False  # nothing the hand does here cannot be undone within the episode

    def oracle(self, state: WorldState) -> np.ndarray:
        if not self._shut(state):
            depth, lateral, dz = self.local_offset(state)
            if abs(lateral) < 0.03 and abs(dz) < 0.02 and -0.02 < depth < HANDLE_REACH:
                # Behind the bar at its height: push towards the cabinet until the fingers meet
                # the drawer's front (however far behind the bar it is) and it shuts. Farther
                # in, the hand is over the drawer itself (a place into it left it there, low
                # over a short box): pushing there pressed it against the cabinet's top.
                return self.along(state, 1.0, self.p.oracle_speed)
            return self.approach(state)
        return self.rise(state, self.p.clear)
