"""The sequencing of a shift's orders (planner/jobs/sequencing.py): on random cost matrices of
up to 6 orders, CP-SAT's sequence is a brute-force optimum of the same matrix (the same
objective, and the same sequence whenever the optimum is unique), under pick-before-place,
capacity (parts and mass), deadlines and priorities; an impossible deadline is refused."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from conftest import examples
from planner.jobs.sequencing import NoSequence, solve
from shift_brute import brute_rest


@st.composite
def shifts(draw):
    n = draw(st.integers(1, 6), label="orders")
    max_parts = draw(st.sampled_from([1, 1, 2, 3] if n <= 4 else [1]), label="max_parts")
    seed = draw(st.integers(0, 2**32 - 1), label="seed")
    rng = np.random.default_rng(seed)
    N = 2 * n + 2
    # whole seconds (exact in the solver's milliseconds), so ties are real ties
    cost = rng.integers(1, 60, size=(N, N)).astype(float)
    if draw(st.booleans(), label="stations"):  # a metric: nodes at random stations on a line
        x = rng.integers(0, 30, size=N).astype(float)
        cost = np.abs(x[:, None] - x[None, :]) + rng.integers(0, 5, size=N)[None, :]
    cost[:, -1] *= draw(st.sampled_from([0.0, 1.0]), label="end_costs")  # open shift or a fixed end
    np.fill_diagonal(cost, 0.0)
    masses = np.round(rng.uniform(0.1, 1.0, n), 2)
    max_mass = draw(st.sampled_from([np.inf, 1.2]), label="max_mass")
    deadlines = np.full(n, np.inf)
    if draw(st.booleans(), label="deadlines"):
        deadlines[rng.integers(0, n)] = float(rng.integers(20, 200))
    priority = np.zeros(n)
    if draw(st.booleans(), label="priority"):
        priority[rng.integers(0, n)] = float(rng.integers(1, 4))
    return cost, masses, max_parts, max_mass, deadlines, priority


@examples(60)
@given(shifts())
def test_the_sequence_is_a_brute_force_optimum(case):
    cost, masses, max_parts, max_mass, deadlines, priority = case
    best, optima, count = brute_rest(cost, masses, max_parts, max_mass, deadlines, priority, (), (), 0.0)
    if count == 0:
        with pytest.raises(NoSequence, match="proved infeasible"):
            solve(cost, masses, max_parts, max_mass, deadlines, priority, budget=20.0)
        return
    seq = solve(cost, masses, max_parts, max_mass, deadlines, priority, budget=20.0)
    assert seq.status == "optimal"
    assert seq.objective == pytest.approx(best, abs=1e-6)
    assert seq.nodes in optima, (seq.nodes, optima[:3])
    if len(optima) == 1:
        assert seq.nodes == optima[0]


def test_capacity_two_interleaves_when_it_pays():
    # two orders picked at station 0 and placed at station 9: one trip with two parts
    x = np.array([0, 0, 0, 9, 9, 0], dtype=float)  # start, picks, places, end back home
    cost = np.abs(x[:, None] - x[None, :])
    one = solve(cost, [0.2, 0.3], max_parts=1)
    two = solve(cost, [0.2, 0.3], max_parts=2)
    assert one.duration == pytest.approx(36.0) and two.duration == pytest.approx(18.0)
    assert two.nodes[:2] in ((1, 2), (2, 1))
    # the mass limit forbids the shared trip
    assert solve(cost, [0.2, 0.3], max_parts=2, max_mass=0.4).duration == pytest.approx(36.0)


def test_impossible_deadline_is_refused():
    cost = np.full((4, 4), 10.0)
    np.fill_diagonal(cost, 0.0)
    with pytest.raises(NoSequence, match="deadlines"):
        solve(cost, [0.2], deadlines=[15.0])
    assert solve(cost, [0.2], deadlines=[20.0]).duration == pytest.approx(30.0)


def test_same_problem_same_sequence():
    rng = np.random.default_rng(5)
    cost = rng.uniform(1, 50, size=(22, 22))
    a = solve(cost, np.full(10, 0.3), max_parts=2, budget=1.0)
    b = solve(cost, np.full(10, 0.3), max_parts=2, budget=1.0)
    assert a == b
