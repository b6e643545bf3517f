"""The 6.2 task (path, time law, masses, stowed start) and the per-point constraints, checked
against the project's own kinematics and statics (twist_margin, first-order cable rates,
statics kernel, reference capacity margin)."""

from __future__ import annotations

import numpy as np
import pytest

from planner.errors import InputError
from planner.kinematics import first_order_model, required_twist_set, twist_margin
from planner.model.config import Configuration
from planner.redundancy.cells import evaluate_cells, required_wrenches, velocity_interval, cable_vectors
from planner.redundancy.task import quintic, task_from_scenario
from planner.scenario import load_scenario
from planner.statics.required_wrench import static_wrench_kernel
from planner.wrench.capacity_margin import capacity_margin


@pytest.fixture(scope="module")
def scenario():
    return load_scenario("fastkit_shelf")


@pytest.fixture(scope="module")
def task(scenario):
    return task_from_scenario(scenario)


def test_thesis_defaults_and_path(task, scenario):
    assert task.k1 == 50 and task.k2 == 100
    assert task.masses.tolist() == [1.0, 2.5]
    assert task.rho_bounds.tolist() == [1.1, 4.0] and task.rho_speed == 0.2
    assert task.t_max.tolist() == [10.0, 10.0]
    assert task.moving == 1 and task.bases[1, 0] == 1.1
    # P1, P2: the scenario's way-points; P0 stowed: x midway between the pulleys at 0.5
    # (fixed base) and 1.1 - 0.5 (moving base), y, z of the scenario's start
    assert np.allclose(task.waypoints[1], scenario.waypoints[0].platform)
    assert np.allclose(task.waypoints[2], scenario.waypoints[1].platform)
    assert np.allclose(task.waypoints[0], [0.55, 0.0, 1.2, 0, 0, 0])
    P = task.poses()
    assert np.allclose(P[0], task.waypoints[0]) and np.allclose(P[task.k1 - 1], task.waypoints[1])
    assert np.allclose(P[-1], task.waypoints[2])
    # Eq. 6.2 weights: m1 / k1 on segment 1, m2 / (k2 - k1) on segment 2
    w = task.weights()
    assert np.isclose(w[:50].sum(), 1.0) and np.isclose(w[50:].sum(), 2.5)
    assert np.isclose(task.times(7.0, 3.0)[-1], 10.0) and np.isclose(task.times(7.0, 3.0)[49], 7.0)


def test_time_law_and_kinematics_by_finite_differences(task):
    tau = np.linspace(0, 1, 201)
    s, ds, dds = quintic(tau)
    assert s[0] == 0 and np.isclose(s[-1], 1) and ds[0] == ds[-1] == 0 and dds[0] == dds[-1] == 0
    h = 1e-6
    assert np.allclose((quintic(tau + h)[0] - quintic(tau - h)[0]) / (2 * h), ds, atol=1e-6)
    assert np.allclose((quintic(tau + h)[1] - quintic(tau - h)[1]) / (2 * h), dds, atol=1e-5)
    t1, t2 = 6.0, 2.0
    vel, acc = task.kinematics(t1, t2)
    # velocity of the platform position against finite differences along the path in time
    D = task.displacements()
    k = 20  # a segment-1 point, tau = 20/49
    tk = 20 / 49
    pos = lambda tt: task.waypoints[0][:3] + quintic(tt / t1)[0] * D[0]
    T = tk * t1
    assert np.allclose(vel[k], (pos(T + 1e-6) - pos(T - 1e-6)) / 2e-6, atol=1e-6)
    assert np.allclose(acc[k], (pos(T + 1e-4) - 2 * pos(T) + pos(T - 1e-4)) / 1e-8, atol=1e-4)
    assert np.allclose(vel[[0, 49, 99]], 0) and np.allclose(acc[[0, 49, 99]], 0)


def test_bad_inputs(scenario):
    with pytest.raises(InputError, match="x-only"):
        task_from_scenario(load_scenario("mopick_test"))
    with pytest.raises(InputError, match="masses"):
        task_from_scenario(scenario, masses=[1.0, -2.0])
    with pytest.raises(InputError):
        task_from_scenario(scenario, masses="heavy")
    with pytest.raises(InputError, match="rho"):
        task_from_scenario(scenario, rho_bounds=(4.0, 1.1))
    with pytest.raises(InputError, match="path points"):
        task_from_scenario(scenario, k1=1)
    scen = task_from_scenario(scenario, masses="scenario", rws_box="scenario")
    assert scen.masses.tolist() == [5.0, 7.5]  # robot's 5 kg platform, 2.5 kg box on segment 2
    assert scen.rws_box.tolist() == [2, 2, 2, 0.2, 0.2, 0.2]


def test_required_wrench_matches_statics_kernel(task):
    rng = np.random.default_rng(3)
    acc = rng.normal(0, 2, (5, 3))
    mass = rng.uniform(0.5, 3, 5)
    w = required_wrenches(task, acc, mass)
    pose = task.waypoints[1]
    for q in range(5):
        f = -mass[q] * acc[q]  # d'Alembert force as an external wrench, com at the origin
        ref = static_wrench_kernel(3, pose, np.zeros(3), mass[q], 9.81, np.r_[f, 0, 0, 0])
        assert np.allclose(w[q], ref)
    assert w[0, 2] > 0  # the cables hold the weight up


def _cells(task, n=40, seed=0, speed=1.0):
    rng = np.random.default_rng(seed)
    k = rng.integers(0, task.k2, n)
    rho = rng.uniform(*task.rho_bounds, n)
    vel = rng.normal(0, speed, (n, 3))
    return k, rho, vel


def test_velocity_interval_is_the_twist_margin_and_the_cable_rates(task):
    """Interval non-empty iff nu >= 0 (project's twist_margin with the base moving); inside
    it the first-order model's cable rates respect the limits, just outside they do not (or
    the base is too fast)."""
    k, rho, vel = _cells(task, n=40, speed=1.6)
    P = task.poses()[k]
    L, u = cable_vectors(task, P, rho)
    vlo, vhi = velocity_interval(task, u, vel)
    both = 0
    for q in range(len(k)):
        config = Configuration(P[q], task.bases_at(rho[q]))
        tw = np.r_[vel[q], 0, 0, 0]
        nu = twist_margin(task.robot, config, required_twist_set(tw), moving_bases=True).margin
        if abs(nu) < 1e-7:
            continue
        assert (vlo[q] <= vhi[q]) == (nu > 0), (q, nu, vlo[q], vhi[q])
        model = first_order_model(task.robot, config)
        rates = lambda v, model=model, tw=tw: np.abs(model.cable_rates(tw, np.array([-v])))  # joint x = -rho_dot (yaw pi)
        if vlo[q] <= vhi[q]:
            both += 1
            for v in np.linspace(vlo[q], vhi[q], 5):
                assert np.all(rates(v) <= 2.0 + 1e-9)
            for v in (vlo[q] - 1e-4, vhi[q] + 1e-4):
                assert abs(v) > 0.2 or np.any(rates(v) > 2.0)
    assert both >= 5  # the sample exercised the feasible side too


def test_mu_matches_reference_hsm(task):
    k, rho, _ = _cells(task, n=12, seed=5)
    vel, acc = task.kinematics(3.0, 2.0)
    P = task.poses()[k]
    c = evaluate_cells(task, P, vel[k] * 0, acc[k], task.point_masses()[k], rho)
    w = required_wrenches(task, acc[k], task.point_masses()[k])
    signs = set()
    for q in range(len(k)):
        ref = capacity_margin(task.robot, Configuration(P[q], task.bases_at(rho[q])), w[q][None]).margin
        assert np.isclose(c.mu[q], ref, atol=1e-9) or (c.mu[q] < 0 and ref < 0)
        signs.add(ref > 0)
    assert signs == {True, False}
