"""Twist margin nu and the wrench and twist capability along the axes, against linear
programs (twist feasibility, and W t = w with G t <= h for the wrenches)."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from hypothesis import event, given
from hypothesis import strategies as st

import planner
from planner.kinematics import (available_twist_set, first_order_model, margin_of, ray_extent,
                                required_twist_set, twist_capability, twist_feasible_lp,
                                twist_margin, wrench_capability)
from planner.statics.snapshot import statics_at
from planner.model.robot import frozen_array

from conftest import examples, robot_cases
from kinematics_helpers import MOBILITIES, small_joint_count

LOW = ("point2", "planar3", "point3")


def shipped(name):
    if name == "fastkit200":  # the TDA study's tension limits (thesis 3.4.2)
        fk = planner.load_robot("fastkit")
        robot = dataclasses.replace(fk, cables=tuple(dataclasses.replace(c, tension=frozen_array([0.0, 200.0]))
                                                     for c in fk.cables))
    else:
        robot = planner.load_robot(name)
    poses = {
        "planar_2base_4cable": ([2.0, 1.4], [[0, 0, 0], [6, 0, np.pi]]),
        "planar_4base_8cable": ([3.0, 1.5, 0.1], [[0, 0, 0], [1.5, 0, 0], [4.5, 0, np.pi], [6, 0, np.pi]]),
        "mopick": ([0.2, 0.3, 0.5], [[1.5, 1.5, 0], [-1.5, 1.5, 0], [-1.5, -1.5, 0], [1.5, -1.5, 0]]),
        "fastkit": ([1.3, 0.1, 1.2, 0.05, 0, 0.1], [[0, 0, 0], [3.4, 0, np.pi]]),
        "fastkit200": ([1.7, 0.0, 1.2, 0, 0, 0], [[0, 0, 0], [3.4, 0, np.pi]]),
    }
    pose, bases = poses[name]
    return robot, planner.Configuration.of(robot, pose, bases)


# ---------------------------------------------------------------------------------------
# twist margin


@examples(50)
@given(case=robot_cases(models=LOW, r_values=(0, 1, 2)),
       mob=st.lists(st.sampled_from(MOBILITIES), min_size=1, max_size=4), seed=st.integers(0, 2**31))
def test_twist_margin_is_the_distance_to_the_boundary(case, mob, seed):
    """nu > 0 iff the twist is feasible (LP); inside, the ball of radius nu fits (LP on
    random directions) and the binding normal leaves the set just beyond nu."""
    case = small_joint_count(case, mob)
    fm = first_order_model(case.robot, case.config)
    if np.linalg.cond(fm.A) > 1e6:
        event("skipped: ill-conditioned A")
        return
    ats = available_twist_set(fm)
    rng = np.random.default_rng(seed)
    ext = np.abs(ats.vertices).max(axis=0)
    x = rng.uniform(-0.9, 0.9, fm.n) * ext
    nu = margin_of(ats, x[None, :])
    scale = ext.max()
    if abs(nu.margin) < 1e-6 * scale:
        return
    assert twist_feasible_lp(fm, x) == (nu.margin > 0)
    if nu.margin > 0:
        event("inside")
        for d in rng.normal(size=(5, fm.n)):
            assert twist_feasible_lp(fm, x + (1 - 1e-6) * nu.margin * d / np.linalg.norm(d))
        assert not twist_feasible_lp(fm, x + (nu.margin + 1e-6 * scale) * nu.normal)
        np.testing.assert_allclose(nu.vertex, x)
    # a box RTS: the worst vertex
    box = required_twist_set(x, 0.1 * ext)
    assert len(box) == 2 ** fm.n
    each = [margin_of(ats, v[None, :]).margin for v in box]
    assert margin_of(ats, box).margin == pytest.approx(min(each))


def test_twist_margin_wrapper_and_binding():
    r, cfg = shipped("planar_4base_8cable")
    rts = required_twist_set([0.3, 0.2, 0.1], [0.1, 0.1, 0.0])
    assert len(rts) == 4
    for moving in (False, True):
        nu = twist_margin(r, cfg, rts, moving_bases=moving)
        ref = margin_of(available_twist_set(first_order_model(r, cfg, moving_bases=moving)), rts)
        assert nu.margin == ref.margin and nu.binding == ref.binding
        assert nu.margin > 0 and nu.binding
    assert twist_margin(r, cfg, rts).margin >= twist_margin(r, cfg, rts, moving_bases=False).margin


# ---------------------------------------------------------------------------------------
# capability


def test_ray_extent():
    N = np.vstack([np.eye(2), -np.eye(2)])
    d = np.array([1.0, 2.0, 1.0, 2.0])
    np.testing.assert_allclose(ray_extent(N, d, [0.5, 0], [[1, 0], [-1, 0], [0, 1], [np.sqrt(.5), np.sqrt(.5)]]),
                               [0.5, 1.5, 2.0, 0.5 / np.sqrt(0.5)])
    assert np.isnan(ray_extent(N, d, [3.0, 0], [[1, 0]])).all()
    assert np.isinf(ray_extent(N[:2], d[:2], [0, 0], [[-1, 0]])).all()


@pytest.mark.parametrize("name", ["planar_2base_4cable", "planar_4base_8cable", "mopick", "fastkit"])
def test_twist_capability_against_lp(name):
    r, cfg = shipped(name)
    fixed = twist_capability(r, cfg, moving_bases=False)
    moving = twist_capability(r, cfg)
    assert fixed.names == moving.names == first_order_model(r, cfg).twist_names
    for cap, mv in ((fixed, False), (moving, True)):
        fm = first_order_model(r, cfg, moving_bases=mv)
        np.testing.assert_allclose(cap.positive, cap.negative, rtol=1e-9)  # centrally symmetric
        for k in range(fm.n):
            for sgn, lam in ((1, cap.positive[k]), (-1, cap.negative[k])):
                e = np.zeros(fm.n)
                e[k] = sgn
                assert np.isfinite(lam) and lam > 0
                assert twist_feasible_lp(fm, (1 - 1e-6) * lam * e)
                assert not twist_feasible_lp(fm, (1 + 1e-6) * lam * e)
    assert np.all(moving.absolute >= fixed.absolute * (1 - 1e-12))


def aws_contains(robot, s, w, with_bases: bool) -> bool:
    """Some tensions with W t = w and G t <= h (cable limits, and base rows if asked)."""
    from scipy.optimize import linprog
    R = len(s.h) if with_bases else 2 * robot.m
    res = linprog(np.zeros(robot.m), A_ub=s.G[:R], b_ub=s.h[:R], A_eq=s.W, b_eq=w,
                  bounds=[(None, None)] * robot.m, method="highs")
    return res.status == 0


@pytest.mark.parametrize("name", ["planar_2base_4cable", "mopick", "fastkit200"])
def test_wrench_capability_against_lp(name):
    """w0 +- lam e_k is in the AWS just below lam and not just above (LP over tensions)."""
    r, cfg = shipped(name)
    s = statics_at(r, cfg)
    caps = {wb: wrench_capability(r, cfg, with_bases=wb, statics=s) for wb in (False, True)}
    for wb, cap in caps.items():
        assert cap.names == r.platform.model.wrench_names
        w0 = cap.origin
        assert aws_contains(r, s, w0, wb)
        for k in range(r.n):
            for sgn, lam in ((1, cap.positive[k]), (-1, cap.negative[k])):
                e = np.zeros(r.n)
                e[k] = sgn
                tol = 1e-6 * max(1.0, lam)
                assert aws_contains(r, s, w0 + (lam - tol) * e, wb)
                assert not aws_contains(r, s, w0 + (lam + tol) * e, wb)
    # base conditions only shrink the AWS
    assert np.all(caps[True].positive <= caps[False].positive + 1e-9)
    assert np.all(caps[True].negative <= caps[False].negative + 1e-9)


def test_wrench_capability_hull_equals_hsm():
    r, cfg = shipped("planar_2base_4cable")
    a = wrench_capability(r, cfg, method="hsm")
    b = wrench_capability(r, cfg, method="hull")
    np.testing.assert_allclose(a.positive, b.positive, rtol=1e-9)
    np.testing.assert_allclose(a.negative, b.negative, rtol=1e-9)
    with pytest.raises(ValueError):
        wrench_capability(r, cfg, method="nope")


def test_fastkit_study_limits_tipping_cuts_the_vertical_force():
    """0-200 N cables (thesis 3.4.2): the bases' tipping rows cut the AWS along +fz, so
    the MCDPR can hold less than the bolted-down CDPR (thesis Fig. 4.8's observation)."""
    r, cfg = shipped("fastkit200")
    fixed = wrench_capability(r, cfg, with_bases=False)
    moving = wrench_capability(r, cfg, with_bases=True)
    k = r.platform.model.wrench_names.index("fz")
    assert moving.positive[k] < 0.8 * fixed.positive[k]
