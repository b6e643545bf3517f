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


@njit(cache=True)
def row_is_constant(A: np.ndarray, G: np.ndarray, k: int) -> bool:
    """Whether row k is constant on W t = w: |A_k| <= 1e-12 |G_k| (round-off of the
    reduction)."""
    a2 = 0.0
    for i in range(A.shape[1]):
        a2 += A[k, i] * A[k, i]
    g2 = 0.0
    for i in range(G.shape[1]):
        g2 += G[k, i] * G[k, i]
    return a2 <= 1e-24 * g2


@njit(cache=True)
def drop_constant_rows(A: np.ndarray, b: np.ndarray, G: np.ndarray, tol: float):
    """Split off the rows constant on W t = w (|A_k| <= 1e-12 |G_k|, round-off of the SVD).

    Returns (A_kept, b_kept, keep (K,) int64, worst): ``worst`` is the index of the most
    violated constant row (b_k < -tol), or -1 when every constant row holds.
    """
    R, r = A.shape
    keep = np.empty(R, dtype=np.int64)
    K = 0
    worst = -1
    for k in range(R):
        if row_is_constant(A, G, k):
            if b[k] < -tol and (worst < 0 or b[k] < b[worst]):
                worst = k
        else:
            keep[K] = k
            K += 1
    keep = keep[:K].copy()
    Ak = np.empty((K, r))
    bk = np.empty(K)
    for q in range(K):  # element by element (a row assignment is several times slower)
        for i in range(r):
            Ak[q, i] = A[keep[q], i]
        bk[q] = b[keep[q]]
    return Ak, bk, keep, worst


@njit(cache=True)
def zero_constant_rows(A: np.ndarray, b: np.ndarray, G: np.ndarray, tol: float) -> int:
    """:func:`drop_constant_rows` in place: the rows constant on W t = w get A_k = 0 exactly
    and a holding one b_k >= 0, so the interval and the polygon clip keep everything on
    them, as if removed; a violated one is left for the caller. Returns the most violated
    constant row (b_k < -tol), or -1 when every constant row holds."""
    R, r = A.shape
    worst = -1
    for k in range(R):
        if row_is_constant(A, G, k):
            if b[k] < -tol:
                if worst < 0 or b[k] < b[worst]:
                    worst = k
            elif b[k] < 0.0:
                b[k] = 0.0  # holds within tol: as if dropped (0 <= b_k everywhere)
            for i in range(r):
                A[k, i] = 0.0
    return worst


@njit(cache=True)
def search_half_width(tP: np.ndarray, t_min: np.ndarray, t_max: np.ndarray) -> float:
    """A half-width that surely contains the feasible set in lambda-space: with N orthonormal,
    |lam| = |t - t_P| <= sqrt(sum_i max((t_max_i - tP_i)^2, (t_min_i - tP_i)^2))."""
    s = 0.0
    for i in range(tP.shape[0]):
        a = (t_max[i] - tP[i]) ** 2
        c = (t_min[i] - tP[i]) ** 2
        s += a if a > c else c
    return np.sqrt(s) * 1.01 + 1.0
