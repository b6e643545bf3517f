"""The feasible set for two degrees of redundancy: a convex polygon in lambda-space (3.3.1).

The thesis walks the polygon's edges from line intersection to line intersection; clipping
a box that surely contains the set by every half-plane (Sutherland-Hodgman on a convex
polygon, O(R^2) for R rows) gives the same vertices with simpler bookkeeping.
"""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True)
def clip_polygon(A: np.ndarray, b: np.ndarray, half_width: float):
    """Vertices (k, 2), counter-clockwise, of ``{lam : A lam <= b}`` within the box
    ``|lam_i| <= half_width``; k = 0 when empty. Also returns the index of the row that
    emptied it (-1 when non-empty).

    A vertex within round-off of a line (``|a.x - b| <= 1e-12 (|b| + |a| half_width)``)
    counts as on it, so a set without interior (a segment or a point, e.g. a cable whose
    limits are equal) comes back as its vertices instead of vanishing.
    """
    R = A.shape[0]
    cap = R + 5
    P = np.empty((cap, 2))
    Q = np.empty((cap, 2))
    hw = half_width
    P[0, 0], P[0, 1] = -hw, -hw
    P[1, 0], P[1, 1] = hw, -hw
    P[2, 0], P[2, 1] = hw, hw
    P[3, 0], P[3, 1] = -hw, hw
    n = 4
    for k in range(R):
        ax, ay, bk = A[k, 0], A[k, 1], b[k]
        eps = 1e-12 * (abs(bk) + (abs(ax) + abs(ay)) * hw)
        q = 0
        for i in range(n):
            j = i + 1 if i + 1 < n else 0
            di = ax * P[i, 0] + ay * P[i, 1] - bk
            dj = ax * P[j, 0] + ay * P[j, 1] - bk
            if di <= eps:
                Q[q, 0], Q[q, 1] = P[i, 0], P[i, 1]
                q += 1
            if (di < -eps and dj > eps) or (di > eps and dj < -eps):
                s = di / (di - dj)
                Q[q, 0] = P[i, 0] + s * (P[j, 0] - P[i, 0])
                Q[q, 1] = P[i, 1] + s * (P[j, 1] - P[i, 1])
                q += 1
        if q == 0:
            return P[:0].copy(), k
        P, Q = Q, P
        n = q
    return P[:n].copy(), -1


@njit(cache=True)
def polygon_centroid(V: np.ndarray):
    """Area centroid (2,) and area of a CCW polygon V (k, 2); for zero area, the vertex mean."""
    k = V.shape[0]
    ox, oy = 0.0, 0.0
    for i in range(k):
        ox += V[i, 0]
        oy += V[i, 1]
    ox /= k
    oy /= k
    area2 = 0.0
    cx, cy = 0.0, 0.0
    for i in range(k):
        j = i + 1 if i + 1 < k else 0
        x0, y0 = V[i, 0] - ox, V[i, 1] - oy
        x1, y1 = V[j, 0] - ox, V[j, 1] - oy
        cr = x0 * y1 - x1 * y0
        area2 += cr
        cx += (x0 + x1) * cr
        cy += (y0 + y1) * cr
    out = np.empty(2)
    if area2 > 0.0:
        out[0] = ox + cx / (3.0 * area2)
        out[1] = oy + cy / (3.0 * area2)
    else:
        out[0], out[1] = ox, oy
    return out, 0.5 * area2
