"""``pour(container, into)``: tip the held container over a target container until most of
its particles are in the target, then bring it back upright, still held."""

from __future__ import annotations

import math
from collections.abc import Mapping

import numpy as np
from pydantic import Field

from skillchain.geometry import norm
from skillchain.sim.action import ACTION_SCALE, ROTATION_SCALE, displacement_action
from skillchain.sim.spec import SceneSpec
from skillchain.sim.world_state import WorldState
from skillchain.skills.base import CLOSE, SKILLS, Skill, SkillParams, hand_features
from skillchain.skills.carry import target_top

BACK_CLEARANCE = 0.04
"""How high over the target's top the container's bottom returns after pouring (m): carry
leaves it 3-7 cm over."""

POUR_HEIGHT = 0.04
"""How high over the target's top the scripted pour holds the container's opening (m)."""
TIP_BACK = 0.2
"""The fastest tip back (action units): at -1 (0.5 rad a step asked, some 0.06 turned) the
orientation error outweighs the position error tenfold in the OSC's torques, and the arm swings
the hand 20 cm away from the robot, elbow straight."""


class PourParams(SkillParams):
    """Parameters of ``pour``.

    Attributes:
        fraction: Share of the particles that must end up in the target.
        upright_deg: To succeed, the container must be back within this tilt (so the next
            skill, e.g. place, can start).
        back_tolerance: To succeed, the container's centre must also be back over the target's
            centre within this horizontal distance (m), where the carry before it left the arm.
        pour_deg: How far the scripted controller tips the container.
        particles: Particle group to pour (default: every group of the scene).
    """

    # An episode runs ~100-180 steps: the failure penalty must outweigh the shaping that failing
    # early cuts off (at most 0.25 per step), or SAC learns to drop the cup at once.
    failure_penalty: float = -50.0
    fraction: float = Field(0.8, gt=0.0, le=1.0)
    upright_deg: float = Field(15.0, gt=0.0, lt=90.0)
    pour_deg: float = Field(125.0, gt=45.0, le=170.0)
    back_tolerance: float = Field(0.04, gt=0.0)
    particles: str | None = None


@SKILLS.register("pour")
class Pour(Skill):
    """Pour by tipping the held container about a horizontal axis across the pinch line (see
    :func:`tilt_axis`), then tip it back.

    Observation (19): object centre − grip site, half extents, finger opening and contacts (9,
    as lift/carry/place), the container's up axis (3), target top − container centre (3),
    target radius (1), share of particles in the target (1) and still in the container (1),
    signed tilt (1, rad). Action (5): grip-site displacement scaled by 5 cm, a rotation about
    the tilt axis (tipping) and one about the spout direction (levelling the sideways lean),
    each scaled by 0.5 rad; the gripper stays closed. Needs a
    scene with the OSC_POSE controller.
    """

    name = "pour"
    roles = ("container", "into")
    accepts = {"container": ("cup",), "into": ("cup", "bowl")}
    # Tipped away from the robot, the wrist swings out by the hand's length: past its trained
    # band the elbow locks and the cup cannot tip back (docs/skills.md, "A carry after pour").
    area_roles = ("into",)
    initiation = "the cup is pinched, upright within 30°, and holds at least `fraction` of the particles"
    termination = (
        "succeeds with `fraction` of the particles in the target and the cup back upright within "
        "`upright_deg`, over the target within `back_tolerance`; fails if the cup drops out of "
        "the hand or more than 1 − `fraction` spill"
    )
    params_model = PourParams
    obs_dim = 19
    action_dim = 5

    def __init__(
        self,
        bindings: Mapping[str, str],
        params: PourParams,
        max_steps: int,
        hold_z: float,
        axis: np.ndarray,
    ) -> None:
        super().__init__(bindings, params, max_steps)
        self.p: PourParams = params
        self.cup, self.into = bindings["container"], bindings["into"]
        self.hold_z = hold_z  # the oracle keeps the grip site at its starting height
        self.axis = axis  # horizontal tilt axis, across the fingers' pinch line
        self.spout = np.cross(axis, [0.0, 0.0, 1.0])  # where the opening turns when tipped
        self._where_cache: tuple[WorldState, tuple[np.ndarray, np.ndarray, np.ndarray]] | None = None

    @classmethod
    def for_episode(
        cls,
        bindings: Mapping[str, str],
        params: SkillParams,
        max_steps: int,
        state: WorldState,
        rng: np.random.Generator,
    ) -> Pour:
        assert isinstance(params, PourParams)
        return cls(bindings, params, max_steps, hold_z=float(state.eef.pos[2]), axis=tilt_axis(state))

    @classmethod
    def check_bindings(cls, bindings: Mapping[str, str], scene: SceneSpec) -> None:
        super().check_bindings(bindings, scene)
        if scene.controller != "OSC_POSE":
            raise ValueError("pour rotates the hand: its scene needs controller: OSC_POSE")
        if not scene.particles:
            raise ValueError("pour needs particles: in its scene (what it pours)")

    # -- geometry --------------------------------------------------------------------------

    def _particles(self, state: WorldState) -> np.ndarray:
        if self.p.particles is not None:
            return state.particles[self.p.particles]
        return np.concatenate(list(state.particles.values())) if state.particles else np.zeros((0, 3))

    def _where(self, state: WorldState) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The particles and which of them are in the target and in the container.

        Reward, termination, observation and oracle all ask within one step; the masks are
        computed once per state.
        """
        if self._where_cache is not None and self._where_cache[0] is state:
            return self._where_cache[1]
        pts = self._particles(state)
        where = (pts, state.points_inside(pts, self.into), state.points_inside(pts, self.cup))
        self._where_cache = (state, where)
        return where

    def shares(self, state: WorldState) -> tuple[float, float]:
        """Share of the particles in the target and share still in the container."""
        pts, in_target, in_cup = self._where(state)
        if not len(pts):
            return 0.0, 0.0
        # A cup dipped into the target does not count its own contents as poured.
        return float((in_target & ~in_cup).mean()), float(in_cup.mean())

    def tilt(self, state: WorldState) -> float:
        """Signed tilt of the container about the tilt axis (rad; + turns the opening to the spout side)."""
        up = state.up_axis(self.cup)
        return math.atan2(float(up @ self.spout), float(up[2]))

    # -- the option ------------------------------------------------------------------------

    def can_start(self, state: WorldState) -> bool:
        _, in_cup = self.shares(state)
        return state.pinched(self.cup) and state.upright(self.cup, 30.0) and in_cup >= self.p.fraction

    def succeeded(self, state: WorldState) -> bool:
        in_target, _ = self.shares(state)
        return (
            in_target >= self.p.fraction
            and state.pinched(self.cup)
            and state.upright(self.cup, self.p.upright_deg)
            and norm(self.back_error(state)[:2]) <= self.p.back_tolerance
        )

    def spilled(self, state: WorldState) -> float:
        """Share of the particles that fell past the target: outside both containers and lower
        than the target's rim (particles still in the air may yet land in it)."""
        pts, in_target, in_cup = self._where(state)
        if not len(pts):
            return 0.0
        rim = state.objects[self.into].pos[2] + state.extents[self.into][2]
        return float((~in_target & ~in_cup & (pts[:, 2] < rim)).mean())

    def back_error(self, state: WorldState) -> np.ndarray:
        """From the container's centre to where it returns after pouring: over the target's
        centre, its bottom :data:`BACK_CLEARANCE` over the target's top (m)."""
        lift = float(state.extents[self.cup][2]) + BACK_CLEARANCE
        return target_top(state, self.into) + np.array([0.0, 0.0, lift]) - state.objects[self.cup].pos

    def mouth(self, state: WorldState) -> np.ndarray:
        """Centre of the container's opening."""
        return state.objects[self.cup].pos + state.extents[self.cup][2] * state.up_axis(self.cup)

    def failed(self, state: WorldState) -> bool:
        # (the 1e-9: with 10 beads and fraction 0.8, 1 - 0.8 is 0.19999… in floating point)
        return not state.pinched(self.cup) or self.spilled(state) > 1.0 - self.p.fraction + 1e-9

    def reward(self, state: WorldState) -> tuple[float, dict[str, float]]:
        in_target, in_cup = self.shares(state)
        offset = target_top(state, self.into)[:2] - self.mouth(state)[:2]
        tipped = min(1.0, max(0.0, self.tilt(state) / math.radians(self.p.pour_deg)))
        terms = {
            "poured": -0.1 * (1.0 - in_target),
            "over_target": -0.05 * math.tanh(10.0 * norm(offset)),
            # The beads only move once the cup is tipped far: reward tipping while any are in it.
            "tip": -0.05 * (1.0 - tipped) if in_cup > 0.0 else 0.0,
        }
        if in_target >= self.p.fraction:  # poured: now tip back
            terms["upright"] = -0.05 * abs(self.tilt(state)) / math.pi
            terms["back"] = -0.05 * math.tanh(10.0 * norm(self.back_error(state)))
        return self.with_outcome(state, terms)

    def observe(self, state: WorldState) -> np.ndarray:
        in_target, in_cup = self.shares(state)
        return np.concatenate(
            [
                hand_features(state, self.cup),
                state.up_axis(self.cup),
                target_top(state, self.into) - state.objects[self.cup].pos,
                [state.extents[self.into][0], in_target, in_cup, self.tilt(state)],
            ]
        ).astype(np.float32)

    def oracle(self, state: WorldState) -> np.ndarray:
        _, in_cup = self.shares(state)
        tilt = self.tilt(state)
        goal = math.radians(self.p.pour_deg) if in_cup > 0.0 else 0.0
        # Keep the opening, not the centre, over the target and a few cm above its rim, a little
        # short of the middle: the beads leave the opening moving towards the spout side.
        want = target_top(state, self.into) + np.array([0.0, 0.0, POUR_HEIGHT]) - 0.025 * self.spout
        move = (want - self.mouth(state)) / ACTION_SCALE
        if tilt < math.radians(60.0):
            move[2] = (self.hold_z - state.eef.pos[2]) / ACTION_SCALE
        if goal == 0.0:
            # Poured: tip back (slowly: TIP_BACK) and bring the cup back over the target, where
            # the carry left the arm bent. Tipped back in place at full speed, the hand swung
            # 20 cm away in 25 steps and the arm ended straight, where no next skill can steer.
            move = displacement_action(self.back_error(state))
        turn = np.clip((goal - tilt) / ROTATION_SCALE, -1.0, 1.0)
        if goal > 0.0 and tilt < math.radians(30.0):
            turn = min(turn, 0.4)  # start gently: the rim pinch is shallow
        if goal > 0.0 and tilt > math.radians(80.0):
            turn = min(turn, 0.3)  # the beads start to run out: tip slower, so they fall in
        if goal == 0.0:
            turn = max(turn, -TIP_BACK)
        # Level the sideways lean (about the spout direction) that the hand's drift leaves; only
        # near upright, where the lean is what keeps the next skill from starting.
        lean = float(state.up_axis(self.cup) @ self.axis)
        level = 0.0
        if abs(tilt) < math.radians(45.0):
            level = float(np.clip(math.asin(max(-1.0, min(1.0, lean))) / ROTATION_SCALE, -1.0, 1.0))
        return np.concatenate([np.clip(move, -1.0, 1.0), [turn, level]])

    def to_controller(self, action: np.ndarray) -> np.ndarray:
        a = np.clip(action, -1.0, 1.0)
        return np.concatenate([a[:3], a[3] * self.axis + a[4] * self.spout, [CLOSE]])


def tilt_axis(state: WorldState) -> np.ndarray:
    """The hand's own x axis made horizontal: across the line between the finger pads.

    Turning about it, the fingers carry the container by their normal forces; turning about
    the pinch line itself, only torsional friction would (robosuite's OSC lets the hand's yaw
    drift, so the pinch line is read from the state, not assumed).
    """
    hand_x = state.eef.x_axis * [1.0, 1.0, 0.0]
    n = norm(hand_x)
    return hand_x / n if n > 1e-6 else np.array([0.0, 1.0, 0.0])
