"""Properties of the tension distribution algorithm on random robots of every platform model.

Reference: HiGHS (scipy.optimize.linprog) on the same constraints ``W t = w, G t <= h``.
The LP maximises the uniform slack s of the normalised rows; s > 0 means the tension set
has an interior, s < 0 that it is empty. Cases are skipped (hypothesis.assume) only where

* W is rank deficient or badly conditioned (the TDA raises there; tested separately), or
* |s| <= NEAR_BOUNDARY * max tension: the set is within round-off of empty, where the
  TDA (tolerance 1e-10) and HiGHS (primal feasibility tolerance 1e-7) may legitimately
  disagree.

Rows constant on the solutions of W t = w (e.g. the sliding and lift-off rows of a robot
with a single base, whose resultant force W t = w fixes) once made the TDA report empty
sets as feasible with violated rows, and name non-irreducible conflicts; the regression
tests below keep that fixed.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given
from hypothesis import strategies as st
from shapely.geometry import Point, Polygon

import planner
from planner.errors import InputError, RankDeficientError
from planner.model.loader import robot_from_dict
from planner.tensions import distribute_tensions, tension_distribution

from conftest import (MODELS, NEAR_BOUNDARY, WRENCH_ROWS, base_to_world, examples,
                      lp_max_slack, make_case, planar3_r5_cases,
                      platform_position, problem_of, reference_geometry, robot_cases, rot_z,
                      tda, tension_scale, weight_wrench6, well_conditioned)

def sources(**kw):
    """One strategy per platform model, plus the 4-base 8-cable planar3 robot (r = 5)."""
    out = [pytest.param(robot_cases(models=(mdl,), **kw), id=mdl) for mdl in MODELS]
    out.append(pytest.param(planar3_r5_cases(**kw), id="planar3-r5"))
    return out


SOURCES = sources()  # a mix of empty and non-empty tension sets
FEASIBLE = sources(feasible=True)  # non-empty with the base rows (so also without)
# half clearly non-empty, half anything (near the boundary too)
EITHER = [pytest.param(f.values[0] | a.values[0], id=f.id) for f, a in zip(FEASIBLE, SOURCES)]


def _setup(case, base_conditions):
    s, W, w, G, h = problem_of(case, base_conditions)
    assume(well_conditioned(W))
    scale = tension_scale(case.robot)
    slack = lp_max_slack(W, w, G, h, cap=scale)
    return s, W, w, G, h, scale, slack




def _distribution(case, base_conditions):
    td = tda(case, base_conditions)
    expected_method = {0: "exact", 1: "interval", 2: "polygon"}.get(case.robot.r, "polytope")
    assert td.method == expected_method
    return td


@pytest.mark.parametrize("base_conditions", [True, False], ids=["mcdpr", "cdpr"])
@pytest.mark.parametrize("source", SOURCES)
@examples(60)
@given(data=st.data())
def test_feasibility_agrees_with_lp(source, base_conditions, data):
    case = data.draw(source, label="case")
    s, W, w, G, h, scale, slack = _setup(case, base_conditions)
    assume(abs(slack) > NEAR_BOUNDARY * scale)
    td = _distribution(case, base_conditions)
    assert td.feasible == (slack > 0), (slack, td.conflicts)
    if td.feasible:
        assert td.conflicts == ()
        assert td.tensions is not None and td.tensions.shape == (case.robot.m,)
    else:
        assert td.tensions is None and td.slack is None
        assert len(td.conflicts) >= 1


@pytest.mark.parametrize("base_conditions", [True, False], ids=["mcdpr", "cdpr"])
@pytest.mark.parametrize("source", EITHER)
@examples(60)
@given(data=st.data())
def test_tensions_satisfy_equilibrium_and_every_row(source, base_conditions, data):
    """Whenever the TDA reports feasible (near the boundary too), W t = w holds to 1e-9
    relative and every bound, tipping, sliding and lift-off row to 1e-9 x max tension."""
    case = data.draw(source, label="case")
    s, W, w, G, h, scale, slack = _setup(case, base_conditions)
    td = _distribution(case, base_conditions)
    if slack > NEAR_BOUNDARY * scale:
        assert td.feasible
    assume(td.feasible)
    t = td.tensions
    res = np.abs(W @ t - w).max()
    assert res <= 1e-9 * max(1.0, np.abs(w).max(), np.abs(W).max() * np.abs(t).max())
    viol = G @ t - h
    assert viol.max() <= 1e-9 * scale, dict(zip(td.labels, viol))
    np.testing.assert_allclose(td.slack, h - G @ t, atol=1e-9 * scale)
    assert len(td.labels) == len(h)
    # the stated parametrisation t = particular + N lam
    np.testing.assert_allclose(td.particular + td.nullspace @ td.lam, t, atol=1e-9 * scale)
    np.testing.assert_allclose(td.nullspace.T @ td.nullspace, np.eye(case.robot.r), atol=1e-10)
    np.testing.assert_allclose(W @ td.nullspace, 0, atol=1e-10 * max(1, np.abs(W).max()))


@pytest.mark.parametrize("source", FEASIBLE)
@examples(60)
@given(data=st.data())
def test_platform_equilibrium_from_forces(source, data):
    """The TDA's tensions hold the platform: sum u t + weight = 0 and the moments about
    the platform origin vanish, computed from an independent cable geometry (only the
    platform model's wrench components)."""
    case = data.draw(source, label="case")
    s, W, w, G, h, scale, slack = _setup(case, True)
    td = _distribution(case, True)
    assert td.feasible
    a, b, u, L = reference_geometry(case)
    pos = platform_position(case.model, case.platform)
    # the cables pull the platform towards the bases: force u t at the anchor b
    cable = np.r_[(u * td.tensions[:, None]).sum(axis=0),
                  np.cross(b - pos, u * td.tensions[:, None]).sum(axis=0)]
    ext = np.zeros(6) if case.external is None else case.external
    total = (cable + weight_wrench6(case) + ext)[WRENCH_ROWS[case.model]]
    assert np.abs(total).max() <= 1e-8 * max(1.0, np.abs(weight_wrench6(case)).max(),
                                             np.abs(ext).max(), td.tensions.max())


@pytest.mark.parametrize("source", FEASIBLE)
@examples(60)
@given(data=st.data())
def test_base_conditions_hold_physically(source, data):
    """Tipping and sliding checked without G: from each base's contact resultant the ZMP lies
    in the (world-frame) contact polygon and the resultant force lies in the friction
    pyramid of the base frame, with a non-negative normal force."""
    case = data.draw(source, label="case")
    s, W, w, G, h, scale, slack = _setup(case, True)
    td = _distribution(case, True)
    assert td.feasible
    t = td.tensions
    F, M = s.contact_resultants(t)
    zmp = s.zmp(t)
    tips = np.array([lbl.startswith("tipping:") for lbl in td.labels])
    all_tipping_hold = bool(np.all(td.slack[tips] >= -1e-9 * scale))
    assert all_tipping_hold
    tol = 1e-9 * scale
    for j, base in enumerate(case.spec["bases"]):
        pose = case.bases[j]
        m_b = base["mass"] * case.spec["gravity"]
        # the resultant force recomputed from the cables
        on_j = [i for i, c in enumerate(case.spec["cables"]) if c["base"] == base["name"]]
        a, b, u, L = reference_geometry(case)
        f = np.array([0.0, 0.0, m_b]) + (u[on_j] * t[on_j, None]).sum(axis=0)
        np.testing.assert_allclose(F[j], f, atol=1e-9 * max(m_b, scale))
        assert f[2] >= -tol  # no lift-off
        if f[2] <= 1e-6 * m_b:
            continue  # (almost) lifting off: no ZMP
        # ZMP in the contact polygon: cross-product test (with tolerance) and shapely
        C = np.array([base_to_world(pose, c)[:2] for c in base["contacts"]])
        e = np.roll(C, -1, axis=0) - C
        d = zmp[j] - C
        cross = e[:, 0] * d[:, 1] - e[:, 1] * d[:, 0]
        # -F_z cross / |e| is the tipping moment about the edge: bounded by the tolerance
        assert np.all(-f[2] * cross / np.linalg.norm(e, axis=1) <= tol), cross
        poly = Polygon(C)
        assert poly.buffer(tol / f[2] + 1e-12).contains(Point(zmp[j]))
        # friction pyramid in the base frame
        mu = base["friction"]
        if math.isfinite(mu):
            fl = rot_z(pose[2]).T @ f
            assert abs(fl[0]) <= mu * fl[2] + tol
            assert abs(fl[1]) <= mu * fl[2] + tol


@pytest.mark.parametrize("source", FEASIBLE)
@examples(30)
@given(data=st.data())
def test_tensions_continuous_in_the_pose(source, data):
    """Where the tension set keeps a clear interior, moving the platform by 1 micrometre
    (or micro-radian) moves the centroid tensions by a tiny amount (measured: at most about
    11 x 1e-6 x max tension on random robots; a jump would be of order max tension)."""
    case = data.draw(source, label="case")
    s, W, w, G, h, scale, slack = _setup(case, True)
    assume(slack > 1e-3 * scale)
    t0 = _distribution(case, True).tensions
    rng = np.random.default_rng(data.draw(st.integers(0, 2**32 - 1), label="direction_seed"))
    d = rng.normal(size=case.platform.shape)
    d *= 1e-6 / np.linalg.norm(d)
    cfg = planner.Configuration.of(case.robot, case.platform + d, case.bases)
    td = tension_distribution(case.robot, cfg, external=case.external)
    assert td.feasible
    assert np.abs(td.tensions - t0).max() <= 1e-3 * scale


def _perm_inverse(t_perm, perm):
    out = np.empty_like(t_perm)
    out[perm] = t_perm
    return out


@pytest.mark.parametrize("source", FEASIBLE)
@examples(50)
@given(data=st.data())
def test_centroid_independent_of_nullspace_basis(source, data):
    """Permuting the cables (columns of W and G), mixing the rows of W (M W t = M w) or
    rescaling the rows of G changes the null-space basis and the row normalisation the
    TDA sees, not the tension set: the centroid must be the same."""
    case = data.draw(source, label="case")
    base_conditions = data.draw(st.booleans(), label="base_conditions")
    s, W, w, G, h, scale, slack = _setup(case, base_conditions)
    assume(slack > NEAR_BOUNDARY * scale)
    ra = case.robot.arrays
    labels = case.robot.constraint_labels[: len(h)]
    ref = distribute_tensions(W, w, G, h, ra.t_min, ra.t_max, labels)
    assert ref.feasible
    assume(not ref.degenerate)
    rng = np.random.default_rng(data.draw(st.integers(0, 2**32 - 1), label="perm_seed"))
    m, n = case.robot.m, case.robot.n
    tol = 1e-7 * scale

    perm = rng.permutation(m)
    Q1, _ = np.linalg.qr(rng.normal(size=(n, n)))
    Q2, _ = np.linalg.qr(rng.normal(size=(n, n)))
    Mx = Q1 @ np.diag(rng.uniform(1.0, 5.0, n)) @ Q2
    D = rng.uniform(0.3, 3.0, len(h))
    variants = [  # (W, w, G, h, t_min, t_max, map back)
        (W[:, perm], w, G[:, perm], h, ra.t_min[perm], ra.t_max[perm], lambda t: _perm_inverse(t, perm)),
        (Mx @ W, Mx @ w, G, h, ra.t_min, ra.t_max, lambda t: t),
        (W, w, D[:, None] * G, D * h, ra.t_min, ra.t_max, lambda t: t),
    ]
    for W2, w2, G2, h2, lo, hi, back in variants:
        td = distribute_tensions(W2, w2, G2, h2, lo, hi, labels)
        assert td.feasible
        np.testing.assert_allclose(back(td.tensions), ref.tensions, atol=tol)


@pytest.mark.parametrize("base_conditions", [True, False], ids=["mcdpr", "cdpr"])
@pytest.mark.parametrize("source", SOURCES)
# infeasible cases are a minority for some sources (planar3-r5 without base rows): the
# filter health check then fails at random; Hypothesis still raises Unsatisfiable if no
# drawn case is infeasible, so the test cannot pass vacuously
@examples(40, suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])
@given(data=st.data())
def test_conflicts_are_an_irreducible_infeasible_subset(source, base_conditions, data):
    """The named conflict rows together with W t = w are infeasible (HiGHS), and dropping
    any one of them makes the rest feasible."""
    case = data.draw(source, label="case")
    s, W, w, G, h, scale, slack = _setup(case, base_conditions)
    assume(slack < -NEAR_BOUNDARY * scale)
    td = _distribution(case, base_conditions)
    assert not td.feasible
    labels = list(td.labels)
    assert len(set(td.conflicts)) == len(td.conflicts) >= 1
    assert set(td.conflicts) <= set(labels)
    assert len(td.conflicts) <= case.robot.r + 1  # a vertex of the Farkas system
    idx = [labels.index(c) for c in td.conflicts]
    sub = lp_max_slack(W, w, G[idx], h[idx], cap=scale)
    assert sub < 0, (td.conflicts, sub)
    for k in range(len(idx)):
        rest = idx[:k] + idx[k + 1:]
        if not rest:
            continue  # W t = w alone is solvable (W has full row rank)
        drop = lp_max_slack(W, w, G[rest], h[rest], cap=scale)
        assert drop >= -1e-9 * scale, (td.conflicts, td.conflicts[k], drop)


# ---------------------------------------------------------------------------------------
# regressions (rows constant on W t = w) and the known Qhull bug (strict xfails)


def test_redundant_constant_row_keeps_an_empty_set_empty():
    """W = [1 1 1], w = 1, 1 <= t_i <= 10 is empty (sum t >= 3 > 1). Without the extra row
    the TDA says so; adding the always-true row 'sum t <= 5' (constant on W t = w) makes it
    report feasible tensions [1/3, 1/3, 1/3], which violate t_min = 1."""
    W = np.array([[1.0, 1.0, 1.0]])
    w = np.array([1.0])
    G = np.vstack([-np.eye(3), np.eye(3)])
    h = np.r_[-np.ones(3), 10 * np.ones(3)]
    td = distribute_tensions(W, w, G, h, np.ones(3), 10 * np.ones(3))
    assert not td.feasible
    td = distribute_tensions(W, w, np.vstack([G, np.ones((1, 3))]), np.r_[h, 5.0],
                             np.ones(3), 10 * np.ones(3))
    assert not td.feasible
    assert set(td.conflicts) == {"row0", "row1", "row2"}


def test_redundant_constant_row_keeps_an_empty_set_empty_polytope():
    """The same with r = 3 (polytope path)."""
    W = np.ones((1, 4))
    G = np.vstack([-np.eye(4), np.eye(4), np.ones((1, 4))])
    h = np.r_[-np.ones(4), 10 * np.ones(4), 5.0]
    td = distribute_tensions(W, np.array([1.0]), G, h, np.ones(4), 10 * np.ones(4))
    assert not td.feasible


def test_violated_constant_row_is_the_whole_conflict():
    """W = [1 1], w = 1, 0 <= t_i <= 10 and the row t1 + t2 <= 0.5, which no solution of
    W t = w satisfies: it alone is the irreducible conflict."""
    W = np.array([[1.0, 1.0]])
    G = np.vstack([-np.eye(2), np.eye(2), W])
    h = np.array([0.0, 0.0, 10.0, 10.0, 0.5])
    td = distribute_tensions(W, np.array([1.0]), G, h, np.zeros(2), 10 * np.ones(2))
    assert not td.feasible
    assert td.conflicts == ("row4",)


def test_single_base_robot_interval_conflict_is_irreducible():
    """The same on a random single-base point2 robot (r = 1): a tipping row violated
    whatever the tensions is reported alone (it once came with an unrelated bound)."""
    case = make_case("point2", 1, 9205)
    s, W, w, G, h = problem_of(case)
    assert case.robot.p == 1
    td = tda(case)
    assert not td.feasible
    idx = [list(td.labels).index(c) for c in td.conflicts]
    scale = tension_scale(case.robot)
    for k in range(len(idx)):
        rest = idx[:k] + idx[k + 1:]
        assert not rest or lp_max_slack(W, w, G[rest], h[rest], cap=scale) >= -1e-9 * scale


def test_qhull_failure_is_retried_not_replaced_by_the_vertex_mean(monkeypatch):
    """Make Qhull's default ConvexHull fail (as it does on rare inputs) on a plain box
    polytope with crowded vertices: the centroid must still be the volume centroid (or the
    result flagged), not the vertex mean."""
    import planner.tensions.polytope as polytope
    from scipy.spatial import ConvexHull, QhullError
    real = ConvexHull

    def flaky(points, *args, **kw):
        if not args and not kw.get("qhull_options"):
            raise QhullError("QH6347 qhull precision error (simulated)")
        return real(points, *args, **kw)

    monkeypatch.setattr(polytope, "ConvexHull", flaky)
    # t in [0, 10]^4 with t1 + t2 + t3 + t4 = 10 and the extra cut t1 <= 1: a 3-D
    # polytope (r = 3) whose vertex mean differs from its volume centroid
    W = np.ones((1, 4))
    G = np.vstack([-np.eye(4), np.eye(4), [[1.0, 0, 0, 0]]])
    h = np.r_[np.zeros(4), 10 * np.ones(4), 1.0]
    td = distribute_tensions(W, np.array([10.0]), G, h, np.zeros(4), 10 * np.ones(4))
    monkeypatch.undo()
    ref = distribute_tensions(W, np.array([10.0]), G, h, np.zeros(4), 10 * np.ones(4))
    assert td.feasible and ref.feasible and not ref.degenerate
    assert td.degenerate or np.allclose(td.tensions, ref.tensions, atol=1e-9)


def test_qhull_wide_merge_planar3_r5():
    """Found with scipy 1.17.1 / Qhull 2020.2 (depends on Qhull's rounding): the default
    hull of these vertices fails with QH6347; the centroid must still be exact."""
    case = make_case("planar3", 5, 1147316192, p=4, friendly=True)
    s, W, w, G, h = problem_of(case, base_conditions=False)
    ra = case.robot.arrays
    rng = np.random.default_rng(697418401)  # replay the draws of the property test
    rng.permutation(case.robot.m), rng.normal(size=(3, 3)), rng.normal(size=(3, 3)), rng.uniform(1, 5, 3)
    D = rng.uniform(0.3, 3.0, len(h))  # a positive scaling of the rows of G
    ref = distribute_tensions(W, w, G, h, ra.t_min, ra.t_max)
    td = distribute_tensions(W, w, D[:, None] * G, D * h, ra.t_min, ra.t_max)
    assert td.feasible and not td.degenerate
    np.testing.assert_allclose(td.tensions, ref.tensions, atol=1e-6 * ra.t_max.max())


@pytest.mark.parametrize("model,r,seed", [("point2", 2, 0), ("planar3", 3, 0), ("point3", 3, 0), ("spatial6", 2, 0)])
def test_single_base_robot_with_an_empty_set(model, r, seed):
    """Random single-base robots whose tension set is clearly empty (LP slack < 0) are
    reported infeasible (they were once reported feasible with violated rows)."""
    case = make_case(model, r, seed, p=1)
    s, W, w, G, h = problem_of(case)
    scale = tension_scale(case.robot)
    assert lp_max_slack(W, w, G, h, cap=scale) < -1e-3 * scale
    td = tda(case)
    assert not td.feasible, (td.tensions, (G @ td.tensions - h).max())


# ---------------------------------------------------------------------------------------
# rank-deficient wrench matrices


def _point3_in_a_vertical_plane() -> dict:
    base = {"mass": 20.0, "com": [0.0, 0.0, 0.3],
            "contacts": [[-0.3, -0.3], [0.3, -0.3], [0.3, 0.3], [-0.3, 0.3]],
            "friction": 0.5, "radius": 0.4, "height": 1.0, "mobility": "fixed"}
    return {"name": "flat", "platform": {"model": "point3", "mass": 1.0},
            "defaults": {"cable": {"tension": [0.0, 100.0], "speed": 1.0}},
            "bases": [dict(base, name="A"), dict(base, name="B"), dict(base, name="C")],
            "cables": [{"base": "A", "exit": [0.0, 0.0, 2.0]},
                       {"base": "B", "exit": [0.0, 0.0, 2.5]},
                       {"base": "C", "exit": [0.0, 0.0, 1.5]}]}


def test_rank_deficient_point3_in_a_vertical_plane_raises():
    robot = robot_from_dict(_point3_in_a_vertical_plane(), "flat.toml")
    # bases and platform all in the plane y = 0: every u has u_y = 0, rank W = 2 < 3
    config = planner.Configuration.of(robot, [1.0, 0.0, 1.0], [[-1, 0, 0], [3, 0, 0], [0.5, 0, 1.0]])
    for bc in (True, False):
        with pytest.raises(RankDeficientError) as exc:
            tension_distribution(robot, config, base_conditions=bc)
        assert isinstance(exc.value, InputError)
        msg = str(exc.value)
        assert msg.startswith("configuration: ") and "rank < 3" in msg and "\n" not in msg
    # the same robot off the plane is fine
    config = planner.Configuration.of(robot, [1.0, 0.5, 1.0], [[-1, 0, 0], [3, 0, 0], [0.5, 2, 0]])
    tension_distribution(robot, config)


def test_rank_deficient_spatial6_with_one_anchor_point_raises():
    case = make_case("spatial6", 2, 7)
    spec = case.spec
    for c in spec["cables"]:
        c["anchor"] = [0.1, -0.05, 0.02]  # every cable through one point: no moment about it
    robot = robot_from_dict(spec)
    config = planner.Configuration.of(robot, case.platform, case.bases)
    with pytest.raises(RankDeficientError, match="rank"):
        tension_distribution(robot, config)


def test_distribute_tensions_rank_deficient_raises():
    W = np.array([[1.0, 2.0, 3.0], [2.0, 4.0, 6.0]])
    G = np.vstack([-np.eye(3), np.eye(3)])
    h = np.r_[np.zeros(3), 10 * np.ones(3)]
    with pytest.raises(RankDeficientError):
        distribute_tensions(W, np.array([1.0, 2.0]), G, h, np.zeros(3), 10 * np.ones(3))


# ---------------------------------------------------------------------------------------
# shipped robots in a known configuration


def test_planar_2base_4cable_symmetric_configuration():
    robot = planner.load_robot("planar_2base_4cable")
    config = planner.Configuration.of(robot, [3.0, 1.5], [[0, 0, 0], [6, 0, np.pi]])
    td = tension_distribution(robot, config)
    assert td.feasible and td.method == "polygon"
    t = td.tensions
    # mirror symmetry about x = 3: c11 <-> c12, c21 <-> c22
    np.testing.assert_allclose(t[[0, 1]], t[[2, 3]], rtol=1e-9)
    assert np.all(t >= 0) and np.all(t <= 280)
    # heavier payload: eventually infeasible, with a named conflict
    heavy = tension_distribution(robot, config, payload=400.0)
    assert not heavy.feasible and heavy.conflicts


def test_mopick_square():
    robot = planner.load_robot("mopick")
    config = planner.Configuration.of(robot, [1.0, 1.0, 0.8], [[0, 0, 0], [2, 0, 0], [2, 2, 0], [0, 2, 0]])
    cdpr = tension_distribution(robot, config, base_conditions=False)
    assert cdpr.feasible
    np.testing.assert_allclose(cdpr.tensions, cdpr.tensions[0], rtol=1e-9)
    # with 5 kg bases the 1.2 m high exits tip them over at this spread
    mcdpr = tension_distribution(robot, config)
    assert not mcdpr.feasible
    assert all(c.startswith("tipping:") for c in mcdpr.conflicts)
