"""The whole TDA of a configuration in one compiled call, for r = m - n <= 2.

:func:`planner.tensions.distribute.distribute_tensions` takes prebuilt matrices and runs its
steps as separate calls (SVD reduction, constant rows, interval or polygon, centroid); from
a configuration, :func:`planner.tensions.distribute.tension_distribution` first builds the
statics. Each step is quick; the calls between them are not. :func:`tda_kernel` does all of
it in one call, from the robot's arrays, the platform pose and the base layout:

1. cable geometry, the wrench matrix W (n, m) and the tension constraints G t <= h
   (the same compiled functions the statics use);
2. the required wrench w (n,): weight of platform and payload plus an external wrench, or
   given (the export's wrenches include the inertial term);
3. the reduction t = t_P + N lam by a Householder QR of W^T instead of an SVD: t_P is the
   minimum-norm solution, N (m, r) an orthonormal null-space basis (another basis than the
   SVD's, which changes lam and the vertices by a rotation but not the tensions: the
   centroid is basis independent), and the rank test uses W's singular values, those of
   the triangular factor, by one-sided Jacobi;
4. the feasible interval (r = 1) or polygon (r = 2) and its centroid, by the same functions
   as :mod:`planner.tensions.distribute`.

Where the general path does more than this (an empty polygon, whose conflicting rows come
from an LP; r >= 3) the kernel says so (status ``GENERAL``) and the caller runs the general
path; the caller also raises for a rank-deficient W (status ``RANK``).
"""

from __future__ import annotations

import numpy as np
from numba import njit, prange

from planner.statics.base_stability import tension_constraints_of
from planner.statics.frames import platform_frame
from planner.statics.geometry import cable_geometry_of
from planner.statics.required_wrench import static_wrench_kernel
from planner.statics.wrench_matrix import select_rows, wrench_matrix_full
from planner.tensions.interval import feasible_interval
from planner.tensions.lambda_space import RANK_TOL, search_half_width, zero_constant_rows
from planner.tensions.polygon import clip_polygon, polygon_centroid

#: kernel statuses
FEASIBLE, INFEASIBLE, GENERAL, RANK = 0, 1, 2, 3
#: relative tolerance on the constraints (as planner.tensions.distribute.FEAS_TOL)
FEAS_TOL = 1e-10


@njit(cache=True)
def matvec(M: np.ndarray, x: np.ndarray) -> np.ndarray:
    """M @ x for M (a, b), x (b,), without BLAS (these matrices are a few rows wide)."""
    out = np.zeros(M.shape[0])
    for i in range(M.shape[0]):
        s = 0.0
        for k in range(M.shape[1]):
            s += M[i, k] * x[k]
        out[i] = s
    return out


@njit(cache=True)
def matmul(A: np.ndarray, B: np.ndarray) -> np.ndarray:
    """A @ B for A (a, b), B (b, c), without BLAS."""
    out = np.zeros((A.shape[0], B.shape[1]))
    for i in range(A.shape[0]):
        for k in range(A.shape[1]):
            v = A[i, k]
            for j in range(B.shape[1]):
                out[i, j] += v * B[k, j]
    return out


@njit(cache=True)
def singular_value_ratio(R: np.ndarray) -> float:
    """s_min / s_max of a small square matrix R (n, n) by one-sided Jacobi (0 for a zero
    matrix): the singular values are the column norms once the columns are orthogonal."""
    n = R.shape[0]
    A = R.copy()
    for _sweep in range(60):
        rotated = False
        for p in range(n - 1):
            for q in range(p + 1, n):
                alpha = 0.0
                beta = 0.0
                gamma = 0.0
                for i in range(n):
                    alpha += A[i, p] * A[i, p]
                    beta += A[i, q] * A[i, q]
                    gamma += A[i, p] * A[i, q]
                if gamma == 0.0 or abs(gamma) <= 1e-15 * np.sqrt(alpha * beta):
                    continue
                rotated = True
                zeta = (beta - alpha) / (2.0 * gamma)
                t = (1.0 if zeta >= 0.0 else -1.0) / (abs(zeta) + np.sqrt(1.0 + zeta * zeta))
                c = 1.0 / np.sqrt(1.0 + t * t)
                s = c * t
                for i in range(n):
                    ap = A[i, p]
                    A[i, p] = c * ap - s * A[i, q]
                    A[i, q] = s * ap + c * A[i, q]
        if not rotated:
            break
    smax = 0.0
    smin = np.inf
    for k in range(n):
        v = 0.0
        for i in range(n):
            v += A[i, k] * A[i, k]
        v = np.sqrt(v)
        smax = max(smax, v)
        smin = min(smin, v)
    return smin / smax if smax > 0.0 else 0.0


@njit(cache=True)
def reduce_by_qr(W: np.ndarray, w: np.ndarray):
    """Minimum-norm solution t_P (m,) of W t = w, an orthonormal null-space basis N (m, r)
    and s_min / s_max of W, from a Householder QR of W^T (m, n), n <= m."""
    n, m = W.shape
    A = np.empty((m, n))
    for i in range(m):
        for k in range(n):
            A[i, k] = W[k, i]
    V = np.zeros((m, n))  # Householder vectors
    beta = np.zeros(n)
    for k in range(n):
        norm = 0.0
        for i in range(k, m):
            norm += A[i, k] * A[i, k]
        norm = np.sqrt(norm)
        if norm == 0.0:
            continue
        alpha = -norm if A[k, k] >= 0.0 else norm
        vv = 0.0
        for i in range(k, m):
            V[i, k] = A[i, k]
        V[k, k] -= alpha
        for i in range(k, m):
            vv += V[i, k] * V[i, k]
        if vv == 0.0:
            continue
        beta[k] = 2.0 / vv
        for j in range(k, n):
            d = 0.0
            for i in range(k, m):
                d += V[i, k] * A[i, j]
            d *= beta[k]
            for i in range(k, m):
                A[i, j] -= d * V[i, k]
    # Q = H_0 H_1 ... H_{n-1}, accumulated backwards on the identity
    Q = np.zeros((m, m))
    for i in range(m):
        Q[i, i] = 1.0
    for k in range(n - 1, -1, -1):
        if beta[k] == 0.0:
            continue
        for j in range(k, m):
            d = 0.0
            for i in range(k, m):
                d += V[i, k] * Q[i, j]
            d *= beta[k]
            for i in range(k, m):
                Q[i, j] -= d * V[i, k]
    Rt = np.empty((n, n))
    for i in range(n):
        for k in range(n):
            Rt[i, k] = A[i, k] if k >= i else 0.0
    ratio = singular_value_ratio(Rt)
    # R^T y = w by forward substitution, t_P = Q[:, :n] y
    y = np.zeros(n)
    if ratio > 0.0:
        for i in range(n):
            s = w[i]
            for k in range(i):
                s -= Rt[k, i] * y[k]
            y[i] = s / Rt[i, i]
    tP = np.zeros(m)
    for i in range(m):
        s = 0.0
        for k in range(n):
            s += Q[i, k] * y[k]
        tP[i] = s
    N = np.empty((m, m - n))
    for i in range(m):
        for k in range(m - n):
            N[i, k] = Q[i, n + k]
    return tP, N, ratio


@njit(cache=True)
def solve_reduced(W, w, G, h, t_min, t_max):
    """The TDA of ``W t = w, G t <= h`` for r = m - n <= 2.

    Returns (status, t (m,), lam (r,), t_P (m,), N (m, r), vertices (k, r), degenerate,
    conflicts (c,) int64 row indices of G): status FEASIBLE (t, lam, vertices set),
    INFEASIBLE (conflicts set), GENERAL (the caller runs the general path) or RANK."""
    n, m = W.shape
    r = m - n
    tP, N, ratio = reduce_by_qr(W, w)
    none = np.empty(0, dtype=np.int64)
    lam = np.zeros(r)
    V = np.zeros((0, r))
    if ratio < RANK_TOL:
        return RANK, tP, lam, tP, N, V, False, none
    if r > 2:
        return GENERAL, tP, lam, tP, N, V, False, none
    A = matmul(G, N)
    b = h - matvec(G, tP)
    tmax = 1.0
    for i in range(m):
        tmax = max(tmax, abs(t_max[i]))
    tol = FEAS_TOL * tmax
    worst = zero_constant_rows(A, b, G, tol)
    if worst >= 0:
        c = np.empty(1, dtype=np.int64)
        c[0] = worst
        return INFEASIBLE, tP, lam, tP, N, V, False, c
    if r == 0:
        return FEASIBLE, tP.copy(), lam, tP, N, np.zeros((1, 0)), True, none
    if r == 1:
        lo, hi, k_lo, k_hi = feasible_interval(A[:, 0], b, tol)
        if lo > hi + tol:
            if k_lo < 0 or k_hi < 0:
                return GENERAL, tP, lam, tP, N, V, False, none
            a0, a1 = k_lo, k_hi
            if a0 == a1:
                c = np.empty(1, dtype=np.int64)
                c[0] = a0
            else:
                c = np.empty(2, dtype=np.int64)
                c[0], c[1] = min(a0, a1), max(a0, a1)
            return INFEASIBLE, tP, lam, tP, N, V, False, c
        lam[0] = 0.5 * (lo + hi)
        V = np.empty((2, 1))
        V[0, 0], V[1, 0] = lo, hi
        degenerate = hi - lo <= tol
    else:
        bound = search_half_width(tP, t_min, t_max)
        V, _ = clip_polygon(A, b, bound)
        if V.shape[0] == 0:
            return GENERAL, tP, lam, tP, N, V, False, none  # the conflict needs an LP
        c2, area = polygon_centroid(V)
        lam[0], lam[1] = c2[0], c2[1]
        degenerate = area <= 1e-12 * bound * bound
    t = tP + matvec(N, lam)
    return FEASIBLE, t, lam, tP, N, V, degenerate, none


@njit(cache=True)
def statics_matrices(model_code, wrench_rows, cable_base, exit_local, anchor_local, t_min, t_max,
                     base_mass, base_com, friction, contacts, n_contacts, base_has_cables, gravity,
                     pose, bases, with_bases):
    """W (n, m), G (R, m), h (R,) at a configuration (as :func:`planner.statics.snapshot.
    statics_kernel`, from the arrays of :class:`planner.model.robot.RobotArrays`)."""
    a, b, L, u = cable_geometry_of(model_code, cable_base, exit_local, anchor_local, pose, bases)
    pos, _ = platform_frame(model_code, pose)
    W = select_rows(wrench_matrix_full(b, u, pos), wrench_rows)
    G, h = tension_constraints_of(cable_base, t_min, t_max, base_mass, base_com, friction, contacts,
                                  n_contacts, base_has_cables, gravity, bases, a, u, with_bases)
    return W, G, h


def layout(m: int, R: int, r: int) -> dict[str, tuple[int, int]]:
    """Where :func:`tda_kernel` writes each output in its buffer: name -> (offset, size) for
    ``t`` (m,), ``slack`` (R,), ``lam`` (r,), ``tP`` (m,), ``N`` (m, r) row-major and the
    vertices ``V`` (at most R + 5, r) row-major; ``"size"`` the buffer length."""
    out, o = {}, 0
    for name, size in (("t", m), ("slack", R), ("lam", r), ("tP", m), ("N", m * r), ("V", (R + 5) * r)):
        out[name] = (o, size)
        o += size
    out["size"] = (o, 0)
    return out


@njit(cache=True)
def tda_kernel(model_code, wrench_rows, cable_base, exit_local, anchor_local, t_min, t_max,
               base_mass, base_com, friction, contacts, n_contacts, base_has_cables, gravity,
               platform_com, mass, external, pose, bases, with_bases, out):
    """The TDA at one configuration: platform ``pose`` (n_pose,), ``bases`` (p, 3), for the
    weight of ``mass`` [kg] (platform and payload) at ``platform_com`` (3,) plus the
    ``external`` wrench (6,) on the platform.

    Writes t, the slack h - G t, lam, t_P, N and the vertices into ``out`` as :func:`layout`
    places them (one buffer: returning six new arrays to Python would cost more than the
    whole TDA) and returns (status, degenerate, vertex count, conflict count, conflict row 0,
    conflict row 1)."""
    W, G, h = statics_matrices(model_code, wrench_rows, cable_base, exit_local, anchor_local, t_min, t_max,
                               base_mass, base_com, friction, contacts, n_contacts, base_has_cables, gravity,
                               pose, bases, with_bases)
    w6 = static_wrench_kernel(model_code, pose, platform_com, mass, gravity, external)
    n = wrench_rows.shape[0]
    w = np.empty(n)
    for k in range(n):
        w[k] = w6[wrench_rows[k]]
    status, t, lam, tP, N, V, degenerate, conflicts = solve_reduced(W, w, G, h, t_min, t_max)
    m = t.shape[0]
    R = h.shape[0]
    r = lam.shape[0]
    o = 0
    for i in range(m):
        out[o + i] = t[i]
    o += m
    for q in range(R):
        s = h[q]
        for i in range(m):
            s -= G[q, i] * t[i]
        out[o + q] = s
    o += R
    for k in range(r):
        out[o + k] = lam[k]
    o += r
    for i in range(m):
        out[o + i] = tP[i]
    o += m
    for i in range(m):
        for k in range(r):
            out[o + i * r + k] = N[i, k]
    o += m * r
    nv = V.shape[0]
    for v in range(nv):
        for k in range(r):
            out[o + v * r + k] = V[v, k]
    nc = conflicts.shape[0]
    c0 = conflicts[0] if nc > 0 else -1
    c1 = conflicts[1] if nc > 1 else -1
    return status, degenerate, nv, nc, c0, c1


@njit(cache=True, parallel=True)
def tda_batch_kernel(model_code, wrench_rows, cable_base, exit_local, anchor_local, t_min, t_max,
                     base_mass, base_com, friction, contacts, n_contacts, base_has_cables, gravity,
                     poses, bases, wrenches, with_bases, nchunk, out_t, out_status):
    """Tensions of K configurations: ``poses`` (K, n_pose), ``bases`` (K, p, 3), required
    wrenches ``wrenches`` (K, n) (given: they may include inertial terms); into ``out_t``
    (K, m) (NaN unless FEASIBLE) and ``out_status`` (K,), split over ``nchunk`` chunks."""
    K = poses.shape[0]
    m = cable_base.shape[0]
    nchunk = max(1, min(K, nchunk))
    for ch in prange(nchunk):
        for k in range(ch * K // nchunk, (ch + 1) * K // nchunk):
            W, G, h = statics_matrices(model_code, wrench_rows, cable_base, exit_local, anchor_local, t_min,
                                       t_max, base_mass, base_com, friction, contacts, n_contacts,
                                       base_has_cables, gravity, poses[k], bases[k], with_bases)
            status, t, _, _, _, _, _, _ = solve_reduced(W, wrenches[k], G, h, t_min, t_max)
            out_status[k] = status
            for i in range(m):
                out_t[k, i] = t[i] if status == FEASIBLE else np.nan
