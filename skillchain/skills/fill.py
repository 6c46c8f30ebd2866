"""``fill(container)``: hold still while water runs into a container, until it is full enough.

Nothing moves the water but the faucet (:mod:`skillchain.sim.flow`): once a cup stands under an
open spout, filling it is waiting. The option is honest about that: it starts only while the
container is not yet full, succeeds once :meth:`~skillchain.sim.world_state.WorldState.fill`
reaches ``fraction``, and holds the hand where it is (the fingers as they were) meanwhile.
There is nothing to learn, so it is *scripted*: its policy is its oracle, and the library
ships no network for it (:attr:`~skillchain.skills.base.Skill.scripted`).
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np
from pydantic import Field

from skillchain.geometry import norm
from skillchain.sim.revolute import SPOUT_SITE
from skillchain.sim.world_state import WorldState
from skillchain.skills.base import CLOSE, SKILLS, Skill, SkillParams


def under_a_spout(state: WorldState, container: str) -> bool:
    """Whether some faucet's spout (a ``<faucet>/spout`` site) is over ``container``'s opening:
    within its radius horizontally, above its rim."""
    pos, (radius, _, half_h) = state.objects[container].pos, state.extents[container]
    return any(
        norm(p[:2] - pos[:2]) < radius and p[2] > pos[2] + half_h
        for name, p in state.sites.items()
        if name.endswith(f"/{SPOUT_SITE}")
    )


class FillParams(SkillParams):
    """Parameters of ``fill``.

    Attributes:
        fraction: How full the container must be (its particles' volume over what fills it
            to the brim).
    """

    fraction: float = Field(0.8, gt=0.0, le=1.0)


@SKILLS.register("fill")
class Fill(Skill):
    """Wait, the hand held still, until a container is filled to ``fraction``.

    Observation (2): how full the container is, and how much is still to come. Action (3): a
    grip-site displacement, which the oracle keeps at zero; the fingers stay closed.
    """

    name = "fill"
    roles = ("container",)
    accepts = {"container": ("cup", "bowl")}
    obs_dim = 2
    action_dim = 3
    params_model = FillParams
    scripted = True
    initiation = "the container is less than `fraction` full and stands under a faucet's spout"
    termination = (
        "succeeds once the container is `fraction` full; never fails (with the valve shut, the "
        "episode's steps run out)"
    )

    def __init__(self, bindings: Mapping[str, str], params: FillParams, max_steps: int) -> None:
        super().__init__(bindings, params, max_steps)
        self.p: FillParams = params
        self.container = bindings["container"]

    def can_start(self, state: WorldState) -> bool:
        # Waiting anywhere else fills nothing: a high level would spend decisions on it.
        return not self.succeeded(state) and under_a_spout(state, self.container)

    def succeeded(self, state: WorldState) -> bool:
        return state.fill(self.container) >= self.p.fraction

    def failed(self, state: WorldState) -> bool:
        return False

    def reward(self, state: WorldState) -> tuple[float, dict[str, float]]:
        return self.with_outcome(state, {"to_fill": -max(0.0, self.p.fraction - state.fill(self.container))})

    def observe(self, state: WorldState) -> np.ndarray:
        full = state.fill(self.container)
        return np.array([full, self.p.fraction - full], dtype=np.float32)

    def oracle(self, state: WorldState) -> np.ndarray:
        return np.zeros(3)

    def to_controller(self, action: np.ndarray) -> np.ndarray:
        return np.concatenate([np.clip(action, -1.0, 1.0), [CLOSE]])
