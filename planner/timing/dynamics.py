"""The wrench the cables must supply to a moving platform (Newton-Euler), vectorised.

The platform (mass ``robot.platform.mass``, inertia ``robot.platform.inertia`` about its
centre of mass, platform frame) carries a payload [kg] modelled as a point mass at the
platform's centre of mass (its own inertia is neglected). With the com at ``r_c = R com``
from the platform origin, its acceleration is ``a_c = ddpos + alpha x r_c + w x (w x r_c)``;
the cables supply (world frame, moments about the platform origin, as
:func:`planner.statics.required_wrench.static_wrench`)

    F = M (a_c + g z),   M_o = I_w alpha + w x (I_w w) + r_c x F,   I_w = R I R^T,

which for zero rates is exactly the static wrench. :func:`inertial_wrench6` is the part
that vanishes at rest; passed negated as ``external`` to
:func:`planner.tensions.tension_distribution` it adds the inertial term to the weight.
"""

from __future__ import annotations

import numpy as np

from planner.model.robot import Robot
from planner.timing.joint_space import platform_kinematics, unpack


def inertial_wrench6(robot: Robot, X: np.ndarray, dX: np.ndarray, ddX: np.ndarray,
                     payload: float | np.ndarray = 0.0) -> np.ndarray:
    """(K, 6) the cables' extra wrench [F; M_o] due to the platform's acceleration, at
    configurations X (K, d) with time derivatives dX, ddX; ``payload`` [kg] scalar or (K,)."""
    X = np.atleast_2d(np.asarray(X, dtype=float))
    n_pose = len(robot.platform.model.pose_coords)
    P, _ = unpack(X, n_pose)
    dP, _ = unpack(np.atleast_2d(dX), n_pose)
    ddP, _ = unpack(np.atleast_2d(ddX), n_pose)
    pos, R, dpos, ddpos, w, al = platform_kinematics(robot.platform.model.name, P, dP, ddP)
    mass = robot.platform.mass + np.broadcast_to(np.asarray(payload, dtype=float), (X.shape[0],))
    rc = np.einsum("kij,j->ki", R, robot.platform.com)
    ac = ddpos + np.cross(al, rc) + np.cross(w, np.cross(w, rc))
    F = mass[:, None] * ac
    Iw = np.einsum("kij,jl,kml->kim", R, robot.platform.inertia, R)
    M = np.einsum("kij,kj->ki", Iw, al) + np.cross(w, np.einsum("kij,kj->ki", Iw, w)) + np.cross(rc, F)
    return np.concatenate([F, M], axis=1)


def static_wrench6(robot: Robot, X: np.ndarray, payload: float | np.ndarray = 0.0) -> np.ndarray:
    """(K, 6) the cables' wrench holding platform and payload still (weight at the com)."""
    X = np.atleast_2d(np.asarray(X, dtype=float))
    n_pose = len(robot.platform.model.pose_coords)
    P, _ = unpack(X, n_pose)
    z = np.zeros_like(P)
    _, R, _, _, _, _ = platform_kinematics(robot.platform.model.name, P, z, z)
    mass = robot.platform.mass + np.broadcast_to(np.asarray(payload, dtype=float), (X.shape[0],))
    rc = np.einsum("kij,j->ki", R, robot.platform.com)
    F = np.zeros((X.shape[0], 3))
    F[:, 2] = mass * robot.gravity
    return np.concatenate([F, np.cross(rc, F)], axis=1)


def required_wrenches(robot: Robot, X: np.ndarray, dX: np.ndarray | None = None, ddX: np.ndarray | None = None,
                      payload: float | np.ndarray = 0.0) -> np.ndarray:
    """(K, n) the wrench the cables must supply, in the platform model's components:
    weight of platform and payload plus the inertial term (zero rates: static)."""
    X = np.atleast_2d(np.asarray(X, dtype=float))
    w6 = static_wrench6(robot, X, payload)
    if dX is not None or ddX is not None:
        dX = np.zeros_like(X) if dX is None else dX
        ddX = np.zeros_like(X) if ddX is None else ddX
        w6 = w6 + inertial_wrench6(robot, X, dX, ddX, payload)
    return w6[:, robot.arrays.wrench_rows]
