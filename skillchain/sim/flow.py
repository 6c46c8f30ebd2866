"""Water from a faucet: particles released from a reservoir the scene holds.

MuJoCo's model is fixed once compiled, so water cannot be created as it flows. Instead every
particle of a group with a ``source:`` faucet is compiled into the model and *parked* at each
reset: moved inside the faucet's column, with its geoms' collisions switched off and its weight
compensated (``body_gravcomp`` 1), so it neither moves nor touches anything and costs the solver
nothing. While the faucet's valve is open past ``open_above``, :meth:`Flow.advance` releases
the next parked particle just below the spout every ``1 / rate`` seconds (collisions and weight
back on, a downward speed ``speed``) until the reservoir is empty. What the released particles
land in is the physics' business.

The released count and the clock are the flow's own state; :meth:`Flow.state` and
:meth:`Flow.restore` carry them through snapshots (the model fields follow from the count).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from skillchain.sim.spec import ParticlesSpec

_BELOW_SPOUT = 0.002
"""Gap (m) between the spout's outlet and a released particle's top."""


class Flow:
    """The reservoir of one particle group whose ``source`` is a faucet.

    Args:
        model: The compiled ``MjModel`` (its particle fields are switched as they are released).
        data: Its ``MjData``.
        group: The particle group (``source``, ``rate``, ``open_above``, ``speed``).
        bodies: The group's particle body ids, in release order.
        valve_qpos: The faucet valve joint's qpos address.
        spout_site: The id of the faucet's ``spout`` site.
        park: Where parked particles wait (inside the faucet's column, world frame).
        control_dt: Seconds per control step (:meth:`advance` is called once per step).
    """

    def __init__(
        self,
        model: Any,
        data: Any,
        group: ParticlesSpec,
        bodies: np.ndarray,
        valve_qpos: int,
        spout_site: int,
        park: np.ndarray,
        control_dt: float,
    ) -> None:
        self.model, self.data, self.group = model, data, group
        self.bodies = np.asarray(bodies, dtype=np.int64)
        self.valve_qpos, self.spout_site = valve_qpos, spout_site
        self.park_at = np.asarray(park, dtype=float)
        self.dt = control_dt
        self.period = 1.0 / group.rate
        jnt = model.body_jntadr[self.bodies]
        self._qpos = model.jnt_qposadr[jnt]
        self._qvel = model.jnt_dofadr[jnt]
        # Every geom of every particle body, and the collision masks it was compiled with.
        self._geoms = [
            np.arange(model.body_geomadr[b], model.body_geomadr[b] + model.body_geomnum[b])
            for b in self.bodies
        ]
        self._contype = [model.geom_contype[g].copy() for g in self._geoms]
        self._conaffinity = [model.geom_conaffinity[g].copy() for g in self._geoms]
        self.released = 0
        self.clock = self.period

    @property
    def valve(self) -> float:
        """The valve's angle (rad)."""
        return float(self.data.qpos[self.valve_qpos])

    @property
    def flowing(self) -> bool:
        """Whether the valve is open past the group's ``open_above``."""
        return self.valve >= self.group.open_above

    def park(self) -> None:
        """Puts every particle back into the reservoir (a reset)."""
        for i in range(len(self.bodies)):
            self._switch(i, parked=True)
            q = self._qpos[i]
            self.data.qpos[q : q + 7] = np.concatenate([self.park_at, [1.0, 0.0, 0.0, 0.0]])
            v = self._qvel[i]
            self.data.qvel[v : v + 6] = 0.0
        self.released = 0
        self.clock = self.period

    def advance(self) -> bool:
        """One control step of flow: releases the next particle when it is due. Returns
        whether one was released (the caller recomputes the derived quantities then)."""
        if not self.flowing:
            self.clock = self.period  # the first particle leaves as soon as the valve opens
            return False
        released = False
        if self.clock >= self.period and self.released < len(self.bodies):
            self._release(self.released)
            self.released += 1
            self.clock -= self.period
            released = True
        self.clock += self.dt
        return released

    def state(self) -> tuple[int, float]:
        """``(released, clock)``: what a snapshot keeps of the flow."""
        return self.released, self.clock

    def restore(self, state: tuple[int, float]) -> None:
        """Sets the flow to ``state`` (the particles' poses come with the physics)."""
        released, clock = state
        for i in range(len(self.bodies)):
            self._switch(i, parked=i >= released)
        self.released, self.clock = int(released), float(clock)

    def _release(self, i: int) -> None:
        self._switch(i, parked=False)
        outlet = self.data.site_xpos[self.spout_site]
        pos = outlet - np.array([0.0, 0.0, self.group.radius + _BELOW_SPOUT])
        q, v = self._qpos[i], self._qvel[i]
        self.data.qpos[q : q + 7] = np.concatenate([pos, [1.0, 0.0, 0.0, 0.0]])
        self.data.qvel[v : v + 6] = np.array([0.0, 0.0, -self.group.speed, 0.0, 0.0, 0.0])

    def _switch(self, i: int, *, parked: bool) -> None:
        geoms = self._geoms[i]
        self.model.body_gravcomp[self.bodies[i]] = 1.0 if parked else 0.0
        self.model.geom_contype[geoms] = 0 if parked else self._contype[i]
        self.model.geom_conaffinity[geoms] = 0 if parked else self._conaffinity[i]
