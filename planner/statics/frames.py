"""Platform and base frames as (position, rotation) from pose coordinates."""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True)
def rotation_rpy(roll: float, pitch: float, yaw: float) -> np.ndarray:
    """R = Rz(yaw) @ Ry(pitch) @ Rx(roll), (3, 3)."""
    cr, sr = np.cos(roll), np.sin(roll)
    cp, sp = np.cos(pitch), np.sin(pitch)
    cy, sy = np.cos(yaw), np.sin(yaw)
    R = np.empty((3, 3))
    R[0, 0] = cy * cp
    R[0, 1] = cy * sp * sr - sy * cr
    R[0, 2] = cy * sp * cr + sy * sr
    R[1, 0] = sy * cp
    R[1, 1] = sy * sp * sr + cy * cr
    R[1, 2] = sy * sp * cr - cy * sr
    R[2, 0] = -sp
    R[2, 1] = cp * sr
    R[2, 2] = cp * cr
    return R


@njit(cache=True)
def platform_frame(model_code: int, pose: np.ndarray):
    """Platform origin (3,) and rotation (3, 3) in the world frame.

    model_code: 0 point2 [x, z]; 1 planar3 [x, z, theta_y]; 2 point3 [x, y, z];
    3 spatial6 [x, y, z, roll, pitch, yaw].
    """
    pos = np.zeros(3)
    R = np.zeros((3, 3))
    R[0, 0] = 1.0
    R[1, 1] = 1.0
    R[2, 2] = 1.0
    if model_code == 0:
        pos[0] = pose[0]
        pos[2] = pose[1]
    elif model_code == 1:
        pos[0] = pose[0]
        pos[2] = pose[1]
        c, s = np.cos(pose[2]), np.sin(pose[2])
        R[0, 0] = c
        R[0, 2] = s
        R[2, 0] = -s
        R[2, 2] = c
    else:
        # element by element: a slice assignment also compiles numba's shape-mismatch error
        # path (a small part of a machine's first run; the rest of the kernel dominates)
        pos[0] = pose[0]
        pos[1] = pose[1]
        pos[2] = pose[2]
        if model_code == 3:
            R = rotation_rpy(pose[3], pose[4], pose[5])
    return pos, R


@njit(cache=True)
def base_point(base_pose: np.ndarray, local: np.ndarray) -> np.ndarray:
    """World coordinates (3,) of a point given in a base frame (base pose [x, y, yaw])."""
    c, s = np.cos(base_pose[2]), np.sin(base_pose[2])
    out = np.empty(3)
    out[0] = base_pose[0] + c * local[0] - s * local[1]
    out[1] = base_pose[1] + s * local[0] + c * local[1]
    out[2] = local[2] if local.shape[0] > 2 else 0.0
    return out
