"""Reduce ``W t = w, G t <= h`` to ``A lam <= b`` with ``t = t_P + N lam`` (Eq. 3.24-3.44)."""

from __future__ import annotations

import numpy as np
from numba import njit

RANK_TOL = 1e-10


@njit(cache=True)
def reduce_to_lambda(W: np.ndarray, w: np.ndarray, G: np.ndarray, h: np.ndarray):
    """Particular solution t_P (m,), orthonormal null-space basis N (m, r), A = G N (R, r),
    b = h - G t_P (R,), and the singular-value ratio s_min / s_max of W (rank test)."""
    n, m = W.shape
    U, S, Vt = np.linalg.svd(W)
    ratio = S[n - 1] / S[0] if S[0] > 0 else 0.0
    tP = np.zeros(m)
    Utw = U.T @ w
    for k in range(n):
        if S[k] > 0:
            tP += Vt[k] * (Utw[k] / S[k])
    N = np.ascontiguousarray(Vt[n:].T)
    A = G @ N
    b = h - G @ tP
    return tP, N, A, b, ratio
