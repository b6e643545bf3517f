"""The compiled single-call TDA (planner.tensions.fused, planner.tensions.evaluator) against the
general path (planner.tensions.distribute.general_tension_distribution: statics, SVD reduction,
the same interval and polygon functions) on random robots of every platform model: the
same feasibility, conflicts, method and degeneracy, tensions and slacks to round-off, the
same null space and feasible set (in another orthonormal basis), and the batch equal to
the single calls."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import assume, given
from hypothesis import strategies as st

from planner.errors import RankDeficientError
from planner.model.config import Configuration
from planner.statics.snapshot import statics_at
from planner.tensions.distribute import general_tension_distribution, required_wrench
from planner.tensions.evaluator import tda_evaluator

from conftest import (MODELS, NEAR_BOUNDARY, examples, lp_max_slack, problem_of, robot_cases,
                      tension_scale, well_conditioned)

CASES = [pytest.param(robot_cases(models=(mdl,), r_values=(0, 1, 2)), id=mdl) for mdl in MODELS]
FEASIBLE = [pytest.param(robot_cases(models=(mdl,), r_values=(1, 2), feasible=True), id=mdl) for mdl in MODELS]


def _both(case, base_conditions):
    ev = tda_evaluator(case.robot)
    try:
        want = general_tension_distribution(case.robot, case.config, 0.0, case.external, base_conditions)
    except RankDeficientError:
        with pytest.raises(RankDeficientError):
            ev(case.config, 0.0, case.external, base_conditions)
        return None, None
    return ev(case.config, 0.0, case.external, base_conditions), want


def _same(got, want, scale):
    assert got.feasible == want.feasible
    assert got.conflicts == want.conflicts
    assert got.method == want.method and got.labels == want.labels
    np.testing.assert_allclose(got.particular, want.particular, rtol=0, atol=1e-9 * scale)
    # the same null space, in another orthonormal basis
    np.testing.assert_allclose(got.nullspace.T @ got.nullspace, np.eye(got.nullspace.shape[1]), atol=1e-12)
    np.testing.assert_allclose(got.nullspace @ got.nullspace.T, want.nullspace @ want.nullspace.T, atol=1e-9)
    if not want.feasible:
        assert got.tensions is None and got.slack is None and got.lam is None
        return
    assert got.degenerate == want.degenerate
    np.testing.assert_allclose(got.tensions, want.tensions, rtol=0, atol=1e-9 * scale)
    np.testing.assert_allclose(got.slack, want.slack, rtol=0, atol=1e-9 * scale)
    np.testing.assert_allclose(got.particular + got.nullspace @ got.lam, got.tensions, atol=1e-9 * scale)
    # the feasible set's vertices, mapped to tensions, are the same points
    vg = got.particular + got.vertices @ got.nullspace.T
    vw = want.particular + want.vertices @ want.nullspace.T
    assert len(vg) == len(vw)
    d = np.linalg.norm(vg[:, None, :] - vw[None, :, :], axis=2)
    assert d.min(axis=1).max() <= 1e-7 * scale and d.min(axis=0).max() <= 1e-7 * scale


def _check(case, base_conditions):
    s, W, w, G, h = problem_of(case, base_conditions)
    scale = tension_scale(case.robot)
    if well_conditioned(W):
        # within round-off of empty the two decisions may legitimately differ
        assume(abs(lp_max_slack(W, w, G, h, cap=scale)) > NEAR_BOUNDARY * scale)
    got, want = _both(case, base_conditions)
    if want is not None:
        _same(got, want, scale)


@pytest.mark.parametrize("base_conditions", [True, False], ids=["bases", "cdpr"])
@pytest.mark.parametrize("source", CASES)
@examples(60)
@given(data=st.data())
def test_fused_tda_equals_the_general_path(source, base_conditions, data):
    _check(data.draw(source, label="case"), base_conditions)


@pytest.mark.parametrize("source", FEASIBLE)
@examples(40)
@given(data=st.data())
def test_fused_tda_equals_the_general_path_on_non_empty_sets(source, data):
    _check(data.draw(source, label="case"), True)


@pytest.mark.parametrize("source", CASES)
@examples(15)
@given(data=st.data())
def test_batch_equals_single_calls(source, data):
    case = data.draw(source, label="case")
    robot = case.robot
    rng = np.random.default_rng(data.draw(st.integers(0, 2**31), label="rng"))
    K = 12
    poses = case.config.platform + rng.normal(0.0, 0.05, (K, len(case.config.platform)))
    bases = np.repeat(np.asarray(case.config.bases)[None], K, axis=0)
    configs = [Configuration(poses[k], bases[k]) for k in range(K)]
    w = np.array([required_wrench(robot, c, 0.0, case.external) for c in configs])
    T, ok = tda_evaluator(robot).batch(poses, bases, w)
    scale = tension_scale(robot)
    for k, c in enumerate(configs):
        try:
            td = general_tension_distribution(robot, c, 0.0, case.external)
        except RankDeficientError:
            assert not ok[k] and np.isnan(T[k]).all()
            continue
        st_ = statics_at(robot, c)
        if not well_conditioned(st_.W) or abs(lp_max_slack(st_.W, w[k], st_.G, st_.h, cap=scale)) <= NEAR_BOUNDARY * scale:
            continue  # near rank deficiency or within round-off of empty the decisions may differ
        assert ok[k] == td.feasible
        if td.feasible:
            np.testing.assert_allclose(T[k], td.tensions, rtol=0, atol=1e-9 * tension_scale(robot))
        else:
            assert np.isnan(T[k]).all()


def test_redundancy_three_takes_the_general_path():
    from conftest import make_case

    case = make_case("point3", 3, seed=5, friendly=True)
    got = tda_evaluator(case.robot)(case.config, 0.0, case.external)
    want = general_tension_distribution(case.robot, case.config, 0.0, case.external)
    assert got.method == want.method == "polytope" and got.feasible == want.feasible
    if want.feasible:
        np.testing.assert_allclose(got.tensions, want.tensions)
