"""Segments (cables) against boxes and vertical cylinders: exact distances for checks that
report clearances (numpy), and conservative hit tests for pre-filters (compiled, one
segment at a time, with array wrappers). The one home of
these computations (the transcription's independent check and the iterative planner's
collision pre-filter use them; FCL does the planners' exact collision checks).

Frames: world, metres. A box is given by its centre (3,), half extents (3,) and the cosine
and sine of its yaw about z; a cylinder stands on the floor or spans [zlo, zhi] about a
vertical axis through (cx, cy).
"""

from __future__ import annotations

import numpy as np
from numba import njit


def box_frame(center, size, yaw: float, inflate: float = 0.0) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(centre (3,), rotation R (3, 3) body to world, half extents (3,) grown by ``inflate``)
    of a box of full ``size`` (3,) yawed by ``yaw`` [rad]."""
    c, s = np.cos(yaw), np.sin(yaw)
    R = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    return np.asarray(center, dtype=float), R, 0.5 * np.asarray(size, dtype=float) + inflate


def point_box_distance(q: np.ndarray, center, size, yaw: float, inflate: float = 0.0) -> float:
    """Distance [m] from point q (3,) to the box grown by ``inflate`` (0 inside)."""
    ctr, R, half = box_frame(center, size, yaw, inflate)
    loc = R.T @ (np.asarray(q, dtype=float) - ctr)
    return float(np.linalg.norm(np.maximum(np.abs(loc) - half, 0.0)))


def segment_box_distance(x0: np.ndarray, x1: np.ndarray, center, size, yaw: float,
                         inflate: float = 0.0) -> np.ndarray:
    """Distances (K,) between segments x0-x1 (K, 3) and the box grown by ``inflate``: the
    distance to a box is convex along a segment, so a ternary search on the segment
    parameter finds its minimum (to ~1e-13 of the segment length after 80 rounds)."""
    ctr, R, half = box_frame(center, size, yaw, inflate)
    p0 = (np.atleast_2d(x0) - ctr) @ R
    p1 = (np.atleast_2d(x1) - ctr) @ R

    def dist(s):
        q = p0 + s[:, None] * (p1 - p0)
        return np.linalg.norm(np.maximum(np.abs(q) - half, 0.0), axis=1)

    lo = np.zeros(len(p0))
    hi = np.ones(len(p0))
    for _ in range(80):
        m1 = lo + (hi - lo) / 3.0
        m2 = hi - (hi - lo) / 3.0
        left = dist(m1) <= dist(m2)
        hi = np.where(left, m2, hi)
        lo = np.where(left, lo, m1)
    return np.minimum(dist(0.5 * (lo + hi)), np.minimum(dist(np.zeros(len(p0))), dist(np.ones(len(p0)))))


def point_cylinder_distance(q: np.ndarray, center_xy, radius: float, height: float) -> float:
    """Distance [m] from q (3,) to the solid vertical cylinder of ``radius`` over [0, height]."""
    dr = max(float(np.linalg.norm(np.asarray(q[:2], dtype=float) - np.asarray(center_xy, dtype=float))) - radius, 0.0)
    dz = max(q[2] - height, -q[2], 0.0)
    return float(np.hypot(dr, dz))


def segment_point_distance_2d(x0: np.ndarray, x1: np.ndarray, o: np.ndarray) -> float:
    """Distance [m] in the plane from point o (2,) to the segment x0-x1 (2,)."""
    d = x1 - x0
    dd = float(d @ d)
    s = 0.0 if dd == 0 else min(1.0, max(0.0, float((o - x0) @ d) / dd))
    return float(np.linalg.norm(x0 + s * d - o))


def clip_below(x0: np.ndarray, x1: np.ndarray, z: float):
    """The part (x0', x1') of the segment x0-x1 (3,) with height <= z, or None if empty."""
    if x0[2] > x1[2]:
        x0, x1 = x1, x0
    if x0[2] > z:
        return None
    if x1[2] <= z:
        return x0, x1
    s = (z - x0[2]) / (x1[2] - x0[2])
    return x0, x0 + s * (x1 - x0)


@njit(cache=True, inline="always")
def _slab(s0, d, lo, hi, t0, t1):
    """The parameter range [t0, t1] of the line s0 + t d (one coordinate) narrowed to
    where lo <= s0 + t d <= hi; an empty range has t0 > t1."""
    if abs(d) < 1e-15:
        if lo <= s0 <= hi:
            return t0, t1
        return np.inf, -np.inf
    ta = (lo - s0) / d
    tb = (hi - s0) / d
    return max(t0, min(ta, tb)), min(t1, max(ta, tb))


@njit(cache=True, inline="always")
def segment_may_hit_box(x0, y0, z0, x1, y1, z1, r, cx, cy, cz, hx, hy, hz, cos_yaw, sin_yaw) -> bool:
    """Whether the segment (x0, y0, z0)-(x1, y1, z1) of radius ``r`` may touch the box
    (centre, half extents, yaw by its cosine and sine): the segment meets the box grown by
    r along every axis (slab test), a superset of the true contacts."""
    dx0, dy0, dx1, dy1 = x0 - cx, y0 - cy, x1 - cx, y1 - cy
    a0, b0, c0 = cos_yaw * dx0 + sin_yaw * dy0, -sin_yaw * dx0 + cos_yaw * dy0, z0 - cz
    a1, b1, c1 = cos_yaw * dx1 + sin_yaw * dy1, -sin_yaw * dx1 + cos_yaw * dy1, z1 - cz
    t0, t1 = _slab(a0, a1 - a0, -hx - r, hx + r, 0.0, 1.0)
    t0, t1 = _slab(b0, b1 - b0, -hy - r, hy + r, t0, t1)
    t0, t1 = _slab(c0, c1 - c0, -hz - r, hz + r, t0, t1)
    return t0 <= t1


@njit(cache=True, inline="always")
def segment_hits_cylinder(x0, y0, z0, x1, y1, z1, r, cx, cy, zlo, zhi, radius) -> bool:
    """Whether the segment of radius ``r`` comes within ``radius + r`` of the vertical axis
    through (cx, cy) while between heights zlo - r and zhi + r."""
    t0, t1 = _slab(z0, z1 - z0, zlo - r, zhi + r, 0.0, 1.0)
    if not t0 <= t1:
        return False
    dx, dy = x1 - x0, y1 - y0
    ax, ay = x0 + t0 * dx - cx, y0 + t0 * dy - cy
    ex, ey = (t1 - t0) * dx, (t1 - t0) * dy
    ee = ex * ex + ey * ey
    t = min(max(-(ax * ex + ay * ey) / ee, 0.0), 1.0) if ee > 1e-30 else 0.0
    qx, qy = ax + t * ex, ay + t * ey
    return qx * qx + qy * qy <= (radius + r) ** 2


@njit(cache=True)
def _box_hits(P0, P1, R, cx, cy, cz, hx, hy, hz, cos_yaw, sin_yaw, out):
    for k in range(P0.shape[0]):
        out[k] = segment_may_hit_box(P0[k, 0], P0[k, 1], P0[k, 2], P1[k, 0], P1[k, 1], P1[k, 2], R[k],
                                     cx, cy, cz, hx, hy, hz, cos_yaw, sin_yaw)


@njit(cache=True)
def _cylinder_hits(P0, P1, R, CX, CY, zlo, zhi, radius, out):
    for k in range(P0.shape[0]):
        out[k] = segment_hits_cylinder(P0[k, 0], P0[k, 1], P0[k, 2], P1[k, 0], P1[k, 1], P1[k, 2], R[k],
                                       CX[k], CY[k], zlo, zhi, radius)


def _flat(shape, *arrays):
    """The arrays broadcast to ``shape`` (+ their trailing axis for points) and flattened."""
    out = []
    for a, pts in arrays:
        a = np.asarray(a, dtype=float)
        out.append(np.ascontiguousarray(np.broadcast_to(a, shape + (3,) if pts else shape).reshape((-1, 3) if pts else -1)))
    return out


def segments_may_hit_box(p0: np.ndarray, p1: np.ndarray, r, center, half, cos_yaw: float,
                         sin_yaw: float) -> np.ndarray:
    """:func:`segment_may_hit_box` of segments p0-p1 (..., 3) with radii ``r`` (broadcast):
    bool (...)."""
    p0, p1 = np.asarray(p0, dtype=float), np.asarray(p1, dtype=float)
    shape = np.broadcast_shapes(p0.shape[:-1], p1.shape[:-1], np.shape(r))
    P0, P1, R = _flat(shape, (p0, True), (p1, True), (r, False))
    out = np.empty(len(R), dtype=np.bool_)
    _box_hits(P0, P1, R, *(float(v) for v in center), *(float(v) for v in half), float(cos_yaw), float(sin_yaw), out)
    return out.reshape(shape)


def segments_hit_cylinder(p0: np.ndarray, p1: np.ndarray, r, cx, cy, zlo, zhi, radius) -> np.ndarray:
    """:func:`segment_hits_cylinder` of segments p0-p1 (..., 3) with radii ``r`` and axes
    (cx, cy) (scalars or arrays, broadcast): bool (...)."""
    p0, p1 = np.asarray(p0, dtype=float), np.asarray(p1, dtype=float)
    shape = np.broadcast_shapes(p0.shape[:-1], p1.shape[:-1], np.shape(r), np.shape(cx), np.shape(cy))
    P0, P1, R, CX, CY = _flat(shape, (p0, True), (p1, True), (r, False), (cx, False), (cy, False))
    out = np.empty(len(R), dtype=np.bool_)
    _cylinder_hits(P0, P1, R, CX, CY, float(zlo), float(zhi), float(radius), out)
    return out.reshape(shape)
