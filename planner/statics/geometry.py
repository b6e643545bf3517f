"""Cable geometry: exit points, anchor points, lengths and unit vectors (world frame)."""

from __future__ import annotations

import numpy as np
from numba import njit

from planner.statics.frames import platform_frame


def cable_geometry(ra, pose: np.ndarray, bases: np.ndarray):
    """Cable geometry at one configuration.

    ra: RobotArrays; pose: platform pose (n_pose,); bases: (p, 3) [x, y, yaw].
    Returns exits a (m, 3), anchors b (m, 3), lengths (m,) and unit vectors u (m, 3)
    pointing from the platform anchor to the base exit point, u = (a - b) / |a - b|.
    (A Python shell over the compiled :func:`cable_geometry_of`, which compiled code calls
    directly: one kernel fewer to compile on a machine's first run.)
    """
    # read-only arrays (a Configuration's) would compile a second specialisation
    pose = kernel_array(pose)
    bases = kernel_array(bases)
    return cable_geometry_of(ra.model_code, ra.cable_base, ra.exit_local, ra.anchor_local, pose, bases)


def kernel_array(a) -> np.ndarray:
    """``a`` as the kernels take it: a writeable C-contiguous float64 array (``a`` itself
    when it already is one; numba types read-only and non-contiguous arrays apart)."""
    if isinstance(a, np.ndarray) and a.dtype == np.float64 and a.flags.writeable and a.flags.c_contiguous:
        return a
    return np.array(a, dtype=np.float64)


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
    # element by element: row assignments and ``R @ v`` would also compile numba's
    # shape-mismatch error paths and a BLAS call (seconds of a machine's first run)
    for i in range(m):
        j = cable_base[i]
        c, s = np.cos(bases[j, 2]), np.sin(bases[j, 2])
        e = exit_local[i]
        a[i, 0] = bases[j, 0] + c * e[0] - s * e[1]  # base_point, without its (3,) temporary
        a[i, 1] = bases[j, 1] + s * e[0] + c * e[1]
        a[i, 2] = e[2]
        v = anchor_local[i]
        for r in range(3):
            b[i, r] = pos[r] + R[r, 0] * v[0] + R[r, 1] * v[1] + R[r, 2] * v[2]
        d0 = a[i, 0] - b[i, 0]
        d1 = a[i, 1] - b[i, 1]
        d2 = a[i, 2] - b[i, 2]
        L[i] = np.sqrt(d0 * d0 + d1 * d1 + d2 * d2)
        # divided, not multiplied by 1 / L: the same round-off as the margin kernel's own
        # geometry, so exact ties (symmetric layouts) break the same way in both
        Li = L[i] if L[i] > 0 else 1.0
        u[i, 0] = d0 / Li
        u[i, 1] = d1 / Li
        u[i, 2] = d2 / Li
    return a, b, L, u
