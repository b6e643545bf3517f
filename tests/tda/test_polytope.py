"""The r >= 3 volume centroid: exact against brute force on random polytopes, and on the
r = 5 case where Qhull's own triangulation of merged facets overlapped (cone volumes 1.2 %
above the hull volume, centroid tensions 0.5 N off after a change of the null-space basis)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.spatial import ConvexHull, HalfspaceIntersection

from conftest import make_case, problem_of
from planner.tda.distribute import distribute_tensions
from planner.tda.lambda_space import reduce_to_lambda
from planner.tda.polytope import chebyshev_centre, polytope_centroid


def test_centroid_of_the_overlapping_triangulation_case_is_basis_independent():
    case = make_case("planar3", 5, 10000000, p=4, friendly=True)
    s, W, w, G, h = problem_of(case, True)
    ra = case.robot.arrays
    ref = distribute_tensions(W, w, G, h, ra.t_min, ra.t_max)
    rng = np.random.default_rng(6)
    n = case.robot.n
    rng.permutation(case.robot.m)  # the draws of the property test that found it
    Q1, _ = np.linalg.qr(rng.normal(size=(n, n)))
    Q2, _ = np.linalg.qr(rng.normal(size=(n, n)))
    Mx = Q1 @ np.diag(rng.uniform(1.0, 5.0, n)) @ Q2
    mixed = distribute_tensions(Mx @ W, Mx @ w, G, h, ra.t_min, ra.t_max)
    assert ref.method == mixed.method == "polytope"
    np.testing.assert_allclose(mixed.tensions, ref.tensions, atol=1e-7 * float(ra.t_max.max()))
    # the triangulation Qhull gives by default for this basis is the overlapping one
    tP, N, A, b, _ = reduce_to_lambda(Mx @ W, Mx @ w, G, h)
    c, _ = chebyshev_centre(A, b, 1e4)
    V = HalfspaceIntersection(np.hstack([A, -b[:, None]]), c).intersections
    hull = ConvexHull(V)
    cones = np.abs(np.linalg.det(V[hull.simplices] - V[hull.vertices].mean(axis=0))).sum() / math.factorial(5)
    assert abs(cones / hull.volume - 1) > 1e-3


@pytest.mark.parametrize("seed", range(12))
def test_centroid_matches_monte_carlo(seed):
    """Random bounded polytopes in 3-5 dimensions: the centroid agrees with the mean of
    uniform samples (rejection from the bounding box) within 4 standard errors."""
    rng = np.random.default_rng(seed)
    r = 3 + seed % 3
    A = rng.normal(size=(4 * r, r))
    A /= np.linalg.norm(A, axis=1, keepdims=True)
    b = rng.uniform(0.5, 1.5, len(A))
    V, c = polytope_centroid(A, b, np.zeros(r))
    lo, hi = V.min(axis=0), V.max(axis=0)
    X = rng.uniform(lo, hi, size=(1_000_000, r))
    inside = X[np.all(X @ A.T <= b, axis=1)]
    assert len(inside) > 2_000
    se = inside.std(axis=0) / np.sqrt(len(inside))
    assert np.all(np.abs(inside.mean(axis=0) - c) <= 4 * se + 1e-12), (inside.mean(axis=0), c, se)
