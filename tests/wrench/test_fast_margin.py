"""The compiled capacity margin (planner/wrench/fast_margin.py) against the reference
``capacity_margin(..., method="hsm")`` and Qhull's ``method="hull"``.

Required: identical margins (to 1e-9, relative to max(1, |mu|)) where the RWS is inside
the AWS; outside, the same sign, and (facets_only, as the reference HSM) the same value
as the reference HSM. Cases: the shipped robots at random configurations around their
nominal ones, a point RWS (the platform weight) and a box RWS, with and without the base
conditions; random robots of every platform model from tests/conftest.py; batch against
single calls, broadcasting of bases and RWS, empty tension sets (-inf), bases without
cables, rank-deficient generator pairs and a flat AWS.
"""

from __future__ import annotations

import copy

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

import planner
from planner.model.config import Configuration
from planner.model.loader import read_toml, resolve_robot_path, robot_from_dict
from planner.statics.snapshot import statics_at, statics_kernel
from planner.wrench import capacity_margin, required_wrench_set
from planner.wrench.aws_hrep import face_info
from planner.wrench.hsm_zonotope import zonotope_intervals
from planner.wrench.fast_margin import (MarginEvaluator, capacity_margin_fast, capacity_margins,
                                        evaluator)
from planner.wrench.tension_space import tension_spaces

from planner.studies.nominal import HALF_WIDTHS, NOMINAL, sample_configurations

from conftest import MODELS, examples, make_case, reference_wrench, robot_cases

TOL = 1e-9

#: configurations compared per robot: (against hsm, against hull)
COUNTS = {"mopick": (60, 30), "planar_2base_4cable": (30, 15), "planar_4base_8cable": (12, 8),
          "fastkit": (4, 2), "spatial_4base_8cable": (4, 2)}




def assert_agree(mu: float, ref: float, exact_outside: bool, what: str) -> None:
    """Inside: equal to TOL; outside: same sign (and equal when ``exact_outside``)."""
    if np.isinf(ref) or np.isinf(mu):
        assert mu == ref, f"{what}: fast {mu} reference {ref}"
        return
    scale = max(1.0, abs(ref))
    if ref > 0 or exact_outside:
        assert abs(mu - ref) <= TOL * scale, f"{what}: fast {mu!r} reference {ref!r}"
    if abs(ref) > TOL * scale:
        assert np.sign(mu) == np.sign(ref), f"{what}: fast {mu!r} reference {ref!r}"


def _spec(name: str) -> dict:
    return copy.deepcopy(read_toml(resolve_robot_path(name)))


# ---------------------------------------------------------------------------------------
# the zonotope path's own geometry against the statics kernels


@pytest.mark.parametrize("with_bases", [True, False])
def test_zonotope_tables_match_statics(with_bases):
    robot = planner.load_robot("mopick")
    ev = MarginEvaluator(robot, with_bases=with_bases)
    assert ev.zonotope
    P, B = sample_configurations("mopick", 200, np.random.default_rng(0))
    for k in range(len(P)):
        ok, W, lo, hi = zonotope_intervals(ev.zonotope_tables, P[k], B[k])
        s = statics_at(robot, Configuration.of(robot, P[k], B[k]), with_bases=with_bases)
        np.testing.assert_allclose(W, s.W, rtol=0, atol=1e-13)
        spaces = tension_spaces(robot, s, with_bases)
        assert ok == all(not sp.empty for sp in spaces)
        for i, sp in enumerate(spaces):
            assert sp.cables.tolist() == [i]
            v = sp.vertices[:, 0]
            np.testing.assert_allclose([lo[i], hi[i]], [v.min(), v.max()], rtol=1e-12, atol=1e-12)


# ---------------------------------------------------------------------------------------
# shipped robots


@pytest.mark.parametrize("name", list(NOMINAL))
def test_shipped_robots_against_reference(name):
    robot = planner.load_robot(name)
    n_hsm, n_hull = COUNTS[name]
    P, B = sample_configurations(name, n_hsm, np.random.default_rng(7))
    P[0], B[0] = NOMINAL[name][0], NOMINAL[name][1]
    inside = outside = 0
    for k in range(n_hsm):
        cfg = Configuration.of(robot, P[k], B[k])
        box = k % 2 == 1
        rws = required_wrench_set(robot, cfg, 0.0, HALF_WIDTHS[name] if box else None)
        methods = ("hsm", "hull") if k < n_hull else ("hsm",)
        for method in methods:
            ref = capacity_margin(robot, cfg, rws, method=method)
            for with_bases, r in ((True, ref.margin), (False, ref.margin_cdpr)):
                mu = capacity_margin_fast(robot, P[k], B[k], rws, with_bases=with_bases)
                assert_agree(mu, r, method == "hsm", f"{name} k={k} box={box} bases={with_bases} {method}")
                inside += r > 0
                outside += r < 0
    assert inside > 0 and outside > 0  # both kinds of case were exercised


@pytest.mark.parametrize("name", ["mopick", "planar_4base_8cable"])
def test_binding_normal_names_the_reference_facet(name):
    robot = planner.load_robot(name)
    pose, bases = (np.array(x, dtype=float) for x in NOMINAL[name])
    cfg = Configuration.of(robot, pose, bases)
    rws = required_wrench_set(robot, cfg)
    ref = capacity_margin(robot, cfg, rws)
    mu, e, x = evaluator(robot).binding(pose, bases, rws)
    assert abs(mu - ref.margin) <= TOL * max(1.0, abs(ref.margin))
    assert abs(np.linalg.norm(e) - 1.0) < 1e-12 and x == 0
    s = statics_at(robot, cfg)
    spaces = tension_spaces(robot, s)
    dim, names = face_info(s.W, spaces, e)
    assert dim == robot.n - 1
    assert set(names) == set(ref.binding)


# ---------------------------------------------------------------------------------------
# random robots of every platform model


@pytest.mark.parametrize("model", MODELS)
@examples(25)
@given(data=st.data())
def test_random_robots_against_hsm(model, data):
    # (spatial6 with r = 3 is left out: with nine cables on one or two bases the reference
    # enumerates its generator systems in Python for up to minutes per case)
    r_values = (0, 1, 2) if model == "spatial6" else (0, 1, 2, 3)
    case = data.draw(robot_cases(models=(model,), r_values=r_values), label="case")
    with_bases = data.draw(st.booleans(), label="with_bases")
    box = data.draw(st.booleans(), label="box")
    robot = case.robot
    w = reference_wrench(case)
    rws = w[None, :]
    if box:
        rng = np.random.default_rng(case.seed)
        rws = w + rng.uniform(-1, 1, (5, robot.n)) * 0.05 * max(1.0, np.abs(w).max())
    ref = capacity_margin(robot, case.config, rws)
    mu = MarginEvaluator(robot, with_bases=with_bases)(case.platform, case.bases, rws)
    assert_agree(mu, ref.margin if with_bases else ref.margin_cdpr, True, repr(case))


@pytest.mark.parametrize("seed", range(4))
def test_random_zonotope_robots_against_hull(seed):
    """One cable per base on every platform model (the zonotope path for n = 2, 3, 6)."""
    for model in MODELS:
        n = {"point2": 2, "planar3": 3, "point3": 3, "spatial6": 6}[model]
        case = make_case(model, 1, seed, p=n + 1, friendly=True)
        robot = case.robot
        assert MarginEvaluator(robot).zonotope
        rws = reference_wrench(case)[None, :]
        for method in ("hsm", "hull"):
            ref = capacity_margin(robot, case.config, rws, method=method)
            for with_bases, r in ((True, ref.margin), (False, ref.margin_cdpr)):
                mu = MarginEvaluator(robot, with_bases=with_bases)(case.platform, case.bases, rws)
                assert_agree(mu, r, method == "hsm", f"{case!r} {method} bases={with_bases}")


# ---------------------------------------------------------------------------------------
# batch, single call, broadcasting


@pytest.mark.parametrize("name", ["mopick", "planar_2base_4cable", "fastkit"])
def test_batch_equals_single_and_broadcasting(name):
    robot = planner.load_robot(name)
    K = 40
    P, B = sample_configurations(name, K, np.random.default_rng(3))
    cfg = Configuration.of(robot, *NOMINAL[name])
    box = required_wrench_set(robot, cfg, 0.0, HALF_WIDTHS[name])
    ev = evaluator(robot)
    mu = capacity_margins(robot, P, B, box)
    single = np.array([capacity_margin_fast(robot, P[k], B[k], box) for k in range(K)])
    np.testing.assert_array_equal(mu, single)
    # bases shared (p, 3) == bases repeated (K, p, 3)
    shared = ev.batch(P, B[0], box)
    np.testing.assert_array_equal(shared, ev.batch(P, np.repeat(B[:1], K, axis=0), box))
    np.testing.assert_array_equal(shared[:1], mu[:1])
    # rws per configuration (K, q, n) == shared (q, n)
    np.testing.assert_array_equal(ev.batch(P, B, np.repeat(box[None], K, axis=0)), mu)
    # a point RWS given as (n,) == (1, n)
    w = box.mean(axis=0)
    np.testing.assert_array_equal(ev.batch(P, B, w), ev.batch(P, B, w[None]))
    assert ev(P[1], B[1], w) == ev(P[1], B[1], w[None])
    # binding information
    res = ev.batch(P, B, box, return_binding=True)
    np.testing.assert_array_equal(res.mu, mu)
    fin = np.isfinite(mu)
    np.testing.assert_allclose(np.linalg.norm(res.normal[fin], axis=1), 1.0, atol=1e-12)
    assert np.all((res.vertex[fin] >= 0) & (res.vertex[fin] < len(box)))
    # a point RWS's margin is never below the box's (the box contains it)
    assert np.all(ev.batch(P, B, w) >= mu - 1e-9)


def test_input_validation():
    robot = planner.load_robot("mopick")
    ev = evaluator(robot)
    pose, bases = NOMINAL["mopick"]
    with pytest.raises(ValueError):
        ev(pose, bases, np.zeros((1, 2)))
    with pytest.raises(ValueError):
        ev(pose[:2], bases, np.zeros((1, 3)))
    with pytest.raises(ValueError):
        ev.batch(np.zeros((3, 3)), np.zeros((2, 4, 3)), np.zeros((1, 3)))
    assert ev.batch(np.zeros((0, 3)), bases, np.zeros((1, 3))).shape == (0,)
    assert evaluator(robot) is ev  # cached per robot object


def test_facets_only_false_is_a_lower_bound():
    """Without the facet filter the min runs over all candidate supporting planes: the same
    inside, never above outside."""
    robot = planner.load_robot("mopick")
    P, B = sample_configurations("mopick", 300, np.random.default_rng(5))
    w = required_wrench_set(robot, Configuration.of(robot, P[0], B[0]))
    a = MarginEvaluator(robot).batch(P, B, w)
    b = MarginEvaluator(robot, facets_only=False).batch(P, B, w)
    assert np.all(b <= a + 1e-12)
    np.testing.assert_allclose(b[a > 0], a[a > 0], rtol=0, atol=1e-12)


# ---------------------------------------------------------------------------------------
# degenerate cases


def test_empty_tension_space_is_minus_inf():
    """A minimum tension above what a light base can pull without tipping empties T_j."""
    spec = _spec("mopick")
    spec["defaults"]["cable"]["tension"] = [10.0, 15.0]
    robot = robot_from_dict(spec)
    pose, bases = np.array([1.3, 1.3, 0.2]), np.array(NOMINAL["mopick"][1])
    cfg = Configuration.of(robot, pose, bases)
    rws = required_wrench_set(robot, cfg)
    assert any(sp.empty for sp in tension_spaces(robot, statics_at(robot, cfg)))
    for method in ("hsm", "hull"):
        assert capacity_margin(robot, cfg, rws, method=method).margin == -np.inf
    assert capacity_margin_fast(robot, pose, bases, rws) == -np.inf
    assert np.isfinite(capacity_margin_fast(robot, pose, bases, rws, with_bases=False))
    res = evaluator(robot).batch(pose[None], bases, rws, return_binding=True)
    assert res.mu[0] == -np.inf and res.candidate[0] == -1 and np.isnan(res.normal[0]).all()
    # the general path (two cables on one base): the planar robot with an impossible minimum
    spec = _spec("planar_2base_4cable")
    spec["defaults"]["cable"]["tension"] = [270.0, 280.0]
    robot = robot_from_dict(spec)
    pose, bases = np.array([3.0, 0.3]), np.array(NOMINAL["planar_2base_4cable"][1])
    cfg = Configuration.of(robot, pose, bases)
    rws = required_wrench_set(robot, cfg)
    ref = capacity_margin(robot, cfg, rws)
    assert ref.margin == -np.inf
    assert capacity_margin_fast(robot, pose, bases, rws) == -np.inf


@pytest.mark.parametrize("name", ["mopick", "planar_2base_4cable"])
def test_base_without_cables(name):
    """A base that carries no cable changes nothing (its pose is irrelevant)."""
    spec = _spec(name)
    spare = copy.deepcopy(spec["bases"][0])
    spare["name"] = "spare"
    spec["bases"].append(spare)
    robot = robot_from_dict(spec)
    plain = planner.load_robot(name)
    P, B = sample_configurations(name, 30, np.random.default_rng(11))
    B5 = np.concatenate([B, np.tile([[[9.0, 9.0, 0.3]]], (len(B), 1, 1))], axis=1)
    w = required_wrench_set(plain, Configuration.of(plain, P[0], B[0]))
    assert evaluator(robot).zonotope == evaluator(plain).zonotope
    np.testing.assert_allclose(evaluator(robot).batch(P, B5, w), evaluator(plain).batch(P, B, w),
                               rtol=0, atol=1e-12)
    for k in range(3):
        ref = capacity_margin(robot, Configuration.of(robot, P[k], B5[k]), w)
        assert_agree(capacity_margin_fast(robot, P[k], B5[k], w), ref.margin, True, f"k={k}")


def test_rank_deficient_pairs_and_flat_aws():
    """MoPICK at the exits' height on the diagonals: u1 = -u3 and u2 = -u4 (two
    rank-deficient generator pairs) and the AWS is flat (all cables horizontal). The fast
    path gives what the reference HSM gives (Qhull's path: -inf for any flat AWS); just
    above that height everything is regular again and all three agree."""
    robot = planner.load_robot("mopick")
    bases = np.array(NOMINAL["mopick"][1])
    for z in (1.2, 1.2 + 1e-7, 1.25):
        pose = np.array([0.0, 0.0, z])
        cfg = Configuration.of(robot, pose, bases)
        rws = required_wrench_set(robot, cfg)
        hsm = capacity_margin(robot, cfg, rws, method="hsm")
        mu = capacity_margin_fast(robot, pose, bases, rws)
        assert_agree(mu, hsm.margin, True, f"z={z}")
        if z > 1.2:
            assert_agree(mu, capacity_margin(robot, cfg, rws, method="hull").margin, False, f"z={z}")
        else:
            assert mu < 0
    # a rank-deficient pair in a full-dimensional AWS: M1's exit raised and M3's lowered,
    # the platform on the segment between them (u1 = -u3), M2 and M4 regular (M2's exit
    # lowered too, or all four exits and the platform would be coplanar)
    spec = _spec("mopick")
    spec["cables"][0]["exit"] = [0.0, 0.0, 2.0]
    spec["cables"][1]["exit"] = [0.0, 0.0, 0.9]
    spec["cables"][2]["exit"] = [0.0, 0.0, 0.4]
    robot = robot_from_dict(spec)
    a1, a3 = np.array([1.5, 1.5, 2.0]), np.array([-1.5, -1.5, 0.4])
    for s_ in (0.3, 0.5, 0.62):
        pose = a1 + s_ * (a3 - a1)
        cfg = Configuration.of(robot, pose, bases)
        s = statics_at(robot, cfg)
        assert np.linalg.norm(np.cross(s.units[0], s.units[2])) < 1e-12
        assert abs(np.linalg.det(s.units[[0, 1, 3]])) > 0.05
        for half in (None, [1, 1, 1, 0, 0, 0]):
            rws = required_wrench_set(robot, cfg, 0.0, half)
            for method in ("hsm", "hull"):
                ref = capacity_margin(robot, cfg, rws, method=method)
                for with_bases, r in ((True, ref.margin), (False, ref.margin_cdpr)):
                    mu = capacity_margin_fast(robot, pose, bases, rws, with_bases=with_bases)
                    assert_agree(mu, r, method == "hsm", f"s={s_} {method} bases={with_bases}")


def test_general_path_uses_statics_kernel_inputs():
    """The general path runs on statics_kernel's W, G, h: at FASTKIT's nominal
    configuration, passed as a Configuration's read-only arrays, it gives the reference."""
    robot = planner.load_robot("fastkit")
    cfg = Configuration.of(robot, *NOMINAL["fastkit"])
    assert not cfg.platform.flags.writeable
    ev = evaluator(robot)
    assert not ev.zonotope
    _, _, _, _, W, G, h = statics_kernel(robot.arrays, cfg.platform, cfg.bases, True)
    assert W.shape == (6, 8) and G.shape[0] == len(robot.constraint_labels)
    rws = required_wrench_set(robot, cfg)
    assert_agree(ev(cfg.platform, cfg.bases, rws), capacity_margin(robot, cfg, rws).margin, True, "nominal")
    assert ev.batch(cfg.platform, cfg.bases, rws)[0] == ev(cfg.platform, cfg.bases, rws)
