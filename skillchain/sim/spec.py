"""Pydantic models of a scene: arena, robot, control, and the objects with their placement."""

from __future__ import annotations

from typing import Annotated, Literal, TypeVar

import numpy as np
from pydantic import BaseModel, Field, field_validator, model_validator

from skillchain.registry import Registry
from skillchain.sim.catalogue import (
    CATALOGUE,
    CYLINDER_TORSIONAL_FRICTION,
    PEG_LENGTH,
    SOCKET_SITE,
    drawer_headroom,
    rack_half_extents,
)
from skillchain.sim.revolute import cabinet_headroom, faucet_footprint
from skillchain.specio import FrozenModel, LocatedError, Range, spec_hash


class TableSpec(FrozenModel):
    """A table arena."""

    size: tuple[float, float, float] = (0.8, 0.8, 0.05)
    height: float = Field(0.8, gt=0.0, description="height of the table top above the floor (m)")
    friction: tuple[float, float, float] = (1.0, 0.005, 0.0001)


class PlacementSpec(FrozenModel):
    """Uniform placement of an object on the table, relative to the table centre; with
    ``inside:`` on the floor of another object (a drawer cabinet's drawer, a bowl), relative to
    the middle of that floor in the host's own frame; or with ``on:`` standing on the top of a
    box placed on the table, relative to the middle of its top. ``on:`` may list several boxes:
    each reset stands the object on one of them, drawn uniformly (a pad that is occupied in
    some layouts and free in others)."""

    x: Range = (0.0, 0.0)
    y: Range = (0.0, 0.0)
    yaw: Range = (0.0, 0.0)
    inside: str | None = None
    on: tuple[str, ...] = Field((), description="box object(s) to stand on; one drawn per reset")

    @field_validator("on", mode="before")
    @classmethod
    def _one_or_many(cls, value: object) -> object:
        return (value,) if isinstance(value, str) else value

    @model_validator(mode="after")
    def _ordered(self) -> PlacementSpec:
        for name in ("x", "y", "yaw"):
            lo, hi = getattr(self, name)
            if lo > hi:
                raise ValueError(f"{name}: low {lo} is above high {hi}; write [low, high]")
        if self.on and self.inside is not None:
            raise ValueError("give inside: or on:, not both")
        if len(set(self.on)) != len(self.on):
            raise ValueError(f"on: names a box twice: {list(self.on)}")
        return self

    @property
    def on_table(self) -> bool:
        """Whether the object stands on the table itself (not inside or on another object)."""
        return self.inside is None and not self.on


ObjectType = Literal[
    "box",
    "cylinder",
    "ball",
    "cup",
    "bowl",
    "drawer_cabinet",
    "hinged_cabinet",
    "faucet",
    "table_top",
    "rack",
]
"""The catalogue's types (:data:`~skillchain.sim.catalogue.CATALOGUE`, which describes each)."""
_SIZE_LEN = {t: len(k.size) for t, k in CATALOGUE.items()}
BOXY_TYPES = ("box", "drawer_cabinet", "hinged_cabinet", "faucet", "table_top", "rack")
"""Types whose ``size`` is half extents ``[x, y, z]``."""
HOSTS = ("drawer_cabinet", "hinged_cabinet", "rack", "bowl")
"""Types an object may be placed ``inside:``."""
FIXED_TYPES = frozenset(t for t, k in CATALOGUE.items() if k.fixed)
"""Object types bolted to the table: posed when the model is built, not at every reset."""


def _half_height(kind: str, size: tuple[float, ...]) -> float:
    """Half the vertical extent of an upright object of type ``kind`` and ``size``."""
    if kind == "rack":
        return rack_half_extents(size)[2]
    return size[-1] if kind != "ball" else size[0]


class VariantSpec(FrozenModel):
    """One shape an object may take when the scene is rebuilt: a type and a size range."""

    type: Literal["box", "cylinder", "ball", "cup", "bowl", "drawer_cabinet", "hinged_cabinet", "faucet"]
    size_low: tuple[float, ...]
    size_high: tuple[float, ...]
    placement: PlacementSpec | None = None
    """Where this variant goes (None: the object's own ``placement``): a door and a faucet, say,
    each where the robot can work it."""

    @model_validator(mode="after")
    def _sizes(self) -> VariantSpec:
        want = _SIZE_LEN[self.type]
        if len(self.size_low) != want or len(self.size_high) != want:
            raise ValueError(f"a {self.type} variant takes {want} values in size_low and size_high")
        if any(lo <= 0 or lo > hi for lo, hi in zip(self.size_low, self.size_high, strict=True)):
            raise ValueError("variant sizes must satisfy 0 < size_low <= size_high")
        return self


class SocketSpec(FrozenModel):
    """One place on a table top (a furniture part's base) where a part goes in.

    Attributes:
        at: Its centre ``(x, y)`` from the slab's centre (m).
        shape: ``ring``: a round socket, a ring of low walls (``size``: its inner radius; none
            given: the object's ``socket_radius``); ``slot``: a rectangular one for a panel,
            four low walls (``size``: its inner half extents ``[x, y]``); ``ledge``: nothing on
            the slab, a point ``height`` over its face where a part comes to rest on something
            else (a board on the pegs of two side panels standing in slots).
        size: See ``shape``.
        height: A ledge's height over the slab's face (m); rings and slots are on the face.
    """

    at: tuple[float, float]
    shape: Literal["ring", "slot", "ledge"] = "ring"
    size: tuple[float, ...] = ()
    height: float = Field(0.0, ge=0.0)

    @model_validator(mode="after")
    def _shape(self) -> SocketSpec:
        want = {"ring": (0, 1), "slot": (2,), "ledge": (0,)}[self.shape]
        if len(self.size) not in want:
            raise ValueError(f"a {self.shape} socket takes {' or '.join(map(str, want))} size values")
        if any(v <= 0 for v in self.size):
            raise ValueError("socket sizes must be positive")
        if (self.shape == "ledge") != (self.height > 0):
            raise ValueError("a ledge needs a height over the face; rings and slots sit on it (height 0)")
        return self


class ObjectSpec(FrozenModel):
    """An object of the catalogue (:mod:`skillchain.sim.objects`) on the table.

    ``size`` follows robosuite: box half-extents ``[x, y, z]``; cylinder ``[radius, half_height]``;
    ball ``[radius]``; cup and bowl (open-top containers) ``[outer radius, half_height]``;
    drawer_cabinet the carcass half-extents ``[x (depth), y, z]``, bolted to the table with its
    drawer opening towards the robot (−x); hinged_cabinet the same, its door swinging out
    towards the robot about its front-left corner; faucet its column's half-extents, the spout
    reaching towards −x (:mod:`skillchain.sim.revolute`); table_top the slab's half-extents
    ``[x, y, z]``, lying upside down with a shallow leg socket (a ring) near each corner of its
    upward face.

    With ``variants``, every rebuild of the scene (``resample_every``) draws one variant
    uniformly and a size uniformly in its range (and a density in ``density_range``);
    ``type``/``size`` are then the shape of the first build.
    """

    name: str = Field(pattern=r"^[a-z][a-z0-9_]*$")
    type: ObjectType
    size: tuple[float, ...]
    wall: float = Field(0.005, gt=0.0, description="wall thickness of a cup or bowl (m)")
    drawer_travel: float = Field(0.2, gt=0.0, description="how far a drawer pulls out (m)")
    door_opening: float = Field(
        0.1, gt=0.0, description="hinged_cabinet: depth of the front part its top leaves uncovered (m)"
    )
    spout_reach: float = Field(0.16, gt=0.0, description="faucet: how far its spout reaches out (m)")
    torsional_friction: float | None = Field(
        None,
        ge=0.0,
        description="box/cylinder/ball: contacts get condim 4 with this torsional friction (m), so a "
        "pinched part does not swing about the finger axis; 0 turns it off. Default: "
        f"{CYLINDER_TORSIONAL_FRICTION} for a cylinder (the fingers' pads touch it along two lines, "
        "about which it would otherwise pivot freely), none for a box or ball",
    )
    socket_radius: float = Field(0.028, gt=0.0, description="inner radius of a table top's leg sockets (m)")
    socket_inset: float = Field(0.06, gt=0.0, description="socket centres' distance from the top's edges (m)")
    sockets: tuple[SocketSpec, ...] | None = Field(
        None,
        description="table_top: its sockets, rings, slots and ledges (sites socket0, socket1, ... in "
        "order); default a ring near each corner (socket_radius, socket_inset)",
    )
    pegs: tuple[float, ...] = Field(
        (),
        description="box: heights (m, over its bottom) of rows of pegs sticking out of both its "
        "x faces, two pegs a row, for a board to rest on (a shelf's side panel)",
    )
    pose: tuple[float, float, float] | None = None
    """Concrete ``(x, y, yaw)`` of a fixed object, drawn from ``placement`` when the model is built."""
    rgba: tuple[float, float, float, float] = (0.8, 0.2, 0.2, 1.0)
    density: float = Field(500.0, gt=0.0)
    placement: PlacementSpec = PlacementSpec()
    variants: tuple[VariantSpec, ...] = ()
    density_range: Range | None = None

    @property
    def fixed(self) -> bool:
        """Whether the object is bolted to the table (no free joint)."""
        return self.type in FIXED_TYPES

    @property
    def varies(self) -> bool:
        """Whether rebuilding the model can change this object."""
        p = self.placement
        moves = self.fixed and (p.x[0] < p.x[1] or p.y[0] < p.y[1] or p.yaw[0] < p.yaw[1])
        return bool(self.variants) or self.density_range is not None or moves

    def shapes(self) -> list[tuple[str, PlacementSpec]]:
        """``(type, placement)`` of every shape a rebuild may give the object: its variants
        (each in its own placement, or the object's), else itself."""
        if not self.variants:
            return [(self.type, self.placement)]
        return [(v.type, v.placement or self.placement) for v in self.variants]

    def sample(self, rng: np.random.Generator) -> ObjectSpec:
        """A concrete object: a variant and size drawn from the ranges, and the pose of a fixed
        object (itself if nothing varies)."""
        if not self.varies and not (self.fixed and self.pose is None):
            return self
        update: dict[str, object] = {"variants": (), "density_range": None}
        if self.fixed and not self.variants:
            p = self.placement
            update["pose"] = (float(rng.uniform(*p.x)), float(rng.uniform(*p.y)), float(rng.uniform(*p.yaw)))
        if self.variants:
            v = self.variants[int(rng.integers(len(self.variants)))]
            update["type"] = v.type
            update["size"] = tuple(float(x) for x in rng.uniform(v.size_low, v.size_high))
            p = v.placement or self.placement
            update["placement"] = p
            if self.fixed:  # its pose in its own variant's ranges
                update["pose"] = (
                    float(rng.uniform(*p.x)),
                    float(rng.uniform(*p.y)),
                    float(rng.uniform(*p.yaw)),
                )
        if self.density_range is not None:
            update["density"] = float(rng.uniform(*self.density_range))
        return self.model_copy(update=update)

    @model_validator(mode="after")
    def _size_matches_type(self) -> ObjectSpec:
        want = _SIZE_LEN[self.type]
        if len(self.size) != want or min(self.size) <= 0:
            raise ValueError(
                f"object {self.name!r}: a {self.type} takes {want} positive size values, got "
                f"{list(self.size)}"
            )
        mixed = [v.type for v in self.variants if (v.type in FIXED_TYPES) != self.fixed]
        if mixed:
            what = "bolted to the table" if self.fixed else "free"
            raise ValueError(
                f"object {self.name!r}: a {self.type} is {what}, a {mixed[0]} variant is not: the "
                "variants of one object are all fixed (cabinets, faucets) or all free"
            )
        if self.sockets is not None and self.type != "table_top":
            raise ValueError(f"object {self.name!r}: sockets: belong to a table_top, not a {self.type}")
        if self.pegs and (self.type != "box" or self.variants):
            raise ValueError(
                f"object {self.name!r}: pegs: belong to a box without variants, not a {self.type}"
            )
        if self.type == "table_top":
            for k, sock in enumerate(self.socket_specs()):
                if abs(sock.at[0]) > self.size[0] or abs(sock.at[1]) > self.size[1]:
                    raise ValueError(
                        f"object {self.name!r}: socket {k} at {list(sock.at)} is off the slab "
                        f"(half extents {list(self.size[:2])})"
                    )
        for h in self.pegs:
            if not 0.0 < h < 2 * self.size[2]:
                raise ValueError(
                    f"object {self.name!r}: a peg row at {h:g} m is not on the box "
                    f"(0 < height < {2 * self.size[2]:g})"
                )
        return self

    @property
    def torsion(self) -> float:
        """The torsional friction its contacts get (m; 0: none, condim 3)."""
        if self.torsional_friction is not None:
            return self.torsional_friction
        return CYLINDER_TORSIONAL_FRICTION if self.type == "cylinder" else 0.0

    @property
    def half_height(self) -> float:
        """Half of the object's vertical extent when upright."""
        return _half_height(self.type, self.size)

    @property
    def half_extents(self) -> tuple[float, float, float]:
        """Half sizes along the object's own x, y, z axes (upright)."""
        if self.type == "rack":
            return rack_half_extents(self.size)
        if self.type in BOXY_TYPES:
            return (self.size[0], self.size[1], self.size[2])
        if self.type in ("cylinder", "cup", "bowl"):
            return (self.size[0], self.size[0], self.size[1])
        return (self.size[0], self.size[0], self.size[0])

    @property
    def horizontal_radius(self) -> float:
        """Radius of the object's footprint circle (for collision-free placement)."""
        if self.type == "faucet":
            return faucet_footprint(self.size)[0][2]  # the column; see footprint()
        if self.type in BOXY_TYPES:
            hx, hy, _ = self.half_extents
            hx += PEG_LENGTH if self.pegs else 0.0
            return float((hx**2 + hy**2) ** 0.5)
        return self.size[0]

    def footprint(self) -> list[tuple[float, float, float]]:
        """Circles ``(x, y, radius)`` in the object's own frame that hold its footprint on the
        table (placement keeps other objects out of them): one round its centre of
        :attr:`horizontal_radius`, or a faucet's column and valve box."""
        if self.type == "faucet":
            return faucet_footprint(self.size)
        return [(0.0, 0.0, self.horizontal_radius)]

    def site_names(self) -> tuple[str, ...]:
        """Named points of this object that skills may bind to (``"<object>/<site>"``)."""
        if self.type == "table_top":
            return tuple(f"{self.name}/{SOCKET_SITE}{k}" for k in range(len(self.socket_specs())))
        return tuple(f"{self.name}/{site}" for site in CATALOGUE[self.type].sites)

    def socket_specs(self) -> tuple[SocketSpec, ...]:
        """A table top's sockets: its ``sockets``, or a ring near each corner (−x−y, +x−y, +x+y,
        −x+y) of radius ``socket_radius``, ``socket_inset`` in from the edges."""
        if self.sockets is not None:
            return self.sockets
        ix, iy = self.size[0] - self.socket_inset, self.size[1] - self.socket_inset
        return tuple(SocketSpec(at=at) for at in ((-ix, -iy), (ix, -iy), (ix, iy), (-ix, iy)))

    def socket_offsets(self) -> list[tuple[float, float]]:
        """Centres of a table top's sockets relative to its centre (x, y), in order."""
        return [s.at for s in self.socket_specs()]

    def socket_sites(self) -> list[tuple[float, float, float]]:
        """The sockets' sites in the top's frame, in order: on the slab's upward face, a ledge
        over it."""
        return [(s.at[0], s.at[1], self.size[2] + s.height) for s in self.socket_specs()]

    def socket_site(self, k: int) -> tuple[float, float, float]:
        """Socket ``k``'s site (see :meth:`socket_sites`)."""
        return self.socket_sites()[k]

    def ring_radius(self, socket: SocketSpec) -> float:
        """Inner radius of a ring socket."""
        return socket.size[0] if socket.size else self.socket_radius

    @property
    def floor_thickness(self) -> float:
        """Thickness of a container's floor: three walls, so that falling particles, which
        move ~7 mm per 5 ms physics step, cannot pass through it (with two, 1 in 10 kitchen pours
        lost a bead that sank through the bowl's floor onto the table)."""
        return 3.0 * self.wall

    @property
    def floor_top(self) -> float:
        """Height of the top of a container's floor over its centre (its ``floor`` site)."""
        return -self.size[1] + self.floor_thickness

    @property
    def inner_radius(self) -> float:
        """Radius of a container's opening (cup, bowl)."""
        return self.size[0] - self.wall

    @property
    def inner_volume(self) -> float:
        """What a container (cup, bowl) holds up to its brim (m³): its opening's area times the
        height from its floor's top to its rim."""
        return float(np.pi * self.inner_radius**2 * (self.size[1] - self.floor_top))


MAX_PARTICLES = 64
"""The most balls a particle group may have (each is a body with its own free joint)."""


class ParticlesSpec(FrozenModel):
    """Small balls: beads that start inside a container (what ``pour`` moves), or water that
    a faucet's spout lets out while its valve is open.

    Attributes:
        name: Group name; the balls are bodies ``<name>0``, ``<name>1``, …
        inside: The container (a cup or bowl object) they start in.
        source: A faucet object whose reservoir holds them: each reset parks them out of the
            world (no contacts, no weight), and while the faucet's valve is open past
            ``open_above`` they leave its spout one at a time, ``rate`` per second, at
            ``speed`` downwards, until the reservoir is empty (:mod:`skillchain.sim.flow`).
    """

    name: str = Field(pattern=r"^[a-z][a-z0-9_]*$")
    inside: str | None = None
    source: str | None = None
    count: int = Field(8, ge=1, le=MAX_PARTICLES)
    radius: float = Field(0.007, gt=0.0)
    density: float = Field(1000.0, gt=0.0)
    friction: float = Field(0.1, gt=0.0, description="sliding friction of the balls against anything")
    rgba: tuple[float, float, float, float] = (0.9, 0.75, 0.1, 1.0)
    rate: float = Field(10.0, gt=0.0, description="source: particles per second while the valve is open")
    open_above: float = Field(0.5, gt=0.0, description="source: the valve angle (rad) past which it flows")
    speed: float = Field(0.2, ge=0.0, description="source: the particles' downward speed at the spout (m/s)")

    @property
    def ball_volume(self) -> float:
        """The volume of one ball (m³)."""
        return 4.0 / 3.0 * float(np.pi) * self.radius**3

    @model_validator(mode="after")
    def _one_origin(self) -> ParticlesSpec:
        if (self.inside is None) == (self.source is None):
            raise ValueError(
                f"particles {self.name!r}: give inside: (a container they start in) or source: "
                "(a faucet they flow from), one of the two"
            )
        return self


def container_volumes(objects: list[ObjectSpec]) -> dict[str, float]:
    """What each container (cup, bowl) of ``objects`` holds up to its brim (m³), by name."""
    return {o.name: o.inner_volume for o in objects if o.type in ("cup", "bowl")}


class ConnectionSpec(FrozenModel):
    """A joint the scene may make: ``part`` (a leg, a panel, a board) welded into socket
    ``socket`` of ``to`` (a ring, a slot or a ledge of a table top).

    The weld switches on when the part's bottom centre is within ``distance`` of the socket's
    site and the part's axis lines up with the top's (cosine above ``min_cos``; with
    ``max_yaw_deg``, its turn about the vertical too), as the IKEA furniture environment does;
    the assembled part then moves as one body, square to the top.
    """

    part: str
    to: str
    socket: int = Field(ge=0, description="the socket's index in the top's sockets")
    distance: float = Field(0.02, gt=0.0)
    min_cos: float = Field(0.99, gt=0.0, le=1.0)
    max_yaw_deg: float | None = Field(
        None,
        gt=0.0,
        le=90.0,
        description="also the part's turn about the vertical against the top's, modulo 180° (a "
        "panel into a slot): at most this (degrees); None: any",
    )


ControllerImpl = Literal["fast", "robosuite"]
"""The implementations of the arm's controller (``SceneSpec.controller_impl``)."""

HASH_EXCLUDE = {"controller_impl"}
"""Scene fields that do not change what a scene is, left out of its hash."""


class SceneSpec(FrozenModel):
    """A whole scene: one robot at a table with objects."""

    robot: Literal["Panda"] = "Panda"
    controller: Literal["OSC_POSITION", "OSC_POSE"] = "OSC_POSITION"
    """OSC_POSE adds a rotation to the action; with zero rotation it moves exactly as OSC_POSITION."""
    hold_upright: bool = False
    """With OSC_POSE, a position-only action (no rotation) also turns the hand back towards
    pointing straight down and towards the robot's home yaw: robosuite's OSC otherwise lets the
    hand's orientation drift (10-50° of tilt after a few skills, and the yaw winds the wrist
    towards its limits), and a held object leans with it."""
    controller_impl: ControllerImpl = "fast"
    """Who computes the arm's and gripper's control on each physics substep: ``fast``, our own
    compiled operational-space controller (:mod:`skillchain.sim.fast_control`), or
    ``robosuite``'s. The same control law, gains and limits (torques agree to rounding), so it
    is not part of a scene's hash; ``fast`` steps several times faster. It supports every
    ``robot`` and ``controller`` this spec accepts."""
    control_freq: Annotated[float, Field(gt=0.0)] = 20.0
    sim_timestep: Annotated[float, Field(gt=0.0, le=0.01)] = 0.002
    robot_init_noise: Annotated[float, Field(ge=0.0)] = 0.0
    resample_every: Annotated[int, Field(ge=0)] = 0
    """Rebuild the scene with freshly drawn object variants every this many resets (0: never)."""
    table: TableSpec = TableSpec()
    objects: tuple[ObjectSpec, ...] = ()
    particles: tuple[ParticlesSpec, ...] = ()
    connections: tuple[ConnectionSpec, ...] = ()

    def content_hash(self) -> str:
        """Hash of what the scene is (start-state banks are tied to it); which implementation
        steps the controller is left out, since both give the same physics."""
        return spec_hash(self, exclude=HASH_EXCLUDE)

    @model_validator(mode="after")
    def _check(self) -> SceneSpec:
        if self.hold_upright and self.controller != "OSC_POSE":
            raise ValueError("hold_upright turns the hand: set controller: OSC_POSE as well")
        by_name = {o.name: o for o in self.objects}
        for c in self.connections:
            part, to = by_name.get(c.part), by_name.get(c.to)
            if part is None or part.fixed or part.type == "table_top":
                raise ValueError(f"connection part {c.part!r} must name a free object of the scene (a leg)")
            if to is None or to.type != "table_top":
                raise ValueError(f"connection to {c.to!r} must name a table_top object")
            n = len(to.socket_specs())
            if c.socket >= n:
                raise ValueError(
                    f"connection {c.part} -> {c.to}: socket {c.socket} does not exist ({c.to!r} has "
                    f"sockets 0..{n - 1})"
                )
        names = [o.name for o in self.objects] + [p.name for p in self.particles]
        for o in self.objects:
            host = next((h for h in self.objects if h.name == o.placement.inside), None)
            if o.placement.inside is not None and (host is None or host.type not in HOSTS):
                raise ValueError(
                    f"object {o.name!r}: placement inside: must name a {', '.join(HOSTS[:-1])} or "
                    f"{HOSTS[-1]} object, got {o.placement.inside!r}"
                )
            if host is not None and host.placement.inside is not None:
                raise ValueError(f"object {o.name!r}: its host {host.name!r} is itself placed inside another")
            if host is not None and host.type in ("drawer_cabinet", "hinged_cabinet"):
                _fits_in_cabinet(o, host)
            for name in o.placement.on:
                box = by_name.get(name)
                if box is None or box.type != "box" or not box.placement.on_table or box.variants:
                    raise ValueError(
                        f"object {o.name!r}: placement on: must name box objects that stand on the "
                        f"table (no variants), got {name!r}"
                    )
                if o.fixed:
                    raise ValueError(f"object {o.name!r}: a fixed object cannot stand on another")
        for i, p in enumerate(self.particles):
            if p.source is not None:
                faucet = by_name.get(p.source)
                if faucet is None or faucet.type != "faucet":
                    raise LocatedError(
                        ("particles", i, "source"),
                        f"particles {p.name!r}: source: must name a faucet object, got {p.source!r}",
                    )
                if p.rate > self.control_freq:
                    raise LocatedError(
                        ("particles", i, "rate"),
                        f"particles {p.name!r}: rate {p.rate:g}/s is above control_freq "
                        f"({self.control_freq:g}): at most one particle leaves the spout per control step",
                    )
                continue
            host = next((o for o in self.objects if o.name == p.inside), None)
            if host is None or host.type not in ("cup", "bowl"):
                raise LocatedError(
                    ("particles", i, "inside"),
                    f"particles {p.name!r}: inside: must name a cup or bowl object, got {p.inside!r}",
                )
            if p.radius >= host.inner_radius:
                raise LocatedError(
                    ("particles", i, "radius"),
                    f"particles {p.name!r}: radius {p.radius:g} m does not fit in {host.name!r} (its "
                    f"opening's radius is {host.inner_radius:.3f} m); give a radius below that",
                )
        dup = {n for n in names if names.count(n) > 1}
        if dup:
            raise ValueError(f"duplicate object names: {sorted(dup)}")
        substeps = (1.0 / self.control_freq) / self.sim_timestep
        if abs(substeps - round(substeps)) > 1e-6:
            raise ValueError(
                f"1/control_freq ({1 / self.control_freq:g} s) must be a whole multiple of "
                f"sim_timestep ({self.sim_timestep:g} s)"
            )
        return self

    def object(self, name: str) -> ObjectSpec:
        """The object called ``name``."""
        reg: Registry[ObjectSpec] = Registry("object")
        for o in self.objects:
            reg.add(o.name, o)
        return reg.get(name)


M = TypeVar("M", bound=BaseModel)

_DRAWER_MARGIN = 0.003  # room (m) left over an object standing in a drawer as it slides shut


def _fits_in_cabinet(obj: ObjectSpec, cabinet: ObjectSpec) -> None:
    """Raises ValueError when ``obj`` (at its tallest variant) is too tall to stand in
    ``cabinet``: in a drawer, its top would wedge under the cabinet's top panel and jam the
    drawer; behind a door, under the door's flap and jam the door."""
    heights = [2 * obj.half_height] + [2 * _half_height(v.type, v.size_high) for v in obj.variants]
    drawer = cabinet.type == "drawer_cabinet"
    room = (drawer_headroom(cabinet.size) if drawer else cabinet_headroom(cabinet.size)) - _DRAWER_MARGIN
    if max(heights) > room:
        where, jam = ("the drawer", "the drawer") if drawer else ("behind the door", "the door")
        raise ValueError(
            f"object {obj.name!r} is {max(heights) * 100:.1f} cm tall, but at most {room * 100:.1f} cm "
            f"stands {where} of {cabinet.name!r} (its top would wedge under the cabinet's top and jam "
            f"{jam}): make the object shorter or the cabinet taller (its size z)"
        )


def with_controller_impl(spec: M, impl: ControllerImpl | None) -> M:
    """``spec`` (a skill or task spec: a model with a ``scene``) with its scene's
    ``controller_impl`` set (None: as it is)."""
    if impl is None:
        return spec
    scene: SceneSpec = spec.scene  # type: ignore[attr-defined]
    return spec.model_copy(update={"scene": scene.model_copy(update={"controller_impl": impl})})
