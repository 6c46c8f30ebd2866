"""Scenes built from a :class:`SceneSpec` by one generic robosuite environment class.

:class:`Scene` owns a robosuite env built with ``ignore_done=True`` and ``hard_reset=False``
(the model is compiled once) and gives the rest of skillchain what it needs: seeded resets,
controller steps, a :class:`WorldState` per step, snapshots and offscreen frames.
"""

from __future__ import annotations

import dataclasses
import functools
import math
from pathlib import Path
from typing import Any, Protocol

import mujoco
import numpy as np

from skillchain.errors import SimulationError
from skillchain.sim import mujoco_log, robosuite_setup
from skillchain.sim import objects as objects_lib
from skillchain.sim import snapshot as snapshots
from skillchain.sim.action import ACTION_SCALE, ROTATION_SCALE
from skillchain.sim.catalogue import CATALOGUE, FLOOR_SITE
from skillchain.sim.contacts import (
    ArrayMapping,
    BodyContacts,
    ContactTable,
    FingerContacts,
    GeomTables,
    GroundedParticles,
)
from skillchain.sim.fast_control import FastControl
from skillchain.sim.flow import Flow
from skillchain.sim.objects import object_model, particle_model, particle_offsets
from skillchain.sim.placement import draw_on_box, draw_table_placements
from skillchain.sim.revolute import VALVE_JOINT
from skillchain.sim.snapshot import Snapshot
from skillchain.sim.spec import ObjectSpec, ParticlesSpec, SceneSpec, container_volumes
from skillchain.sim.world_state import Pose, WorldState


def _controller_config(spec: SceneSpec) -> dict[str, Any]:
    from robosuite.controllers import load_composite_controller_config

    config = load_composite_controller_config(controller="BASIC", robot=spec.robot)
    arm = config["body_parts"]["right"]
    rot = [ROTATION_SCALE] * 3 if spec.controller == "OSC_POSE" else []
    arm.update(
        type=spec.controller,
        output_max=[ACTION_SCALE] * 3 + rot,
        output_min=[-ACTION_SCALE] * 3 + [-r for r in rot],
    )
    for key in ("orientation_limits", "uncouple_pos_ori"):
        arm.pop(key, None)
    return dict(config)


@functools.cache
def _scene_env_class() -> type:
    """The robosuite ``ManipulationEnv`` subclass shared by all scenes (defined once, lazily).

    Defined on first use so importing skillchain does not import robosuite; robosuite's
    metaclass registers it under the name ``SkillchainScene``.
    """
    from robosuite.environments.manipulation.manipulation_env import ManipulationEnv
    from robosuite.models.arenas import TableArena
    from robosuite.models.tasks import ManipulationTask

    class SkillchainScene(ManipulationEnv):
        """A table, one robot and primitive objects, all taken from a SceneSpec."""

        def __init__(self, scene_spec: SceneSpec, workdir: Path, **kwargs: Any) -> None:
            self.scene_spec = scene_spec
            self.workdir = workdir
            self.table_offset = np.array((0.0, 0.0, scene_spec.table.height))
            # The first build puts fixed objects at the middle of their placement ranges.
            self.objects: list[ObjectSpec] = [_midpoint_pose(o) for o in scene_spec.objects]
            super().__init__(robots=[scene_spec.robot], **kwargs)

        def _load_model(self) -> None:
            super()._load_model()
            # Built from self.objects on every (hard) load, so a rebuild picks up new variants.
            self.object_models = [object_model(o, self.workdir) for o in self.objects]
            for spec, model in zip(self.objects, self.object_models, strict=True):
                if spec.fixed and spec.pose is not None:
                    x, y, yaw = spec.pose
                    z = self.table_offset[2] + spec.half_height
                    model.get_obj().set("pos", f"{x} {y} {z}")
                    model.get_obj().set("quat", f"{math.cos(yaw / 2)} 0 0 {math.sin(yaw / 2)}")
            for group in self.scene_spec.particles:
                self.object_models += [particle_model(group, i) for i in range(group.count)]
            table = self.scene_spec.table
            xpos = self.robots[0].robot_model.base_xpos_offset["table"](table.size[0])
            self.robots[0].robot_model.set_base_xpos(xpos)
            arena = TableArena(
                table_full_size=table.size,
                table_friction=table.friction,
                table_offset=self.table_offset,
            )
            arena.set_origin([0, 0, 0])
            self.model = ManipulationTask(
                mujoco_arena=arena,
                mujoco_robots=[r.robot_model for r in self.robots],
                mujoco_objects=self.object_models,
            )
            self._add_welds()

        def _add_welds(self) -> None:
            """One inactive weld per declared connection, holding the part upright in its socket."""
            import xml.etree.ElementTree as ET

            by_name = {o.name: (o, m) for o, m in zip(self.objects, self.object_models, strict=False)}
            for c in self.scene_spec.connections:
                part, part_model = by_name[c.part]
                top, top_model = by_name[c.to]
                sx, sy, sz = top.socket_site(c.socket)
                z = sz + part.half_height
                ET.SubElement(
                    self.model.equality,
                    "weld",
                    name=f"connect_{c.part}_{c.to}{c.socket}",
                    body1=top_model.root_body,
                    body2=part_model.root_body,
                    relpose=f"{sx} {sy} {z} 1 0 0 0",
                    active="false",
                )

        def reward(self, action: Any = None) -> float:
            return 0.0  # rewards belong to skills, computed from WorldState

        def _check_success(self) -> bool:
            return False

    return SkillchainScene


def _midpoint_pose(spec: ObjectSpec) -> ObjectSpec:
    if not spec.fixed or spec.pose is not None:
        return spec
    p = spec.placement
    return spec.model_copy(update={"pose": (sum(p.x) / 2, sum(p.y) / 2, sum(p.yaw) / 2)})


_UNSTABLE_WARNINGS = (
    int(mujoco.mjtWarning.mjWARN_BADQPOS),
    int(mujoco.mjtWarning.mjWARN_BADQVEL),
    int(mujoco.mjtWarning.mjWARN_BADQACC),
)
"""MuJoCo's warnings of a diverged simulation (it resets the data and counts them)."""


class SceneLike(Protocol):
    """What envs, executors and trainers use of a scene: :class:`Scene` (robosuite and
    MuJoCo), or a stand-in without physics for fast tests of the logic around it."""

    spec: SceneSpec

    def reset(self, rng: np.random.Generator, *, reseeded: bool = False) -> WorldState:
        """Resets the scene from ``rng``; returns the new state."""
        ...

    def step(self, controller_action: np.ndarray) -> WorldState:
        """Applies one controller action for one control step."""
        ...

    @property
    def state(self) -> WorldState:
        """The state after the last reset, step or restore."""
        ...

    def snapshot(self) -> Snapshot:
        """A restorable copy of the current state."""
        ...

    def restore(self, snap: Snapshot) -> WorldState:
        """Restores ``snap``; returns the state it holds."""
        ...

    def render(self, width: int = 320, height: int = 240, camera: str = "frontview") -> np.ndarray:
        """An RGB frame."""
        ...

    def move_object(self, name: str, x: float, y: float, yaw: float) -> WorldState:
        """Stands free object ``name`` upright on the table at ``x, y`` (table frame), at
        rest, out of the hand and out of any weld (a scripted disturbance)."""
        ...

    def close(self) -> None:
        """Frees what the scene holds."""
        ...


class Scene:
    """A built scene: a robosuite env plus the bookkeeping to read and reset it.

    Args:
        spec: What to build.
        render: Build an offscreen renderer (needed for videos; costs memory and time).
        seed: Seed for robosuite's own RNG (joint noise); resets reseed it.
    """

    def __init__(self, spec: SceneSpec, *, render: bool = False, seed: int | None = None) -> None:
        mujoco_log.ensure_routed()  # never MUJOCO_LOG.TXT in the current folder
        robosuite_setup.configure(spec.sim_timestep)
        cls = _scene_env_class()
        self._scratch = objects_lib.scratch_dir()  # generated MJCF of this scene's objects
        noise = {"magnitude": spec.robot_init_noise, "type": "gaussian"}
        try:
            self.env = cls(
                scene_spec=spec,
                workdir=Path(self._scratch.name),
                controller_configs=_controller_config(spec),
                initialization_noise=noise,
                use_camera_obs=False,
                has_renderer=False,
                has_offscreen_renderer=render,
                control_freq=spec.control_freq,
                horizon=10**9,
                ignore_done=True,
                hard_reset=False,
                seed=seed,
            )
        except Exception as exc:  # robosuite raises bare exceptions; give them a type and context
            raise SimulationError(f"could not build scene: {exc}") from exc
        self.spec = spec
        self.render_enabled = render
        # We read the sim through WorldState; robosuite's own observables would be wasted work.
        for name in list(self.env._observables):
            self.env.modify_observable(name, "enabled", False)
        self.env.reset()
        self._resets = 0
        self._bind_model()
        self._state: WorldState | None = None
        self._unstable = False  # the last control step diverged (see :meth:`step`)
        self._pose_control = spec.controller == "OSC_POSE"
        self._no_rotation = np.zeros(3)
        self._home_yaw = self._hand_yaw_at(np.asarray(self.env.robots[0].init_qpos))

    def _bind_model(self) -> None:
        """Caches ids and names of the compiled model (again after every rebuild)."""
        sim = self.env.sim
        self._model = sim.model._model
        if any(o.type in ("cup", "bowl") for o in self.env.objects):
            # A flat container floor on the table gets a single convex contact point otherwise and
            # sinks onto its walls; multi-point convex contacts let it stand (scenes without
            # containers keep MuJoCo's default, which the shipped primitive skills were trained on).
            self._model.opt.enableflags |= mujoco.mjtEnableBit.mjENBL_MULTICCD
        robot = self.env.robots[0]
        self._eef_site = robot.eef_site_id["right"]
        self._gripper_qpos_idx = np.array(robot._ref_gripper_joint_pos_indexes["right"])
        catalogue = self.env.object_models[: len(self.env.objects)]
        self._object_body = {
            o.name: sim.model.body_name2id(m.root_body)
            for o, m in zip(self.env.objects, catalogue, strict=True)
        }
        self._particle_bodies = {
            g.name: np.array(
                [sim.model.body_name2id(f"{g.name}{i}_main") for i in range(g.count)], dtype=np.int64
            )
            for g in self.spec.particles
        }
        self._particle_joints = {
            g.name: [f"{g.name}{i}_joint0" for i in range(g.count)] for g in self.spec.particles
        }
        self._object_names = list(self._object_body)
        self._object_body_ids = np.array(list(self._object_body.values()), dtype=np.int64)
        self._object_joint = {
            o.name: m.joints[0] for o, m in zip(self.env.objects, catalogue, strict=True) if not o.fixed
        }
        # Arm joints by robosuite name, articulations as "<object>/<joint>".
        joint_names = list(robot.robot_joints)
        qpos_idx = list(robot._ref_joint_pos_indexes)
        site_names: list[str] = []
        self._site_ids: list[int] = []
        for o in self.env.objects:
            for joint in CATALOGUE[o.type].joints:
                joint_names.append(f"{o.name}/{joint.name}")
                qpos_idx.append(int(sim.model.get_joint_qpos_addr(f"{o.name}_{joint.name}")))
            for site in o.site_names():  # the catalogue's sites, compiled as "<object>_<site>"
                site_names.append(site)
                self._site_ids.append(sim.model.site_name2id(site.replace("/", "_")))
        self._weld_ids = [
            mujoco.mj_name2id(self._model, mujoco.mjtObj.mjOBJ_EQUALITY, f"connect_{c.part}_{c.to}{c.socket}")
            for c in self.spec.connections
        ]
        self._arm_joints = joint_names
        self._arm_qpos_idx = np.array(qpos_idx)
        self._flows = [self._flow(g) for g in self.spec.particles if g.source is not None]
        self._volumes = container_volumes(list(self.env.objects))
        self._particle_volumes = {g.name: g.ball_volume for g in self.spec.particles}
        self._site_names = site_names
        self.table_top = np.array([0.0, 0.0, self.spec.table.height])
        self._extents = {o.name: np.array(o.half_extents) for o in self.env.objects}
        geom_body = sim.model.geom_bodyid
        fingers = robot.gripper["right"].important_geoms
        # Per geom: 1 if it belongs to the left finger, 2 the right, 0 neither (fast lookups).
        finger_side = np.zeros(sim.model.ngeom, dtype=np.int8)
        for code, side in ((1, "left_finger"), (2, "right_finger")):
            finger_side[[sim.model.geom_name2id(g) for g in fingers[side]]] = code
        self._geom_tables = GeomTables(
            body=[int(b) for b in geom_body],
            body_name=[sim.model.body_id2name(int(b)) for b in geom_body],
            finger_side=finger_side.tolist(),
            object_body=dict(self._object_body),
        )
        self._arm_joint_index = {name: i for i, name in enumerate(self._arm_joints)}
        # Particles touching these are not lost: a container, the robot, other particles.
        prefixes = (robot.robot_model.naming_prefix, robot.gripper["right"].naming_prefix)
        holds = np.array([sim.model.body_id2name(i).startswith(prefixes) for i in range(sim.model.nbody)])
        for ids in self._particle_bodies.values():
            holds[ids] = True
        for o, m in zip(self.env.objects, catalogue, strict=True):
            if o.name in self._volumes:
                holds[[sim.model.body_name2id(b) for b in m.bodies]] = True
        self._holds_particles = holds
        self._warning_counts = sim.data._data.warning.number  # a view: MuJoCo counts into it
        # A rebuild makes a new MjData and new robosuite controllers: bind the fast path anew.
        self._control = FastControl(self.env) if self.spec.controller_impl == "fast" else None

    def _flow(self, group: ParticlesSpec) -> Flow:
        """The reservoir of a particle group that flows from a faucet."""
        sim, faucet = self.env.sim, str(group.source)
        return Flow(
            self._model,
            sim.data._data,
            group,
            self._particle_bodies[group.name],
            int(sim.model.get_joint_qpos_addr(f"{faucet}_{VALVE_JOINT}")),
            int(sim.model.site_name2id(f"{faucet}_spout")),
            park=np.array(sim.data.xpos[self._object_body[faucet]]),
            control_dt=1.0 / self.spec.control_freq,
        )

    # -- episode control -------------------------------------------------------------------

    def reset(self, rng: np.random.Generator, *, reseeded: bool = False) -> WorldState:
        """Resets robot and objects: joint noise and object placement both drawn from ``rng``.

        Args:
            rng: Source of all randomness of the reset.
            reseeded: ``rng`` was just seeded: object variants are redrawn now (a rebuild), so
                that a seeded reset gives the same scene whatever came before it.
        """
        self.env.rng = np.random.default_rng(rng.integers(2**63))
        every = self.spec.resample_every
        varies = any(o.varies for o in self.spec.objects)
        if varies and (reseeded or (every and self._resets % every == 0)):
            self._rebuild(rng)
        self._resets += 1
        self._unstable = False
        self.env.reset()
        self._place_objects(rng)
        self.env.sim.forward()
        return self._refresh()

    def _rebuild(self, rng: np.random.Generator) -> None:
        """Draws new object variants and recompiles the model (a robosuite hard reset)."""
        self._rebuild_with([o.sample(rng) for o in self.spec.objects])

    def _rebuild_with(self, objects: list[ObjectSpec]) -> None:
        self.env.objects = objects
        self.env.hard_reset = True
        try:
            self.env.reset()
        finally:
            self.env.hard_reset = False
        for name in list(self.env._observables):
            self.env.modify_observable(name, "enabled", False)
        self._bind_model()

    @property
    def objects(self) -> list[ObjectSpec]:
        """The objects as currently built (concrete variants)."""
        return list(self.env.objects)

    def _place_objects(self, rng: np.random.Generator) -> None:
        placements = draw_table_placements(self.env.objects, rng)
        for obj in self.env.objects:
            if obj.name not in placements:
                continue
            x, y, yaw = placements[obj.name]
            pos = self.table_top + np.array([x, y, obj.half_height + 0.001])
            quat = np.array([math.cos(yaw / 2), 0.0, 0.0, math.sin(yaw / 2)])
            self.env.sim.data.set_joint_qpos(self._object_joint[obj.name], np.concatenate([pos, quat]))
        for obj in self.env.objects:  # after the table: a bowl or box host has its place by now
            if obj.placement.inside is not None:
                self._place_inside(obj, rng)
            elif obj.placement.on:
                self._place_on(obj, rng)
        for flow in self._flows:
            flow.park()
        for group in self.spec.particles:
            if group.inside is None:
                continue  # water: parked in its faucet above
            host = next(o for o in self.env.objects if o.name == group.inside)
            qpos = self.env.sim.data.get_joint_qpos(self._object_joint[host.name])
            for joint, offset in zip(
                self._particle_joints[group.name],
                particle_offsets(host, group.radius, group.count),
                strict=True,
            ):
                self.env.sim.data.set_joint_qpos(joint, np.concatenate([qpos[:3] + offset, [1.0, 0, 0, 0]]))

    def _place_inside(self, obj: ObjectSpec, rng: np.random.Generator) -> None:
        """Stands ``obj`` on its host's floor, offset in the host's frame (hosts are upright)."""
        host = next(o for o in self.env.objects if o.name == obj.placement.inside)
        data = self.env.sim.data
        if host.fixed:  # a cabinet's drawer or floor, a rack's plate
            site = "inside" if host.type == "drawer_cabinet" else FLOOR_SITE
            floor = np.array(data.site_xpos[self.env.sim.model.site_name2id(f"{host.name}_{site}")])
        else:  # a bowl, already on the table
            pos = data.get_joint_qpos(self._object_joint[host.name])[:3]
            floor = pos - np.array([0.0, 0.0, host.half_height - host.floor_thickness])
        w, _, _, z = data.xquat[self._object_body[host.name]]
        host_yaw = 2.0 * math.atan2(z, w)
        p = obj.placement
        dx, dy = rng.uniform(*p.x), rng.uniform(*p.y)
        c, s_ = math.cos(host_yaw), math.sin(host_yaw)
        pos = floor + np.array([c * dx - s_ * dy, s_ * dx + c * dy, obj.half_height + 0.001])
        yaw = host_yaw + rng.uniform(*p.yaw)
        quat = np.array([math.cos(yaw / 2), 0.0, 0.0, math.sin(yaw / 2)])
        data.set_joint_qpos(self._object_joint[obj.name], np.concatenate([pos, quat]))

    def _place_on(self, obj: ObjectSpec, rng: np.random.Generator) -> None:
        """Stands ``obj`` on the top of one of its ``on:`` boxes (already on the table)."""
        name, dx, dy, dyaw = draw_on_box(obj, obj.placement.on, rng)
        host = next(o for o in self.env.objects if o.name == name)
        data = self.env.sim.data
        top = data.get_joint_qpos(self._object_joint[name])[:3] + np.array([0.0, 0.0, host.half_height])
        w, _, _, z = data.xquat[self._object_body[name]]
        host_yaw = 2.0 * math.atan2(z, w)
        c, s_ = math.cos(host_yaw), math.sin(host_yaw)
        pos = top + np.array([c * dx - s_ * dy, s_ * dx + c * dy, obj.half_height + 0.001])
        yaw = host_yaw + dyaw
        quat = np.array([math.cos(yaw / 2), 0.0, 0.0, math.sin(yaw / 2)])
        data.set_joint_qpos(self._object_joint[obj.name], np.concatenate([pos, quat]))

    def full_action(self, controller_action: np.ndarray) -> np.ndarray:
        """The controller's whole action vector that :meth:`step` would apply now for
        ``controller_action``: in an OSC_POSE scene a 4-vector gets the rotation that holds the
        hand upright (``hold_upright``) or none. A flat learner acts in this space, so an
        oracle's 4-vector is recorded as this.

        Raises:
            SimulationError: An action of another length than the controller's (or 4).
        """
        if self._pose_control and len(controller_action) == 4:
            rotation = self._upright_rotation() if self.spec.hold_upright else self._no_rotation
            return np.concatenate([controller_action[:3], rotation, controller_action[3:]])
        if len(controller_action) != self.action_dim:
            raise SimulationError(
                f"controller action of length {len(controller_action)}; {self.spec.controller} takes "
                f"{self.action_dim}"
            )
        return controller_action

    def step(self, controller_action: np.ndarray) -> WorldState:
        """Applies one controller action for one control step.

        Args:
            controller_action: ``[dx, dy, dz, gripper]``, or with an OSC_POSE controller
                ``[dx, dy, dz, rx, ry, rz, gripper]`` (axis-angle rotation); a 4-vector in an
                OSC_POSE scene rotates by nothing. All in [-1, 1].
        """
        controller_action = self.full_action(controller_action)
        before = self._instabilities()
        if self._control is not None:
            self._control.step(controller_action)
        else:
            self.env.step(controller_action)
        # MuJoCo resets a diverged simulation and counts it: the step's state is not physics.
        self._unstable = self._instabilities() > before
        if any([flow.advance() for flow in self._flows]):
            self.env.sim.forward()  # a particle just left a spout: its pose is new
        state = self._refresh()
        if self._weld_ids and self._connect(state):
            self.env.sim.forward()
            state = self._refresh()  # only when a weld was just switched on
        return state

    def _instabilities(self) -> int:
        """How often MuJoCo has found the simulation unstable since the last reset: NaN, inf or
        huge values in qpos, qvel or qacc (``mjWARN_BADQPOS``/``BADQVEL``/``BADQACC``)."""
        counts = self._warning_counts
        return int(
            counts[_UNSTABLE_WARNINGS[0]] + counts[_UNSTABLE_WARNINGS[1]] + counts[_UNSTABLE_WARNINGS[2]]
        )

    def _hand_yaw_at(self, arm_qpos: np.ndarray) -> float:
        """The hand's yaw with the arm at ``arm_qpos`` (forward kinematics only; the sim's
        state is left as it was)."""
        robot = self.env.robots[0]
        data = self.env.sim.data._data
        idx = np.asarray(robot._ref_joint_pos_indexes)
        saved = data.qpos[idx].copy()
        data.qpos[idx] = arm_qpos
        mujoco.mj_kinematics(self._model, data)
        yaw = _yaw_of(data.site_xmat[self._eef_site].reshape(3, 3)[:, 0])
        data.qpos[idx] = saved
        mujoco.mj_forward(self._model, data)
        return yaw

    def _upright_rotation(self) -> np.ndarray:
        """The rotation action (axis-angle, ``_ROTATION_PER_UNIT`` rad per unit) that turns the
        hand half-way back to straight down (about a horizontal axis) and half-way back to the
        robot's home yaw (about the vertical). The yaw matters as much as the tilt: left to
        drift, it winds the wrist towards its joint limits over a chain (in the kitchen, joint 7
        from 0.8 to 2.6 rad by the time pour starts), and a pour then has no room to tip."""
        approach = self.state.eef.z_axis
        down = np.array([0.0, 0.0, -1.0])
        axis = np.cross(approach, down)
        sin, cos = float(np.linalg.norm(axis)), float(approach @ down)
        # Half the error each step, so it never overshoots.
        tilt = 0.5 * math.atan2(sin, cos) * axis / sin if sin > 1e-9 else self._no_rotation
        error = math.remainder(self._home_yaw - _yaw_of(self.state.eef.x_axis), math.tau)
        yaw = np.array([0.0, 0.0, 0.5 * error])
        return np.asarray(np.clip((tilt + yaw) / ROTATION_SCALE, -1.0, 1.0))

    def _connect(self, state: WorldState) -> bool:
        """Switches on the weld of every connection whose part sits in its socket, aligned."""
        data = self.env.sim.data._data
        made = False
        for c, weld in zip(self.spec.connections, self._weld_ids, strict=True):
            if data.eq_active[weld]:
                continue
            bottom = state.objects[c.part].pos - state.extents[c.part][2] * state.up_axis(c.part)
            gap = float(np.linalg.norm(bottom - state.sites[f"{c.to}/socket{c.socket}"]))
            aligned = float(state.up_axis(c.part) @ state.up_axis(c.to)) > c.min_cos
            if (
                gap < c.distance
                and aligned
                and (c.max_yaw_deg is None or state.yaw_between(c.part, c.to) <= c.max_yaw_deg)
            ):
                data.eq_active[weld] = 1
                made = True
        return made

    @property
    def state(self) -> WorldState:
        """The WorldState after the last reset, step or restore."""
        if self._state is None:
            raise SimulationError("scene has no state yet; call reset() first")
        return self._state

    @property
    def action_dim(self) -> int:
        """Size of the controller's action vector."""
        return int(self.env.action_dim)

    # -- snapshots -------------------------------------------------------------------------

    def snapshot(self) -> Snapshot:
        """A restorable copy of the current physics and controller state (and object variants)."""
        snap = snapshots.take(self.env)
        objects = tuple(o.model_dump(mode="json") for o in self.env.objects)
        return dataclasses.replace(snap, objects=objects, flows=tuple(f.state() for f in self._flows))

    def restore(self, snap: Snapshot) -> WorldState:
        """Restores ``snap`` and returns the state it holds (rebuilding for other variants)."""
        if snap.objects and list(snap.objects) != [o.model_dump(mode="json") for o in self.env.objects]:
            self._rebuild_with([ObjectSpec.model_validate(o) for o in snap.objects])
        for flow, state in zip(self._flows, snap.flows, strict=True):
            flow.restore(state)
        snapshots.restore(self.env, snap)
        self._unstable = False
        return self._refresh()

    # -- reading ---------------------------------------------------------------------------

    def _refresh(self) -> WorldState:
        data = self.env.sim.data._data  # raw MjData: robosuite's wrapper adds a lookup per access
        # One fancy-indexed copy per array; the per-object poses are views into it.
        bodies = self._object_body_ids
        pos, quat, vel = data.xpos[bodies], data.xquat[bodies], data.cvel[bodies, 3:]
        objects = {n: Pose(pos=pos[i], quat=quat[i]) for i, n in enumerate(self._object_names)}
        object_vel = {n: vel[i] for i, n in enumerate(self._object_names)}
        table = ContactTable(data.contact.geom.copy(), self._geom_tables)
        eef_quat = np.empty(4)
        mujoco.mju_mat2Quat(eef_quat, data.site_xmat[self._eef_site])
        vel6 = np.empty(6)
        mujoco.mj_objectVelocity(self._model, data, mujoco.mjtObj.mjOBJ_SITE, self._eef_site, vel6, 0)
        self._state = WorldState(
            step=int(self.env.timestep),
            eef=Pose(pos=data.site_xpos[self._eef_site].copy(), quat=eef_quat),
            eef_vel=vel6[3:],
            gripper_qpos=data.qpos[self._gripper_qpos_idx],
            objects=objects,
            object_vel=object_vel,
            joints=ArrayMapping(data.qpos[self._arm_qpos_idx], self._arm_joint_index),
            contacts=BodyContacts(table),
            finger_contacts=FingerContacts(table),
            table_top=self.table_top,
            extents=self._extents,
            particles={g: data.xpos[ids] for g, ids in self._particle_bodies.items()},
            sites=dict(zip(self._site_names, data.site_xpos[self._site_ids], strict=True))
            if self._site_ids
            else {},
            sim_unstable=self._unstable,
            volumes=self._volumes,
            particle_volumes=self._particle_volumes,
            # Nothing to decode in a scene without particles (most): no view built per step.
            particles_grounded=GroundedParticles(
                table,
                self._particle_bodies,
                self._holds_particles,
                {f.group.name: f.released for f in self._flows},
            )
            if self._particle_bodies
            else {},
            connections=frozenset(
                frozenset((c.part, c.to))
                for c, weld in zip(self.spec.connections, self._weld_ids, strict=True)
                if data.eq_active[weld]
            ),
        )
        return self._state

    def move_object(self, name: str, x: float, y: float, yaw: float) -> WorldState:
        """Stands free object ``name`` upright on the table at ``x, y`` (table frame, m) with
        ``yaw``, at rest, its welds switched off: a part knocked off, or pulled out of the hand
        (the fingers stay as they were and close on nothing).

        Raises:
            SimulationError: ``name`` is not a free object of the scene.
        """
        obj = next((o for o in self.env.objects if o.name == name), None)
        if obj is None or obj.fixed:
            raise SimulationError(f"move_object: {name!r} is not a free object of the scene")
        data = self.env.sim.data
        for c, weld in zip(self.spec.connections, self._weld_ids, strict=True):
            if name in (c.part, c.to):
                data._data.eq_active[weld] = 0
        pos = self.table_top + np.array([x, y, obj.half_height + 0.001])
        quat = np.array([math.cos(yaw / 2), 0.0, 0.0, math.sin(yaw / 2)])
        joint = self._object_joint[name]
        data.set_joint_qpos(joint, np.concatenate([pos, quat]))
        data.set_joint_qvel(joint, np.zeros(6))
        self.env.sim.forward()
        return self._refresh()

    def body_name(self, obj: str) -> str:
        """The MuJoCo body name of object ``obj`` (as used in contacts)."""
        return str(self.env.sim.model.body_id2name(self._object_body[obj]))

    def render(self, width: int = 320, height: int = 240, camera: str = "frontview") -> np.ndarray:
        """An RGB frame from ``camera`` (needs ``render=True`` at construction)."""
        if not self.render_enabled:
            raise SimulationError("scene was built without a renderer; pass render=True")
        frame = self.env.sim.render(width=width, height=height, camera_name=camera)
        return np.ascontiguousarray(frame[::-1])

    def close(self) -> None:
        """Frees the simulator, any renderer and the generated MJCF files."""
        self.env.close()
        self._scratch.cleanup()


def _yaw_of(hand_x: np.ndarray) -> float:
    """Heading (rad) of the hand's x axis projected on the horizontal plane."""
    return math.atan2(float(hand_x[1]), float(hand_x[0]))
