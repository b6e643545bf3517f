"""The r >= 3 volume centroid: exact against brute force on random polytopes, and on the
r = 5 case where Qhull's own triangulation of merged facets overlapped (cone volumes 1.2 %
above the hull volume, centroid tensions 0.5 N off after a change of the null-space basis)."""

from __future__ import annotations

import math

import numpy as np
import pytest
import scipy
from scipy.spatial import ConvexHull, HalfspaceIntersection

from conftest import make_case, problem_of
from planner.tensions.distribute import distribute_tensions
from planner.tensions.lambda_space import reduce_to_lambda
from planner.tensions.polytope import chebyshev_centre, polytope_centroid


def _recorded_case():
    """The r = 5 case the property test found, in its own basis and in the mixed one."""
    case = make_case("planar3", 5, 10000000, p=4, friendly=True)
    s, W, w, G, h = problem_of(case, True)
    rng = np.random.default_rng(6)
    n = case.robot.n
    rng.permutation(case.robot.m)  # the draws of the property test that found it
    Q1, _ = np.linalg.qr(rng.normal(size=(n, n)))
    Q2, _ = np.linalg.qr(rng.normal(size=(n, n)))
    Mx = Q1 @ np.diag(rng.uniform(1.0, 5.0, n)) @ Q2
    return case, W, w, G, h, Mx


def _cone_excess(A, b):
    """(cone volumes over the hull volume) - 1 for Qhull's default triangulation of the
    polytope A lam <= b: 0 for a proper triangulation, > 0 where simplices overlap."""
    c, _ = chebyshev_centre(A, b, 1e4)
    V = HalfspaceIntersection(np.hstack([A, -b[:, None]]), c).intersections
    hull = ConvexHull(V)
    r = A.shape[1]
    cones = np.abs(np.linalg.det(V[hull.simplices] - V[hull.vertices].mean(axis=0))).sum()
    return cones / math.factorial(r) / hull.volume - 1


def test_centroid_of_the_recorded_case_is_basis_independent():
    """The property, whatever triangulation the installed Qhull gives: the centroid
    tensions do not depend on the basis the wrench rows are written in."""
    case, W, w, G, h, Mx = _recorded_case()
    ra = case.robot.arrays
    ref = distribute_tensions(W, w, G, h, ra.t_min, ra.t_max)
    mixed = distribute_tensions(Mx @ W, Mx @ w, G, h, ra.t_min, ra.t_max)
    assert ref.method == mixed.method == "polytope"
    np.testing.assert_allclose(mixed.tensions, ref.tensions, atol=1e-7 * float(ra.t_max.max()))


def test_recorded_case_still_shows_the_overlapping_triangulation():
    """The defect the guard was written for, where the installed Qhull still has it. It
    depends on floating-point details below the versions: with numpy 2.4.6 and scipy 1.17.1
    one machine gives an excess of 1.15 %, another a proper triangulation (excess 0)."""
    case, W, w, G, h, Mx = _recorded_case()
    tP, N, A, b, _ = reduce_to_lambda(Mx @ W, Mx @ w, G, h)
    excess = _cone_excess(A, b)
    if abs(excess) <= 1e-3:
        pytest.skip(f"the installed Qhull (scipy {scipy.__version__}) triangulates the recorded "
                    f"case properly (cone volume excess {excess:.1e}): no defect to show")
    assert excess > 1e-3


def test_overlapping_triangulation_is_detected_and_replaced(monkeypatch):
    """The guard itself, independent of what Qhull does today: a hull whose triangulation
    lists one facet simplex twice (cone volumes over the hull volume, the centroid pulled
    towards that facet) is rejected and the joggled hull used; the centroid equals the one
    from a proper triangulation."""
    import planner.tensions.polytope as polytope

    rng = np.random.default_rng(3)
    A = rng.normal(size=(16, 4))
    A /= np.linalg.norm(A, axis=1, keepdims=True)
    b = rng.uniform(0.5, 1.5, len(A))
    _, good = polytope_centroid(A, b, np.zeros(4))

    real_hull = polytope.ConvexHull
    calls = []

    class OverlappingHull:
        """A ConvexHull whose default triangulation repeats its first simplex."""

        def __init__(self, points, qhull_options=None):
            h = real_hull(points, qhull_options=qhull_options)
            calls.append(qhull_options)
            self.vertices, self.volume = h.vertices, h.volume
            self.simplices = h.simplices if qhull_options else np.vstack([h.simplices, h.simplices[:1]])

    monkeypatch.setattr(polytope, "ConvexHull", OverlappingHull)
    _, cent = polytope_centroid(A, b, np.zeros(4))
    assert calls == [None, "QJ"]
    np.testing.assert_allclose(cent, good, atol=1e-9)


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
