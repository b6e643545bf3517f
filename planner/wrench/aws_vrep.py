"""Available wrench set by its vertices (thesis 4.1.1, convex-hull method).

AWS = sum_j W_j T_j: the Cartesian product of the vertex sets of the T_j, mapped by W, and
their convex hull (Qhull). Exact but slow: the reference against which the hyperplane
shifting method is tested.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.spatial import ConvexHull, QhullError

from planner.wrench.tension_space import TensionPolytope


@dataclass(frozen=True, eq=False)
class WrenchHull:
    """``points`` (k, n) images of the tension-space vertices; ``normals`` (F, n) unit outward
    facet normals and ``offsets`` (F,) with ``normals @ w <= offsets`` inside (coplanar
    Qhull simplices merged). ``full_dimensional`` is False when the AWS has no interior
    (then ``normals`` is empty) or is empty (``points`` empty)."""

    points: np.ndarray
    normals: np.ndarray
    offsets: np.ndarray
    full_dimensional: bool
    volume: float


def aws_points(W: np.ndarray, spaces: list[TensionPolytope]) -> np.ndarray:
    """(prod v_j, n) wrenches W t for every vertex t of T = T_1 x ... x T_p."""
    n = W.shape[0]
    pts = np.zeros((1, n))
    for sp in spaces:
        if sp.empty:
            return np.zeros((0, n))
        img = sp.vertices @ W[:, sp.cables].T  # (v_j, n)
        pts = (pts[:, None, :] + img[None, :, :]).reshape(-1, n)
    return pts


def aws_hull(W: np.ndarray, spaces: list[TensionPolytope]) -> WrenchHull:
    """The V-representation of the AWS and its facets from Qhull."""
    n = W.shape[0]
    pts = aws_points(W, spaces)
    flat = WrenchHull(pts, np.zeros((0, n)), np.zeros(0), False, 0.0)
    if len(pts) <= n:
        return flat
    scale = max(1.0, float(np.abs(pts).max()))
    spread = pts - pts.mean(axis=0)
    if np.linalg.matrix_rank(spread, tol=1e-9 * scale) < n:
        return flat
    try:
        hull = ConvexHull(pts)
    except QhullError:
        # coincident points (cables on one line, equal limits) can defeat Qhull's default
        # precision handling: merge near-duplicates and try again
        key = np.round(pts / (1e-9 * scale)).astype(np.int64)
        _, idx = np.unique(key, axis=0, return_index=True)
        hull = ConvexHull(pts[np.sort(idx)])
        pts = pts[np.sort(idx)]
    E = hull.equations  # (F, n + 1): normal . x + offset <= 0 inside
    normals, offsets = merge_planes(E[:, :n], -E[:, n])
    return WrenchHull(pts, normals, offsets, True, float(hull.volume))


def merge_planes(normals: np.ndarray, offsets: np.ndarray, tol: float = 1e-9):
    """Merge (near-)identical planes (unit normals): Qhull triangulates facets."""
    scale = max(1.0, float(np.abs(offsets).max(initial=0.0)))
    keep: list[int] = []
    for i in range(len(normals)):
        if not keep:
            keep.append(i)
            continue
        K = np.array(keep)
        same = (np.abs(normals[K] - normals[i]).max(axis=1) <= tol) & (np.abs(offsets[K] - offsets[i]) <= tol * scale)
        if not same.any():
            keep.append(i)
    return normals[keep], offsets[keep]
