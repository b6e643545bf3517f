"""Tension spaces of the bases (planner/wrench/tension_space.py, thesis 4.1.1).

For each base j carrying cables, T_j = {t_j : cable limits, tipping, sliding, lift-off}
and its vertices. References: the rows of ``Statics.G, h`` (every base row involves its
own cables only, so T = T_1 x ... x T_p), and a brute-force vertex enumeration (every
m_j-row subset solved, feasible solutions kept, duplicates merged) from tests/conftest.py.
Cases: random robots of every platform model, with and without the base rows (the
cable-limits-only box has its 2^m_j corners), empty tension spaces (a cable whose minimum
tension tips or lifts its base) and flat ones (t_min = t_max for one cable or for all of a
base's cables).
"""

from __future__ import annotations

import copy
import itertools
import math

import numpy as np
import pytest
from hypothesis import assume, given
from hypothesis import strategies as st
from scipy.optimize import linprog

import planner
from planner.model.loader import robot_from_dict
from planner.statics.snapshot import statics_at
from planner.wrench.tension_space import polytope_vertices, tension_spaces

from conftest import (MODELS, brute_force_vertices, examples, make_case, planar3_r5_cases,
                      same_point_sets, sized_cases)

TOL = 1e-9
#: brute force only where the number of m_j-row subsets stays small (about 6 us each)
MAX_SUBSETS = 70_000


def sources():
    out = [pytest.param(sized_cases(mdl, (0, 1, 2, 3) if mdl != "spatial6" else (0, 1, 2),
                                    None if mdl != "spatial6" else (2, 3, 4)), id=mdl)
           for mdl in MODELS]
    out.append(pytest.param(planar3_r5_cases(), id="planar3-r5"))
    return out


def scale_of(sp) -> float:
    return max(1.0, float(np.abs(sp.b).max(initial=0.0)))


def rebuild(case, spec):
    """The case's configuration on a modified robot dict."""
    robot = robot_from_dict(spec, source="<modified>")
    return robot, planner.Configuration.of(robot, case.platform, case.bases)


def check_space(robot, s, sp, with_bases: bool, brute: bool = True) -> None:
    """Every property of one tension space against the statics rows and brute force."""
    m = robot.m
    R = len(s.h) if with_bases else 2 * m
    cables = np.asarray(sp.cables)
    assert np.array_equal(cables, np.where(robot.arrays.cable_base == sp.base)[0])
    # the rows: the base's cable limits and (with_bases) its own base rows, nothing else
    want = [i for i in range(R) if (i < 2 * m and robot.arrays.cable_base[i % m] == sp.base)
            or (i >= 2 * m and robot.constraint_base[i] == sp.base)]
    assert list(sp.rows) == want
    assert sp.labels == tuple(robot.constraint_labels[k] for k in want)
    np.testing.assert_array_equal(sp.A, s.G[np.ix_(want, cables)])
    np.testing.assert_array_equal(sp.b, s.h[want])
    others = np.setdiff1d(np.arange(m), cables)
    assert np.all(s.G[np.ix_(want, others)] == 0), "a base row involves another base's cables"

    scale = scale_of(sp)
    V = sp.vertices
    mj = len(cables)
    assert V.ndim == 2 and V.shape[1] == mj
    assert sp.empty == (len(V) == 0)
    if len(V):
        viol = V @ sp.A.T - sp.b
        k, i = np.unravel_index(np.argmax(viol), viol.shape)
        assert viol[k, i] <= TOL * scale, f"vertex {V[k]} violates {sp.labels[i]} by {viol[k, i]:.3e}"
        # a vertex: at least m_j linearly independent rows hold with equality
        for v in V:
            act = np.abs(sp.A @ v - sp.b) <= TOL * scale
            rank = np.linalg.matrix_rank(sp.A[act]) if act.any() else 0
            assert rank >= mj, (f"{v} has only {rank} independent active rows of {mj}: "
                                f"{[sp.labels[k] for k in np.where(act)[0]]}")
        # no vertex listed twice
        D = np.abs(V[:, None] - V[None]).max(axis=2)
        np.fill_diagonal(D, np.inf)
        assert D.min(initial=np.inf) > TOL * scale, "a vertex is listed twice"
    if brute and math.comb(len(sp.b), mj) <= MAX_SUBSETS:
        B = brute_force_vertices(sp.A, sp.b, TOL * scale)
        extra, missing = same_point_sets(V, B, 1e-7 * scale)
        assert len(missing) == 0, f"{len(missing)} vertices missing, e.g. {missing[:3]}"
        assert len(extra) == 0, f"{len(extra)} points are not vertices, e.g. {extra[:3]}"
        assert len(V) == len(B), (len(V), len(B))


@pytest.mark.parametrize("with_bases", [True, False], ids=["mcdpr", "cdpr"])
@pytest.mark.parametrize("source", sources())
@examples(30)
@given(data=st.data())
def test_vertices_are_exactly_the_vertices(source, with_bases, data):
    """Vertices satisfy every row to 1e-9 (x the largest right-hand side), each has m_j
    independent active rows, none repeats, and brute force finds the same set."""
    case = data.draw(source, label="case")
    s = statics_at(case.robot, case.config)
    spaces = tension_spaces(case.robot, s, with_bases)
    assert [sp.base for sp in spaces] == sorted(set(case.robot.arrays.cable_base.tolist()))
    for sp in spaces:
        check_space(case.robot, s, sp, with_bases)


@pytest.mark.parametrize("source", sources())
@examples(30)
@given(data=st.data())
def test_cable_limits_only_gives_the_box_corners(source, data):
    """Without the base rows T_j is the box of the cable limits: exactly its 2^m_j corners,
    and the MCDPR's T_j lies inside it."""
    case = data.draw(source, label="case")
    s = statics_at(case.robot, case.config)
    ra = case.robot.arrays
    boxes = tension_spaces(case.robot, s, with_bases=False)
    full = tension_spaces(case.robot, s, with_bases=True)
    for box, sp in zip(boxes, full):
        c = box.cables
        corners = np.array(list(itertools.product(*[(ra.t_min[i], ra.t_max[i]) for i in c])))
        assert len(box.vertices) == 2 ** len(c)
        extra, missing = same_point_sets(box.vertices, corners, 1e-12 * scale_of(box))
        assert len(extra) == len(missing) == 0, (box.vertices, corners)
        assert box.labels == tuple(l for l in sp.labels if l.startswith("tension_"))
        if not sp.empty:
            assert np.all(sp.vertices >= ra.t_min[c] - TOL * scale_of(sp))
            assert np.all(sp.vertices <= ra.t_max[c] + TOL * scale_of(sp))


def lp_feasible(A, b) -> bool:
    res = linprog(np.zeros(A.shape[1]), A_ub=A, b_ub=b, bounds=[(None, None)] * A.shape[1],
                  method="highs")
    return res.status == 0


@pytest.mark.parametrize("model", MODELS)
@examples(12)
@given(seed=st.integers(0, 2**32 - 100), r=st.sampled_from([0, 1, 2]))
def test_empty_tension_space_has_no_vertices(model, seed, r):
    """A base whose cables must pull 10^5 N (minimum tension) tips over or slides whatever
    the tensions: its T_j is empty (checked by an LP), with no vertices; the other bases'
    spaces are unaffected."""
    case = make_case(model, r, seed, friendly=True)
    spec = copy.deepcopy(case.spec)
    for c in spec["cables"]:
        if c["base"] == "B1":
            c["tension"] = [1e5, 2e5]
    robot, cfg = rebuild(case, spec)
    s = statics_at(robot, cfg)
    s0 = statics_at(case.robot, case.config)
    spaces = tension_spaces(robot, s)
    before = {sp.base: sp for sp in tension_spaces(case.robot, s0)}
    for sp in spaces:
        empty_lp = not lp_feasible(sp.A, sp.b)
        if sp.base == 0:
            # a steep cable pulling the base down onto its footprint can be held: skip those
            assume(empty_lp)
            assert sp.empty and sp.vertices.shape == (0, len(sp.cables))
        else:
            np.testing.assert_array_equal(sp.vertices, before[sp.base].vertices)
        check_space(robot, s, sp, True)


@pytest.mark.parametrize("dim", [1, 2, 3, 4])
def test_polytope_vertices_of_an_empty_system(dim):
    """x_0 >= 2 and x_0 <= 1 inside a box: no vertices, for every code path (interval,
    polygon, half-space intersection)."""
    A = np.vstack([np.eye(dim), -np.eye(dim), -np.eye(dim)[:1], np.eye(dim)[:1]])
    b = np.r_[np.full(dim, 10.0), np.zeros(dim), -2.0, 1.0]
    V = polytope_vertices(A, b, 10.0)
    assert V.shape == (0, dim)


def _pinned_spec(case, base: int, which: str):
    """A copy of the case's robot dict whose cables on ``base`` (one, or all) have
    t_min = t_max at a point strictly inside T_j (the Chebyshev centre of T_j), so that
    the pinned T_j is non-empty but flat; None when T_j has no interior."""
    s = statics_at(case.robot, case.config)
    sp = next(x for x in tension_spaces(case.robot, s) if x.base == base)
    A, b = sp.A, sp.b
    d = A.shape[1]
    norms = np.linalg.norm(A, axis=1)
    res = linprog(np.r_[np.zeros(d), -1.0], A_ub=np.hstack([A, norms[:, None]]), b_ub=b,
                  bounds=[(None, None)] * d + [(None, None)], method="highs")
    if res.status != 0 or res.x[-1] <= 1e-3 * scale_of(sp):
        return None, None
    centre = res.x[:d]
    spec = copy.deepcopy(case.spec)
    pinned = sp.cables[:1] if which == "one" else sp.cables
    for k, i in enumerate(sp.cables):
        if i in pinned:
            spec["cables"][i]["tension"] = [float(centre[k]), float(centre[k])]
    return spec, pinned


#: flat polygons (m_j = 2) are covered by the tests below
@pytest.mark.parametrize("which", ["one", "all"])
@pytest.mark.parametrize("mj", [1, 2, 3, 4])
@examples(10)
@given(seed=st.integers(0, 2**32 - 100))
def test_flat_tension_space(mj, which, seed):
    """t_min = t_max for one cable (or every cable) of a base with m_j cables: the flat
    T_j's vertices are those of brute force, the pinned tensions are exact, and a fully
    pinned base has a single vertex."""
    # point3 robots: m = 3 on three bases (m_j = 1), m = 4 on three bases (one carries 2),
    # m = m_j on one base (m_j >= 3)
    r, p = {1: (0, 3), 2: (1, 3)}.get(mj, (mj - 3, 1))
    check_flat(make_case("point3", r, seed, p=p, friendly=True), mj, which)


def check_flat(case, mj: int, which: str, skip=assume) -> None:
    base = int(np.argmax(np.bincount(case.robot.arrays.cable_base)))
    assert int(np.sum(case.robot.arrays.cable_base == base)) == mj
    spec, pinned = _pinned_spec(case, base, which)
    skip(spec is not None)
    robot, cfg = rebuild(case, spec)
    s = statics_at(robot, cfg)
    sp = next(x for x in tension_spaces(robot, s) if x.base == base)
    assert not sp.empty, "pinning at an interior point must leave T_j non-empty"
    check_space(robot, s, sp, True)
    cols = [list(sp.cables).index(i) for i in pinned]
    pins = robot.arrays.t_min[pinned]
    np.testing.assert_allclose(sp.vertices[:, cols], np.broadcast_to(pins, (len(sp.vertices), len(pins))),
                               rtol=0, atol=TOL * scale_of(sp))
    if which == "all" or mj == 1:
        assert len(sp.vertices) == 1
    elif mj == 2:
        assert len(sp.vertices) == 2  # a segment
    else:
        assert len(sp.vertices) >= mj  # an (m_j - 1)-dimensional polytope




@pytest.mark.parametrize("c", [0.3, 0.7, 0.8])
def test_flat_polygon_segment(c):
    """0 <= x1 <= 100 with x0 pinned at c: the segment's two end points."""
    A = np.array([[-1.0, 0.0], [0.0, -1.0], [1.0, 0.0], [0.0, 1.0]])
    V = polytope_vertices(A, np.array([-c, 0.0, c, 100.0]), 100.0)
    extra, missing = same_point_sets(V, np.array([[c, 0.0], [c, 100.0]]), 1e-9 * 100)
    assert len(V) == 2 and len(extra) == len(missing) == 0, V


def test_flat_polygon_point():
    """Both coordinates pinned: the single point (0.3, 0.7)."""
    A = np.array([[-1.0, 0.0], [0.0, -1.0], [1.0, 0.0], [0.0, 1.0]])
    V = polytope_vertices(A, np.array([-0.3, -0.7, 0.3, 0.7]), 100.0)
    np.testing.assert_allclose(V, [[0.3, 0.7]], atol=1e-9 * 100)


@pytest.mark.parametrize("which,seed", [("one", 0), ("one", 2), ("all", 2), ("all", 3)])
def test_flat_tension_space_two_cables(which, seed):
    """A point3 robot on three bases, one carrying two cables, one (or both) of them pinned
    at an interior point of T_j: T_j is a segment (or a point), not empty."""
    def skip(ok):
        assert ok, "no interior to pin at"

    check_flat(make_case("point3", 1, seed, p=3, friendly=True), 2, which, skip)
