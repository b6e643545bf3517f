"""Base stability from cable tensions, vectorised over samples: ground contact resultants,
the zero moment point (ZMP) normalised in each base's footprint, friction and lift-off
(thesis 3.1.2; the same physics as :mod:`planner.statics.base_stability`, written here
independently for many samples at once)."""

from __future__ import annotations

import numpy as np

from planner.model.robot import Robot


def contact_resultants(robot: Robot, bases: np.ndarray, exits: np.ndarray, units: np.ndarray, tensions: np.ndarray):
    """Ground reaction force F (K, p, 3) and its moment M (K, p, 3) about the world origin:
    the base's weight at its com plus the cables' pull ``-u t`` at the exit points
    (bases (K, p, 3), exits and unit vectors (K, m, 3) from anchor to exit, tensions (K, m))."""
    K, p = bases.shape[0], robot.p
    F = np.zeros((K, p, 3))
    M = np.zeros((K, p, 3))
    for j, b in enumerate(robot.bases):
        Wj = b.mass * robot.gravity
        c, s = np.cos(bases[:, j, 2]), np.sin(bases[:, j, 2])
        gx = bases[:, j, 0] + c * b.com[0] - s * b.com[1]
        gy = bases[:, j, 1] + s * b.com[0] + c * b.com[1]
        F[:, j, 2] = Wj
        M[:, j, 0] = gy * Wj
        M[:, j, 1] = -gx * Wj
    for i, cab in enumerate(robot.cables):
        f = units[:, i] * tensions[:, i:i + 1]
        F[:, cab.base] += f
        M[:, cab.base] += np.cross(exits[:, i], f)
    return F, M


def zmp(F: np.ndarray, M: np.ndarray) -> np.ndarray:
    """ZMP (K, p, 2) on the floor; NaN where the vertical force is not positive."""
    with np.errstate(divide="ignore", invalid="ignore"):
        out = np.stack([-M[..., 1] / F[..., 2], M[..., 0] / F[..., 2]], axis=-1)
    out[F[..., 2] <= 1e-12] = np.nan
    return out


def _chord(P: np.ndarray, level: np.ndarray, level_axis: int, along: int):
    """Extent (lo, hi) (K,) along ``along`` of the convex polygon P (c, 2) cut at
    ``P[:, level_axis] == level`` (K,)."""
    lo = np.full(level.shape, np.inf)
    hi = np.full(level.shape, -np.inf)
    c = len(P)
    for k in range(c):
        p0, p1 = P[k], P[(k + 1) % c]
        d0 = p0[level_axis] - level
        d1 = p1[level_axis] - level
        cross = d0 * d1 <= 0
        den = p1[level_axis] - p0[level_axis]
        with np.errstate(divide="ignore", invalid="ignore"):
            s = np.where(den != 0, d0 / (d0 - d1), 0.0)
        x = np.where(den != 0, p0[along] + s * (p1[along] - p0[along]), np.minimum(p0[along], p1[along]))
        x2 = np.where(den != 0, x, np.maximum(p0[along], p1[along]))
        lo = np.where(cross, np.minimum(lo, np.minimum(x, x2)), lo)
        hi = np.where(cross, np.maximum(hi, np.maximum(x, x2)), hi)
    return lo, hi


def normalized_zmp(robot: Robot, bases: np.ndarray, z: np.ndarray) -> np.ndarray:
    """Normalised ZMP (K, p, 2) [xi, eta] of world ZMPs z (K, p, 2) in each base's contact
    polygon (base frame): xi along the chord parallel to the base x axis at the point's y,
    eta along the chord parallel to y at its x (chords at the polygon's extreme when beyond
    it); both in [0, 1] exactly when the point lies in the polygon. NaN in, NaN out."""
    out = np.full(z.shape, np.nan)
    for j, b in enumerate(robot.bases):
        P = np.asarray(b.contacts, dtype=float)
        c, s = np.cos(bases[:, j, 2]), np.sin(bases[:, j, 2])
        dx, dy = z[:, j, 0] - bases[:, j, 0], z[:, j, 1] - bases[:, j, 1]
        q = np.stack([c * dx + s * dy, -s * dx + c * dy], axis=1)
        ok = np.all(np.isfinite(q), axis=1)
        for axis in (0, 1):
            other = 1 - axis
            level = np.clip(np.where(ok, q[:, other], 0.0), P[:, other].min(), P[:, other].max())
            lo, hi = _chord(P, level, other, axis)
            extent = P[:, axis].max() - P[:, axis].min()
            width = hi - lo
            with np.errstate(divide="ignore", invalid="ignore"):
                val = np.where(width > 1e-9 * extent, (q[:, axis] - lo) / width,
                               np.where(q[:, axis] == lo, 0.5,
                                        np.where(q[:, axis] < lo, (q[:, axis] - lo) / extent, 1.0 + (q[:, axis] - lo) / extent)))
            out[:, j, axis] = np.where(ok, val, np.nan)
    return out


def friction_use(robot: Robot, bases: np.ndarray, F: np.ndarray) -> np.ndarray:
    """(K, p) the largest friction-pyramid face value ``max(|f_x|, |f_y|) - mu f_z`` in the
    base frame (> 0: the base slides); -inf for frictionless-infinite bases."""
    out = np.full(F.shape[:2], -np.inf)
    for j, b in enumerate(robot.bases):
        if not np.isfinite(b.friction):
            continue
        c, s = np.cos(bases[:, j, 2]), np.sin(bases[:, j, 2])
        fx = c * F[:, j, 0] + s * F[:, j, 1]
        fy = -s * F[:, j, 0] + c * F[:, j, 1]
        out[:, j] = np.maximum(np.abs(fx), np.abs(fy)) - b.friction * F[:, j, 2]
    return out
