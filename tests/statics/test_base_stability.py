"""Base tipping, sliding and lift-off rows against brute-force physics, the ZMP, and the
normalised ZMP against shapely."""

from __future__ import annotations

import math

import numpy as np
from hypothesis import given
from hypothesis import strategies as st
from shapely.geometry import Point, Polygon

import planner
from planner.model.loader import robot_from_dict
from planner.statics.base_stability import normalized_zmp
from planner.statics.snapshot import statics_at

from conftest import (base_to_world, ccw_polygon, examples, make_case, planar3_r5_cases,
                      reference_geometry, robot_cases, rot_z)


def _random_tensions(case, seed):
    rng = np.random.default_rng(seed)
    ra = case.robot.arrays
    return ra.t_min + rng.uniform(0, 1, case.robot.m) * (ra.t_max - ra.t_min)


def _row(robot, label):
    return robot.constraint_labels.index(label)


CASES = st.one_of(robot_cases(), planar3_r5_cases(), robot_cases(p=1))


@examples(60)
@given(case=CASES, seed=st.integers(0, 2**32 - 1))
def test_tipping_rows_are_moments_about_the_edges(case, seed):
    """(G t - h) of tipping row k is the moment about footprint edge k (axis from contact
    k to k+1) of the base weight at its com and of the cable forces -u t at the exits."""
    s = statics_at(case.robot, case.config)
    t = _random_tensions(case, seed)
    a, b, u, L = reference_geometry(case)
    g = case.spec["gravity"]
    val = s.G @ t - s.h
    for j, base in enumerate(case.spec["bases"]):
        pose = case.bases[j]
        on_j = [i for i, c in enumerate(case.spec["cables"]) if c["base"] == base["name"]]
        com = base_to_world(pose, base["com"])
        C = [base_to_world(pose, c) for c in base["contacts"]]
        k_n = len(C)
        for k in range(k_n):
            ck, cn = C[k], C[(k + 1) % k_n]
            axis = (cn - ck) / np.linalg.norm(cn - ck)
            moment = np.cross(com - ck, [0.0, 0.0, -base["mass"] * g])
            for i in on_j:
                moment = moment + np.cross(a[i] - ck, -u[i] * t[i])
            ref = axis @ moment
            got = val[_row(case.robot, f"tipping:{base['name']}:edge{k + 1}")]
            assert abs(got - ref) <= 1e-9 * max(1.0, abs(ref), base["mass"] * g, t.max())


@examples(60)
@given(case=CASES, seed=st.integers(0, 2**32 - 1))
def test_sliding_and_lift_off_rows_are_the_friction_pyramid(case, seed):
    """Sliding rows: (+-f_x, +-f_y in the base frame) - mu f_z of the contact resultant
    f = (0, 0, m g) + sum u t; lift-off: -f_z. Infinite friction: no sliding rows."""
    s = statics_at(case.robot, case.config)
    t = _random_tensions(case, seed)
    a, b, u, L = reference_geometry(case)
    val = s.G @ t - s.h
    labels = case.robot.constraint_labels
    for j, base in enumerate(case.spec["bases"]):
        name = base["name"]
        on_j = [i for i, c in enumerate(case.spec["cables"]) if c["base"] == name]
        f = np.array([0.0, 0.0, base["mass"] * case.spec["gravity"]]) + (u[on_j] * t[on_j, None]).sum(axis=0)
        fl = rot_z(case.bases[j][2]).T @ f
        tol = 1e-9 * max(1.0, np.abs(f).max())
        mu = base["friction"]
        if math.isfinite(mu):
            for d, v in (("+x", fl[0]), ("-x", -fl[0]), ("+y", fl[1]), ("-y", -fl[1])):
                assert abs(val[_row(case.robot, f"sliding:{name}:{d}")] - (v - mu * fl[2])) <= tol
        else:
            assert not any(lbl.startswith(f"sliding:{name}:") for lbl in labels)
        assert abs(val[_row(case.robot, f"lift_off:{name}")] + fl[2]) <= tol
        np.testing.assert_allclose(s.contact_resultants(t)[0][j], f, atol=tol)


@examples(60)
@given(case=CASES, seed=st.integers(0, 2**32 - 1))
def test_tipping_rows_and_zmp(case, seed):
    """With F_z > 0 the tipping value of edge k equals -F_z times the signed distance of the
    ZMP from the edge line (positive inside); so all tipping rows hold iff the ZMP lies in
    the contact polygon (shapely) iff the normalised ZMP is in [0, 1]^2."""
    s = statics_at(case.robot, case.config)
    t = _random_tensions(case, seed)
    val = s.G @ t - s.h
    F, M = s.contact_resultants(t)
    zmp = s.zmp(t)
    zn = s.zmp_normalized(t)
    for j, base in enumerate(case.spec["bases"]):
        if F[j, 2] <= 1e-9:
            assert np.all(np.isnan(zmp[j])) and np.all(np.isnan(zn[j]))
            continue
        # ZMP definition: the contact moment about the ZMP has no horizontal part
        z3 = np.r_[zmp[j], 0.0]
        Mz = M[j] - np.cross(z3, F[j])
        assert np.abs(Mz[:2]).max() <= 1e-9 * max(1.0, np.abs(M[j]).max())
        C = np.array([base_to_world(case.bases[j], c)[:2] for c in base["contacts"]])
        poly = Polygon(C)
        rows = [_row(case.robot, f"tipping:{base['name']}:edge{k + 1}") for k in range(len(C))]
        e = np.roll(C, -1, axis=0) - C
        dist = (e[:, 0] * (zmp[j, 1] - C[:, 1]) - e[:, 1] * (zmp[j, 0] - C[:, 0])) / np.linalg.norm(e, axis=1)
        np.testing.assert_allclose(val[rows], -F[j, 2] * dist, atol=1e-9 * max(1.0, F[j, 2]))
        boundary = poly.exterior.distance(Point(zmp[j]))
        if boundary < 1e-7:
            continue
        inside = poly.contains(Point(zmp[j]))
        assert bool(np.all(val[rows] <= 0)) == inside
        assert bool(np.all((zn[j] >= 0) & (zn[j] <= 1))) == inside


def test_base_without_cables_has_no_rows_and_zmp_at_com():
    case = make_case("point3", 1, 3, p=2)
    spec = case.spec
    spec["bases"].append(dict(spec["bases"][0], name="idle", com=[*spec["bases"][0]["com"][:2], 0.5]))
    robot = robot_from_dict(spec)
    poses = np.vstack([case.bases, [[5.0, -1.0, 0.7]]])
    cfg = planner.Configuration.of(robot, case.platform, poses)
    assert not any(":idle:" in lbl or lbl.endswith(":idle") for lbl in robot.constraint_labels)
    assert not robot.arrays.base_has_cables[2]
    s = statics_at(robot, cfg)
    t = _random_tensions(case, 0)
    F, M = s.contact_resultants(t)
    np.testing.assert_allclose(F[2], [0, 0, spec["bases"][2]["mass"] * 9.81])
    np.testing.assert_allclose(s.zmp(t)[2], base_to_world(poses[2], spec["bases"][2]["com"])[:2], atol=1e-12)


@examples(40)
@given(case=CASES)
def test_row_counts_labels_and_owners(case):
    robot = case.robot
    s = statics_at(robot, case.config)
    expect = 2 * robot.m
    for j, b in enumerate(robot.bases):
        if robot.arrays.base_has_cables[j]:
            expect += len(b.contacts) + (4 if math.isfinite(b.friction) else 0) + 1
    assert s.G.shape == (expect, robot.m) and s.h.shape == (expect,)
    assert len(robot.constraint_labels) == expect == len(robot.constraint_base)
    assert len(set(robot.constraint_labels)) == expect
    names = [c.name for c in robot.cables]
    assert robot.constraint_labels[: robot.m] == tuple(f"tension_min:{n}" for n in names)
    assert robot.constraint_labels[robot.m: 2 * robot.m] == tuple(f"tension_max:{n}" for n in names)
    np.testing.assert_array_equal(s.G[: robot.m], -np.eye(robot.m))
    np.testing.assert_array_equal(s.G[robot.m: 2 * robot.m], np.eye(robot.m))
    np.testing.assert_array_equal(s.h[: robot.m], -robot.arrays.t_min)
    np.testing.assert_array_equal(s.h[robot.m: 2 * robot.m], robot.arrays.t_max)
    # every base row involves that base's cables only
    owner = robot.arrays.cable_base
    for k in range(2 * robot.m, expect):
        j = robot.constraint_base[k]
        assert robot.bases[j].name in robot.constraint_labels[k]
        assert np.all(s.G[k, owner != j] == 0)


def test_zero_friction_forbids_horizontal_contact_force():
    spec = make_case("point2", 1, 5, p=2).spec
    for b in spec["bases"]:
        b["friction"] = 0.0
    robot = robot_from_dict(spec)
    case = make_case("point2", 1, 5, p=2)
    s = statics_at(robot, planner.Configuration.of(robot, case.platform, case.bases))
    t = _random_tensions(case, 1)
    F, _ = s.contact_resultants(t)
    val = s.G @ t - s.h
    for j, b in enumerate(robot.bases):
        fl = rot_z(case.bases[j][2]).T @ F[j]
        got = [val[_row(robot, f"sliding:{b.name}:{d}")] for d in ("+x", "-x", "+y", "-y")]
        np.testing.assert_allclose(got, [fl[0], -fl[0], fl[1], -fl[1]], atol=1e-9 * np.abs(F[j]).max())


# ---------------------------------------------------------------------------------------
# normalised ZMP


@examples(200)
@given(seed=st.integers(0, 2**32 - 1))
def test_normalized_zmp_in_unit_square_iff_inside(seed):
    rng = np.random.default_rng(seed)
    P = ccw_polygon(rng)
    poly = Polygon(P)
    lo, hi = P.min(axis=0), P.max(axis=0)
    span = hi - lo
    pts = lo - 0.5 * span + rng.uniform(0, 1, (40, 2)) * 2 * span
    # and points near vertices and edges, on both sides
    k = rng.integers(0, len(P), 20)
    near = P[k] + (np.roll(P, -1, axis=0)[k] - P[k]) * rng.uniform(0, 1, (20, 1)) + rng.normal(0, 1e-3, (20, 2))
    for q in np.vstack([pts, near]):
        if poly.exterior.distance(Point(q)) < 1e-9:
            continue
        zn = normalized_zmp(P, q)
        assert np.all(np.isfinite(zn))
        assert bool(np.all((zn >= 0) & (zn <= 1))) == poly.contains(Point(q)), (P.tolist(), q, zn)


@examples(100)
@given(seed=st.integers(0, 2**32 - 1))
def test_normalized_zmp_of_a_rectangle_is_per_axis(seed):
    rng = np.random.default_rng(seed)
    x0, y0 = rng.uniform(-1, 1, 2)
    wx, wy = rng.uniform(0.1, 2, 2)
    P = np.array([[x0, y0], [x0 + wx, y0], [x0 + wx, y0 + wy], [x0, y0 + wy]])
    q = rng.uniform(-1, 1, 2) * 3
    np.testing.assert_allclose(normalized_zmp(P, q), [(q[0] - x0) / wx, (q[1] - y0) / wy], rtol=1e-12, atol=1e-12)


def test_normalized_zmp_nan_and_vertices():
    P = np.array([[0.0, 0.0], [1.0, 0.0], [0.5, 1.0]])
    assert np.all(np.isnan(normalized_zmp(P, [np.nan, np.nan])))
    np.testing.assert_allclose(normalized_zmp(P, [0.5, 0.5]), [0.5, 0.5])
    # the apex: the horizontal chord is a single vertex, inside only at that point
    zn = normalized_zmp(P, [0.5, 1.0])
    assert np.all((zn >= 0) & (zn <= 1))
    assert not np.all((normalized_zmp(P, [0.5, 1.01]) >= 0) & (normalized_zmp(P, [0.5, 1.01]) <= 1))
    assert not np.all((normalized_zmp(P, [0.9, 0.9]) >= 0) & (normalized_zmp(P, [0.9, 0.9]) <= 1))


@examples(40)
@given(case=CASES, seed=st.integers(0, 2**32 - 1))
def test_statics_zmp_normalized_uses_the_base_frame(case, seed):
    """Statics.zmp_normalized: the world ZMP mapped into each (rotated) base frame."""
    s = statics_at(case.robot, case.config)
    t = _random_tensions(case, seed)
    zmp = s.zmp(t)
    zn = s.zmp_normalized(t)
    for j, base in enumerate(case.spec["bases"]):
        if not np.all(np.isfinite(zmp[j])):
            continue
        pose = case.bases[j]
        local = (rot_z(pose[2]).T @ np.r_[zmp[j] - pose[:2], 0.0])[:2]
        np.testing.assert_allclose(zn[j], normalized_zmp(np.array(base["contacts"]), local), atol=1e-12)


@examples(30)
@given(case=CASES)
def test_row_kinds_follow_the_constraint_labels(case):
    """The compiled row kinds (which the fused TDA and the statics share) name the same
    rows as ``Robot.constraint_labels``."""
    from planner.statics.base_stability import CABLE_MAX, CABLE_MIN, LIFT_OFF, SLIDING, TIPPING, row_kinds_of

    ra = case.robot.arrays
    kinds = row_kinds_of(case.robot.m, np.asarray(ra.friction, dtype=float), np.asarray(ra.n_contacts, dtype=np.int64),
                         np.asarray(ra.base_has_cables))
    names = {CABLE_MIN: "tension_min", CABLE_MAX: "tension_max", TIPPING: "tipping", SLIDING: "sliding",
             LIFT_OFF: "lift_off"}
    assert [names[int(k)] for k in kinds] == [lb.split(":")[0] for lb in case.robot.constraint_labels]
