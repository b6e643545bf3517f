"""The DP schedule against brute force: on a tiny path every schedule on the DP's grids is
enumerated and checked by the independent verifier; the DP must return the best of them."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from planner.redundancy.schedule import best_schedule, grid_spacing, solve_segment1, solve_segment2
from planner.redundancy.task import task_from_scenario
from planner.redundancy.verify import check_schedule
from planner.scenario import load_scenario


@pytest.fixture(scope="module")
def tiny():
    return task_from_scenario(load_scenario("fastkit_shelf"), k1=3, k2=5)


def test_grid_spacing_puts_full_speed_on_the_grid():
    for dt in (0.004, 0.02, 0.1, 0.2049):
        h, n = grid_spacing(0.2, dt, 0.01, 8)
        assert 1 <= n <= 8 and np.isclose(n * h, 0.2 * dt)


@pytest.mark.parametrize("t1,t2", [(8.0, 2.0), (10.0, 4.0)])
def test_dp_is_the_best_schedule_on_its_grids(tiny, t1, t2):
    s1 = solve_segment1(tiny, t1, n_max=1)
    s2 = solve_segment2(tiny, t2, tiny.rho_bounds[1], n_max=1)
    f2, beta = best_schedule(tiny, t1, t2, n_max=1)
    best, count, ok_count = -np.inf, 0, 0
    for moves in itertools.product((-1, 0, 1), repeat=tiny.k1 - 1):
        idx = np.concatenate([[0], np.cumsum(moves)])
        if idx.min() < 0 or idx.max() >= len(s1.rho):
            continue
        seg1 = s1.rho[idx]
        for i0 in range(len(s2.rho)):
            if abs(s2.rho[i0] - seg1[-1]) > 0.2 * s2.dt + 1e-9:
                continue
            for moves2 in itertools.product((-1, 0, 1), repeat=tiny.k2 - tiny.k1 - 1):
                idx2 = np.concatenate([[i0], i0 + np.cumsum(moves2)]).astype(int)
                if idx2.min() < 0 or idx2.max() >= len(s2.rho):
                    continue
                b = np.concatenate([seg1, s2.rho[idx2]])
                c = check_schedule(tiny, t1, t2, b, twists=False, collisions=False)
                count += 1
                if c.ok:
                    ok_count += 1
                    best = max(best, c.f2)
    assert count > 20 and ok_count >= 1  # the enumeration is not trivial and not empty
    assert beta is not None and np.isclose(f2, best, rtol=1e-12, atol=1e-12)
    chk = check_schedule(tiny, t1, t2, beta, twists=True, collisions=False)
    assert chk.ok, chk.violations
    assert np.isclose(chk.f2, f2)


def test_infeasible_times_give_no_schedule(tiny):
    # 2 s of segment 1: the base reaches at most 1.5 m, the pick needs about 2 m
    f2, beta = best_schedule(tiny, 2.0, 5.0)
    assert beta is None and f2 == -np.inf
