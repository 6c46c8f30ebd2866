"""``KinematicScene``: a stand-in for :class:`~skillchain.sim.scene.Scene` without physics.

It satisfies :class:`~skillchain.sim.scene.SceneLike`, so skill envs, the high-level env, the
executors and the curricula around them run on it in milliseconds, with no robosuite and no
MuJoCo model. Pure numpy kinematics; every draw comes from the ``rng`` a reset is given.

What is modelled:

- **The hand.** The grip site starts at a fixed home above the table (about where robosuite's
  Panda holds it at its home joint angles: 0.46 m in front of the robot's base, 1.01 m above
  the floor), moved by Gaussian noise of ``robot_init_noise × 0.2 m`` per axis (robosuite's
  joint noise, roughly, in Cartesian terms). Each step moves it by
  ``response × clip(action[:3], -1, 1) × ACTION_SCALE``, ``response`` 0.5 by default
  (:data:`HAND_RESPONSE`): robosuite's OSC sets its goal ``ACTION_SCALE × action`` from where
  the hand is and covers about half of it in one control step (a scripted reach
  ``clip(20·(target − eef))`` takes ~14 steps to a cube, twice what the full step would take),
  and the oracles are tuned to that: grasp's ``xy_gain: 2`` would swing about the grasp point
  for ever on a hand that covers the whole step. ``response=1`` gives exactly the commanded
  step. No momentum, no arm reach limit, no collision with objects. It never goes below
  ``HAND_MIN_HEIGHT`` above the table top, nor so low that a held object's bottom would go
  into the table. It points straight down and keeps its home yaw. With ``OSC_POSE`` a
  7-vector action is accepted and its rotation ignored.
- **The fingers.** ``controller_action[-1] > 0`` closes them by ``FINGER_SPEED`` per step and
  per finger (robosuite's gripper command moves a fifth of its range per step: 10 steps from
  open to shut), otherwise they open at that speed up to ``FINGER_OPEN`` (0.04) each;
  ``gripper_qpos`` is ``(q, -q)``, as the Panda's. Closing with the grip site inside an object's
  horizontal footprint and within its height, and the object's half width
  (``max(extents[:2])``, what :meth:`WorldState.width` says a pinch spans) at most the current
  finger opening, stops the fingers at that half width: the object is then pinched (both
  ``finger_contacts`` True) and rides with the hand at the offset it had. Closing on nothing
  goes on to 0. Opening past the half width releases it. Fixed objects and objects wider than
  the open hand are never pinched.
- **Objects.** Placed as :meth:`Scene._place_objects` places them, with the same draws from
  ``rng`` in the same order (so a seed puts every object at the same x, y and yaw as the real
  scene does): uniformly in their ``placement`` ranges relative to the table centre, without
  overlapping footprints; ``inside:`` a bowl or a (closed) drawer on the host's floor; ``on:``
  on a box's top; fixed objects at their ``pose``. They stand upright, resting (not 1 mm
  above, as the real scene drops them). Object variants are drawn and redrawn exactly when
  the real scene rebuilds its model (a reseeded reset, every ``resample_every`` resets) and
  travel in snapshots.
- **Falling.** An object that is neither held nor resting falls straight down under gravity,
  onto the highest support surface under its centre that is not above its bottom (with
  ``SUPPORT_SLACK``): the table, another object's top, a cup's or bowl's floor, a drawer
  cabinet's top or its (closed) drawer's floor.
- **Readings.** ``eef_vel`` and ``object_vel`` are the last step's displacement over the control
  period; ``extents`` and ``table_top`` as in the real scene; ``joints`` holds the articulations
  only (``<cabinet>/drawer``, ``<cabinet>/door``, ``<faucet>/valve``, always 0); ``sites`` the
  drawer's ``handle`` and ``inside`` (drawer closed), a hinged cabinet's or faucet's sites (joint
  at 0) and a table top's ``socket0…3``; ``particles`` ride rigidly in their container, at the
  positions the real scene starts them at, and a faucet's water waits in its column;
  ``contacts`` has each finger with the pinched object and each resting object with its
  support, in robosuite's body names (``<object>_main``, ``table``,
  ``gripper0_right_leftfinger``/``rightfinger``).

What is not: dynamics of any kind besides the fall (no forces, masses, friction, tipping,
sliding, or swinging in the pinch); collisions (the hand and a held object pass through other
objects, so nothing is ever pushed and the skills' "moved the object" failures never fire); a
pinch centring the object between the fingers; object rotation (objects keep their yaw and
stay upright, also in the hand); hand rotation (``pour`` cannot tip); drawers, doors and
levers (the joints stay at 0, so ``open`` and ``open_hinge`` cannot succeed); water (it never
flows); furniture connections (never made, so ``place`` into a socket never connects);
pouring (particles never leave their container); objects riding on or in a carried object
(they stay, then fall once it has left); arm joints (absent from ``joints``); one finger
touching alone; the arm's reach; and rendering
(:meth:`KinematicScene.render` returns a black frame of the asked size). On the shipped tasks,
the oracle chain gets through every reach, grasp, lift and carry of ``stool`` and
``table_assembly`` and stops at the first insertion (no weld) and at ``open_drawer``.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from skillchain.errors import SimulationError
from skillchain.sim.action import ACTION_SCALE
from skillchain.sim.catalogue import (
    CATALOGUE,
    FLOOR_SITE,
    drawer_centre_z,
    drawer_floor_z,
    drawer_half_extents,
)
from skillchain.sim.furniture import rack_floor_z
from skillchain.sim.objects import DRAWER_JOINT, HANDLE_REACH, particle_offsets
from skillchain.sim.placement import draw_on_box, draw_table_placements
from skillchain.sim.revolute import site_offsets as revolute_site_offsets
from skillchain.sim.snapshot import Snapshot
from skillchain.sim.spec import ObjectSpec, SceneSpec, container_volumes
from skillchain.sim.world_state import Pose, WorldState

if TYPE_CHECKING:
    from skillchain.sim.scene import SceneLike

HOME_FROM_BASE = (0.46, 0.0)
"""Home grip site relative to the robot's base (x, y; m); the base stands ``0.16 + table
length / 2`` behind the table centre, as robosuite's Panda does at a table."""
HOME_HEIGHT = 1.01
"""Home grip-site height above the floor (m)."""
HAND_RESPONSE = 0.5
"""Share of the commanded displacement the hand covers in one control step (see the module)."""
HAND_NOISE_PER_RAD = 0.2
"""Std of the home position's noise per axis (m) per radian of ``robot_init_noise``."""
HAND_MIN_HEIGHT = 0.005
"""Lowest grip-site height above the table top (m)."""
FINGER_OPEN = 0.04
"""Finger joint position of an open hand (m, each finger)."""
FINGER_SPEED = 0.004
"""How far each finger moves per control step (m)."""
GRAVITY = 9.81
SUPPORT_SLACK = 0.005
"""A released object whose bottom is up to this far (m) below a surface lands on it."""
PINCH_TOL = 1e-9

TABLE_BODY = "table"
FINGER_BODIES = ("gripper0_right_leftfinger", "gripper0_right_rightfinger")
DOWN = np.array([0.0, 1.0, 0.0, 0.0])
"""Hand orientation ``(w, x, y, z)``: half a turn about x, so the hand's z axis points down."""

_TAG = 7301.0  # first entry of every kinematic snapshot's physics array
_HEADER = 12  # tag, eef (3), eef_vel (3), finger, held, held offset (3)
_PER_OBJECT = 11  # pos (3), quat (4), vel (3), vertical fall speed
_BOXY = ("box", "drawer_cabinet", "table_top")


def _midpoint_pose(spec: ObjectSpec) -> ObjectSpec:
    """A fixed object at the middle of its placement ranges (the real scene's first build)."""
    if not spec.fixed or spec.pose is not None:
        return spec
    p = spec.placement
    return spec.model_copy(update={"pose": (sum(p.x) / 2, sum(p.y) / 2, sum(p.yaw) / 2)})


def _yaw_quat(yaw: float) -> np.ndarray:
    return np.array([math.cos(yaw / 2), 0.0, 0.0, math.sin(yaw / 2)])


def _yaw_of(quat: np.ndarray) -> float:
    return 2.0 * math.atan2(float(quat[3]), float(quat[0]))


def _rotate(yaw: float, v: tuple[float, float, float] | np.ndarray) -> np.ndarray:
    c, s = math.cos(yaw), math.sin(yaw)
    return np.array([c * v[0] - s * v[1], s * v[0] + c * v[1], v[2]])


def drawer_site_offsets(size: tuple[float, ...]) -> dict[str, np.ndarray]:
    """The drawer cabinet's ``handle`` and ``inside`` sites relative to its centre, drawer
    closed, in its own frame: the arithmetic of
    :func:`~skillchain.sim.objects.drawer_cabinet_mjcf` (a test compares the two)."""
    dhx, _, _ = drawer_half_extents(size)
    cx = -size[0] + dhx
    return {
        "handle": np.array([cx - dhx - HANDLE_REACH, 0.0, drawer_centre_z(size)]),
        "inside": np.array([cx, 0.0, drawer_floor_z(size)]),
    }


class KinematicScene:
    """A scene without physics, for fast tests of the logic around a scene (see the module).

    Args:
        spec: What to stand in for.
        seed: Accepted for symmetry with :class:`~skillchain.sim.scene.Scene`, whose seed only
            matters before its first reset; every reset here draws all it needs from the
            reset's ``rng``, so the seed changes nothing.
        response: Share of the commanded displacement the hand covers per step (1: all of it).
    """

    def __init__(self, spec: SceneSpec, *, seed: int | None = None, response: float = HAND_RESPONSE) -> None:
        if not 0.0 < response <= 1.0:
            raise ValueError(f"response must be in (0, 1], got {response}")
        self.spec = spec
        self.seed = seed
        self.response = response
        table = spec.table
        self.table_top = np.array([0.0, 0.0, table.height])
        base_x = -0.16 - table.size[0] / 2
        height = max(HOME_HEIGHT, table.height + HAND_MIN_HEIGHT + 0.1)
        self.home = np.array([base_x + HOME_FROM_BASE[0], HOME_FROM_BASE[1], height])
        self._dt = 1.0 / spec.control_freq
        self._resets = 0
        self._steps = 0
        self._state: WorldState | None = None
        self._eef = self.home.copy()
        self._eef_vel = np.zeros(3)
        self._finger = FINGER_OPEN
        self._held = -1
        self._held_offset = np.zeros(3)
        self._build([_midpoint_pose(o) for o in spec.objects])

    # -- the objects as built --------------------------------------------------------------

    def _build(self, objects: list[ObjectSpec]) -> None:
        """Takes ``objects`` as the current variants (the real scene's model rebuild)."""
        self._objects = objects
        self._names = [o.name for o in objects]
        self._index = {n: i for i, n in enumerate(self._names)}
        n = len(objects)
        self._pos = np.zeros((n, 3))
        self._quat = np.tile(_yaw_quat(0.0), (n, 1))
        self._vel = np.zeros((n, 3))
        self._fall = np.zeros(n)
        self._extents = {o.name: np.array(o.half_extents) for o in objects}
        self._half_width = np.array([max(o.half_extents[:2]) for o in objects])
        self._pinchable = np.array([not o.fixed and max(o.half_extents[:2]) <= FINGER_OPEN for o in objects])
        self._particle_offsets = {
            g.name: (
                self._index[g.inside],
                particle_offsets(objects[self._index[g.inside]], g.radius, g.count),
            )
            for g in self.spec.particles
            if g.inside is not None
        }
        # Water never flows here: it waits in its faucet's column (where the real scene parks it).
        self._water = {
            g.name: (self._index[str(g.source)], g.count) for g in self.spec.particles if g.source is not None
        }
        self._particle_volumes = {g.name: g.ball_volume for g in self.spec.particles}
        self._volumes = container_volumes(objects)
        self._held = -1

    @property
    def objects(self) -> list[ObjectSpec]:
        """The objects as currently built (concrete variants)."""
        return list(self._objects)

    @property
    def action_dim(self) -> int:
        """Size of the controller's action vector (as the real scene's controller takes it)."""
        return 7 if self.spec.controller == "OSC_POSE" else 4

    def body_name(self, obj: str) -> str:
        """The body name of object ``obj`` in ``contacts`` (robosuite's root body name)."""
        return f"{obj}_main"

    # -- episode control -------------------------------------------------------------------

    def reset(self, rng: np.random.Generator, *, reseeded: bool = False) -> WorldState:
        """Resets hand and objects from ``rng``, drawing from it as the real scene does.

        Args:
            rng: Source of all randomness of the reset.
            reseeded: ``rng`` was just seeded: object variants are redrawn now.
        """
        noise_rng = np.random.default_rng(rng.integers(2**63))  # the real scene's robosuite RNG
        every = self.spec.resample_every
        varies = any(o.varies for o in self.spec.objects)
        if varies and (reseeded or (every and self._resets % every == 0)):
            self._build([o.sample(rng) for o in self.spec.objects])
        self._resets += 1
        self._steps = 0
        sigma = self.spec.robot_init_noise * HAND_NOISE_PER_RAD
        self._eef = self.home + sigma * noise_rng.standard_normal(3)
        self._eef[2] = max(self._eef[2], self.table_top[2] + HAND_MIN_HEIGHT)
        self._eef_vel = np.zeros(3)
        self._finger = FINGER_OPEN
        self._held = -1
        self._held_offset = np.zeros(3)
        self._vel[:] = 0.0
        self._fall[:] = 0.0
        self._place_objects(rng)
        return self._refresh()

    def _place_objects(self, rng: np.random.Generator) -> None:
        """As :meth:`Scene._place_objects`, draw for draw; objects stand resting."""
        objs = self._objects
        placements = draw_table_placements(objs, rng)
        for i, obj in enumerate(objs):
            if obj.fixed:
                assert obj.pose is not None  # fixed objects get a pose when built
                x, y, yaw = obj.pose
                self._set_pose(i, self.table_top + np.array([x, y, obj.half_height]), yaw)
                continue
            if obj.name in placements:
                x, y, yaw = placements[obj.name]
                self._set_pose(i, self.table_top + np.array([x, y, obj.half_height]), yaw)
        for i, obj in enumerate(objs):
            if obj.placement.inside is not None:
                self._place_inside(i, obj, rng)
            elif obj.placement.on:
                self._place_on(i, obj, rng)

    def _place_on(self, i: int, obj: ObjectSpec, rng: np.random.Generator) -> None:
        name, dx, dy, dyaw = draw_on_box(obj, obj.placement.on, rng)
        h = self._index[name]
        host_yaw = _yaw_of(self._quat[h])
        top = self._pos[h] + np.array([0.0, 0.0, self._objects[h].half_height])
        self._set_pose(i, top + _rotate(host_yaw, (dx, dy, obj.half_height)), host_yaw + dyaw)

    def _place_inside(self, i: int, obj: ObjectSpec, rng: np.random.Generator) -> None:
        h = self._index[str(obj.placement.inside)]
        host = self._objects[h]
        host_yaw = _yaw_of(self._quat[h])
        if host.type == "drawer_cabinet":
            floor = self._pos[h] + _rotate(host_yaw, drawer_site_offsets(host.size)["inside"])
        elif host.type == "hinged_cabinet":
            floor = self._pos[h] + _rotate(host_yaw, revolute_site_offsets(host)[FLOOR_SITE])
        elif host.type == "rack":
            floor = self._pos[h] + np.array([0.0, 0.0, rack_floor_z(host.size)])
        else:  # a bowl
            floor = self._pos[h] - np.array([0.0, 0.0, host.half_height - host.floor_thickness])
        p = obj.placement
        dx, dy = rng.uniform(*p.x), rng.uniform(*p.y)
        pos = floor + _rotate(host_yaw, (dx, dy, obj.half_height))
        self._set_pose(i, pos, host_yaw + rng.uniform(*p.yaw))

    def _set_pose(self, i: int, pos: np.ndarray, yaw: float) -> None:
        self._pos[i] = pos
        self._quat[i] = _yaw_quat(float(yaw))

    def step(self, controller_action: np.ndarray) -> WorldState:
        """Applies one controller action for one control step.

        Args:
            controller_action: ``[dx, dy, dz, gripper]``, or with OSC_POSE also
                ``[dx, dy, dz, rx, ry, rz, gripper]`` (the rotation is ignored). All in [-1, 1].
        """
        action = np.asarray(controller_action, dtype=np.float64)
        if not (len(action) == self.action_dim or (self.action_dim == 7 and len(action) == 4)):
            raise SimulationError(
                f"controller action of length {len(action)}; {self.spec.controller} takes {self.action_dim}"
            )
        old_eef, old_pos = self._eef.copy(), self._pos.copy()
        eef = self._eef + self.response * ACTION_SCALE * np.clip(action[:3], -1.0, 1.0)
        lowest = self.table_top[2] + HAND_MIN_HEIGHT
        if self._held >= 0:
            held_bottom = self._held_offset[2] - self._objects[self._held].half_height
            lowest = max(lowest, self.table_top[2] - held_bottom)
        eef[2] = max(eef[2], lowest)
        self._eef = eef
        self._move_fingers(closing=float(action[-1]) > 0.0)
        if self._held >= 0:
            self._pos[self._held] = self._eef + self._held_offset
        self._fall_objects()
        self._eef_vel = (self._eef - old_eef) / self._dt
        self._vel = (self._pos - old_pos) / self._dt
        self._steps += 1
        return self._refresh()

    def _move_fingers(self, closing: bool) -> None:
        if not closing:
            self._finger = min(FINGER_OPEN, self._finger + FINGER_SPEED)
            if self._held >= 0 and self._finger > self._half_width[self._held] + PINCH_TOL:
                self._held = -1  # let go
            return
        if self._held >= 0:
            return  # holding: the fingers rest on the object
        target = self._between_fingers()
        stop = 0.0 if target < 0 else float(self._half_width[target])
        self._finger = max(stop, self._finger - FINGER_SPEED)
        if target >= 0 and self._finger <= stop + PINCH_TOL:
            self._held = target
            self._held_offset = self._pos[target] - self._eef
            self._fall[target] = 0.0

    def _between_fingers(self) -> int:
        """The first object (scene order) the closing fingers would pinch, or -1."""
        for i in range(len(self._objects)):
            fits = self._pinchable[i] and self._half_width[i] <= self._finger + PINCH_TOL
            if fits and self._contains(i, self._eef):
                return i
        return -1

    def _contains(self, i: int, point: np.ndarray) -> bool:
        """Whether ``point`` lies within object ``i``'s footprint and height."""
        rel = point - self._pos[i]
        return abs(rel[2]) <= self._objects[i].half_extents[2] and self._over(i, rel)

    def _over(self, i: int, rel: np.ndarray) -> bool:
        """Whether the horizontal offset ``rel`` from object ``i``'s centre is in its footprint."""
        obj = self._objects[i]
        ex, ey, _ = obj.half_extents
        local = _rotate(-_yaw_of(self._quat[i]), (float(rel[0]), float(rel[1]), 0.0))
        if obj.type in _BOXY:
            return abs(local[0]) <= ex and abs(local[1]) <= ey
        return math.hypot(local[0], local[1]) <= ex

    def _surfaces(self, j: int) -> list[float]:
        """Heights an object may rest on over object ``j``."""
        obj, z = self._objects[j], float(self._pos[j][2])
        top = z + obj.half_height
        if obj.type in ("cup", "bowl"):
            return [z - obj.half_height + obj.floor_thickness]
        if obj.type == "drawer_cabinet":
            inside = self._pos[j] + _rotate(_yaw_of(self._quat[j]), drawer_site_offsets(obj.size)["inside"])
            return [float(inside[2]), top]
        if obj.type == "hinged_cabinet":
            floor = self._pos[j] + _rotate(_yaw_of(self._quat[j]), revolute_site_offsets(obj)[FLOOR_SITE])
            return [float(floor[2]), top]
        if obj.type == "rack":
            return [z + rack_floor_z(obj.size), top]
        return [top]

    def _support(self, i: int) -> tuple[float, str]:
        """The surface object ``i`` rests on or falls onto: its height and body."""
        bottom = float(self._pos[i][2]) - self._objects[i].half_height
        best, body = float(self.table_top[2]), TABLE_BODY
        for j in range(len(self._objects)):
            if j == i or not self._over(j, self._pos[i] - self._pos[j]):
                continue
            for s in self._surfaces(j):
                if best < s <= bottom + SUPPORT_SLACK:
                    best, body = s, self.body_name(self._names[j])
        return best, body

    def _fall_objects(self) -> None:
        for i, obj in enumerate(self._objects):
            if obj.fixed or i == self._held:
                continue
            support, _ = self._support(i)
            bottom = float(self._pos[i][2]) - obj.half_height
            if bottom <= support + PINCH_TOL and self._fall[i] == 0.0:
                self._pos[i][2] = support + obj.half_height  # resting (snapped up if sunk in)
                continue
            self._fall[i] -= GRAVITY * self._dt
            self._pos[i][2] += self._fall[i] * self._dt
            if self._pos[i][2] - obj.half_height <= support:
                self._pos[i][2] = support + obj.half_height
                self._fall[i] = 0.0

    @property
    def state(self) -> WorldState:
        """The WorldState after the last reset, step or restore."""
        if self._state is None:
            raise SimulationError("scene has no state yet; call reset() first")
        return self._state

    # -- snapshots -------------------------------------------------------------------------

    def snapshot(self) -> Snapshot:
        """The whole kinematic state, packed into ``physics`` (and the object variants)."""
        physics = np.concatenate(
            [
                [_TAG],
                self._eef,
                self._eef_vel,
                [self._finger, float(self._held)],
                self._held_offset,
                self._pos.ravel(),
                self._quat.ravel(),
                self._vel.ravel(),
                self._fall,
            ]
        )
        objects = tuple(o.model_dump(mode="json") for o in self._objects)
        return Snapshot(physics=physics, controllers=(), env_timestep=self._steps, objects=objects)

    def restore(self, snap: Snapshot) -> WorldState:
        """Restores a snapshot of this scene (taking its object variants first).

        Raises:
            SimulationError: ``snap`` is not a kinematic snapshot of this scene (e.g. one of the
                real scene's MuJoCo states).
        """
        if snap.objects and list(snap.objects) != [o.model_dump(mode="json") for o in self._objects]:
            self._build([ObjectSpec.model_validate(o) for o in snap.objects])
        n = len(self._objects)
        p = np.asarray(snap.physics, dtype=np.float64)
        if p.shape != (_HEADER + _PER_OBJECT * n,) or p[0] != _TAG:
            raise SimulationError(
                f"not a kinematic snapshot of this scene ({p.shape[0]} values; a kinematic one of "
                f"{n} objects has {_HEADER + _PER_OBJECT * n} starting with {_TAG:g})"
            )
        self._eef, self._eef_vel = p[1:4].copy(), p[4:7].copy()
        self._finger, self._held = float(p[7]), int(p[8])
        self._held_offset = p[9:12].copy()
        k = _HEADER
        self._pos = p[k : k + 3 * n].reshape(n, 3).copy()
        k += 3 * n
        self._quat = p[k : k + 4 * n].reshape(n, 4).copy()
        k += 4 * n
        self._vel = p[k : k + 3 * n].reshape(n, 3).copy()
        self._fall = p[k + 3 * n :].copy()
        self._steps = int(snap.env_timestep)
        return self._refresh()

    def move_object(self, name: str, x: float, y: float, yaw: float) -> WorldState:
        """As :meth:`Scene.move_object`: upright at rest on the table, out of the hand.

        Raises:
            SimulationError: ``name`` is not a free object of the scene.
        """
        i = self._index.get(name)
        if i is None or self._objects[i].fixed:
            raise SimulationError(f"move_object: {name!r} is not a free object of the scene")
        if self._held == i:
            self._held = -1
        self._set_pose(i, self.table_top + np.array([x, y, self._objects[i].half_height]), yaw)
        self._vel[i] = 0.0
        self._fall[i] = 0.0
        return self._refresh()

    # -- reading ---------------------------------------------------------------------------

    def _refresh(self) -> WorldState:
        names, held = self._names, self._held
        objects = {n: Pose(pos=self._pos[i].copy(), quat=self._quat[i].copy()) for i, n in enumerate(names)}
        contacts: set[frozenset[str]] = set()
        if held >= 0:
            contacts |= {frozenset((self.body_name(names[held]), f)) for f in FINGER_BODIES}
        for i, obj in enumerate(self._objects):
            if i == held or self._fall[i] != 0.0:
                continue
            support, body = self._support(i)
            if abs(float(self._pos[i][2]) - obj.half_height - support) < 1e-6:
                contacts.add(frozenset((self.body_name(names[i]), body)))
        sites: dict[str, np.ndarray] = {}
        joints: dict[str, float] = {}
        for i, obj in enumerate(self._objects):
            yaw = _yaw_of(self._quat[i])
            if obj.type == "drawer_cabinet":
                joints[f"{obj.name}/{DRAWER_JOINT}"] = 0.0
                for site, offset in drawer_site_offsets(obj.size).items():
                    sites[f"{obj.name}/{site}"] = self._pos[i] + _rotate(yaw, offset)
            for name, offset in revolute_site_offsets(obj).items():
                sites[f"{obj.name}/{name}"] = self._pos[i] + _rotate(yaw, offset)
            for joint in CATALOGUE[obj.type].joints:
                joints.setdefault(f"{obj.name}/{joint.name}", 0.0)  # never moved here
            if obj.type in ("cup", "bowl"):  # on its axis: the yaw does not move it
                sites[f"{obj.name}/{FLOOR_SITE}"] = self._pos[i] + np.array([0.0, 0.0, obj.floor_top])
            if obj.type == "table_top":
                for k, at in enumerate(obj.socket_sites()):
                    sites[f"{obj.name}/socket{k}"] = self._pos[i] + _rotate(yaw, at)
            if obj.type == "rack":
                sites[f"{obj.name}/{FLOOR_SITE}"] = self._pos[i] + np.array(
                    [0.0, 0.0, rack_floor_z(obj.size)]
                )
        self._state = WorldState(
            step=self._steps,
            eef=Pose(pos=self._eef.copy(), quat=DOWN.copy()),
            eef_vel=self._eef_vel.copy(),
            gripper_qpos=np.array([self._finger, -self._finger]),
            objects=objects,
            object_vel={n: self._vel[i].copy() for i, n in enumerate(names)},
            joints=joints,
            contacts=frozenset(contacts),
            finger_contacts={n: (i == held, i == held) for i, n in enumerate(names)},
            table_top=self.table_top,
            extents=self._extents,
            particles={
                **{g: self._pos[h] + off for g, (h, off) in self._particle_offsets.items()},
                **{g: np.tile(self._pos[h], (n, 1)) for g, (h, n) in self._water.items()},
            },
            sites=sites,
            connections=frozenset(),
            volumes=self._volumes,
            particle_volumes=self._particle_volumes,
        )
        return self._state

    def render(self, width: int = 320, height: int = 240, camera: str = "frontview") -> np.ndarray:
        """A black RGB frame of ``height × width`` (nothing is drawn; any camera name)."""
        return np.zeros((height, width, 3), dtype=np.uint8)

    def close(self) -> None:
        """Nothing to free (the scene stays usable)."""


if TYPE_CHECKING:

    def _conforms(scene: KinematicScene) -> SceneLike:
        return scene  # mypy checks that KinematicScene satisfies SceneLike
