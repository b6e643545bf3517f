"""Non-dominated extraction against brute force (minimise f1, maximise f2)."""

from __future__ import annotations

import numpy as np
from hypothesis import given
from hypothesis import strategies as st

from planner.redundancy.pareto import dominates, non_dominated, pick_spread

from conftest import examples


def brute_force(f1, f2):
    n = len(f1)
    return np.array([np.isfinite(f1[i]) and np.isfinite(f2[i]) and
                     not any(dominates(f1[j], f2[j], f1[i], f2[i]) for j in range(n)
                             if np.isfinite(f1[j]) and np.isfinite(f2[j]))
                     for i in range(n)], dtype=bool)


values = st.lists(st.tuples(st.integers(0, 12), st.one_of(st.integers(-5, 5), st.just(None))),
                  min_size=0, max_size=40)


@examples(200)
@given(values)
def test_non_dominated_matches_brute_force(pts):
    # small integer values force many ties in f1 and in f2; None is an unfeasible point
    f1 = np.array([a * 0.5 for a, _ in pts], dtype=float)
    f2 = np.array([np.nan if b is None else b * 0.25 for _, b in pts], dtype=float)
    mask = non_dominated(f1, f2)
    assert np.array_equal(mask, brute_force(f1, f2))
    idx = np.where(mask)[0]
    for i in idx:  # mutually non-dominated
        assert not any(dominates(f1[j], f2[j], f1[i], f2[i]) for j in idx)
    for i in np.where(~mask & np.isfinite(f2))[0]:  # every other feasible point is dominated
        assert any(dominates(f1[j], f2[j], f1[i], f2[i]) for j in idx)


def test_dominates_definition():
    assert dominates(1.0, 2.0, 2.0, 2.0)  # faster, as good
    assert dominates(1.0, 3.0, 1.0, 2.0)  # as fast, better
    assert not dominates(1.0, 2.0, 1.0, 2.0)  # equal points do not dominate each other
    assert not dominates(1.0, 1.0, 2.0, 2.0)  # a trade-off


def test_pick_spread_takes_extremes_and_spreads():
    f1 = np.array([10.0, 11.0, 12.0, 13.0, 14.0, 15.0, 16.0, 20.0])
    f2 = np.arange(8.0)
    got = pick_spread(f1, f2, 4)
    assert got[0] == 0 and got[-1] == 7 and len(set(got)) == 4
    assert [f1[i] for i in got] == sorted(f1[i] for i in got)
    assert pick_spread(f1[:3], f2[:3], 4) == [0, 1, 2]
    assert pick_spread([], [], 4) == []
