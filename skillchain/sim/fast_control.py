"""Our own operational-space arm controller and gripper, for a robosuite scene's control step.

robosuite 1.5.2 runs its controller through a chain of Python objects on every physics
substep (``robot.control`` → composite controller → ``OSC.run_controller``), rereading names,
rebuilding the full mass matrix and recomputing action limits each time: about 72% of a
``SkillEnv`` step. :class:`FastControl` computes the same control law from the same numbers:

- once per control step: the goal (from the hand's pose after the first substep's
  ``mj_step1``, as robosuite's "achieved" goal mode does), the gripper's command and the
  controller's frame, which is fixed for a fixed-base arm;
- on every substep: the hand's Jacobian (from the hinge axes), the arm's block of the mass matrix
  read straight from MuJoCo's sparse ``qM``, and one compiled kernel for the rest.

The arithmetic follows robosuite's line by line (the same inverses, pseudo-inverses and the
same order of products), so the torques agree to rounding and the trajectories are the same.
robosuite still builds the model, resets the robot and holds the controller's state (its goal
and the gripper's command), so snapshots and soft resets work unchanged with either path.
"""

from __future__ import annotations

from typing import Any

import mujoco
import numba
import numpy as np

from skillchain.errors import SimulationError

SUPPORTED_ROBOTS = ("Panda",)
"""Robots whose arm and gripper :class:`FastControl` drives: one arm of hinge joints on a fixed
base (its mount neither moves nor turns, so the controller's frame is read once per step and
robosuite's base-velocity terms are zero)."""
SUPPORTED_CONTROLLERS = ("OSC_POSITION", "OSC_POSE")
"""Arm controller types :class:`FastControl` implements."""

_NULLSPACE_KP = 10.0
"""robosuite's ``nullspace_torques`` default joint gain (critically damped)."""


@numba.njit(cache=True)
def _cholesky(a: np.ndarray) -> tuple[np.ndarray, bool]:
    """Lower Cholesky factor of a symmetric matrix; False if it is not safely positive definite."""
    n = a.shape[0]
    low = np.zeros((n, n))
    scale = 0.0
    for i in range(n):
        scale = max(scale, abs(a[i, i]))
    for j in range(n):
        d = a[j, j]
        for k in range(j):
            d -= low[j, k] * low[j, k]
        if not d > 1e-12 * scale:  # near-singular: the caller takes robosuite's pseudo-inverse
            return low, False
        low[j, j] = np.sqrt(d)
        for i in range(j + 1, n):
            v = a[i, j]
            for k in range(j):
                v -= low[i, k] * low[j, k]
            low[i, j] = v / low[j, j]
    return low, True


@numba.njit(cache=True)
def _cho_solve(low: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Solves ``L Lᵀ x = b`` for every column of ``b``."""
    n, m = b.shape
    x = b.copy()
    for c in range(m):
        for i in range(n):
            v = x[i, c]
            for k in range(i):
                v -= low[i, k] * x[k, c]
            x[i, c] = v / low[i, i]
        for i in range(n - 1, -1, -1):
            v = x[i, c]
            for k in range(i + 1, n):
                v -= low[k, i] * x[k, c]
            x[i, c] = v / low[i, i]
    return x


@numba.njit(cache=True)
def _spd_inverse(a: np.ndarray) -> np.ndarray:
    """Inverse of a symmetric positive definite matrix, else robosuite's pseudo-inverse."""
    low, ok = _cholesky(a)
    if ok:
        return _cho_solve(low, np.eye(a.shape[0]))
    return np.ascontiguousarray(np.linalg.pinv(a))


@numba.njit(cache=True)
def osc_torques(
    mass: np.ndarray,
    jac: np.ndarray,
    vel: np.ndarray,
    pos_error: np.ndarray,
    desired_ori: np.ndarray,
    ref_ori: np.ndarray,
    gains: np.ndarray,
    joint_pos: np.ndarray,
    joint_vel: np.ndarray,
    posture: np.ndarray,
    bias: np.ndarray,
) -> np.ndarray:
    """Joint torques of robosuite's OSC (position and orientation uncoupled, fixed impedance).

    The same law as robosuite's ``OSC.run_controller`` with ``opspace_matrices`` and
    ``nullspace_torques``, reorganised so no matrix is inverted explicitly:
    ``M⁻¹Jᵀ`` is one Cholesky solve, the position and orientation blocks of ``J M⁻¹ Jᵀ`` are
    sub-blocks of the full one, and the null-space term ``Nᵀ M y`` equals
    ``M y − Jᵀ Λ J y`` (``Jbarᵀ M = Λ J``).

    Args:
        mass: The arm's block of the joint-space mass matrix (n × n).
        jac: The hand site's Jacobian, position rows then rotation rows (6 × n).
        vel: The hand's linear then angular velocity (its frame, the arm's mount, is fixed).
        pos_error: Goal position minus the hand's position (world frame).
        desired_ori: Goal orientation (world frame, 3 × 3).
        ref_ori: The hand's orientation (3 × 3).
        gains: ``kp`` (6) then ``kd`` (6), position then orientation.
        joint_pos: Arm joint positions.
        joint_vel: Arm joint velocities.
        posture: Joint positions the null-space term pulls towards.
        bias: Gravity, Coriolis and centrifugal forces on the arm's joints (``qfrc_bias``).

    Returns:
        Torques before actuator clipping.
    """
    wrench_goal = np.empty(6)
    ori_error = 0.5 * (
        np.cross(ref_ori[0:3, 0], desired_ori[0:3, 0])
        + np.cross(ref_ori[0:3, 1], desired_ori[0:3, 1])
        + np.cross(ref_ori[0:3, 2], desired_ori[0:3, 2])
    )
    for r in range(3):
        wrench_goal[r] = pos_error[r] * gains[r] + (-vel[r]) * gains[6 + r]
        wrench_goal[3 + r] = ori_error[r] * gains[3 + r] + (-vel[3 + r]) * gains[9 + r]
    low, ok = _cholesky(mass)
    if ok:
        minv_jt = _cho_solve(low, np.ascontiguousarray(jac.T))
    else:
        minv_jt = np.dot(np.linalg.inv(mass), np.ascontiguousarray(jac.T))
    task_inv = np.dot(jac, minv_jt)
    lam_full = _spd_inverse(task_inv)
    lam_pos = _spd_inverse(np.ascontiguousarray(task_inv[0:3, 0:3]))
    lam_ori = _spd_inverse(np.ascontiguousarray(task_inv[3:6, 3:6]))
    wrench = np.concatenate((np.dot(lam_pos, wrench_goal[0:3]), np.dot(lam_ori, wrench_goal[3:6])))
    kv = np.sqrt(_NULLSPACE_KP) * 2
    y = _NULLSPACE_KP * (posture - joint_pos) - kv * joint_vel
    wrench -= np.dot(lam_full, np.dot(jac, y))
    return np.dot(wrench, jac) + bias + np.dot(mass, y)  # wrench·J is Jᵀ·wrench, on C-order arrays


@numba.njit(cache=True)
def _substep(
    qm: np.ndarray,
    mass_idx: np.ndarray,
    xaxis: np.ndarray,
    xanchor: np.ndarray,
    joints: np.ndarray,
    dofs: np.ndarray,
    qpos_idx: np.ndarray,
    qpos: np.ndarray,
    qvel: np.ndarray,
    qfrc_bias: np.ndarray,
    site_xpos: np.ndarray,
    site_xmat: np.ndarray,
    site: int,
    goal: np.ndarray,
    gains: np.ndarray,
    posture: np.ndarray,
) -> np.ndarray:
    """:func:`osc_torques` with its inputs gathered from MuJoCo's arrays, in one compiled call.

    The hand's Jacobian is built from the arm's hinge axes and anchors (``xaxis``,
    ``xanchor``): column ``j`` is ``axis_j × (site − anchor_j)`` for position and ``axis_j``
    for rotation, what ``mj_jacSite`` returns for hinge joints (to 1e-16 here).

    Args:
        goal: The goal position (3) then orientation matrix (9), world frame.
        site: Index of the hand's site; the other arguments are MuJoCo's arrays, the arm's
            joint, dof and qpos indexes, and :func:`osc_torques`'s constants.
    """
    n = dofs.shape[0]
    mass = np.empty((n, n))
    jac = np.empty((6, n))
    vel = np.zeros(6)
    joint_pos, joint_vel, bias = np.empty(n), np.empty(n), np.empty(n)
    p = site_xpos[site]
    for a in range(n):
        d = dofs[a]
        for b in range(n):
            mass[a, b] = qm[mass_idx[a, b]]
        axis, anchor = xaxis[joints[a]], xanchor[joints[a]]
        r0, r1, r2 = p[0] - anchor[0], p[1] - anchor[1], p[2] - anchor[2]
        jac[0, a] = axis[1] * r2 - axis[2] * r1
        jac[1, a] = axis[2] * r0 - axis[0] * r2
        jac[2, a] = axis[0] * r1 - axis[1] * r0
        for r in range(3):
            jac[3 + r, a] = axis[r]
        joint_pos[a] = qpos[qpos_idx[a]]
        joint_vel[a] = qvel[d]
        bias[a] = qfrc_bias[d]
    for r in range(6):  # the hand's velocity: J q̇ over the arm's dofs (no other dof moves it)
        for a in range(n):
            vel[r] += jac[r, a] * joint_vel[a]
    return osc_torques(
        mass,
        jac,
        vel,
        goal[0:3] - p,
        goal[3:12].copy().reshape(3, 3),
        site_xmat[site].copy().reshape(3, 3),
        gains,
        joint_pos,
        joint_vel,
        posture,
        bias,
    )


@numba.njit(cache=True)
def _apply(
    args: tuple[Any, ...],
    goal: np.ndarray,
    gains: np.ndarray,
    posture: np.ndarray,
    ctrl: np.ndarray,
    actuators: np.ndarray,
    low: np.ndarray,
    high: np.ndarray,
) -> None:
    """One substep's control: :func:`_substep`'s torques, clipped to the actuators' range,
    written into ``ctrl``."""
    torques = _substep(*args, goal, gains, posture)  # type: ignore[call-arg]
    for a in range(actuators.shape[0]):
        ctrl[actuators[a]] = min(max(torques[a], low[a]), high[a])


def _clip(x: np.ndarray, low: np.ndarray | float, high: np.ndarray | float) -> np.ndarray:
    """``np.clip`` without its dispatch overhead (the same values: no arithmetic is done)."""
    return np.minimum(np.maximum(x, low), high)


def _mass_block_index(model: Any, dofs: np.ndarray) -> np.ndarray:
    """Indexes into MuJoCo's sparse ``qM`` of the dense block ``M[dofs][:, dofs]``.

    ``qM`` stores, from ``dof_Madr[i]`` on, ``M[i, i]`` and then ``M[i, j]`` for each ancestor
    ``j`` of ``i`` in turn (walking ``dof_parentid``). An arm is a chain, so every pair is there.
    """
    where: dict[tuple[int, int], int] = {}
    for i in map(int, dofs):
        j, k = i, 0
        while j >= 0:
            where[(i, j)] = where[(j, i)] = int(model.dof_Madr[i]) + k
            j, k = int(model.dof_parentid[j]), k + 1
    try:
        return np.array([[where[(int(i), int(j))] for j in dofs] for i in dofs], dtype=np.int64)
    except KeyError as exc:
        raise SimulationError(f"arm dofs {exc} are not on one chain; cannot read their mass block") from None


class FastControl:
    """Runs one control step of a robosuite scene (fixed-base arm with OSC, and its gripper).

    Args:
        env: The robosuite env of a :class:`~skillchain.sim.scene.Scene`, already reset.

    Raises:
        SimulationError: A robot or controller configuration it does not implement.
    """

    def __init__(self, env: Any) -> None:
        robot = env.robots[0]
        if len(env.robots) != 1 or robot.name not in SUPPORTED_ROBOTS:
            raise SimulationError(f"controller_impl fast supports one {' or '.join(SUPPORTED_ROBOTS)} robot")
        arm = robot.composite_controller.part_controllers["right"]
        if arm.name not in SUPPORTED_CONTROLLERS or arm.impedance_mode != "fixed":
            raise SimulationError(
                f"controller_impl fast supports {', '.join(SUPPORTED_CONTROLLERS)} with fixed impedance, "
                f"not {arm.name} ({arm.impedance_mode})"
            )
        if arm.interpolator_pos is not None or arm.interpolator_ori is not None or not arm.uncoupling:
            raise SimulationError(
                "controller_impl fast supports OSC without interpolators, pos/ori uncoupled"
            )
        if arm.input_type != "delta" or arm.input_ref_frame != "base" or not arm.lite_physics:
            raise SimulationError("controller_impl fast supports delta OSC actions in the base frame")
        grip = robot.composite_controller.part_controllers["right_gripper"]
        symmetric = [
            np.allclose(c.input_max, -c.input_min) and np.allclose(c.output_max, -c.output_min)
            for c in (arm, grip)
        ]
        grip_identity = np.allclose(grip.output_max, grip.input_max)  # its scaling maps ±1 to ±1
        if (
            not all(symmetric)
            or not grip_identity
            or grip.interpolator is not None
            or not grip.use_action_scaling
        ):
            raise SimulationError(
                "controller_impl fast supports symmetric action ranges, an unscaled gripper, no interpolator"
            )
        self._env = env
        self._robot = robot
        sim = env.sim
        self._model, self._data = sim.model._model, sim.data._data
        self._substeps = int(env.control_timestep / env.model_timestep)
        self._dofs = np.asarray(arm.qvel_index, dtype=np.int64)
        self._qpos_idx = np.asarray(arm.qpos_index, dtype=np.int64)
        self._mass_idx = _mass_block_index(self._model, self._dofs)
        self._joints = np.asarray(self._model.dof_jntid[self._dofs], dtype=np.int64)
        if np.any(self._model.jnt_type[self._joints] != mujoco.mjtJoint.mjJNT_HINGE):
            raise SimulationError("controller_impl fast supports arms of hinge joints")
        self._site = int(sim.model.site_name2id(arm.ref_name))
        self._center = int(sim.model.site_name2id(f"{arm.naming_prefix}{arm.part_name}_center"))
        self._arm_act = np.asarray(robot._ref_actuators_indexes_dict["right"], dtype=np.int64)
        self._grip_act = np.asarray(robot._ref_actuators_indexes_dict["right_gripper"], dtype=np.int64)
        ctrlrange = self._model.actuator_ctrlrange
        self._arm_lo, self._arm_hi = ctrlrange[self._arm_act, 0].copy(), ctrlrange[self._arm_act, 1].copy()
        self._grip_lo, self._grip_hi = (
            ctrlrange[self._grip_act, 0].copy(),
            ctrlrange[self._grip_act, 1].copy(),
        )
        self._gains = np.concatenate([np.asarray(arm.kp, dtype=float), np.asarray(arm.kd, dtype=float)])
        self._rotate = bool(arm.use_ori)
        self._action_dim = 6 if self._rotate else 3
        # robosuite's action scaling, ``(clip(a) - mid_in) * scale + mid_out``, with the
        # symmetric ranges it is built with here (checked above).
        self._in_lo, self._in_hi = (
            np.asarray(arm.input_min, dtype=float),
            np.asarray(arm.input_max, dtype=float),
        )
        self._out_scale = np.abs(arm.output_max - arm.output_min) / np.abs(arm.input_max - arm.input_min)
        grip_ctrl = robot.composite_controller.part_controllers["right_gripper"]
        self._grip_bias = 0.5 * (grip_ctrl.actuator_max + grip_ctrl.actuator_min)
        self._grip_weight = 0.5 * (grip_ctrl.actuator_max - grip_ctrl.actuator_min)
        self._finger_step = np.array([-1.0, 1.0]) * robot.gripper["right"].speed
        # MjData's arrays are views into memory that lives as long as the data; fetching them
        # once saves a binding lookup each per substep.
        data = self._data
        self._static = (
            data.qM,
            self._mass_idx,
            data.xaxis,
            data.xanchor,
            self._joints,
            self._dofs,
            self._qpos_idx,
            data.qpos,
            data.qvel,
            data.qfrc_bias,
            data.site_xpos,
            data.site_xmat,
            self._site,
        )

    # -- once per control step ---------------------------------------------------------------

    @property
    def _arm(self) -> Any:
        """robosuite's arm controller, which holds the goal. Looked up on every use: each
        robosuite reset builds the robot's controllers anew."""
        return self._robot.composite_controller.part_controllers["right"]

    def _frame(self) -> tuple[np.ndarray, np.ndarray]:
        """The controller's frame (the arm's mount), as robosuite's ``update_state`` reads it."""
        data = self._data
        return np.array(data.site_xpos[self._center]), np.array(data.site_xmat[self._center].reshape(3, 3))

    def _set_goal(self, action: np.ndarray, ref_pos: np.ndarray, ref_ori: np.ndarray) -> None:
        """robosuite's ``OSC.set_goal`` in "achieved" mode, from the hand's pose: the goal is
        the hand's pose in the controller's frame, moved by the scaled action. The same
        products of 4×4 poses as robosuite's, so the goal is bit for bit its. It is kept on
        robosuite's controller, so snapshots hold it."""
        arm = self._arm
        scaled = _clip(action[: self._action_dim], self._in_lo, self._in_hi) * self._out_scale
        origin_inv = np.zeros((4, 4))  # transform_utils.pose_inv(make_pose(origin))
        origin_inv[:3, :3] = arm.origin_ori.T
        origin_inv[:3, 3] = -origin_inv[:3, :3].dot(arm.origin_pos)
        origin_inv[3, 3] = 1.0
        eef = np.zeros((4, 4))
        eef[:3, :3], eef[:3, 3], eef[3, 3] = ref_ori, ref_pos, 1.0
        hand = np.eye(4)
        hand[:3, 3] = ref_pos
        arm.goal_pos = origin_inv.dot(hand)[:3, 3] + scaled[0:3]
        eef_in_origin = origin_inv.dot(eef)[:3, :3]
        if self._rotate:
            import robosuite.utils.transform_utils as T

            arm.goal_ori = np.dot(T.quat2mat(T.axisangle2quat(scaled[3:6])), eef_in_origin)
        else:  # robosuite multiplies by the identity, which changes no bit
            arm.goal_ori = eef_in_origin

    def _gripper_command(self, action: np.ndarray) -> np.ndarray:
        """robosuite's Panda gripper: the finger command moves ``speed`` per step towards the
        action's sign (robosuite's gripper object keeps it), then maps onto the actuators'
        range."""
        gripper = self._robot.gripper["right"]
        command = _clip(gripper.current_action + self._finger_step * np.sign(action), -1.0, 1.0)
        gripper.current_action = command
        return np.asarray(_clip(self._grip_bias + self._grip_weight * command, self._grip_lo, self._grip_hi))

    # -- every substep ---------------------------------------------------------------------

    def arm_torques(self, goal: np.ndarray, posture: np.ndarray | None = None) -> np.ndarray:
        """The OSC torques for the current substep (after ``mj_step1``), before clipping.

        Args:
            goal: The goal position then orientation matrix, world frame (12 values).
            posture: The null-space term's joint target (default: the controller's).
        """
        if posture is None:
            posture = np.asarray(self._arm.initial_joint, dtype=float)
        return _substep(*self._static, goal, self._gains, posture)

    def _cached_torques(self, goal: np.ndarray) -> np.ndarray:
        """The torques from the kinematics robosuite's controller cached at its last forced
        update, as robosuite uses them for the first substep after a reset."""
        arm = self._arm
        return osc_torques(
            np.asarray(arm.mass_matrix, dtype=float),
            np.vstack([arm.J_pos, arm.J_ori]),
            np.concatenate([arm.ref_pos_vel, arm.ref_ori_vel]),
            goal[0:3] - arm.ref_pos,
            goal[3:12].reshape(3, 3),
            np.ascontiguousarray(arm.ref_ori_mat),
            self._gains,
            np.asarray(arm.joint_pos, dtype=float),
            np.asarray(arm.joint_vel, dtype=float),
            np.asarray(arm.initial_joint, dtype=float),
            np.array(self._data.qfrc_bias[self._dofs]),
        )

    def goal(self) -> np.ndarray:
        """The controller's goal in the world frame: position (3), then orientation matrix (9)."""
        arm = self._arm
        return np.concatenate(
            [
                arm.origin_pos + np.dot(arm.origin_ori, arm.goal_pos),
                np.dot(arm.origin_ori, arm.goal_ori).ravel(),
            ]
        )

    def against_robosuite(self) -> tuple[np.ndarray, np.ndarray]:
        """Our torques and robosuite's own controller's for the current state and goal (both
        before clipping), to check that the two agree; leaves the simulation as it was."""
        arm = self._arm
        mujoco.mj_forward(self._model, self._data)
        arm.update(force=True)
        theirs = np.array(arm.run_controller())
        return self.arm_torques(self.goal()), theirs

    def step(self, action: np.ndarray) -> None:
        """One control step: ``action`` is the robosuite action (arm part, then the gripper)."""
        model, data, arm = self._model, self._data, self._arm
        action = np.asarray(action, dtype=float)
        mujoco.mj_step1(model, data)
        arm.update_origin(*self._frame())
        # robosuite refreshes its cached kinematics only once a control call has used them;
        # after a reset the first call still sees those of the reset's own forced update.
        cached = not arm.new_update
        ref_pos = arm.ref_pos if cached else np.array(data.site_xpos[self._site])
        ref_ori = arm.ref_ori_mat if cached else np.array(data.site_xmat[self._site].reshape(3, 3))
        self._set_goal(action, ref_pos, ref_ori)
        goal = self.goal()
        ctrl = data.ctrl
        ctrl[self._grip_act] = self._gripper_command(action[self._action_dim :])
        arm_act, lo, hi = self._arm_act, self._arm_lo, self._arm_hi
        posture = np.asarray(arm.initial_joint, dtype=float)
        static, gains = self._static, self._gains
        for i in range(self._substeps):
            if i:
                mujoco.mj_step1(model, data)
            if i == 0 and cached:
                ctrl[arm_act] = _clip(self._cached_torques(goal), lo, hi)
            else:
                _apply(static, goal, gains, posture, ctrl, arm_act, lo, hi)
            mujoco.mj_step2(model, data)
        arm.new_update = True
        self._env.timestep += 1
        self._env.cur_time += self._env.control_timestep
