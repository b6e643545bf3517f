"""The bi-objective study on a reduced grid: the Pareto points are mutually non-dominated,
every other feasible pair is dominated, every Pareto schedule satisfies every constraint of
Eq. 6.10 by the project's evaluators (mu, nu, cable rates, rho bounds and speed), and the
unfeasible set is physically unfeasible by the reference capacity margin."""

from __future__ import annotations

import numpy as np
import pytest

from planner.model.config import Configuration
from planner.redundancy.pareto import dominates
from planner.redundancy.study import FEASIBLE, NO_SEGMENT1, solve, time_grid
from planner.redundancy.task import task_from_scenario
from planner.redundancy.verify import check_schedule, rws_at
from planner.scenario import load_scenario
from planner.wrench.capacity_margin import capacity_margin


@pytest.fixture(scope="module")
def study():
    task = task_from_scenario(load_scenario("fastkit_shelf"), k1=10, k2=20)
    grid = time_grid(1.0, 10.0)
    return task, solve(task, grid, grid, h_target=0.02)


def test_pareto_points_are_mutually_non_dominated(study):
    task, res = study
    f1 = res.f1()
    P = [(f1[a, b], res.f2[a, b]) for a, b in res.pareto]
    assert len(P) >= 3
    for i, p in enumerate(P):
        for j, q in enumerate(P):
            assert i == j or not dominates(*q, *p)
    # and every feasible pair off the front is dominated by a front point
    on = {(int(a), int(b)) for a, b in res.pareto}
    for a, b in zip(*np.nonzero(res.feasible)):
        if (a, b) not in on:
            assert any(dominates(f, g, f1[a, b], res.f2[a, b]) for f, g in P)


def test_every_pareto_schedule_satisfies_the_constraints(study):
    task, res = study
    for key, beta in res.schedules.items():
        t1, t2 = float(res.t1[key[0]]), float(res.t2[key[1]])
        c = check_schedule(task, t1, t2, beta, twists=True, collisions=False)
        assert c.ok, (t1, t2, c.violations)
        assert np.all(c.mu >= 0) and np.all(c.nu >= 0)
        assert np.max(np.abs(c.rho_dot)) <= 0.2 * (1 + 1e-9)
        assert np.max(c.cable_rate) <= 2.0 * (1 + 1e-9)
        assert beta[0] == task.rho_bounds[0] and np.all(beta <= task.rho_bounds[1] + 1e-9)
        assert np.isclose(c.f2, res.f2[key], rtol=1e-12)


def test_unfeasible_segment1_is_physically_unfeasible(study):
    """For t1 <= 3 s the study finds no schedule: the base can reach at most rho_min +
    0.2 t1 at the pick, and there the reference HSM margin is negative everywhere."""
    task, res = study
    for a, t1 in enumerate(res.t1):
        if t1 > 3.0:
            continue
        assert np.all(res.reason[a] == NO_SEGMENT1)
        pick = task.waypoints[1]
        rws = rws_at(task, pick, np.zeros(3), task.masses[0])  # at rest at the pick
        for rho in np.linspace(task.rho_bounds[0], task.rho_bounds[0] + 0.2 * t1, 5):
            mu = capacity_margin(task.robot, Configuration(pick, task.bases_at(rho)), rws).margin
            assert mu < 0
    assert np.any(res.reason == FEASIBLE)
