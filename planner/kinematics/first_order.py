"""First-order kinematic model of an MCDPR (thesis 5.1, Eq. 5.24): ``A t = B q_dot``.

Twist coordinates. The twist ``t`` (n,) of the platform has the components that match the
platform model's wrench rows (force <-> linear velocity of the platform origin, moment
<-> angular velocity), all in the world frame:

============ ==================================================================
``point2``   ``[vx, vz]``                    [m/s]
``planar3``  ``[vx, vz, wy]``                [m/s, m/s, rad/s]
``point3``   ``[vx, vy, vz]``                [m/s]
``spatial6`` ``[vx, vy, vz, wx, wy, wz]``    [m/s, rad/s]
============ ==================================================================

This is the thesis' ``[omega; p_dot]`` (Eq. 5.9) with the two halves swapped, so that
``A = -W^T`` holds with W exactly as :func:`planner.statics.snapshot.statics_at` builds it
(columns ``[u; r x u]``). ``wy`` of ``planar3`` equals the pose rate ``d theta_y / dt``;
for ``spatial6`` ``w`` is the angular velocity vector, not the roll-pitch-yaw rates.

Derivation. Cable i runs from the anchor ``b_i = p + R b_i^P`` to the exit ``a_i`` on its
base j, ``u_i = (a_i - b_i) / l_i``. Then ``l_dot_i = u_i . (a_dot_i - b_dot_i)`` with
``b_dot_i = v + w x (b_i - p)``, so ``u_i . b_dot_i = W_i . t`` and

    l_dot = -W^T t + (u_i . a_dot_i)_i,  i.e.  A t = B_b q_dot_b + l_dot,  B = [B_b  I_m].

Each base is the thesis' virtual RPP chain (Eq. 5.11-5.13): joint velocities
``[theta_dot, rho_dot_1, rho_dot_2]`` (yaw rate about the vertical axis through the base
origin, translation along the base frame's x and y axes), so the exit point moves with
``a_dot = rho_dot_1 R_j e_x + rho_dot_2 R_j e_y + theta_dot e_z x (a_i - o_j)`` and the
column of B_b of a base joint is ``-u_i . (d a_dot_i / d q_dot)`` for the cables of that base,
zero for the others. (The thesis' Eq. 5.8 writes ``b = p - R b^P``, a sign slip; the anchor
is ``p + R b^P``.)

Joints that follow the base mobility (locked joints are removed, not merely bounded by 0):

============== ========================= =============================================
mobility       joints kept               limits
============== ========================= =============================================
``fixed``      none
``x-only``     x                         ``|rho_dot_1| <= speed``
``diff-drive`` yaw, x (no lateral slip)  ``|theta_dot| <= yaw_rate``, ``|rho_dot_1| <= speed``
``holonomic``  yaw, x, y                 box: ``|rho_dot_1|, |rho_dot_2| <= speed``, yaw as above
============== ========================= =============================================

A joint with a zero limit (``speed = 0`` or ``yaw_rate = 0``) is locked too. The holonomic
box allows ``sqrt(2) speed`` diagonally: a documented simplification (a disc is not a
polytope). Cables: ``|l_dot_i| <= Cable.speed`` (``inf`` allowed: no limit).
``moving_bases=False`` locks every base joint (the classical CDPR, "fixed bases").
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from planner.model.config import Configuration
from planner.model.robot import Robot
from planner.statics.snapshot import Statics, statics_at

#: twist components in the order of the 6-D wrench [fx, fy, fz, mx, my, mz]
TWIST_COMPONENTS = ("vx", "vy", "vz", "wx", "wy", "wz")

#: base joints kept by each mobility, in RPP order
MOBILITY_JOINTS = {
    "fixed": (),
    "x-only": ("x",),
    "diff-drive": ("yaw", "x"),
    "holonomic": ("yaw", "x", "y"),
}


@dataclass(frozen=True, eq=False)
class FirstOrderModel:
    """``A t = B_b q_dot_b + l_dot`` at one configuration (world frame, SI units).

    ``A`` (m, n) = -W^T; ``B_b`` (m, k) base-joint columns; ``base_limits`` (k,) [m/s or
    rad/s] and ``cable_limits`` (m,) [m/s, may be inf] bound ``|q_dot_b|`` and ``|l_dot|``;
    ``base_joints`` (k,) names ``"<base>:yaw|x|y"``, ``joint_base`` (k,) base indices;
    ``cable_names`` (m,); ``twist_names`` (n,) the twist components (module docstring).
    """

    A: np.ndarray
    B_b: np.ndarray
    base_limits: np.ndarray
    cable_limits: np.ndarray
    base_joints: tuple[str, ...]
    joint_base: np.ndarray
    cable_names: tuple[str, ...]
    twist_names: tuple[str, ...]

    @property
    def n(self) -> int:
        return self.A.shape[1]

    @property
    def m(self) -> int:
        return self.A.shape[0]

    @property
    def k(self) -> int:
        """Number of active base joints (the degree of kinematic redundancy)."""
        return self.B_b.shape[1]

    @property
    def B(self) -> np.ndarray:
        """(m, k + m) = [B_b  I_m]."""
        return np.hstack([self.B_b, np.eye(self.m)])

    @property
    def joint_limits(self) -> np.ndarray:
        """(k + m,) limits of ``q_dot = [q_dot_b, l_dot]``."""
        return np.concatenate([self.base_limits, self.cable_limits])

    @property
    def joint_names(self) -> tuple[str, ...]:
        return self.base_joints + self.cable_names

    def cable_rates(self, t: np.ndarray, q_dot_b: np.ndarray | None = None) -> np.ndarray:
        """``l_dot = A t - B_b q_dot_b`` for twists ``t`` (..., n) and base joint velocities
        ``q_dot_b`` (..., k) (default zero): (..., m) [m/s], positive when a cable lengthens."""
        t = np.asarray(t, dtype=float)
        out = t @ self.A.T
        if q_dot_b is not None and self.k:
            out = out - np.asarray(q_dot_b, dtype=float) @ self.B_b.T
        return out

    def locked(self) -> "FirstOrderModel":
        """The same model with every base joint locked (fixed bases)."""
        return FirstOrderModel(self.A, np.zeros((self.m, 0)), np.zeros(0), self.cable_limits, (),
                               np.zeros(0, dtype=np.int64), self.cable_names, self.twist_names)


def active_base_joints(robot: Robot, moving_bases: bool = True) -> list[tuple[int, str, float]]:
    """``(base index, joint kind, limit)`` of every active base joint, bases in order, joints
    in RPP order (yaw, x, y). Zero limits lock a joint."""
    out: list[tuple[int, str, float]] = []
    if not moving_bases:
        return out
    for j, b in enumerate(robot.bases):
        for kind in MOBILITY_JOINTS[b.mobility]:
            lim = float(b.yaw_rate if kind == "yaw" else b.speed)
            if lim > 0:
                out.append((j, kind, lim))
    return out


def base_joint_columns(exits: np.ndarray, units: np.ndarray, cable_base: np.ndarray,
                       base_poses: np.ndarray, joints: list[tuple[int, str]]) -> np.ndarray:
    """B_b (m, k): column of each base joint ``(base index, kind)``, ``kind`` in yaw, x, y.

    ``exits`` a (m, 3) and ``units`` u (m, 3) in the world frame; ``cable_base`` (m,);
    ``base_poses`` (p, 3) [x, y, yaw]. Entry i is ``-u_i . (d a_dot_i / d q_dot)`` for the
    cables of that base (``e_z x (a_i - o_j)`` for yaw [m/rad], the base x or y axis for the
    translations [-]) and zero for the others.
    """
    m = exits.shape[0]
    Bb = np.zeros((m, len(joints)))
    for c, (j, kind) in enumerate(joints):
        rows = np.where(cable_base == j)[0]
        if len(rows) == 0:
            continue
        x, y, yaw = base_poses[j]
        if kind == "yaw":
            d = exits[rows] - np.array([x, y, 0.0])
            vel = np.stack([-d[:, 1], d[:, 0], np.zeros(len(rows))], axis=1)
        elif kind == "x":
            vel = np.tile([np.cos(yaw), np.sin(yaw), 0.0], (len(rows), 1))
        elif kind == "y":
            vel = np.tile([-np.sin(yaw), np.cos(yaw), 0.0], (len(rows), 1))
        else:
            raise ValueError(f"unknown base joint {kind!r} (yaw, x or y)")
        Bb[rows, c] = -np.einsum("ij,ij->i", units[rows], vel)
    return Bb


def twist_names(robot: Robot) -> tuple[str, ...]:
    """The twist components (n,) of the robot's platform model."""
    return tuple(TWIST_COMPONENTS[i] for i in robot.platform.model.wrench_rows)


def first_order_model(robot: Robot, config: Configuration, statics: Statics | None = None,
                      moving_bases: bool = True) -> FirstOrderModel:
    """The first-order model ``A t = B q_dot`` of ``robot`` at ``config``.

    ``moving_bases=False`` locks all base joints (the classical CDPR); otherwise each base's
    joints follow its mobility (module docstring)."""
    s = statics if statics is not None else statics_at(robot, config, with_bases=False)
    joints = active_base_joints(robot, moving_bases)
    Bb = base_joint_columns(s.exits, s.units, robot.arrays.cable_base, np.asarray(config.bases),
                            [(j, kind) for j, kind, _ in joints])
    return FirstOrderModel(
        A=-s.W.T.copy(),
        B_b=Bb,
        base_limits=np.array([lim for _, _, lim in joints], dtype=float),
        cable_limits=np.array([c.speed for c in robot.cables], dtype=float),
        base_joints=tuple(f"{robot.bases[j].name}:{kind}" for j, kind, _ in joints),
        joint_base=np.array([j for j, _, _ in joints], dtype=np.int64),
        cable_names=tuple(c.name for c in robot.cables),
        twist_names=twist_names(robot),
    )
