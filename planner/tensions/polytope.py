"""The feasible set for r >= 3 degrees of redundancy: a convex polytope in lambda-space.

Its volume centroid is computed exactly: a Chebyshev centre from an LP (HiGHS) gives an
interior point, Qhull's half-space intersection the vertices, and a triangulation of the
hull into cones from the interior point the centroid. Cost grows with the number of
vertices (milliseconds for r = 5 with ~50 rows).
"""

from __future__ import annotations

import math

import numpy as np
from scipy.optimize import linprog
from scipy.spatial import ConvexHull, HalfspaceIntersection, QhullError


def chebyshev_centre(A: np.ndarray, b: np.ndarray, bound: float):
    """Centre (r,) and radius of the largest ball in ``{A lam <= b, |lam_i| <= bound}``;
    (None, -inf) when the set is empty."""
    R, r = A.shape
    norms = np.linalg.norm(A, axis=1)
    c = np.zeros(r + 1)
    c[-1] = -1.0
    res = linprog(c, A_ub=np.hstack([A, norms[:, None]]), b_ub=b,
                  bounds=[(-bound, bound)] * r + [(None, bound)], method="highs")
    if res.status != 0:
        return None, -math.inf
    return res.x[:r], float(res.x[-1])


def polytope_centroid(A: np.ndarray, b: np.ndarray, interior: np.ndarray):
    """Vertices (k, r) and volume centroid (r,) of the bounded set ``A lam <= b`` around the
    strictly interior point ``interior``.

    If Qhull cannot build the hull of the vertices as given (nearly coincident vertices can
    make it fail with a wide merge), it is retried with joggled input ('QJ', perturbation
    ~1e-11 relative); :class:`QhullError` propagates only if that fails too."""
    hs = HalfspaceIntersection(np.hstack([A, -b[:, None]]), interior)
    V = hs.intersections
    V = V[np.all(np.isfinite(V), axis=1)]
    V = _unique_rows(V)
    try:
        hull = ConvexHull(V)
    except QhullError:
        hull = ConvexHull(V, qhull_options="QJ")
    verts, cent, vol = _cone_centroid(V, hull)
    if vol > 0 and abs(vol / math.factorial(V.shape[1]) - hull.volume) > VOLUME_RTOL * hull.volume:
        # Qhull's triangulation ('Qt') of merged non-simplicial facets can overlap: the
        # cones' volumes then do not add up to the hull's (seen on a random r = 5 polytope:
        # 1.2 % too much, the centroid 0.5 N off). A joggled hull has simplicial facets only,
        # a proper triangulation of the same boundary (on the original points).
        verts, cent, vol = _cone_centroid(V, ConvexHull(V, qhull_options="QJ"))
    return verts, cent


#: relative mismatch between the cones' volume and Qhull's hull volume that rejects a
#: triangulation
VOLUME_RTOL = 1e-7


def _cone_centroid(V: np.ndarray, hull) -> tuple[np.ndarray, np.ndarray, float]:
    """Hull vertices, volume centroid and total cone volume (times r!) of the hull of V from
    the cones over its triangulated facets, apex the mean of the hull's vertices."""
    c0 = V[hull.vertices].mean(axis=0)
    simp = V[hull.simplices]  # (f, r, r): facets triangulated
    D = simp - c0
    vol = np.abs(np.linalg.det(D))
    cent = (c0 + simp.sum(axis=1)) / (V.shape[1] + 1)
    total = float(vol.sum())
    if total <= 0:
        return V[hull.vertices], c0, 0.0
    return V[hull.vertices], (vol[:, None] * cent).sum(axis=0) / total, total


def _unique_rows(V: np.ndarray, tol: float = 1e-9) -> np.ndarray:
    if len(V) == 0:
        return V
    scale = max(1.0, float(np.abs(V).max()))
    key = np.round(V / (tol * scale)).astype(np.int64)
    _, idx = np.unique(key, axis=0, return_index=True)
    return V[np.sort(idx)]


def unique_points(V: np.ndarray, tol: float) -> np.ndarray:
    """Rows of ``V`` with near-duplicates (max-norm distance <= tol) dropped, first kept."""
    if len(V) <= 1:
        return V
    keep = [0]
    for i in range(1, len(V)):
        if np.min(np.abs(V[keep] - V[i]).max(axis=1)) > tol:
            keep.append(i)
    return V[keep]
