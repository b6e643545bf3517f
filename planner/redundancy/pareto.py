"""Non-dominated points of a bi-objective problem: minimise ``f1``, maximise ``f2``.

A point a dominates b when ``f1_a <= f1_b`` and ``f2_a >= f2_b`` with at least one strict
inequality. The Pareto set is the set of points no other point dominates.
"""

from __future__ import annotations

import numpy as np


def dominates(f1a: float, f2a: float, f1b: float, f2b: float) -> bool:
    """Whether (f1a, f2a) dominates (f1b, f2b) (minimise f1, maximise f2)."""
    return (f1a <= f1b and f2a >= f2b) and (f1a < f1b or f2a > f2b)


def non_dominated(f1, f2) -> np.ndarray:
    """Mask (N,) of the non-dominated points among ``f1``, ``f2`` (N,) (NaN or infinite
    values are never in the set). Points with identical objective values are all kept.

    Sort by f1 ascending (f2 descending among equal f1); a point is non-dominated iff its
    f2 exceeds every f2 of strictly smaller f1 and equals the best f2 of its own f1."""
    f1 = np.asarray(f1, dtype=float)
    f2 = np.asarray(f2, dtype=float)
    ok = np.isfinite(f1) & np.isfinite(f2)
    mask = np.zeros(len(f1), dtype=bool)
    idx = np.where(ok)[0]
    if len(idx) == 0:
        return mask
    order = idx[np.lexsort((-f2[idx], f1[idx]))]
    best_before = -np.inf  # best f2 over strictly smaller f1
    g = 0
    while g < len(order):
        h = g
        while h < len(order) and f1[order[h]] == f1[order[g]]:
            h += 1
        top = f2[order[g]]  # group maximum (sorted descending)
        if top > best_before:
            for q in order[g:h]:
                if f2[q] == top:
                    mask[q] = True
        best_before = max(best_before, top)
        g = h
    return mask


def pick_spread(f1, f2, count: int = 4) -> list[int]:
    """Indices of up to ``count`` points of a front spread along it: both extremes and the
    points nearest to equal steps of f1 in between (distinct, ordered by f1)."""
    f1 = np.asarray(f1, dtype=float)
    f2 = np.asarray(f2, dtype=float)
    if len(f1) == 0 or count <= 0:
        return []
    order = np.lexsort((-f2, f1))
    if len(order) <= count:
        return [int(i) for i in order]
    lo, hi = f1[order[0]], f1[order[-1]]
    chosen: list[int] = []
    for q in range(count):
        target = lo + (hi - lo) * q / (count - 1)
        rest = [i for i in order if int(i) not in chosen]
        i = min(rest, key=lambda r: (abs(f1[r] - target), -f2[r]))
        chosen.append(int(i))
    return sorted(chosen, key=lambda i: (f1[i], -f2[i]))
