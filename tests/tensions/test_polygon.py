"""The TDA's feasible sets and centroids against independent constructions.

* r = 1: the interval computed here from a scipy null-space basis; centroid = midpoint;
* r = 2: scipy.spatial.HalfspaceIntersection for the vertices and shapely for the area
  centroid, in a lambda-space of our own (scipy.linalg.null_space), compared in tension
  space (the centroid commutes with the isometry between the two lambda-spaces);
* r >= 3: HalfspaceIntersection plus a Delaunay triangulation for the volume centroid;
* the kernels clip_polygon, polygon_centroid and feasible_interval on random inputs
  against shapely.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import assume, given
from hypothesis import strategies as st
from scipy.spatial import ConvexHull, Delaunay, HalfspaceIntersection, QhullError
from shapely.geometry import Polygon, box

from planner.tensions.interval import feasible_interval
from planner.tensions.polygon import clip_polygon, polygon_centroid

from conftest import (MODELS, examples, own_chebyshev, own_lambda, planar3_r5_cases,
                      problem_of, robot_cases, tda, tension_scale)


def _own_set(case, base_conditions):
    s, W, w, G, h = problem_of(case, base_conditions)
    tP, N, A, b = own_lambda(W, w, G, h)
    scale = tension_scale(case.robot)
    keep = np.linalg.norm(A, axis=1) > 1e-12 * np.maximum(np.linalg.norm(G, axis=1), 1e-300)
    # rows constant on W t = w hold with margin in a feasible case (checked, then dropped)
    assert np.all(b[~keep] > -1e-9 * scale)
    return tP, N, A[keep], b[keep], scale


def _vertices(A, b, scale):
    centre, radius = own_chebyshev(A, b, cap=scale)
    assume(radius > 1e-6 * scale)  # a set with a clear interior: its centroid is well defined
    hs = HalfspaceIntersection(np.hstack([A, -b[:, None]]), centre)
    V = hs.intersections
    try:
        hull = ConvexHull(V)
    except QhullError:  # rare precision failures in 5-D: joggle (moves points ~1e-11)
        hull = ConvexHull(V, qhull_options="QJ")
    return V[hull.vertices]


@pytest.mark.parametrize("model", MODELS)
@examples(50)
@given(data=st.data())
def test_interval_midpoint(model, data):
    case = data.draw(robot_cases(models=(model,), r_values=(1,), feasible=True), label="case")
    bc = data.draw(st.booleans(), label="base_conditions")
    tP, N, A, b, scale = _own_set(case, bc)
    a = A[:, 0]
    lo = np.max(b[a < 0] / a[a < 0])
    hi = np.min(b[a > 0] / a[a > 0])
    assert lo < hi
    td = tda(case, bc)
    assert td.feasible and td.method == "interval" and not td.degenerate
    np.testing.assert_allclose(td.tensions, tP + N[:, 0] * 0.5 * (lo + hi), atol=1e-6 * scale)
    # the interval's end points map to the same two tension vectors (N may be flipped)
    ends_td = td.particular + np.outer(td.vertices[:, 0], td.nullspace[:, 0])
    ends = tP + np.outer([lo, hi], N[:, 0])
    err = min(np.abs(ends_td - ends).max(), np.abs(ends_td[::-1] - ends).max())
    assert err <= 1e-6 * scale


@pytest.mark.parametrize("model", MODELS)
@examples(50)
@given(data=st.data())
def test_polygon_centroid_matches_halfspace_intersection_and_shapely(model, data):
    case = data.draw(robot_cases(models=(model,), r_values=(2,), feasible=True), label="case")
    bc = data.draw(st.booleans(), label="base_conditions")
    tP, N, A, b, scale = _own_set(case, bc)
    V = _vertices(A, b, scale)
    poly = Polygon(V)
    assert poly.is_valid and poly.area > 0
    c = np.array(poly.centroid.coords[0])
    td = tda(case, bc)
    assert td.feasible and td.method == "polygon" and not td.degenerate
    np.testing.assert_allclose(td.tensions, tP + N @ c, atol=1e-6 * scale)
    # same polygon: vertices in tension space, area preserved by the isometry
    T_td = td.particular + td.vertices @ td.nullspace.T
    T_own = tP + V @ N.T
    dist = np.linalg.norm(T_td[:, None, :] - T_own[None, :, :], axis=2)
    assert dist.min(axis=1).max() <= 1e-6 * scale  # every TDA vertex is a true vertex
    assert dist.min(axis=0).max() <= 1e-6 * scale  # every true vertex is found
    assert abs(Polygon(td.vertices).area - poly.area) <= 1e-6 * max(poly.area, scale)
    assert Polygon(td.vertices).exterior.is_ccw


@pytest.mark.parametrize("source", [pytest.param(robot_cases(r_values=(3,), feasible=True), id="r3"),
                                    pytest.param(planar3_r5_cases(feasible=True), id="planar3-r5")])
@examples(40)
@given(data=st.data())
def test_polytope_centroid_matches_delaunay(source, data):
    case = data.draw(source, label="case")
    bc = data.draw(st.booleans(), label="base_conditions")
    tP, N, A, b, scale = _own_set(case, bc)
    V = _vertices(A, b, scale)
    r = N.shape[1]
    s, W, w, G, h = problem_of(case, bc)
    hull_volume = ConvexHull(V).volume

    def triangulation(opts):
        """Simplices (k, r + 1, r) of a Delaunay triangulation of V, None when it does not
        fill the hull exactly (in 5-D, scipy's default Qz can leave its point at infinity in
        the simplices, or overlapping ones)."""
        try:
            tri = Delaunay(V) if opts is None else Delaunay(V, qhull_options=opts)
        except QhullError:
            return None
        if tri.simplices.max() >= len(V):
            return None
        S = V[tri.simplices]
        vol = np.abs(np.linalg.det(S[:, 1:] - S[:, :1])).sum() / math.factorial(r)
        return S if abs(vol / hull_volume - 1) <= 1e-6 else None

    S = triangulation(None)
    if S is None:  # joggled input: a simplicial triangulation of the same points
        S = triangulation("QJ")
    assert S is not None, "no Delaunay triangulation of the vertices fills their hull"
    vol = np.abs(np.linalg.det(S[:, 1:] - S[:, :1]))
    c = (vol[:, None] * S.mean(axis=1)).sum(axis=0) / vol.sum()
    td = tda(case, bc)
    assert td.feasible and td.method == "polytope" and not td.degenerate
    assert td.lam.shape == (r,)
    np.testing.assert_allclose(td.tensions, tP + N @ c, atol=1e-6 * scale)


# ---------------------------------------------------------------------------------------
# the kernels


def _random_halfplanes(rng, k):
    ang = rng.uniform(0, 2 * np.pi, k)
    A = np.c_[np.cos(ang), np.sin(ang)] * rng.uniform(0.2, 3.0, k)[:, None]
    b = rng.uniform(-1.0, 3.0, k)
    return A, b


def _shapely_halfplanes(A, b, hw):
    poly = box(-hw, -hw, hw, hw)
    big = 10 * hw
    for (ax, ay), bk in zip(A, b):
        n = np.array([ax, ay]) / np.hypot(ax, ay)
        d = bk / np.hypot(ax, ay)
        p0 = n * d  # on the line
        tvec = np.array([-n[1], n[0]])
        half = Polygon([p0 - big * tvec, p0 + big * tvec, p0 + big * tvec - big * n, p0 - big * tvec - big * n])
        poly = poly.intersection(half)
    return poly


@examples(200)
@given(seed=st.integers(0, 2**32 - 1), k=st.integers(1, 12))
def test_clip_polygon_matches_shapely(seed, k):
    rng = np.random.default_rng(seed)
    A, b = _random_halfplanes(rng, k)
    hw = 5.0
    V, row = clip_polygon(A, b, hw)
    ref = _shapely_halfplanes(A, b, hw)
    if ref.is_empty or ref.area < 1e-9:
        assume(ref.is_empty)
        assert len(V) == 0 and 0 <= row < k
        return
    assert row == -1 and len(V) >= 3
    P = Polygon(V)
    assert P.exterior.is_ccw
    assert abs(P.area - ref.area) <= 1e-9 * max(1.0, ref.area)
    assert P.symmetric_difference(ref).area <= 1e-9
    assert np.all(A @ V.T <= b[:, None] + 1e-9)


@examples(200)
@given(seed=st.integers(0, 2**32 - 1), k=st.integers(3, 15))
def test_polygon_centroid_matches_shapely(seed, k):
    rng = np.random.default_rng(seed)
    pts = rng.normal(size=(k, 2)) * rng.uniform(0.01, 100.0) + rng.uniform(-1e3, 1e3, 2)
    hull = ConvexHull(pts)
    V = pts[hull.vertices]  # counter-clockwise
    c, area = polygon_centroid(np.ascontiguousarray(V))
    ref = Polygon(V)
    assert abs(area - ref.area) <= 1e-9 * ref.area
    np.testing.assert_allclose(c, ref.centroid.coords[0], atol=1e-9 * np.abs(V).max())


def test_polygon_centroid_is_not_the_vertex_mean():
    # many vertices crowded at one corner: the vertex mean is pulled there, the area
    # centroid of the unit square is not
    V = np.array([[0, 0], [1, 0], [1, 1], [0.001, 1], [0.0005, 0.9995], [0, 0.999]], dtype=float)
    c, area = polygon_centroid(V)
    ref = Polygon(V)
    np.testing.assert_allclose(c, ref.centroid.coords[0], atol=1e-12)
    assert np.linalg.norm(c - V.mean(axis=0)) > 0.05


def test_polygon_centroid_of_a_segment_is_the_vertex_mean():
    V = np.array([[0.0, 0.0], [2.0, 2.0]])
    c, area = polygon_centroid(V)
    assert area == 0
    np.testing.assert_allclose(c, [1.0, 1.0])


def test_clip_polygon_empty_reports_the_row():
    A = np.array([[1.0, 0.0], [0.0, 1.0], [-1.0, 0.0]])
    b = np.array([1.0, 1.0, -2.0])  # x <= 1 and x >= 2
    V, row = clip_polygon(A, b, 10.0)
    assert len(V) == 0 and row == 2


@examples(200)
@given(seed=st.integers(0, 2**32 - 1), k=st.integers(1, 10))
def test_feasible_interval_matches_brute_force(seed, k):
    rng = np.random.default_rng(seed)
    a = rng.normal(size=k)
    a[rng.random(k) < 0.1] = 0.0
    b = rng.normal(size=k)
    lo, hi, k_lo, k_hi = feasible_interval(a, b, 1e-12)
    if np.any((a == 0) & (b < -1e-12)):
        assert lo > hi and k_lo == k_hi and a[k_lo] == 0 and b[k_lo] < 0
        return
    ref_lo = max([bk / ak for ak, bk in zip(a, b) if ak < 0], default=-np.inf)
    ref_hi = min([bk / ak for ak, bk in zip(a, b) if ak > 0], default=np.inf)
    assert lo == ref_lo and hi == ref_hi
    if np.isfinite(lo):
        assert a[k_lo] < 0 and b[k_lo] / a[k_lo] == lo
    if np.isfinite(hi):
        assert a[k_hi] > 0 and b[k_hi] / a[k_hi] == hi
