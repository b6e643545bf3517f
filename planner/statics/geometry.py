"""Cable geometry: exit points, anchor points, lengths and unit vectors (world frame)."""

from __future__ import annotations

import numpy as np
from numba import njit

from planner.statics.frames import base_point, platform_frame


@njit(cache=True)
def cable_geometry(ra, pose: np.ndarray, bases: np.ndarray):
    """Cable geometry at one configuration.

    ra: RobotArrays; pose: platform pose (n_pose,); bases: (p, 3) [x, y, yaw].
    Returns exits a (m, 3), anchors b (m, 3), lengths (m,) and unit vectors u (m, 3)
    pointing from the platform anchor to the base exit point, u = (a - b) / |a - b|.
    """
    return cable_geometry_of(ra.model_code, ra.cable_base, ra.exit_local, ra.anchor_local, pose, bases)


@njit(cache=True)
def cable_geometry_of(model_code: int, cable_base: np.ndarray, exit_local: np.ndarray,
                      anchor_local: np.ndarray, pose: np.ndarray, bases: np.ndarray):
    """:func:`cable_geometry` from the four arrays it reads (callers in hot loops pass
    them instead of the whole RobotArrays, whose unboxing costs microseconds)."""
    m = cable_base.shape[0]
    pos, R = platform_frame(model_code, pose)
    a = np.empty((m, 3))
    b = np.empty((m, 3))
    u = np.empty((m, 3))
    L = np.empty(m)
    for i in range(m):
        a[i] = base_point(bases[cable_base[i]], exit_local[i])
        b[i] = pos + R @ anchor_local[i]
        d = a[i] - b[i]
        L[i] = np.sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2])
        u[i] = d / L[i] if L[i] > 0 else d
    return a, b, L, u
