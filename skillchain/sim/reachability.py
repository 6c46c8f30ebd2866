"""Where the arm can put its hand pointing down: a map computed once, read without a simulator.

``python -m skillchain.sim.reachability`` solves the Panda's inverse kinematics (damped least
squares within the joint limits, hand at its home orientation: pointing down, home yaw) on a
grid of points in the robot base's frame and writes :data:`MAP_FILE`, shipped with the package.
Task validation reads it: a point is *reachable* when every grid height of the column a skill
uses over it (from just above an object's top to the approach height above it) is.

The base frame moves with the table: robosuite stands the robot ``0.16 m + table length / 2``
behind the table's centre (``base_xpos_offset``), on the floor, whatever the table's height;
:meth:`ReachMap.to_base` converts a point given relative to the table top.
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

MAP_FILE = Path(__file__).with_name("reach_map.json")
"""The shipped map (regenerate with ``python -m skillchain.sim.reachability``)."""
BASE_BEHIND_TABLE = 0.16
"""robosuite's Panda stands this far plus half the table's length behind the table centre (m)."""
POS_TOL = 0.005  # an IK solution within 5 mm …
ROT_TOL_DEG = 5.0  # … and 5° of the target orientation counts as reached


@dataclass(frozen=True)
class ReachMap:
    """Reachability of the grip site, hand pointing down, on a grid in the robot base's frame.

    Attributes:
        xs, ys, zs: Grid coordinates (m) in the base frame (x forward, z up from the base).
        reachable: ``[z][y][x]`` booleans.
        base_height: Height of the base frame's origin above the floor (m).
    """

    xs: np.ndarray
    ys: np.ndarray
    zs: np.ndarray
    reachable: np.ndarray
    base_height: float

    @classmethod
    def load(cls, path: Path = MAP_FILE) -> ReachMap:
        """Reads a map written by :func:`compute_map`."""
        data = json.loads(path.read_text())
        return cls(
            np.array(data["xs"]),
            np.array(data["ys"]),
            np.array(data["zs"]),
            np.array(data["reachable"], dtype=bool),
            float(data["base_height"]),
        )

    def to_base(
        self, table_xy: Sequence[float], above_table: float, table_size: Sequence[float], table_height: float
    ) -> np.ndarray:
        """A point given relative to the table top's centre, in the base frame."""
        base_x = -BASE_BEHIND_TABLE - table_size[0] / 2
        return np.array([table_xy[0] - base_x, table_xy[1], table_height + above_table - self.base_height])

    def reaches(self, point: np.ndarray) -> bool:
        """Whether the grid cell nearest ``point`` (base frame) is reachable; outside the grid:
        no."""
        idx = []
        for axis, v in zip((self.xs, self.ys, self.zs), point, strict=True):
            step = axis[1] - axis[0]
            k = round(float((v - axis[0]) / step))
            if not 0 <= k < len(axis):
                return False
            idx.append(k)
        return bool(self.reachable[idx[2], idx[1], idx[0]])

    def column(self, point: np.ndarray, low: float, high: float) -> bool:
        """Whether every grid height from ``low`` to ``high`` (base frame) over ``point`` is
        reachable."""
        step = self.zs[1] - self.zs[0]
        heights = np.arange(low, high + step / 2, step)
        return all(self.reaches(np.array([point[0], point[1], z])) for z in heights)

    def to_json(self) -> dict[str, Any]:
        """The map as JSON-able data."""
        return {
            "frame": "robot base (x forward, y left, z up from the base origin), metres",
            "hand": "pointing down at the home yaw",
            "tolerance": {"position_m": POS_TOL, "rotation_deg": ROT_TOL_DEG},
            "base_height": self.base_height,
            "xs": self.xs.round(4).tolist(),
            "ys": self.ys.round(4).tolist(),
            "zs": self.zs.round(4).tolist(),
            "reachable": self.reachable.astype(int).tolist(),
        }


def _solve(
    model: Any,
    data: Any,
    site: int,
    qidx: np.ndarray,
    didx: np.ndarray,
    limits: np.ndarray,
    start: np.ndarray,
    target: np.ndarray,
    rot: np.ndarray,
) -> tuple[bool, np.ndarray]:
    """Damped least squares IK from ``start``; whether it reached ``target`` at ``rot``."""
    import mujoco

    q = start.copy()
    jp = np.zeros((3, model.nv))
    jr = np.zeros((3, model.nv))
    for _ in range(150):
        data.qpos[qidx] = q
        mujoco.mj_kinematics(model, data)
        mujoco.mj_comPos(model, data)
        pos = data.site_xpos[site]
        mat = data.site_xmat[site].reshape(3, 3)
        e_pos = target - pos
        e_rot = 0.5 * sum(np.cross(mat[:, i], rot[:, i]) for i in range(3))
        if np.linalg.norm(e_pos) < POS_TOL and np.linalg.norm(e_rot) < np.radians(ROT_TOL_DEG):
            return True, q
        mujoco.mj_jacSite(model, data, jp, jr, site)
        jac = np.vstack([jp[:, didx], jr[:, didx]])
        err = np.concatenate([e_pos, e_rot])
        dq = jac.T @ np.linalg.solve(jac @ jac.T + 1e-3 * np.eye(6), err)
        q = np.clip(q + np.clip(dq, -0.2, 0.2), limits[:, 0], limits[:, 1])
    return False, q


def compute_map(
    xs: np.ndarray, ys: np.ndarray, heights_above_table: np.ndarray, *, progress: bool = True
) -> ReachMap:
    """Solves the IK on the grid (``xs``, ``ys`` relative to the default table's centre, heights
    above its top) in a default scene; returns the map in the base frame."""
    import mujoco
    from rich.progress import track

    from skillchain.sim.scene import Scene
    from skillchain.sim.spec import SceneSpec

    spec = SceneSpec()
    scene = Scene(spec)
    try:
        model = scene.env.sim.model._model
        robot = scene.env.robots[0]
        data = mujoco.MjData(model)
        qidx = np.asarray(robot._ref_joint_pos_indexes)
        didx = np.asarray(robot._ref_joint_vel_indexes)
        jids = [mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, j) for j in robot.robot_joints]
        limits = model.jnt_range[jids]
        site = robot.eef_site_id["right"]
        home = np.asarray(robot.init_qpos, dtype=float)
        data.qpos[qidx] = home
        mujoco.mj_kinematics(model, data)
        rot = data.site_xmat[site].reshape(3, 3).copy()  # pointing down at the home yaw
        base_body = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, robot.robot_model.root_body)
        base = data.xpos[base_body].copy()
    finally:
        scene.close()
    table_top = np.array([0.0, 0.0, spec.table.height])
    ok = np.zeros((len(heights_above_table), len(ys), len(xs)), dtype=bool)
    rows = [(k, j) for k in range(len(heights_above_table)) for j in range(len(ys))]
    for k, j in track(rows, description="reachability", disable=not progress):
        q = home
        for i, x in enumerate(xs):
            target = table_top + np.array([x, ys[j], heights_above_table[k]])
            found, sol = _solve(model, data, site, qidx, didx, limits, q, target, rot)
            if not found:
                found, sol = _solve(model, data, site, qidx, didx, limits, home, target, rot)
            ok[k, j, i] = found
            q = sol if found else home  # warm start along the row
    return ReachMap(
        xs - (base[0] - table_top[0]),
        ys - base[1],
        heights_above_table + table_top[2] - base[2],
        ok,
        float(base[2]),
    )


def plot(reach: ReachMap, path: Path, heights: Sequence[float] = (0.05, 0.20)) -> None:
    """Draws the reachable area of the default table at ``heights`` above its top (m), the
    table's outline and the pick-and-place area the skills are to cover."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.patches import Rectangle

    from skillchain.sim.spec import TableSpec

    table = TableSpec()
    fig, axes = plt.subplots(1, len(heights), figsize=(4.6 * len(heights), 4.4), squeeze=False)
    for ax, h in zip(axes[0], heights, strict=True):
        z = reach.to_base((0.0, 0.0), h, table.size, table.height)[2]
        k = int(np.argmin(np.abs(reach.zs - z)))
        x0 = reach.to_base((0.0, 0.0), h, table.size, table.height)[0]
        extent = (reach.xs[0] - x0, reach.xs[-1] - x0, reach.ys[0], reach.ys[-1])
        ax.imshow(reach.reachable[k], origin="lower", extent=extent, cmap="Greens", vmin=0, vmax=1.6)
        half = table.size[0] / 2, table.size[1] / 2
        ax.add_patch(Rectangle((-half[0], -half[1]), 2 * half[0], 2 * half[1], fill=False, lw=1.5))
        ax.add_patch(Rectangle((-0.20, -0.25), 0.35, 0.50, fill=False, lw=1.2, ls="--", color="tab:blue"))
        ax.plot([-table.size[0] / 2 - BASE_BEHIND_TABLE], [0.0], "ks")
        ax.set_title(f"hand pointing down, {h:.2f} m above the table")
        ax.set_xlabel("x from the table centre (m; the robot at −x)")
    axes[0][0].set_ylabel("y from the table centre (m)")
    fig.suptitle("reachable (green); table (black); pick-and-place area the skills are to cover (dashed)")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main() -> None:
    """Computes the shipped map and writes :data:`MAP_FILE` (with ``--plot PNG``, also a
    picture of it)."""
    import argparse

    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--plot", type=Path, help="also draw the map to this PNG")
    ap.add_argument("--plot-only", action="store_true", help="draw the shipped map; compute nothing")
    args = ap.parse_args()
    if args.plot_only:
        reach = ReachMap.load()
    else:
        step = 0.025
        xs = np.arange(-0.50, 0.40 + step / 2, step)
        ys = np.arange(-0.45, 0.45 + step / 2, step)
        zs = np.arange(0.0, 0.40 + 0.05 / 2, 0.05)
        reach = compute_map(xs, ys, zs)
        MAP_FILE.write_text(json.dumps(reach.to_json()) + "\n")
        by_height = reach.reachable.mean(axis=(1, 2)).round(2).tolist()
        share = dict(zip(zs.round(2).tolist(), by_height, strict=True))
        print(f"wrote {MAP_FILE}: reachable share of the grid by height above the table {share}")
    if args.plot is not None:
        plot(reach, args.plot)
        print(f"wrote {args.plot}")


if __name__ == "__main__":
    main()
