"""Joint space of an MCDPR: from configurations (and their derivatives) to the trajectory of
every actuator, vectorised over K samples.

Configuration vectors ``X`` (K, n_pose + 3 p) are the platform pose followed by every
base's ``[x, y, yaw]`` (world frame, the layout of :class:`planner.model.config.Configuration`).
Derivatives may be taken with respect to time (rates) or to any path parameter s (then
``dX`` = dX/ds and the outputs are d/ds as well): the formulas are the same.

Actuators (joints):

* cable i: length ``l_i = |a_i - b_i|`` (exit point a_i on its base, anchor b_i on the
  platform, as :func:`planner.statics.geometry.cable_geometry`), rate
  ``dl = u . (da - db)``, second derivative ``ddl = u . (dda - ddb) + (|dd|^2 - dl^2) / l``
  with ``d = a - b``, ``u = d / l``; platform points move by ``db = dpos + w x r``,
  ``ddb = ddpos + alpha x r + w x (w x r)`` (``w``, ``alpha`` the platform's angular rate and
  acceleration from the pose coordinates' derivatives); winch angle ``l / drum_radius``
  [rad] where the robot file gives a drum radius;
* base j: x, y, yaw; for a diff-drive base the forward speed ``v = vx cos(yaw) + vy sin(yaw)``,
  the lateral speed (zero for a feasible diff-drive motion) and the wheel angular
  velocities ``(v -+ yaw_rate track / 2) / wheel_radius`` (left, right) [rad/s].
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from planner.model.robot import Robot


def pack(platform: np.ndarray, bases: np.ndarray) -> np.ndarray:
    """Configuration vectors (K, n_pose + 3 p) from poses (K, n_pose) and bases (K, p, 3)."""
    P = np.asarray(platform, dtype=float)
    B = np.asarray(bases, dtype=float)
    return np.concatenate([P, B.reshape(B.shape[0], -1)], axis=1)


def unpack(X: np.ndarray, n_pose: int) -> tuple[np.ndarray, np.ndarray]:
    """(platform (K, n_pose), bases (K, p, 3)) views of configuration vectors X (K, d)."""
    X = np.asarray(X, dtype=float)
    return X[:, :n_pose], X[:, n_pose:].reshape(X.shape[0], -1, 3)


def platform_kinematics(model: str, P: np.ndarray, dP: np.ndarray, ddP: np.ndarray):
    """Platform origin and rotation with their derivatives, (K, ...) arrays.

    Returns pos (K, 3), R (K, 3, 3), dpos, ddpos (K, 3), angular rate w (K, 3) and angular
    acceleration alpha (K, 3), world frame. Rotations: planar3 Ry(theta); spatial6
    Rz(yaw) Ry(pitch) Rx(roll), whose angular rate is
    ``w = e_roll droll + e_pitch dpitch + z dyaw`` with ``e_roll = Rz Ry x``,
    ``e_pitch = Rz y``."""
    K = P.shape[0]
    pos, dpos, ddpos = np.zeros((K, 3)), np.zeros((K, 3)), np.zeros((K, 3))
    R = np.broadcast_to(np.eye(3), (K, 3, 3)).copy()
    w, al = np.zeros((K, 3)), np.zeros((K, 3))
    if model in ("point2", "planar3"):
        for src, dst in ((P, pos), (dP, dpos), (ddP, ddpos)):
            dst[:, 0] = src[:, 0]
            dst[:, 2] = src[:, 1]
        if model == "planar3":
            c, s = np.cos(P[:, 2]), np.sin(P[:, 2])
            R[:, 0, 0], R[:, 0, 2], R[:, 2, 0], R[:, 2, 2] = c, s, -s, c
            w[:, 1] = dP[:, 2]
            al[:, 1] = ddP[:, 2]
    else:
        pos[:], dpos[:], ddpos[:] = P[:, :3], dP[:, :3], ddP[:, :3]
        if model == "spatial6":
            r, p, y = P[:, 3], P[:, 4], P[:, 5]
            dr, dp, dy = dP[:, 3], dP[:, 4], dP[:, 5]
            cr, sr, cp, sp, cy, sy = np.cos(r), np.sin(r), np.cos(p), np.sin(p), np.cos(y), np.sin(y)
            R[:, 0, 0] = cy * cp
            R[:, 0, 1] = cy * sp * sr - sy * cr
            R[:, 0, 2] = cy * sp * cr + sy * sr
            R[:, 1, 0] = sy * cp
            R[:, 1, 1] = sy * sp * sr + cy * cr
            R[:, 1, 2] = sy * sp * cr - cy * sr
            R[:, 2, 0] = -sp
            R[:, 2, 1] = cp * sr
            R[:, 2, 2] = cp * cr
            e_r = np.stack([cy * cp, sy * cp, -sp], axis=1)
            e_p = np.stack([-sy, cy, np.zeros(K)], axis=1)
            e_y = np.broadcast_to([0.0, 0.0, 1.0], (K, 3))
            w = e_r * dr[:, None] + e_p * dp[:, None] + e_y * dy[:, None]
            de_r = (np.stack([-cy * sp, -sy * sp, -cp], axis=1) * dp[:, None]
                    + np.stack([-sy * cp, cy * cp, np.zeros(K)], axis=1) * dy[:, None])
            de_p = np.stack([-cy, -sy, np.zeros(K)], axis=1) * dy[:, None]
            al = (e_r * ddP[:, 3:4] + e_p * ddP[:, 4:5] + e_y * ddP[:, 5:6]
                  + de_r * dr[:, None] + de_p * dp[:, None])
    return pos, R, dpos, ddpos, w, al


@dataclass(frozen=True)
class CableKinematics:
    """Cable lengths (K, m) [m] and their first and second derivatives; exits ``a``,
    anchors ``b`` (K, m, 3) and unit vectors ``u`` (K, m, 3) from anchor to exit."""

    length: np.ndarray
    rate: np.ndarray
    accel: np.ndarray
    a: np.ndarray
    b: np.ndarray
    u: np.ndarray


def cable_kinematics(robot: Robot, X: np.ndarray, dX: np.ndarray | None = None,
                     ddX: np.ndarray | None = None) -> CableKinematics:
    """Cable lengths and derivatives at configurations X (K, d) with derivatives dX, ddX
    (zero when None); see the module docstring for the formulas."""
    X = np.atleast_2d(np.asarray(X, dtype=float))
    dX = np.zeros_like(X) if dX is None else np.atleast_2d(np.asarray(dX, dtype=float))
    ddX = np.zeros_like(X) if ddX is None else np.atleast_2d(np.asarray(ddX, dtype=float))
    n_pose = len(robot.platform.model.pose_coords)
    P, B = unpack(X, n_pose)
    dP, dB = unpack(dX, n_pose)
    ddP, ddB = unpack(ddX, n_pose)
    ra = robot.arrays
    pos, R, dpos, ddpos, w, al = platform_kinematics(robot.platform.model.name, P, dP, ddP)
    # platform anchors
    r = np.einsum("kij,mj->kmi", R, ra.anchor_local)  # (K, m, 3)
    b = pos[:, None, :] + r
    wk = w[:, None, :]
    db = dpos[:, None, :] + np.cross(wk, r)
    ddb = ddpos[:, None, :] + np.cross(al[:, None, :], r) + np.cross(wk, np.cross(wk, r))
    # base exits
    j = ra.cable_base
    yaw, dyaw, ddyaw = B[:, j, 2], dB[:, j, 2], ddB[:, j, 2]  # (K, m)
    c, s = np.cos(yaw), np.sin(yaw)
    ex = ra.exit_local  # (m, 3)
    rx = c * ex[:, 0] - s * ex[:, 1]
    ry = s * ex[:, 0] + c * ex[:, 1]
    a = np.stack([B[:, j, 0] + rx, B[:, j, 1] + ry, np.broadcast_to(ex[:, 2], rx.shape)], axis=2)
    # z x r = (-ry, rx, 0); z x (z x r) = (-rx, -ry, 0)
    da = np.stack([dB[:, j, 0] - dyaw * ry, dB[:, j, 1] + dyaw * rx, np.zeros_like(rx)], axis=2)
    dda = np.stack([ddB[:, j, 0] - ddyaw * ry - dyaw ** 2 * rx,
                    ddB[:, j, 1] + ddyaw * rx - dyaw ** 2 * ry, np.zeros_like(rx)], axis=2)
    d, dd, ddd = a - b, da - db, dda - ddb
    L = np.linalg.norm(d, axis=2)
    u = d / np.where(L > 0, L, 1.0)[..., None]
    dL = np.einsum("kmi,kmi->km", u, dd)
    ddL = np.einsum("kmi,kmi->km", u, ddd) + (np.einsum("kmi,kmi->km", dd, dd) - dL ** 2) / np.where(L > 0, L, np.inf)
    return CableKinematics(L, dL, ddL, a, b, u)


@dataclass(frozen=True)
class BaseKinematics:
    """Per base (K, p): horizontal speed, horizontal acceleration norm, yaw rate and
    acceleration, forward and lateral speed in the base frame; wheel angular velocities
    (K, p, 2) [left, right] in rad/s, NaN for bases without ``wheel_radius``/``track`` or
    that are not diff-drive."""

    speed: np.ndarray
    accel: np.ndarray
    yaw_rate: np.ndarray
    yaw_accel: np.ndarray
    forward: np.ndarray
    lateral: np.ndarray
    wheels: np.ndarray


def base_kinematics(robot: Robot, B: np.ndarray, dB: np.ndarray, ddB: np.ndarray | None = None) -> BaseKinematics:
    """Base motion quantities from bases (K, p, 3) and their rates dB (and ddB)."""
    B = np.asarray(B, dtype=float)
    dB = np.asarray(dB, dtype=float)
    ddB = np.zeros_like(dB) if ddB is None else np.asarray(ddB, dtype=float)
    c, s = np.cos(B[..., 2]), np.sin(B[..., 2])
    fwd = dB[..., 0] * c + dB[..., 1] * s
    lat = -dB[..., 0] * s + dB[..., 1] * c
    wheels = np.full(B.shape[:2] + (2,), np.nan)
    for j, base in enumerate(robot.bases):
        if base.mobility == "diff-drive" and base.wheel_radius and base.track:
            half = 0.5 * base.track * dB[:, j, 2]
            wheels[:, j, 0] = (fwd[:, j] - half) / base.wheel_radius
            wheels[:, j, 1] = (fwd[:, j] + half) / base.wheel_radius
    return BaseKinematics(np.hypot(dB[..., 0], dB[..., 1]), np.hypot(ddB[..., 0], ddB[..., 1]),
                          dB[..., 2], ddB[..., 2], fwd, lat, wheels)


def wheel_rims(robot: Robot, B: np.ndarray, dB: np.ndarray) -> np.ndarray:
    """Fastest wheel rim speed (K, p) [m/s] of each base, ``|v| + |yaw_rate| track / 2``
    (the larger of ``|v -+ yaw_rate track / 2|``, v the forward speed), from bases (K, p, 3)
    and their rates dB (or d/ds: then in m/m); 0 for bases that are not diff-drive with a
    ``track``. The rim speed limit is the base's ``speed`` (the base reaches its top speed
    with both wheels at their top rim speed: wheel angular speed <= speed / wheel_radius)."""
    B = np.asarray(B, dtype=float)
    dB = np.asarray(dB, dtype=float)
    out = np.zeros(B.shape[:2])
    for j, base in enumerate(robot.bases):
        if base.mobility == "diff-drive" and base.track:
            c, s = np.cos(B[:, j, 2]), np.sin(B[:, j, 2])
            out[:, j] = np.abs(dB[:, j, 0] * c + dB[:, j, 1] * s) + 0.5 * base.track * np.abs(dB[:, j, 2])
    return out


def winch_angles(robot: Robot, lengths: np.ndarray) -> np.ndarray:
    """Winch drum angles l / drum_radius (K, m) [rad]; NaN for cables without a drum radius."""
    r = np.array([c.drum_radius if c.drum_radius else np.nan for c in robot.cables])
    return np.asarray(lengths, dtype=float) / r


def joint_names(robot: Robot) -> list[str]:
    """Names of the actuated joints in the order of :func:`joint_vector`: every cable
    (``cable.<name>``) then per base ``base.<name>.x``, ``.y``, ``.yaw``."""
    out = [f"cable.{c.name}" for c in robot.cables]
    for b in robot.bases:
        out += [f"base.{b.name}.x", f"base.{b.name}.y", f"base.{b.name}.yaw"]
    return out


def joint_vector(robot: Robot, X: np.ndarray, dX: np.ndarray | None = None, ddX: np.ndarray | None = None):
    """Joint positions, first and second derivatives (K, m + 3 p): cable lengths followed by
    the bases' x, y, yaw (see :func:`joint_names`)."""
    X = np.atleast_2d(np.asarray(X, dtype=float))
    dX = np.zeros_like(X) if dX is None else np.atleast_2d(dX)
    ddX = np.zeros_like(X) if ddX is None else np.atleast_2d(ddX)
    n_pose = len(robot.platform.model.pose_coords)
    ck = cable_kinematics(robot, X, dX, ddX)
    return (np.concatenate([ck.length, X[:, n_pose:]], axis=1),
            np.concatenate([ck.rate, dX[:, n_pose:]], axis=1),
            np.concatenate([ck.accel, ddX[:, n_pose:]], axis=1))
