"""Capacity margin (planner/wrench/capacity_margin.py, thesis Eq. 4.31) and the required
wrench set.

References, all computed here:

* the V-representation margin (``method="hull"``, Qhull facets of the tension-vertex
  images): the HSM margin equals it to 1e-9 (x the wrench scale) where the RWS is inside,
  and has its sign where it is outside;
* for an inside point, the Euclidean distance to the AWS boundary: the minimum over the
  facets of scipy's own ConvexHull (built here from the independent wrench matrix of
  tests/conftest.py), and by HiGHS on the statics rows (no vertex, no facet): along the
  binding normal the AWS ends exactly mu away, along random directions no sooner;
* a box RWS: its margin is the minimum of its vertices' point margins;
* the binding facet: W_j^T e lies in the cone of the named rows of base j (NNLS), the
  margin is the support function minus e . x; when only cable limits are named the MCDPR
  margin is the cable-limits-only margin; the cable-limits-only AWS contains the MCDPR's,
  so inside it the classical margin is never smaller.
"""

from __future__ import annotations

import copy
import itertools

import numpy as np
import pytest
from hypothesis import assume, event, given
from hypothesis import strategies as st
from scipy.optimize import linprog, nnls
from scipy.spatial import QhullError

import planner
from planner.model.loader import robot_from_dict
from planner.statics.snapshot import statics_at
from planner.wrench import capacity_margin, required_wrench_set
from planner.wrench.aws_vrep import aws_points
from planner.wrench.tension_space import tension_spaces

from conftest import (MODELS, WRENCH_ROWS, examples, make_case, planar3_r5_cases, qhull_planes,
                      reference_wrench, reference_wrench_matrix, sized_cases)

TOL = 1e-9
#: HiGHS' primal feasibility tolerance is 1e-7: ray lengths are compared to 1e-6 x scale
LP_TOL = 1e-6

SIZES = {"point2": ((0, 1, 2, 3), None), "planar3": ((0, 1, 2, 3), None),
         "point3": ((0, 1, 2, 3), None), "spatial6": ((1, 2), (2, 3, 4))}
COUNT = {"point2": 60, "planar3": 60, "point3": 60, "spatial6": 30}


def sources():
    out = [pytest.param(mdl, sized_cases(mdl, *SIZES[mdl]), id=mdl) for mdl in MODELS]
    out.append(pytest.param("planar3", planar3_r5_cases(), id="planar3-r5"))
    return out


def wrench_scale(W, spaces, rws) -> float:
    pts = aws_points(W, spaces)
    return max(1.0, float(np.abs(pts).max(initial=0.0)), float(np.abs(rws).max(initial=0.0)))


def rws_of(case, s, kind: str, rng: np.random.Generator) -> np.ndarray:
    """A point RWS: the static wrench of the case (``weight``) or a random point inside the
    MCDPR's AWS (``inner``: W times a random convex combination of each T_j's vertices);
    None where the tension set is empty."""
    if kind == "weight":
        return required_wrench_set(case.robot, case.config, external=case.external)
    t = np.zeros(case.robot.m)
    for sp in tension_spaces(case.robot, s):
        if sp.empty:
            return None
        t[sp.cables] = rng.dirichlet(np.ones(len(sp.vertices))) @ sp.vertices
    return (s.W @ t)[None, :]


def agree(mu: float, ref: float, scale: float, what: str) -> None:
    if np.isinf(ref) or np.isinf(mu):
        assert mu == ref, f"{what}: hsm {mu} hull {ref}"
    elif ref > TOL * scale:
        assert abs(mu - ref) <= TOL * scale, f"{what}: hsm {mu!r} hull {ref!r}"
    elif ref < -TOL * scale:
        assert mu < 0, f"{what}: hsm {mu!r} hull {ref!r} (outside)"


def qhull_ok(W, spaces) -> bool:
    """Qhull's default options succeed on the AWS points (aws_hull reports a full AWS as
    flat where they do not, see test_aws.py::test_aws_hull_on_degenerate_points)."""
    pts = aws_points(W, spaces)
    if len(pts) <= W.shape[0]:
        return True
    try:
        qhull_planes(pts)
        return True
    except QhullError:
        return False


@pytest.mark.parametrize("model,source", sources())
@examples(40)
@given(data=st.data())
def test_hsm_margin_matches_hull_margin(model, source, data):
    """HSM against the V-representation: equal inside, same sign outside, with and without
    the base rows, for the case's static wrench and for a random point inside the AWS."""
    case = data.draw(source, label="case")
    kind = data.draw(st.sampled_from(["weight", "inner"]), label="rws")
    s = statics_at(case.robot, case.config)
    rws = rws_of(case, s, kind, np.random.default_rng(case.seed))
    assume(rws is not None)
    hsm = capacity_margin(case.robot, case.config, rws, method="hsm", statics=s)
    try:
        hull = capacity_margin(case.robot, case.config, rws, method="hull", statics=s)
    except QhullError:  # Qhull cannot build this hull (test_aws_hull_on_degenerate_points)
        event("aws_hull raised QhullError: hull margin not compared")
        return
    for with_bases, mu, ref in ((True, hsm.margin, hull.margin), (False, hsm.margin_cdpr, hull.margin_cdpr)):
        spaces = tension_spaces(case.robot, s, with_bases)
        if not qhull_ok(s.W, spaces):
            event("Qhull failed: hull margin not compared")
            continue
        scale = wrench_scale(s.W, spaces, rws)
        event(f"{'mcdpr' if with_bases else 'cdpr'} {'inside' if ref > TOL * scale else 'outside'}")
        agree(mu, ref, scale, "mcdpr" if with_bases else "cdpr")
    if kind == "inner":
        assert hsm.margin >= -TOL * wrench_scale(s.W, tension_spaces(case.robot, s), rws)


def ray_length(s, x: np.ndarray, e: np.ndarray, cap: float) -> float:
    """Largest step a (<= cap) with x + a e in the AWS: some t with W t = x + a e and
    G t <= h (HiGHS on the statics rows, no vertices involved)."""
    m = s.W.shape[1]
    c = np.zeros(m + 1)
    c[-1] = -1.0
    res = linprog(c, A_ub=np.hstack([s.G, np.zeros((len(s.h), 1))]), b_ub=s.h,
                  A_eq=np.hstack([s.W, -e[:, None]]), b_eq=x,
                  bounds=[(None, None)] * m + [(None, cap)], method="highs")
    assert res.status == 0, res.message
    return float(res.x[-1])


@pytest.mark.parametrize("model,source", sources())
@examples(25)
@given(data=st.data())
def test_inside_margin_is_the_distance_to_the_boundary(model, source, data):
    """For a point RWS inside the AWS, mu is the Euclidean distance to the boundary: the
    minimum over scipy's own Qhull facets (independent W), and the AWS ends exactly mu away
    along the binding normal and no sooner along random directions (HiGHS)."""
    case = data.draw(source, label="case")
    s = statics_at(case.robot, case.config)
    rng = np.random.default_rng(case.seed)
    rws = rws_of(case, s, "inner", rng)
    assume(rws is not None)
    res = capacity_margin(case.robot, case.config, rws, statics=s)
    spaces = tension_spaces(case.robot, s)
    scale = wrench_scale(s.W, spaces, rws)
    assume(res.margin > 1e-6 * scale)
    x = rws[0]
    # scipy's Qhull on the vertex images under the independent W
    W = reference_wrench_matrix(case)
    pts = aws_points(W, spaces)
    try:
        N, d, _ = qhull_planes(pts)
    except QhullError:
        assume(False)
    assert abs(res.margin - (d - N @ x).min()) <= TOL * scale
    np.testing.assert_allclose(res.vertex, x)
    e = res.normal
    assert abs(np.linalg.norm(e) - 1.0) <= 1e-12
    assert abs(ray_length(s, x, e, 10 * scale) - res.margin) <= LP_TOL * scale
    dirs = rng.normal(size=(5, len(x)))
    for u in dirs / np.linalg.norm(dirs, axis=1)[:, None]:
        assert ray_length(s, x, u, 10 * scale) >= res.margin - LP_TOL * scale


@pytest.mark.parametrize("model,source", sources())
@examples(25)
@given(data=st.data())
def test_box_rws_margin_is_the_worst_vertex(model, source, data):
    """required_wrench_set with half-widths: the 2^k vertices (k non-zero widths among the
    model's components; the other components' widths are ignored) of the box around the
    static wrench; its margin (both ways, with
    and without the base rows) is the minimum of the vertices' point margins."""
    case = data.draw(source, label="case")
    rng = np.random.default_rng(case.seed)
    # up to three non-zero widths among the model's components (at most 8 vertices)
    hw = rng.uniform(0.5, 20.0, 6)
    rows = WRENCH_ROWS[case.model]
    zero = rng.choice(rows, len(rows) - int(rng.integers(0, min(3, len(rows)) + 1)), replace=False)
    hw[zero] = 0.0
    hw[[i for i in range(6) if i not in rows]] = rng.uniform(0.5, 20.0)  # ignored components
    rws = required_wrench_set(case.robot, case.config, 0.0, hw, case.external)
    w0 = reference_wrench(case)
    wh = hw[WRENCH_ROWS[case.model]]
    corners = w0 + np.array(list(itertools.product(*[(-v, v) if v > 0 else (0.0,) for v in wh])))
    assert rws.shape == (2 ** int(np.sum(wh > 0)), case.robot.n)
    np.testing.assert_allclose(rws, corners, atol=1e-9 * max(1.0, np.abs(w0).max()))
    s = statics_at(case.robot, case.config)
    box = capacity_margin(case.robot, case.config, rws, statics=s)
    singles = [capacity_margin(case.robot, case.config, v[None, :], statics=s) for v in rws]
    mu = min(r.margin for r in singles)
    mu_c = min(r.margin_cdpr for r in singles)
    # equal up to the round-off of one matrix product against another
    scale = max(1.0, abs(mu) if np.isfinite(mu) else 1.0, abs(mu_c))
    assert box.margin == mu or abs(box.margin - mu) <= 1e-12 * scale, (box.margin, mu)
    assert abs(box.margin_cdpr - mu_c) <= 1e-12 * scale, (box.margin_cdpr, mu_c)
    if np.isfinite(box.margin):
        k = int(np.argmin([r.margin for r in singles]))
        assert box.binding == singles[k].binding
        np.testing.assert_array_equal(box.vertex, rws[k])


def cable_only(names) -> bool:
    return all(n.startswith("tension_") for n in names)


@pytest.mark.parametrize("model,source", sources())
@examples(COUNT["spatial6"])
@given(data=st.data())
def test_binding_facet_is_consistent(model, source, data):
    """The binding facet's names are constraints of the robot (the classical margin's only
    cable limits); W_j^T e lies in the cone of the named rows of each base (the face of T
    the facet comes from); mu = h(e) - e . x; with only cable limits named the MCDPR
    margin equals the classical one; inside the MCDPR AWS the classical margin is never
    smaller, and outside the classical AWS the MCDPR margin is negative too."""
    case = data.draw(source, label="case")
    kind = data.draw(st.sampled_from(["weight", "inner"]), label="rws")
    s = statics_at(case.robot, case.config)
    rws = rws_of(case, s, kind, np.random.default_rng(case.seed))
    assume(rws is not None)
    res = capacity_margin(case.robot, case.config, rws, statics=s)
    spaces = tension_spaces(case.robot, s)
    scale = wrench_scale(s.W, spaces, rws)
    labels = case.robot.constraint_labels
    assert np.isfinite(res.margin_cdpr) and cable_only(res.binding_cdpr) and res.binding_cdpr
    if not np.isfinite(res.margin):
        assert res.binding == ("aws_empty_or_flat",) and res.normal is None
        assert any(sp.empty for sp in spaces)
        return
    assert set(res.binding) <= set(labels), set(res.binding) - set(labels)
    e, x = res.normal, res.vertex
    # mu = h(e) - e . x, h the support function over the tension-space vertices
    h = sum((sp.vertices @ (s.W[:, sp.cables].T @ e)).max() for sp in spaces)
    assert abs(res.margin - (h - e @ x)) <= TOL * scale
    # normal cone: W_j^T e = A_named^T lambda, lambda >= 0, base by base
    named = set(res.binding)
    for sp in spaces:
        c = s.W[:, sp.cables].T @ e
        rows = [k for k, name in enumerate(sp.labels) if name in named]
        if np.abs(c).max() <= 1e-12:
            continue
        assert rows, f"base {sp.base}: W_j^T e = {c} but no constraint of it is named"
        lam, resid = nnls(sp.A[rows].T, c)
        assert resid <= 1e-7 * max(1.0, np.abs(c).max()), (
            f"base {sp.base}: W_j^T e is not in the cone of {[sp.labels[k] for k in rows]} ({resid:.3e})")
    # the classical AWS contains the MCDPR's
    if res.margin >= 0:
        assert res.margin_cdpr >= res.margin - TOL * scale
    if res.margin_cdpr < -TOL * scale:
        assert res.margin < 0
    if cable_only(res.binding) and res.margin > TOL * scale:
        event("binding: cable limits only")
        assert abs(res.margin - res.margin_cdpr) <= TOL * scale, (res.margin, res.margin_cdpr)


@pytest.mark.parametrize("model,source", sources())
@examples(25)
@given(data=st.data())
def test_classical_margin_bounds_the_mcdpr_margin(model, source, data):
    """margin <= margin_cdpr wherever the MCDPR margin is a distance (inside its AWS);
    outside the classical AWS the MCDPR margin is negative too (outside both, the
    facet-only values are not ordered: test_outside_both_the_margins_are_not_ordered);
    and with immovable bases (a huge mass, no friction limit) the two margins coincide."""
    case = data.draw(source, label="case")
    s = statics_at(case.robot, case.config)
    rws = required_wrench_set(case.robot, case.config, external=case.external)
    res = capacity_margin(case.robot, case.config, rws, statics=s)
    scale = wrench_scale(s.W, tension_spaces(case.robot, s, False), rws)
    if res.margin >= 0:
        assert res.margin <= res.margin_cdpr + TOL * scale
    if res.margin_cdpr < -TOL * scale:
        assert res.margin < 0
    spec = copy.deepcopy(case.spec)
    for b in spec["bases"]:
        b["mass"] = 1e9
        b["friction"] = float("inf")
    robot = robot_from_dict(spec, source="<heavy bases>")
    cfg = planner.Configuration.of(robot, case.platform, case.bases)
    heavy = capacity_margin(robot, cfg, rws)
    assert abs(heavy.margin - heavy.margin_cdpr) <= TOL * max(scale, 1.0)
    assert abs(heavy.margin_cdpr - res.margin_cdpr) <= TOL * scale
    assert cable_only(heavy.binding)


def test_outside_both_the_margins_are_not_ordered():
    """The MCDPR AWS lies inside the classical one, so inside it mu <= mu_cdpr; outside
    both, mu is the facet-only value (d - e . x over the facets, the definition), which is
    not monotone under inclusion: here mu = -38.26 > mu_cdpr = -41.56, by either method."""
    case = make_case("point2", 2, 1717)
    rws = required_wrench_set(case.robot, case.config, external=case.external)
    for method in ("hsm", "hull"):
        res = capacity_margin(case.robot, case.config, rws, method=method)
        assert res.margin_cdpr < res.margin < 0
        np.testing.assert_allclose([res.margin, res.margin_cdpr], [-38.2554980459817, -41.5593332233267],
                                   rtol=1e-9)


# ---------------------------------------------------------------------------------------
# special cases and shipped robots


def test_empty_tension_space_gives_minus_infinity():
    """A base that cannot hold its cables' minimum tension: the MCDPR AWS is empty, the
    margin -inf with binding 'aws_empty_or_flat' (both methods); the classical margin is
    finite."""
    robot = planner.load_robot("mopick")
    spec = copy.deepcopy(robot_spec("mopick"))
    spec["cables"][0]["tension"] = [14.0, 15.0]  # a 5 kg base pulled by 14 N at 1.2 m tips
    robot = robot_from_dict(spec)
    cfg = planner.Configuration.of(robot, [0.4, 0.4, 0.4], MOPICK_BASES)
    for method in ("hsm", "hull"):
        res = capacity_margin(robot, cfg, method=method)
        assert res.margin == -np.inf and res.binding == ("aws_empty_or_flat",)
        assert res.normal is None and res.vertex is None
        assert np.isfinite(res.margin_cdpr)


def robot_spec(name: str) -> dict:
    from planner.model.loader import read_toml, resolve_robot_path
    return read_toml(resolve_robot_path(name))


MOPICK_BASES = [[1.5, 1.5, 0.0], [-1.5, 1.5, 0.0], [-1.5, -1.5, 0.0], [1.5, -1.5, 0.0]]
NOMINAL = {
    "mopick": ([0.4, 0.4, 0.4], MOPICK_BASES, [2, 2, 2, 0, 0, 0]),
    "planar_2base_4cable": ([3.0, 1.5], [[0.0, 0.0, 0.0], [6.0, 0.0, np.pi]], [20, 0, 20, 0, 0, 0]),
    "planar_4base_8cable": ([3.0, 1.5, 0.0], [[0.0, 0.0, 0.0], [1.5, 0.0, 0.0], [4.5, 0.0, np.pi],
                                              [6.0, 0.0, np.pi]], [10, 0, 10, 0, 2, 0]),
    "fastkit": ([1.7, 0.0, 1.2, 0.0, 0.0, 0.0], [[0.0, 0.0, 0.0], [3.4, 0.0, np.pi]],
                [5, 5, 5, 0.5, 0.5, 0.5]),
    "spatial_4base_8cable": ([2.0, 1.5, 1.2, 0.0, 0.0, 0.0],
                             [[0.0, 0.0, 0.6435011087932844], [4.0, 0.0, 2.498091544796509],
                              [4.0, 3.0, -2.498091544796509], [0.0, 3.0, -0.6435011087932844]],
                             [10, 10, 10, 1, 1, 1]),
}


@pytest.mark.parametrize("name", list(NOMINAL))
def test_shipped_robots_at_their_nominal_configuration(name):
    """Both methods agree at each shipped robot's nominal configuration, for its weight and
    a box around it; the weight is inside the AWS there and the classical margin is at
    least the MCDPR's."""
    robot = planner.load_robot(name)
    pose, bases, hw = NOMINAL[name]
    cfg = planner.Configuration.of(robot, pose, bases)
    s = statics_at(robot, cfg)
    for rws in (required_wrench_set(robot, cfg), required_wrench_set(robot, cfg, 0.0, hw)):
        hsm = capacity_margin(robot, cfg, rws, method="hsm")
        hull = capacity_margin(robot, cfg, rws, method="hull")
        for wb, a, b in ((True, hsm.margin, hull.margin), (False, hsm.margin_cdpr, hull.margin_cdpr)):
            agree(a, b, wrench_scale(s.W, tension_spaces(robot, s, wb), rws), name)
        assert hsm.margin_cdpr >= hsm.margin - TOL * max(1.0, abs(hsm.margin))
    assert capacity_margin(robot, cfg).margin > 0


def test_payload_and_unknown_method():
    """The default RWS is the weight of platform and payload; a heavier payload lowers the
    margin of a point inside; an unknown method is refused."""
    robot = planner.load_robot("mopick")
    cfg = planner.Configuration.of(robot, [0.4, 0.4, 0.4], MOPICK_BASES)
    a = capacity_margin(robot, cfg)
    b = capacity_margin(robot, cfg, required_wrench_set(robot, cfg))
    assert a.margin == b.margin and a.binding == b.binding and a.margin_cdpr == b.margin_cdpr
    np.testing.assert_allclose(required_wrench_set(robot, cfg, 0.5), [[0.0, 0.0, 1.5 * 9.81]])
    assert capacity_margin(robot, cfg, payload=0.5).margin < a.margin
    with pytest.raises(ValueError):
        capacity_margin(robot, cfg, method="simplex")


def test_pinned_cable_on_a_two_cable_base():
    """planar_2base_4cable at its nominal configuration with cable c11 pinned at 40.1 N:
    the TDA is feasible, so the AWS is not empty and both margins are finite."""
    from planner.model.loader import read_toml, resolve_robot_path
    from planner.tensions import tension_distribution

    raw = copy.deepcopy(read_toml(resolve_robot_path("planar_2base_4cable")))
    raw["cables"][0]["tension"] = [40.1, 40.1]
    robot = robot_from_dict(raw)
    cfg = planner.Configuration.of(robot, *NOMINAL["planar_2base_4cable"][:2])
    assert tension_distribution(robot, cfg).feasible
    res = capacity_margin(robot, cfg)
    assert np.isfinite(res.margin) and np.isfinite(res.margin_cdpr)
