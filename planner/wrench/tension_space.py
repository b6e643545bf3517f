"""Tension space of each base (thesis 4.1.1): the polytope T_j of its cables' tensions under
the cable limits and, for an MCDPR, that base's tipping, sliding and lift-off rows.

Every base row involves that base's cables only, so the tension set of the robot is the
product T = T_1 x ... x T_p (bases without cables contribute nothing). Vertices by double
description: exact interval (one cable), exact polygon clipping (two cables), Qhull's
half-space intersection around a Chebyshev centre (three or more), and for a polytope
without interior (a face pinned by equal limits, say) enumeration of row subsets.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass

import numpy as np

from planner.model.robot import Robot
from planner.statics.snapshot import Statics
from planner.tensions.interval import feasible_interval
from planner.tensions.polygon import clip_polygon
from planner.tensions.polytope import chebyshev_centre, polytope_centroid, unique_points


@dataclass(frozen=True, eq=False)
class TensionPolytope:
    """T_j = {t_j : A t_j <= b} of base ``base``.

    ``cables`` (m_j,) global cable indices; ``A`` (R_j, m_j), ``b`` (R_j,) with constraint
    names ``labels`` and global row indices ``rows`` (into ``Robot.constraint_labels``);
    ``vertices`` (v_j, m_j), empty (0, m_j) when T_j is empty.
    """

    base: int
    cables: np.ndarray
    A: np.ndarray
    b: np.ndarray
    rows: np.ndarray
    labels: tuple[str, ...]
    vertices: np.ndarray

    @property
    def empty(self) -> bool:
        return len(self.vertices) == 0

    def active(self, v: np.ndarray, tol: float = 1e-9) -> np.ndarray:
        """(R_j,) bool: rows holding with equality at the point ``v`` (m_j,)."""
        scale = max(1.0, float(np.abs(self.b).max(initial=0.0)))
        return np.abs(self.A @ v - self.b) <= tol * scale


def tension_spaces(robot: Robot, statics: Statics, with_bases: bool = True) -> list[TensionPolytope]:
    """The tension polytope of every base that carries cables, in base order.

    ``with_bases=False`` gives the cable-limits-only boxes (the classical CDPR)."""
    labels = robot.constraint_labels
    cable_base = robot.arrays.cable_base
    row_base = robot.constraint_base.copy()
    m = robot.m
    row_base[:m] = cable_base
    row_base[m:2 * m] = cable_base
    R = len(labels) if with_bases else 2 * m
    out = []
    for j in range(robot.p):
        cables = np.where(cable_base == j)[0]
        if len(cables) == 0:
            continue
        rows = np.where(row_base[:R] == j)[0]
        A = statics.G[np.ix_(rows, cables)]
        b = statics.h[rows]
        out.append(TensionPolytope(j, cables, A, b, rows, tuple(labels[k] for k in rows),
                                   polytope_vertices(A, b, float(robot.arrays.t_max[cables].max()))))
    return out


def polytope_vertices(A: np.ndarray, b: np.ndarray, extent: float) -> np.ndarray:
    """Vertices (v, d) of the bounded polytope ``A x <= b`` in R^d, (0, d) when empty.

    ``extent`` bounds |x_i| (the largest tension limit)."""
    d = A.shape[1]
    tol = 1e-10 * max(1.0, extent)
    if d == 1:
        lo, hi, _, _ = feasible_interval(np.ascontiguousarray(A[:, 0]), np.ascontiguousarray(b), tol)
        if lo > hi + tol:
            return np.zeros((0, 1))
        if hi - lo <= tol:
            return np.array([[0.5 * (lo + hi)]])
        return np.array([[lo], [hi]])
    if d == 2:
        V, _ = clip_polygon(np.ascontiguousarray(A), np.ascontiguousarray(b), 2.0 * extent + 1.0)
        return unique_points(V, tol)
    centre, radius = chebyshev_centre(A, b, 2.0 * extent + 1.0)
    if centre is None or radius < -tol:
        return np.zeros((0, d))
    if radius > 1e-7 * max(1.0, extent):
        V, _ = polytope_centroid(A, b, centre)
        return V
    return _vertices_by_enumeration(A, b, tol)


def _vertices_by_enumeration(A: np.ndarray, b: np.ndarray, tol: float) -> np.ndarray:
    """Vertices of a polytope without interior: every feasible point where d independent
    rows hold with equality (small d and few rows only)."""
    R, d = A.shape
    pts = []
    for rows in itertools.combinations(range(R), d):
        M = A[list(rows)]
        if abs(np.linalg.det(M)) < 1e-12 * max(1.0, np.abs(M).max() ** d):
            continue
        x = np.linalg.solve(M, b[list(rows)])
        if np.all(A @ x <= b + tol * 10):
            pts.append(x)
    if not pts:
        return np.zeros((0, d))
    return unique_points(np.array(pts), tol * 10)
