"""A read-only view of the simulation, taken once per control step.

Predicates, rewards and observations read a :class:`WorldState`, never the simulator, so they
can be tested with a hand-made state and cannot change the world by accident.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Set
from dataclasses import dataclass, field

import numpy as np

from skillchain import geometry
from skillchain.sim.catalogue import in_drawer

FILL_PACKING = 0.55
"""The share of a container's volume balls take when they fill it to the brim (random loose
packing of equal balls is ~0.55-0.60; fewer in a narrow cup, whose wall leaves gaps)."""


@dataclass(frozen=True)
class Pose:
    """A position (m, world frame) and a unit quaternion ``(w, x, y, z)``."""

    pos: np.ndarray
    quat: np.ndarray

    @property
    def x_axis(self) -> np.ndarray:
        """The frame's own x axis in the world frame."""
        w, x, y, z = self.quat
        return np.array([1 - 2 * (y * y + z * z), 2 * (x * y + w * z), 2 * (x * z - w * y)])

    @property
    def z_axis(self) -> np.ndarray:
        """The frame's own z axis in the world frame."""
        w, x, y, z = self.quat
        return np.array([2 * (x * z + w * y), 2 * (y * z - w * x), 1 - 2 * (x * x + y * y)])


@dataclass(frozen=True)
class WorldState:
    """What skills, predicates and rewards may know about the world at one instant.

    Attributes:
        step: Control steps since the episode started.
        eef: Pose of the gripper's grip site.
        eef_vel: Linear velocity of the grip site (m/s).
        gripper_qpos: Finger joint positions (m).
        objects: Pose of every object by name.
        object_vel: Linear velocity of every object by name (m/s).
        joints: Named joint values (robot arm joints as ``robot0_joint1``…, articulations).
        contacts: Unordered pairs of body names in contact.
        finger_contacts: Per object, whether the left and the right finger touch it.
        table_top: World position of the table top's centre.
        extents: Half sizes of every object along its own axes (upright), by name.
        particles: Positions ``(n, 3)`` of every particle group, by group name.
        sites: World positions of named points of objects (``"cabinet/handle"``, ``"top/socket0"``).
        connections: Pairs of parts welded together (furniture connections made so far).
        sim_unstable: The control step that led here diverged (MuJoCo reset the simulation):
            the state is not the physics' and the episode should end.
        volumes: What every container (cup, bowl) holds up to its brim (m³), by name.
        particle_volumes: The volume of one particle of every group (m³), by group name.
        particles_grounded: Per particle group, which particles are out of their reservoir and
            rest on something that holds no particles (the table, the floor, a counter; not a
            container or the robot), directly or through other particles
            (:class:`~skillchain.sim.contacts.GroundedParticles`); a group not listed has none.
    """

    step: int
    eef: Pose
    eef_vel: np.ndarray
    gripper_qpos: np.ndarray
    objects: dict[str, Pose]
    object_vel: dict[str, np.ndarray]
    joints: Mapping[str, float]
    contacts: Set[frozenset[str]] = field(default_factory=frozenset)
    finger_contacts: Mapping[str, tuple[bool, bool]] = field(default_factory=dict)
    table_top: np.ndarray = field(default_factory=lambda: np.zeros(3))
    extents: dict[str, np.ndarray] = field(default_factory=dict)
    particles: dict[str, np.ndarray] = field(default_factory=dict)
    sites: dict[str, np.ndarray] = field(default_factory=dict)
    connections: frozenset[frozenset[str]] = field(default_factory=frozenset)
    sim_unstable: bool = False
    volumes: Mapping[str, float] = field(default_factory=dict)
    particle_volumes: Mapping[str, float] = field(default_factory=dict)
    particles_grounded: Mapping[str, np.ndarray] = field(default_factory=dict)

    def upright(self, obj: str, max_tilt_deg: float) -> bool:
        """Whether object ``obj``'s own z axis is within ``max_tilt_deg`` of vertical."""
        return bool(self.up_axis(obj)[2] >= np.cos(np.radians(max_tilt_deg)))

    def width(self, obj: str) -> float:
        """Twice object ``obj``'s largest horizontal half extent (m): what a pinch must span."""
        return 2.0 * float(np.max(self.extents[obj][:2]))

    def up_axis(self, obj: str) -> np.ndarray:
        """The object's own z axis in the world frame."""
        return self.objects[obj].z_axis

    def yaw_between(self, a: str, b: str) -> float:
        """How far (degrees, 0..90) object ``a`` is turned about the vertical against ``b``,
        modulo a half turn (a panel fits its slot either way round)."""
        xa, xb = self.objects[a].x_axis, self.objects[b].x_axis
        turn = math.atan2(xa[1], xa[0]) - math.atan2(xb[1], xb[0])
        return abs(math.degrees(math.remainder(turn, math.pi)))

    @property
    def gripper_opening(self) -> float:
        """Distance between the fingers' joint positions (m); ~0.08 open, ~0 closed."""
        return float(np.sum(np.abs(self.gripper_qpos)))

    def pinched(self, obj: str) -> bool:
        """Whether both fingers touch object ``obj``."""
        left, right = self.finger_contacts.get(obj, (False, False))
        return left and right

    def held(self) -> list[str]:
        """The objects the hand holds and would drop if it opened: pinched and free, i.e. not an
        articulation (a cabinet whose handle the fingers close on has joints of its own,
        ``"cabinet/drawer"``) and not welded to anything (a leg just set into its socket)."""
        fixed = self.articulated()
        fixed.update(part for pair in self.connections for part in pair)
        return [o for o in self.objects if o not in fixed and self.pinched(o)]

    def articulated(self) -> set[str]:
        """The objects with joints of their own (a drawer cabinet: ``"cabinet/drawer"``)."""
        return {name.split("/", 1)[0] for name in self.joints if "/" in name}

    def points_inside(self, points: np.ndarray, obj: str, heaped: bool = False) -> np.ndarray:
        """Which ``points`` ``(n, 3)`` lie within object ``obj``'s cylinder, in its own (possibly
        tilted) frame: radius ``extents[0]``, between its bottom and its top (with ``heaped``,
        at any height above its bottom: heaped over its rim too); for a drawer cabinet, within
        its drawer (:func:`~skillchain.sim.catalogue.in_drawer`)."""
        w, x, y, z = self.objects[obj].quat
        rot = np.array(
            [
                [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
            ]
        )
        drawer = self.sites.get(f"{obj}/inside")
        if drawer is not None:  # a drawer cabinet: what is in its drawer, pulled out or shut
            return in_drawer((np.atleast_2d(points) - drawer) @ rot, tuple(self.extents[obj]))
        local = (np.atleast_2d(points) - self.objects[obj].pos) @ rot  # rows: rot.T @ (p - c)
        r, h = self.extents[obj][0], self.extents[obj][2]
        below_top = np.full(len(local), True) if heaped else local[:, 2] < h
        return np.asarray((np.hypot(local[:, 0], local[:, 1]) < r) & (local[:, 2] > -h) & below_top)

    def lost(self, group: str, container: str | None = None) -> int:
        """How many particles of ``group`` are lost for good: grounded (on the table, the floor,
        a counter, rolling or still) outside every container (a cup or bowl, heaped over its
        rim included, and ``container``, e.g. a drawer), as water on the counter or beads
        spilled on the table. No skill gathers them up again, and a ball cannot roll up a
        container's wall. One still falling, or lying on the hand, is not lost yet."""
        grounded = self.particles_grounded.get(group)
        if grounded is None or not grounded.any():
            return 0
        pts = np.atleast_2d(self.particles[group])[grounded]
        kept = np.zeros(len(pts), dtype=bool)
        for c in {*self.volumes, *([container] if container is not None else [])}:
            kept |= self.points_inside(pts, c, heaped=True)
        return int((~kept).sum())

    def fill(self, container: str, group: str | None = None) -> float:
        """How full container ``container`` is: the volume of the particles (of ``group``, or
        of every group) inside it over the volume they take filling it to the brim
        (:data:`FILL_PACKING` of its own volume). Can pass 1 when they heap over the rim."""
        groups = [group] if group is not None else list(self.particles)
        taken = sum(
            int(self.points_inside(self.particles[g], container).sum()) * self.particle_volumes[g]
            for g in groups
            if len(self.particles[g])
        )
        return float(taken / (FILL_PACKING * self.volumes[container]))

    def fill_within_reach(self, container: str, group: str | None = None) -> float:
        """The most :meth:`fill` could still become: as if every particle (of ``group``, or of
        every group) not :meth:`lost` were in the container."""
        groups = [group] if group is not None else list(self.particles)
        left = sum(
            (len(self.particles[g]) - self.lost(g, container)) * self.particle_volumes[g] for g in groups
        )
        return float(left / (FILL_PACKING * self.volumes[container]))

    def in_contact(self, body_a: str, body_b: str) -> bool:
        """Whether bodies ``body_a`` and ``body_b`` touch."""
        return frozenset((body_a, body_b)) in self.contacts

    def distance(self, a: np.ndarray, b: np.ndarray) -> float:
        """Euclidean distance between two points."""
        return geometry.distance(a, b)
