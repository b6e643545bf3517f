"""Centred zonotopes ``Z = {G x : |x_i| <= 1}`` by their facets (the hyperplane shifting
method on generators, as for the cable-limits-only AWS), and vertices of bounded
H-polytopes.

A facet normal of Z in R^d is orthogonal to d - 1 linearly independent generators; its
offset is the support function ``h(c) = sum_g |c . g|``. The generators with ``c . g != 0``
sit at ``x_g = sign(c . g)`` on the whole facet, the others (parallel to it) are free.
"""

from __future__ import annotations

import itertools
import math

import numpy as np
from scipy.spatial import HalfspaceIntersection, QhullError

from planner.tensions.polytope import unique_points

RANK_TOL = 1e-10
#: refuse to enumerate more generator subsets than this (use an LP membership test instead)
MAX_SUBSETS = 2_000_000


def zonotope_facets(G: np.ndarray, tol: float = RANK_TOL):
    """Facets of the centred zonotope with generators the columns of ``G`` (d, g).

    Returns ``normals`` (F, d) unit, ``offsets`` (F,) with ``normals @ z <= offsets`` on Z,
    and ``signs`` (F, g) in {-1, 0, +1}: the value of each generator coefficient on the
    whole facet (0: free). Generators of (near) zero length are ignored (sign 0). Raises
    ``ValueError`` when the generators do not span R^d (Z has no interior).
    """
    G = np.asarray(G, dtype=float)
    d, g = G.shape
    scale = max(float(np.abs(G).max(initial=0.0)), 1e-300)
    live = np.where(np.linalg.norm(G, axis=0) > tol * scale)[0]
    if len(live) == 0 or np.linalg.matrix_rank(G[:, live], tol=tol * scale * max(d, 1)) < d:
        raise ValueError("the generators do not span the space: the zonotope has no interior")
    if d == 1:
        E = np.array([[1.0], [-1.0]])
    else:
        nsub = math.comb(len(live), d - 1)
        if nsub > MAX_SUBSETS:
            raise ValueError(f"{nsub} generator subsets of size {d - 1}: too many to enumerate")
        subsets = np.array(list(itertools.combinations(live, d - 1)), dtype=np.int64)  # (S, d-1)
        M = np.transpose(G[:, subsets], (1, 2, 0))  # (S, d-1, d): rows are generators
        _, s, Vt = np.linalg.svd(M)
        ok = s[:, -1] > tol * np.maximum(s[:, 0], 1e-300)
        E = Vt[ok, -1, :]
        E = E / np.linalg.norm(E, axis=1, keepdims=True)
        E = _unique_directions(np.vstack([E, -E]))
    proj = E @ G  # (F, g)
    offsets = np.abs(proj).sum(axis=1)
    ptol = tol * 1e2 * np.maximum(np.linalg.norm(G, axis=0), 1e-300)
    signs = np.where(np.abs(proj) > ptol, np.sign(proj), 0.0)
    return E, offsets, signs


def _unique_directions(E: np.ndarray, tol: float = 1e-9) -> np.ndarray:
    key = np.round(E / tol).astype(np.int64)
    _, idx = np.unique(key, axis=0, return_index=True)
    return E[np.sort(idx)]


def zonotope_vertices_2d(G: np.ndarray) -> np.ndarray:
    """Vertices (v, 2) of a centred planar zonotope, counter-clockwise (generators summed in
    angular order): exact and cheap, for plotting."""
    G = np.asarray(G, dtype=float)
    G = G[:, np.linalg.norm(G, axis=0) > 0]
    G = np.where((G[1] < 0) | ((G[1] == 0) & (G[0] < 0)), -G, G)  # upper half-plane
    G = G[:, np.argsort(np.arctan2(G[1], G[0]))]
    start = -G.sum(axis=1)
    steps = np.hstack([2 * G, -2 * G])
    return start + np.cumsum(steps, axis=1).T[np.r_[len(steps[0]) - 1, 0:len(steps[0]) - 1]]


def hrep_vertices(normals: np.ndarray, offsets: np.ndarray, interior: np.ndarray,
                  tol: float = 1e-9) -> np.ndarray:
    """Vertices (v, n) of the bounded polytope ``normals @ x <= offsets`` with ``interior``
    (n,) strictly inside (Qhull's half-space intersection; duplicates merged)."""
    normals = np.asarray(normals, dtype=float)
    offsets = np.asarray(offsets, dtype=float)
    if normals.shape[1] == 1:  # an interval (Qhull needs two dimensions)
        a = normals[:, 0]
        hi = np.min(offsets[a > 0] / a[a > 0])
        lo = np.max(offsets[a < 0] / a[a < 0])
        return np.array([[lo], [hi]])
    H = np.hstack([normals, -offsets[:, None]])
    try:
        V = HalfspaceIntersection(H, np.asarray(interior, dtype=float)).intersections
    except QhullError:
        V = HalfspaceIntersection(H, np.asarray(interior, dtype=float), qhull_options="QJ").intersections
    V = V[np.all(np.isfinite(V), axis=1)]
    return unique_points(V, tol * max(1.0, float(np.abs(V).max(initial=0.0))))




def facet_mask(normals: np.ndarray, offsets: np.ndarray, vertices: np.ndarray,
               tol: float = 1e-8) -> np.ndarray:
    """(F,) bool: rows of ``normals @ x <= offsets`` whose plane holds ``n`` affinely
    independent vertices (a facet, not a redundant or lower-dimensional supporting plane)."""
    n = normals.shape[1]
    scale = max(1.0, float(np.abs(vertices).max(initial=0.0)))
    slack = offsets[:, None] - normals @ vertices.T  # (F, v)
    out = np.zeros(len(offsets), dtype=bool)
    for f in range(len(offsets)):
        on = vertices[np.abs(slack[f]) <= tol * scale]
        if len(on) < n:
            continue
        D = on[1:] - on[0]
        out[f] = np.linalg.matrix_rank(D, tol=tol * scale) == n - 1
    return out
