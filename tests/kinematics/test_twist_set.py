"""Available twist set against brute force: the joint-velocity box vertices mapped by
J = A^-1 B and hulled (m = n), the vertices of the lifted polytope
{(t, q_dot_b) : |A t - B_b q_dot_b| <= l, |q_dot_b| <= q_max} projected and hulled (m > n),
LP membership of random twists; the thesis' subsystem polytopes against their own brute
force, and how they relate to the exact set."""

from __future__ import annotations

import dataclasses
import itertools

import numpy as np
import pytest
from hypothesis import event, given
from hypothesis import strategies as st
from scipy.spatial import ConvexHull, QhullError

import planner
from planner.kinematics import (available_twist_set, first_order_model, subsystem_twist_sets,
                                twist_feasible_lp)
from planner.kinematics.first_order import FirstOrderModel
from planner.kinematics.zonotope import hrep_vertices, zonotope_facets, zonotope_vertices_2d
from planner.wrench.aws_vrep import merge_planes

from conftest import examples, robot_cases
from kinematics_helpers import MOBILITIES, small_joint_count

LOW = ("point2", "planar3", "point3")  # brute-force hulls stay cheap for n <= 3


def box_vertices(limits: np.ndarray) -> np.ndarray:
    return np.array(list(itertools.product(*[(-v, v) for v in limits])))


def lifted_twist_vertices(fm: FirstOrderModel) -> np.ndarray:
    """Brute force: vertices of the lifted polytope in (t, q_dot_b), projected on t.

    Each vertex makes n + k of the m + k paired constraints tight (one side of each pair)."""
    n, k = fm.n, fm.k
    M = np.vstack([np.hstack([fm.A, -fm.B_b]), np.hstack([np.zeros((k, n)), np.eye(k)])])
    lim = np.concatenate([fm.cable_limits, fm.base_limits])
    signs = np.array(list(itertools.product([-1.0, 1.0], repeat=n + k))).T
    pts = []
    for S in itertools.combinations(range(fm.m + k), n + k):
        MS = M[list(S)]
        if abs(np.linalg.det(MS)) < 1e-12 * max(1.0, np.abs(MS).max()) ** (n + k):
            continue
        X = np.linalg.solve(MS, lim[list(S)][:, None] * signs)
        ok = np.all(np.abs(M @ X) <= lim[:, None] * (1 + 1e-9), axis=0)
        pts.append(X[:n, ok].T)
    return np.vstack(pts)


def hull_of(points: np.ndarray):
    """Qhull's hull, retried with wide facets allowed (zonotopes have many coplanar
    points) and then joggled; ``exact`` is False for the joggled hull."""
    for opts, exact in (("", True), ("Q12", True), ("QJ", False)):
        try:
            return ConvexHull(points, qhull_options=opts or None), exact
        except QhullError:
            continue
    raise AssertionError("Qhull failed on every option")


def same_vertices(V1: np.ndarray, V2: np.ndarray, rtol: float = 1e-7):
    """Two vertex lists of polytopes name the same points (so the same polytope)."""
    scale = max(np.abs(V1).max(), np.abs(V2).max())
    assert len(V1) == len(V2)
    for A, B in ((V1, V2), (V2, V1)):
        dist = np.abs(A[:, None, :] - B[None, :, :]).max(axis=2).min(axis=1)
        assert dist.max() <= rtol * scale


def same_polytope(ats, points: np.ndarray, rtol: float = 1e-7):
    """The ATS equals conv(points): mutual containment, equal volume and (when Qhull needs
    no joggle) the same facets."""
    scale = np.abs(points).max()
    hull, exact = hull_of(points)
    normals, offsets = merge_planes(hull.equations[:, :-1], -hull.equations[:, -1], tol=1e-7)
    assert ats.bounded
    assert ats.contains(points, tol=rtol).all()
    assert np.all(ats.vertices @ normals.T <= offsets + 1e-6 * scale)
    np.testing.assert_allclose(hull_of(ats.vertices)[0].volume, hull.volume, rtol=1e-6)
    if not exact:
        return
    assert len(ats.offsets) == len(offsets)
    for e, d in zip(ats.normals, ats.offsets):
        k = np.argmin(np.abs(normals - e).max(axis=1))
        np.testing.assert_allclose(normals[k], e, atol=1e-6)
        np.testing.assert_allclose(offsets[k], d, atol=1e-6 * scale)


@examples(50)
@given(case=robot_cases(models=LOW, r_values=(0,)), mob=st.lists(st.sampled_from(MOBILITIES), min_size=1, max_size=4))
def test_square_ats_is_the_image_of_the_joint_box(case, mob):
    """m = n: ATS = J Q, J = A^-1 B (thesis Eq. 5.25)."""
    case = small_joint_count(case, mob)
    fm = first_order_model(case.robot, case.config)
    if np.linalg.cond(fm.A) > 1e6:
        event("skipped: ill-conditioned A")
        return
    event(f"checked: n={fm.n} m={fm.m} k={fm.k}")
    J = np.linalg.solve(fm.A, fm.B)
    same_polytope(available_twist_set(fm), box_vertices(fm.joint_limits) @ J.T)


@examples(50)
@given(case=robot_cases(models=LOW, r_values=(1, 2)), mob=st.lists(st.sampled_from(MOBILITIES), min_size=1, max_size=4))
def test_redundant_ats_is_the_projection_of_the_lifted_polytope(case, mob):
    """m > n: ATS = projection of {(t, q_dot_b)} on t, by brute-force vertex enumeration."""
    case = small_joint_count(case, mob)
    fm = first_order_model(case.robot, case.config)
    if np.linalg.cond(fm.A) > 1e6:
        event("skipped: ill-conditioned A")
        return
    event(f"checked: n={fm.n} m={fm.m} k={fm.k}")
    same_polytope(available_twist_set(fm), lifted_twist_vertices(fm))


@examples(50)
@given(case=robot_cases(r_values=(0, 1, 2, 3)), mob=st.lists(st.sampled_from(MOBILITIES), min_size=1, max_size=4),
       seed=st.integers(0, 2**31))
def test_membership_agrees_with_lp(case, mob, seed):
    """Random twists in and around the ATS: the H-representation and the LP agree (away
    from the boundary), and every vertex is feasible by LP."""
    case = small_joint_count(case, mob)
    fm = first_order_model(case.robot, case.config)
    if np.linalg.cond(fm.A) > 1e6:
        event("skipped: ill-conditioned A")
        return
    event(f"checked: n={fm.n} m={fm.m} k={fm.k}")
    ats = available_twist_set(fm)
    rng = np.random.default_rng(seed)
    ext = np.abs(ats.vertices).max(axis=0)
    T = rng.uniform(-1.3, 1.3, (40, fm.n)) * ext
    slack = ats.slack(T)
    far = np.abs(slack) > 1e-6 * ext.max()
    lp = np.array([twist_feasible_lp(fm, t) for t in T[far]])
    np.testing.assert_array_equal(lp, slack[far] > 0)
    for v in ats.vertices[:20]:
        assert twist_feasible_lp(fm, v, tol=1e-7)
        assert not twist_feasible_lp(fm, v * (1 + 1e-4))


@examples(50)
@given(case=robot_cases(models=LOW, r_values=(0, 1, 2)), mob=st.lists(st.sampled_from(MOBILITIES), min_size=1, max_size=4),
       seed=st.integers(0, 2**31))
def test_thesis_subsystem_sets(case, mob, seed):
    """Each P_s is the image of the joint box by J^s; exact ATS = intersection of the P_s
    (subset of their union); m = n: a single polytope equal to the exact set."""
    case = small_joint_count(case, mob)
    fm = first_order_model(case.robot, case.config)
    if np.linalg.cond(fm.A) > 1e6:
        event("skipped: ill-conditioned A")
        return
    event(f"checked: n={fm.n} m={fm.m} k={fm.k}")
    th = subsystem_twist_sets(fm)
    ats = available_twist_set(fm)
    assert len(th.sets) + len(th.singular) == len(list(itertools.combinations(range(fm.m), fm.n)))
    for s in th.sets[:4]:
        lim = np.concatenate([fm.base_limits, fm.cable_limits[list(s.cables)]])
        same_polytope(s.polytope, box_vertices(lim) @ s.J.T)
    if fm.m == fm.n:
        assert len(th.sets) == 1
    # intersection by its vertices: the same polytope as the exact set
    E = np.vstack([s.polytope.normals for s in th.sets])
    d = np.concatenate([s.polytope.offsets for s in th.sets])
    same_vertices(ats.vertices, hrep_vertices(E, d, np.zeros(fm.n)))
    # random twists: exact => intersection => union
    rng = np.random.default_rng(seed)
    T = rng.uniform(-1.5, 1.5, (300, fm.n)) * np.abs(ats.vertices).max(axis=0)
    e, i, u = ats.contains(T), th.intersection_contains(T), th.union_contains(T)
    assert np.all(i[e]) and np.all(u[i])


def test_intersection_can_exceed_the_exact_set():
    """Helly's bound matters: one base joint shared by two cables and n = 1 (a base
    whose joints span n platform directions). Exact |t| <= 1, every P_s is |t| <= 2."""
    fm = FirstOrderModel(A=np.array([[1.0], [1.0]]), B_b=np.array([[1.0], [-1.0]]),
                         base_limits=np.array([1.0]), cable_limits=np.array([1.0, 1.0]),
                         base_joints=("b:x",), joint_base=np.array([0]), cable_names=("c1", "c2"),
                         twist_names=("vx",))
    ats = available_twist_set(fm)
    np.testing.assert_allclose(sorted(ats.vertices[:, 0]), [-1.0, 1.0])
    th = subsystem_twist_sets(fm)
    for s in th.sets:
        np.testing.assert_allclose(sorted(s.polytope.vertices[:, 0]), [-2.0, 2.0])
    assert th.intersection_contains([[1.5]])[0] and not ats.contains([[1.5]])[0]


def test_moving_bases_only_grow_the_ats():
    r = planner.load_robot("planar_4base_8cable")
    cfg = planner.Configuration.of(r, [3.0, 1.5, 0.0], [[0, 0, 0], [1.5, 0, 0], [4.5, 0, np.pi], [6, 0, np.pi]])
    fixed = available_twist_set(first_order_model(r, cfg, moving_bases=False))
    moving = available_twist_set(first_order_model(r, cfg))
    assert moving.contains(fixed.vertices).all()
    assert ConvexHull(moving.vertices).volume > 1.2 * ConvexHull(fixed.vertices).volume
    # fixed bases: the classical CDPR, |A t| <= l
    np.testing.assert_array_less(np.abs(fixed.vertices @ first_order_model(r, cfg).A.T),
                                 1.0 + 1e-9)


def feasible_joints(fm: FirstOrderModel, t: np.ndarray) -> np.ndarray:
    """Some q_dot_b within limits with the cable rates of t within theirs (LP), or None."""
    from scipy.optimize import linprog
    r = fm.A @ t
    A_ub = np.vstack([-fm.B_b, fm.B_b])
    b_ub = np.concatenate([fm.cable_limits - r, fm.cable_limits + r]) + 1e-9
    res = linprog(np.zeros(fm.k), A_ub=A_ub, b_ub=b_ub, bounds=[(-q, q) for q in fm.base_limits],
                  method="highs")
    return res.x if res.status == 0 else None


@pytest.mark.parametrize("moving", [False, True])
def test_binding_names_hold_on_the_facet(moving):
    """On a facet, every joint named ``<joint>:+`` / ``:-`` is at that limit for any joint
    velocities that produce a twist of the facet (here: a point inside the facet)."""
    fk = planner.load_robot("fastkit")
    cfg = planner.Configuration.of(fk, [1.2, 0.1, 1.0, 0.05, 0, 0.1], [[0, 0, 0], [3.4, 0, np.pi]])
    fm = first_order_model(fk, cfg, moving_bases=moving)
    ats = available_twist_set(fm)
    assert ats.bounded and len(ats.offsets) > 0
    lim = dict(zip(fm.joint_names, fm.joint_limits))
    for f in range(len(ats.offsets)):
        on = ats.vertices[np.abs(ats.normals[f] @ ats.vertices.T - ats.offsets[f]) < 1e-9]
        t = on.mean(axis=0)
        q = feasible_joints(fm, t) if fm.k else np.zeros(0)
        assert q is not None
        value = dict(zip(fm.joint_names, np.concatenate([q, fm.cable_rates(t, q)])))
        assert ats.binding[f]
        for b in ats.binding[f]:
            name, sign = b.rsplit(":", 1)
            np.testing.assert_allclose(value[name], lim[name] * (1 if sign == "+" else -1), atol=1e-6)


def test_zonotope_tools():
    rng = np.random.default_rng(3)
    G = rng.normal(size=(2, 5))
    E, d, signs = zonotope_facets(G)
    V = zonotope_vertices_2d(G)
    assert len(V) == 10 and len(E) == 10
    hull = ConvexHull(V)
    np.testing.assert_allclose(hull.volume, ConvexHull(box_vertices(np.ones(5)) @ G.T).volume)
    assert np.all(V @ E.T <= d + 1e-12)
    with pytest.raises(ValueError):
        zonotope_facets(np.array([[1.0, 2.0], [2.0, 4.0]]))
    np.testing.assert_allclose(np.abs(signs).sum(axis=1), 4)  # 1 free generator per edge


def test_unlimited_cables_and_rank_deficiency():
    """A cable without a speed limit adds no row; with too few limited cables the ATS is
    unbounded."""
    r = planner.load_robot("planar_2base_4cable")
    cfg = planner.Configuration.of(r, [3.0, 1.5], [[0, 0, 0], [6, 0, np.pi]])
    fm = first_order_model(r, cfg, moving_bases=False)
    lim = fm.cable_limits.copy()
    lim[[0, 1, 2]] = np.inf
    fm1 = dataclasses.replace(fm, cable_limits=lim)
    ats = available_twist_set(fm1)
    assert not ats.bounded and len(ats.offsets) == 2  # one slab |A_4 t| <= 1
    assert twist_feasible_lp(fm1, 100 * np.array([-fm.A[3, 1], fm.A[3, 0]]))  # A_4 t = 0
    with pytest.raises(ValueError):
        subsystem_twist_sets(fm1)


def fastkit_at(pose=(1.2, 0.1, 1.0, 0.05, -0.05, 0.1), rho2=3.4):
    fk = planner.load_robot("fastkit")
    return fk, planner.Configuration.of(fk, list(pose), [[0, 0, 0], [rho2, 0, np.pi]])


@pytest.mark.parametrize("moving", [False, True])
def test_fastkit_ats_against_brute_force(moving):
    """FASTKIT (m = 8, n = 6; the active base x-only when moving): the exact ATS is the
    projection of the lifted polytope, and equals the intersection of the thesis' 28
    subsystem polytopes (every base carries 4 <= n cables)."""
    fk, cfg = fastkit_at()
    fm = first_order_model(fk, cfg, moving_bases=moving)
    assert fm.k == int(moving)
    ats = available_twist_set(fm)
    same_polytope(ats, lifted_twist_vertices(fm))
    th = subsystem_twist_sets(fm)
    assert len(th.sets) + len(th.singular) == 28
    E = np.vstack([s.polytope.normals for s in th.sets])
    d = np.concatenate([s.polytope.offsets for s in th.sets])
    same_vertices(ats.vertices, hrep_vertices(E, d, np.zeros(6)))
    s0 = th.sets[0]  # a square subsystem: the image of its joint box
    lim = np.concatenate([fm.base_limits, fm.cable_limits[list(s0.cables)]])
    same_polytope(s0.polytope, box_vertices(lim) @ s0.J.T)
