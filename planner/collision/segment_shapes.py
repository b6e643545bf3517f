"""Segments (cables) against boxes and vertical cylinders, in numpy: exact distances for
checks that report clearances, and conservative hit tests for pre-filters. The one home of
these computations (the transcription's independent check and the iterative planner's
collision pre-filter use them; FCL does the planners' exact collision checks).

Frames: world, metres. A box is given by its centre (3,), half extents (3,) and the cosine
and sine of its yaw about z; a cylinder stands on the floor or spans [zlo, zhi] about a
vertical axis through (cx, cy).
"""

from __future__ import annotations

import numpy as np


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


def clip_to_slab(s0: np.ndarray, d: np.ndarray, lo, hi, t0: np.ndarray, t1: np.ndarray):
    """Narrow the parameter ranges [t0, t1] of lines s0 + t d (arrays, one coordinate) to
    where lo <= s0 + t d <= hi; an empty range has t0 > t1."""
    with np.errstate(divide="ignore", invalid="ignore"):
        ta = (lo - s0) / d
        tb = (hi - s0) / d
    flat = np.abs(d) < 1e-15
    inside = (s0 >= lo) & (s0 <= hi)
    a = np.where(flat, np.where(inside, -np.inf, np.inf), np.minimum(ta, tb))
    b = np.where(flat, np.where(inside, np.inf, -np.inf), np.maximum(ta, tb))
    return np.maximum(t0, a), np.minimum(t1, b)


def segments_may_hit_box(p0: np.ndarray, p1: np.ndarray, r, center, half, cos_yaw: float,
                         sin_yaw: float) -> np.ndarray:
    """Whether segments p0-p1 (..., 3) of radius ``r`` (broadcast) may touch the box
    (centre (3,), half extents (3,), yaw by its cosine and sine): the segment meets the
    box grown by r along every axis (slab test), a superset of the true contacts."""
    cx, cy, cz = center

    def local(p):
        dx, dy = p[..., 0] - cx, p[..., 1] - cy
        return cos_yaw * dx + sin_yaw * dy, -sin_yaw * dx + cos_yaw * dy, p[..., 2] - cz

    s0, s1 = local(p0), local(p1)
    t0 = np.zeros(p0.shape[:-1])
    t1 = np.ones(p0.shape[:-1])
    for k, h in enumerate(half):
        t0, t1 = clip_to_slab(s0[k], s1[k] - s0[k], -h - r, h + r, t0, t1)
    return t0 <= t1


def segments_hit_cylinder(p0: np.ndarray, p1: np.ndarray, r, cx, cy, zlo, zhi, radius) -> np.ndarray:
    """Whether segments p0-p1 (..., 3) of radius ``r`` come within ``radius + r`` of the
    vertical axis through (cx, cy) (scalars or arrays broadcast to the segments) while
    between heights zlo - r and zhi + r."""
    t0, t1 = clip_to_slab(p0[..., 2], p1[..., 2] - p0[..., 2], zlo - r, zhi + r,
                          np.zeros(p0.shape[:-1]), np.ones(p0.shape[:-1]))
    hit_z = t0 <= t1
    t0, t1 = np.where(hit_z, t0, 0.0), np.where(hit_z, t1, 0.0)
    d = p1[..., :2] - p0[..., :2]
    axis = np.stack([np.broadcast_to(cx, t0.shape), np.broadcast_to(cy, t0.shape)], axis=-1)
    A = p0[..., :2] + t0[..., None] * d - axis
    E = (t1 - t0)[..., None] * d
    ee = np.sum(E * E, axis=-1)
    t = np.where(ee > 1e-30, np.clip(-np.sum(A * E, axis=-1) / np.where(ee > 1e-30, ee, 1.0), 0.0, 1.0), 0.0)
    Q = A + t[..., None] * E
    return hit_z & (np.sum(Q * Q, axis=-1) <= (radius + r) ** 2)
