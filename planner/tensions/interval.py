"""The feasible set for one degree of redundancy: an interval on the lambda axis (3.3.2)."""

from __future__ import annotations

import numpy as np
from numba import njit


#: relative difference below which two bounds on lambda tie
TIE = 1e-12


@njit(cache=True)
def feasible_interval(a: np.ndarray, b: np.ndarray, tol: float):
    """Intersect the rows ``a_k lam <= b_k`` (a, b: (R,)).

    Returns (lo, hi, k_lo, k_hi): the interval and the rows that bound it (-1 when none).
    The interval is empty when lo > hi + tol; then rows k_lo and k_hi conflict. Of bounds
    that tie (within ``TIE`` relative), the lowest row is named. A row with
    a_k == 0 and b_k < -tol is infeasible alone: it is returned as k_lo == k_hi.
    """
    lo, hi = -np.inf, np.inf
    k_lo, k_hi = -1, -1
    for k in range(a.shape[0]):
        if a[k] > 0.0:
            v = b[k] / a[k]
            if v < hi:
                # bounds within round-off of each other are a tie, won by the lower row:
                # symmetric layouts tie exactly, and another null-space basis (the
                # compiled TDA's) must name the same rows
                if not v >= hi - TIE * (1.0 + abs(v)):
                    k_hi = k
                hi = v
        elif a[k] < 0.0:
            v = b[k] / a[k]
            if v > lo:
                if not v <= lo + TIE * (1.0 + abs(v)):
                    k_lo = k
                lo = v
        elif b[k] < -tol:
            return np.inf, -np.inf, k, k
    return lo, hi, k_lo, k_hi
