"""The whole TDA of a configuration in one compiled call, for r = m - n <= 2.

:func:`planner.tensions.distribute.distribute_tensions` takes prebuilt matrices and runs its
steps as separate calls (SVD reduction, constant rows, interval or polygon, centroid); from
a configuration, :func:`planner.tensions.distribute.tension_distribution` first builds the
statics. Each step is quick; the calls between them are not. :func:`tda_single` does all of
it in one call, from the robot's tables (:func:`robot_tables`: two flat arrays, so that a
call unboxes few arguments), the platform pose and the base layout:

1. cable geometry, the wrench matrix W (n, m) and the tension constraints G t <= h
   (the same compiled functions the statics use, so W, G and h are the statics' own);
2. the required wrench w (n,): weight of platform and payload plus an external wrench, or
   given (the export's wrenches include the inertial term);
3. the reduction t = t_P + N lam by a Householder QR of W^T instead of an SVD: t_P is the
   minimum-norm solution, N (m, r) an orthonormal null-space basis (another basis than the
   SVD's, which changes lam and the vertices by a rotation but not the tensions: the
   centroid is basis independent). The rank test compares W's singular-value ratio, that
   of the triangular factor R, with ``RANK_TOL``: the bound ``1 / (|R|_F |R^-1|_F)`` (at
   most the ratio) decides it when it is far above the threshold, one-sided Jacobi
   otherwise;
4. the feasible interval (r = 1) or polygon (r = 2) and its centroid, by the same functions
   as :mod:`planner.tensions.distribute`.

G is mostly zeros (a cable-limit row has one entry, a base row those of the base's cables):
the products ``G N``, ``G t_P`` and ``h - G t`` run over the non-zero entries only, in the
order of the dense products, so they are bit-identical to them.

Where the general path does more than this (an empty polygon, whose conflicting rows come
from an LP; r >= 3) the kernel says so (status ``GENERAL``) and the caller runs the general
path; the caller also raises for a rank-deficient W (status ``RANK``).
"""

from __future__ import annotations

import numpy as np
from numba import njit, prange

from planner.statics.base_stability import layout_rows_of, row_coefficient, row_kinds_of
from planner.tensions.interval import TIE
from planner.tensions.lambda_space import RANK_TOL, search_half_width
from planner.tensions.polygon import clip_polygon, polygon_centroid

#: kernel statuses
FEASIBLE, INFEASIBLE, GENERAL, RANK = 0, 1, 2, 3
#: relative tolerance on the constraints (as planner.tensions.distribute.FEAS_TOL)
FEAS_TOL = 1e-10
#: the singular-value bound decides the rank test when it is this far above RANK_TOL
#: (the bound is at most the ratio; one-sided Jacobi decides the rest)
RANK_MARGIN = 4.0

# --- the robot's tables: where each array sits in ``ri`` (int64) and ``rf`` (float64)
_I_CODE, _I_M, _I_P, _I_N, _I_CMAX, _I_RFULL, _I_NPOSE, _I_MEMO = 0, 1, 2, 3, 4, 5, 6, 7
_I_OFF = 8  # offsets of the int arrays, then of the float arrays
_INT_ARRAYS = ("wrench_rows", "cable_base", "n_contacts", "base_has_cables", "row_base", "base_start", "base_cables",
               "row_kind")
_FLOAT_ARRAYS = ("exit_local", "anchor_local", "t_min", "t_max", "base_mass", "base_com", "friction", "contacts",
                 "platform_com")
_F_GRAVITY = 0
#: status of a configuration whose arrays have the wrong sizes
BAD_SHAPE = -1


def robot_tables(robot) -> tuple[np.ndarray, np.ndarray]:
    """The robot's arrays packed for :func:`tda_single` and :func:`tda_batch`: (rf float64,
    ri int64). ``ri`` holds the sizes, the offsets of every array, the platform's wrench
    rows, the cable-to-base map, the contact counts, whether each base carries cables, the
    base of every constraint row (-1 for the cable limits) and the cables of each base
    (``base_cables[base_start[j]:base_start[j + 1]]``, ascending); ``rf`` gravity and the
    geometry, limits and masses of :class:`planner.model.robot.RobotArrays`."""
    ra = robot.arrays
    m, p = robot.m, robot.p
    cab = np.asarray(ra.cable_base, dtype=np.int64)
    order = np.argsort(cab, kind="stable")
    start = np.searchsorted(cab[order], np.arange(p + 1)).astype(np.int64)
    kinds = row_kinds_of(m, np.asarray(ra.friction, dtype=float), np.asarray(ra.n_contacts, dtype=np.int64),
                         np.asarray(ra.base_has_cables))
    ints = {"wrench_rows": ra.wrench_rows, "cable_base": cab, "n_contacts": ra.n_contacts,
            "base_has_cables": ra.base_has_cables.astype(np.int64), "row_base": robot.constraint_base,
            "base_start": start, "base_cables": order, "row_kind": kinds}
    floats = {"exit_local": ra.exit_local, "anchor_local": ra.anchor_local, "t_min": ra.t_min, "t_max": ra.t_max,
              "base_mass": ra.base_mass, "base_com": ra.base_com, "friction": ra.friction, "contacts": ra.contacts,
              "platform_com": robot.platform.com}
    head = _I_OFF + len(_INT_ARRAYS) + len(_FLOAT_ARRAYS)
    ri_parts, o = [], head
    offsets = []
    for name in _INT_ARRAYS:
        a = np.ascontiguousarray(ints[name], dtype=np.int64).ravel()
        offsets.append(o)
        ri_parts.append(a)
        o += a.size
    rf_parts, of = [np.array([float(ra.gravity)])], 1
    for name in _FLOAT_ARRAYS:
        a = np.ascontiguousarray(floats[name], dtype=np.float64).ravel()
        offsets.append(of)
        rf_parts.append(a)
        of += a.size
    R = len(robot.constraint_labels)
    # the single calls' memo (see _base_memo) and scratch
    rf_parts.append(np.zeros(memo_size(m, p, R) + scratch_size(m, robot.n, R)))
    header = np.zeros(head, dtype=np.int64)
    header[[_I_CODE, _I_M, _I_P, _I_N, _I_CMAX, _I_RFULL, _I_NPOSE, _I_MEMO]] = (
        ra.model_code, m, p, robot.n, ra.contacts.shape[1], R, len(robot.platform.model.pose_coords), of)
    header[_I_OFF:] = offsets
    return np.concatenate(rf_parts), np.concatenate([header, *ri_parts])


@njit(cache=True)
def memo_size(m: int, p: int, R: int) -> int:
    """Length of a memo of :func:`_base_memo`: a valid flag, the bases (p, 3), the exit
    points (m, 3), four numbers per constraint row and h (R,)."""
    return 1 + 3 * p + 3 * m + 5 * R


@njit(cache=True)
def _tables(rf, ri):
    """Views of the arrays :func:`robot_tables` packed (no copies)."""
    m, p, n, cmax = ri[_I_M], ri[_I_P], ri[_I_N], ri[_I_CMAX]
    R = ri[_I_RFULL]
    o = _I_OFF
    wrench_rows = ri[ri[o]:ri[o] + n]
    cable_base = ri[ri[o + 1]:ri[o + 1] + m]
    n_contacts = ri[ri[o + 2]:ri[o + 2] + p]
    base_has_cables = ri[ri[o + 3]:ri[o + 3] + p]
    row_base = ri[ri[o + 4]:ri[o + 4] + R]
    base_start = ri[ri[o + 5]:ri[o + 5] + p + 1]
    base_cables = ri[ri[o + 6]:ri[o + 6] + m]
    row_kind = ri[ri[o + 7]:ri[o + 7] + R]
    f = o + 8
    exit_local = rf[ri[f]:ri[f] + 3 * m].reshape((m, 3))
    anchor_local = rf[ri[f + 1]:ri[f + 1] + 3 * m].reshape((m, 3))
    t_min = rf[ri[f + 2]:ri[f + 2] + m]
    t_max = rf[ri[f + 3]:ri[f + 3] + m]
    base_mass = rf[ri[f + 4]:ri[f + 4] + p]
    base_com = rf[ri[f + 5]:ri[f + 5] + 3 * p].reshape((p, 3))
    friction = rf[ri[f + 6]:ri[f + 6] + p]
    contacts = rf[ri[f + 7]:ri[f + 7] + 2 * p * cmax].reshape((p, cmax, 2))
    platform_com = rf[ri[f + 8]:ri[f + 8] + 3]
    return (wrench_rows, cable_base, n_contacts, base_has_cables, row_base, base_start, base_cables, row_kind,
            exit_local, anchor_local, t_min, t_max, base_mass, base_com, friction, contacts, platform_com)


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
def full_rank(ws, oR, oX, n) -> bool:
    """Whether the upper-triangular Rt (n, n), row-major at ``ws[oR:]``, has s_min / s_max
    >= RANK_TOL: by the bound 1 / (|Rt|_F |Rt^-1|_F) <= s_min / s_max when it clears the
    threshold by RANK_MARGIN (a back substitution into ``ws[oX:]``), else by
    :func:`singular_value_ratio`."""
    f2 = 0.0
    exact = False
    for i in range(n):
        for k in range(i, n):
            f2 += ws[oR + i * n + k] * ws[oR + i * n + k]
        if ws[oR + i * n + i] == 0.0:
            exact = True
    if not exact:
        # |Rt^-1|_F by columns of the inverse: Rt X = I, X upper triangular
        for j in range(n):
            ws[oX + j * n + j] = 1.0 / ws[oR + j * n + j]
            for i in range(j - 1, -1, -1):
                s = 0.0
                for k in range(i + 1, j + 1):
                    s += ws[oR + i * n + k] * ws[oX + k * n + j]
                ws[oX + i * n + j] = -s / ws[oR + i * n + i]
        g2 = 0.0
        for i in range(n):
            for j in range(i, n):
                g2 += ws[oX + i * n + j] * ws[oX + i * n + j]
        bound = 1.0 / np.sqrt(f2 * g2)
        if bound >= RANK_MARGIN * RANK_TOL:  # (NaN and inf fall through to the exact test)
            return True
    Rt = ws[oR:oR + n * n].reshape((n, n))
    return not singular_value_ratio(Rt) < RANK_TOL  # (as the test before this bound, for NaN too)


@njit(cache=True)
def reduce_by_qr(W, w, out, o_tP, o_N, ws) -> bool:
    """Into ``out[o_tP:o_tP + m]`` the minimum-norm solution t_P of W t = w and into
    ``out[o_N:]`` (m, r) row-major an orthonormal null-space basis N, from a Householder QR
    of W^T (m, n), n <= m, with the scratch ``ws`` (:func:`qr_scratch`; flat indices, no
    views: each view costs a reference count). Returns False (t_P and N unset) when W's
    singular-value ratio is below RANK_TOL."""
    n, m = W.shape
    r = m - n
    oA = 0  # W^T (m, n), reduced in place
    oV = oA + m * n  # Householder vectors (rows >= k of column k)
    ob = oV + m * n  # beta (n,)
    oR = ob + n  # Rt (n, n)
    oX = oR + n * n  # Rt^-1 (n, n)
    oQ = oX + n * n  # Q (m, m)
    oy = oQ + m * m  # y (n,)
    for i in range(m):
        for k in range(n):
            ws[oA + i * n + k] = W[k, i]
    for k in range(n):
        ws[ob + k] = 0.0
    for k in range(n):
        norm = 0.0
        for i in range(k, m):
            norm += ws[oA + i * n + k] * ws[oA + i * n + k]
        norm = np.sqrt(norm)
        if norm == 0.0:
            continue
        alpha = -norm if ws[oA + k * n + k] >= 0.0 else norm
        vv = 0.0
        for i in range(k, m):
            ws[oV + i * n + k] = ws[oA + i * n + k]
        ws[oV + k * n + k] -= alpha
        for i in range(k, m):
            vv += ws[oV + i * n + k] * ws[oV + i * n + k]
        if vv == 0.0:
            continue
        bk = 2.0 / vv
        ws[ob + k] = bk
        for j in range(k, n):
            d = 0.0
            for i in range(k, m):
                d += ws[oV + i * n + k] * ws[oA + i * n + j]
            d *= bk
            for i in range(k, m):
                ws[oA + i * n + j] -= d * ws[oV + i * n + k]
    for i in range(n):
        for k in range(n):
            ws[oR + i * n + k] = ws[oA + i * n + k] if k >= i else 0.0
    if not full_rank(ws, oR, oX, n):
        return False
    # Q = H_0 H_1 ... H_{n-1}, accumulated backwards on the identity
    for i in range(m):
        for j in range(m):
            ws[oQ + i * m + j] = 1.0 if i == j else 0.0
    for k in range(n - 1, -1, -1):
        bk = ws[ob + k]
        if bk == 0.0:
            continue
        for j in range(k, m):
            d = 0.0
            for i in range(k, m):
                d += ws[oV + i * n + k] * ws[oQ + i * m + j]
            d *= bk
            for i in range(k, m):
                ws[oQ + i * m + j] -= d * ws[oV + i * n + k]
    # R^T y = w by forward substitution, t_P = Q[:, :n] y
    for i in range(n):
        s = w[i]
        for k in range(i):
            s -= ws[oR + k * n + i] * ws[oy + k]
        ws[oy + i] = s / ws[oR + i * n + i]
    for i in range(m):
        s = 0.0
        for k in range(n):
            s += ws[oQ + i * m + k] * ws[oy + k]
        out[o_tP + i] = s
    for i in range(m):
        for k in range(r):
            out[o_N + i * r + k] = ws[oQ + i * m + n + k]
    return True


@njit(cache=True)
def qr_scratch(m, n):
    """The scratch length :func:`reduce_by_qr` needs."""
    return 2 * m * n + n + 2 * n * n + m * m + n


@njit(cache=True)
def _row_cables(q, m, ri):
    """The columns of G's row q that may be non-zero: (first, last) into ``base_cables``
    (at ``ri[ri[_I_OFF + 6]:]``) for a base row, or (-1, cable) for a cable-limit row."""
    if q < 2 * m:
        return -1, q if q < m else q - m
    j = ri[ri[_I_OFF + 4] + q]
    o = ri[_I_OFF + 5]
    return ri[o + j], ri[o + j + 1]


@njit(cache=True)
def solve_sparse(W, w, G, h, rf, ri, out, full, ws):
    """The TDA of ``W t = w, G t <= h`` for r = m - n <= 2, G with the structure of the
    tension constraints (a cable-limit row has one entry, a base row those of its base's
    cables). Writes into ``out``, as :func:`layout` places them, t and (with ``full``) the
    slack h - G t, lam, t_P, N and the vertices; ``ws`` is scratch (:func:`solve_scratch`).
    Only G's possibly non-zero entries are read; the cable limits and G's structure come from
    the robot's tables ``rf``, ``ri``. Returns (status, degenerate, vertex count,
    conflict count, conflict row 0, conflict row 1): status FEASIBLE, INFEASIBLE, GENERAL
    (the caller runs the general path) or RANK."""
    n, m = W.shape
    r = m - n
    R = G.shape[0]
    o_s = m
    o_l = o_s + R
    o_tP = o_l + r
    o_N = o_tP + m
    o_V = o_N + m * r
    if not reduce_by_qr(W, w, out, o_tP, o_N, ws):
        return RANK, False, 0, 0, -1, -1
    if r > 2:
        return GENERAL, False, 0, 0, -1, -1
    o_tmin = ri[_I_OFF + len(_INT_ARRAYS) + 2]
    o_tmax = ri[_I_OFF + len(_INT_ARRAYS) + 3]
    o_bc = ri[_I_OFF + 6]
    tmax = 1.0
    for i in range(m):
        tmax = max(tmax, abs(rf[o_tmax + i]))
    tol = FEAS_TOL * tmax
    # A = G N, b = h - G t_P over G's non-zero entries (as the dense products: adding the
    # zeros changes no sum), rows constant on W t = w zeroed (planner.tensions.lambda_space.
    # zero_constant_rows): |A_k| <= 1e-12 |G_k|
    rr = max(r, 1)
    oA = qr_scratch(m, n)
    ob = oA + R * rr
    worst = -1
    for q in range(R):
        lo, hi = _row_cables(q, m, ri)
        a0 = 0.0
        a1 = 0.0
        s = 0.0
        g2 = 0.0
        if lo < 0:
            g = G[q, hi]
            if r > 0:
                a0 += g * out[o_N + hi * r]
            if r > 1:
                a1 += g * out[o_N + hi * r + 1]
            s += g * out[o_tP + hi]
            g2 += g * g
        else:
            for c in range(lo, hi):
                i = ri[o_bc + c]
                g = G[q, i]
                if r > 0:
                    a0 += g * out[o_N + i * r]
                if r > 1:
                    a1 += g * out[o_N + i * r + 1]
                s += g * out[o_tP + i]
                g2 += g * g
        bq = h[q] - s
        if a0 * a0 + a1 * a1 <= 1e-24 * g2:
            if bq < -tol:
                if worst < 0 or bq < ws[ob + worst]:
                    worst = q
            elif bq < 0.0:
                bq = 0.0  # holds within tol: as if dropped (0 <= b_k everywhere)
            a0 = 0.0
            a1 = 0.0
        ws[oA + q * rr] = a0
        if r > 1:
            ws[oA + q * rr + 1] = a1
        ws[ob + q] = bq
    if worst >= 0:
        return INFEASIBLE, False, 0, 1, worst, -1
    if r == 0:
        nv = 1
        degenerate = True
    elif r == 1:
        # feasible_interval on (A[:, 0], b), inlined over the flat scratch
        lo_, hi_ = -np.inf, np.inf
        k_lo, k_hi = -1, -1
        single = -1
        for k in range(R):
            ak = ws[oA + k]
            bk = ws[ob + k]
            if ak > 0.0:
                v = bk / ak
                if v < hi_:
                    if not v >= hi_ - TIE * (1.0 + abs(v)):
                        k_hi = k
                    hi_ = v
            elif ak < 0.0:
                v = bk / ak
                if v > lo_:
                    if not v <= lo_ + TIE * (1.0 + abs(v)):
                        k_lo = k
                    lo_ = v
            elif bk < -tol:
                single = k
                break
        if single >= 0:
            lo_, hi_, k_lo, k_hi = np.inf, -np.inf, single, single
        if lo_ > hi_ + tol:
            if k_lo < 0 or k_hi < 0:
                return GENERAL, False, 0, 0, -1, -1
            if k_lo == k_hi:
                return INFEASIBLE, False, 0, 1, k_lo, -1
            return INFEASIBLE, False, 0, 2, min(k_lo, k_hi), max(k_lo, k_hi)
        out[o_l] = 0.5 * (lo_ + hi_)
        out[o_V] = lo_
        out[o_V + 1] = hi_
        nv = 2
        degenerate = hi_ - lo_ <= tol
    else:
        bound = search_half_width(out[o_tP:o_tP + m], rf[o_tmin:o_tmin + m], rf[o_tmax:o_tmax + m])
        V, _ = clip_polygon(ws[oA:oA + 2 * R].reshape((R, 2)), ws[ob:ob + R], bound)
        nv = V.shape[0]
        if nv == 0:
            return GENERAL, False, 0, 0, -1, -1  # the conflict needs an LP
        c2, area = polygon_centroid(V)
        out[o_l], out[o_l + 1] = c2[0], c2[1]
        degenerate = area <= 1e-12 * bound * bound
        if full:
            for v in range(nv):
                out[o_V + 2 * v] = V[v, 0]
                out[o_V + 2 * v + 1] = V[v, 1]
    # t = t_P + N lam (as t_P + matvec(N, lam))
    for i in range(m):
        s = 0.0
        for k in range(r):
            s += out[o_N + i * r + k] * out[o_l + k]
        out[i] = out[o_tP + i] + s
    if full:
        for q in range(R):
            lo, hi = _row_cables(q, m, ri)
            s = h[q]
            if lo < 0:
                s -= G[q, hi] * out[hi]
            else:
                for c in range(lo, hi):
                    i = ri[o_bc + c]
                    s -= G[q, i] * out[i]
            out[o_s + q] = s
    return FEASIBLE, degenerate, nv, 0, -1, -1


@njit(cache=True)
def solve_scratch(m, n, R):
    """The scratch length :func:`solve_sparse` needs."""
    return qr_scratch(m, n) + R * max(m - n, 1) + R


@njit(cache=True)
def _base_memo(rf, ri, g, bases, memo):
    """What the statics take from the base layout alone, kept in ``memo`` (see
    :func:`memo_size`) and recomputed only when ``bases`` differ from the ones it holds:
    the exit points a (m, 3) as :func:`planner.statics.geometry.cable_geometry_of` computes
    them, and the constraint rows' layout part and h
    (:func:`planner.statics.base_stability.layout_rows_of`, which the statics use too);
    ``g`` is gravity. Returns the views (a, rows (R, 4), h)."""
    m, p, R = ri[_I_M], ri[_I_P], ri[_I_RFULL]
    ob = 1
    oa = ob + 3 * p
    orow = oa + 3 * m
    oh = orow + 4 * R
    a = memo[oa:oa + 3 * m].reshape((m, 3))
    rows = memo[orow:orow + 4 * R].reshape((R, 4))
    h = memo[oh:oh + R]
    same = memo[0] == 1.0
    if same:
        for j in range(p):
            for k in range(3):
                if memo[ob + 3 * j + k] != bases[j, k]:
                    same = False
    if same:
        return a, rows, h
    (_, cable_base, n_contacts, base_has_cables, _, _, _, _, exit_local, _, t_min, t_max, base_mass, base_com,
     friction, contacts, _) = _tables(rf, ri)
    for j in range(p):
        for k in range(3):
            memo[ob + 3 * j + k] = bases[j, k]
    for i in range(m):
        j = cable_base[i]
        c, s = np.cos(bases[j, 2]), np.sin(bases[j, 2])
        e = exit_local[i]
        a[i, 0] = bases[j, 0] + c * e[0] - s * e[1]
        a[i, 1] = bases[j, 1] + s * e[0] + c * e[1]
        a[i, 2] = e[2]
    layout_rows_of(t_min, t_max, base_mass, base_com, friction, contacts, n_contacts, base_has_cables, g, bases,
                   rows, h)
    memo[0] = 1.0
    return a, rows, h


@njit(cache=True)
def scratch_size(m, n, R):
    """The scratch length of one TDA (:func:`solve_sparse`'s, then u, W, G and w)."""
    return solve_scratch(m, n, R) + 3 * m + n * m + R * m + n


@njit(cache=True)
def _frame(code, pose):
    """:func:`planner.statics.frames.platform_frame` as 12 scalars (pos, then the rotation
    row by row), by the same arithmetic, without its two arrays."""
    if code == 0:
        return pose[0], 0.0, pose[1], 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0
    if code == 1:
        c, s = np.cos(pose[2]), np.sin(pose[2])
        return pose[0], 0.0, pose[1], c, 0.0, s, 0.0, 1.0, 0.0, -s, 0.0, c
    if code == 2:
        return pose[0], pose[1], pose[2], 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0
    # planner.statics.frames.rotation_rpy
    roll, pitch, yaw = pose[3], pose[4], pose[5]
    cr, sr = np.cos(roll), np.sin(roll)
    cp, sp = np.cos(pitch), np.sin(pitch)
    cy, sy = np.cos(yaw), np.sin(yaw)
    return (pose[0], pose[1], pose[2], cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr,
            sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr, -sp, cp * sr, cp * cr)


@njit(cache=True)
def _statics(rf, ri, g, pose, bases, with_bases, memo, ws):
    """W (n, m), G (R, m) (only its possibly non-zero entries set) and h (R,) at a
    configuration, as :func:`planner.statics.snapshot.statics_kernel` computes them (the
    same arithmetic: cable geometry, wrench matrix, tension constraints), with the base
    layout's part from :func:`_base_memo`, into the scratch ``ws`` after
    :func:`solve_sparse`'s part. Returns (W, G, h, the rotation's first two rows' products
    with the platform com: r0, r1)."""
    m, n, Rf = ri[_I_M], ri[_I_N], ri[_I_RFULL]
    R = Rf if with_bases else 2 * m
    o_wr, o_rb, o_bs, o_bc, o_rk = ri[_I_OFF], ri[_I_OFF + 4], ri[_I_OFF + 5], ri[_I_OFF + 6], ri[_I_OFF + 7]
    f = _I_OFF + len(_INT_ARRAYS)
    o_an, o_com = ri[f + 1], ri[f + 8]
    a, rows, h_all = _base_memo(rf, ri, g, bases, memo)
    p0, p1, p2, R00, R01, R02, R10, R11, R12, R20, R21, R22 = _frame(ri[_I_CODE], pose)
    o = solve_scratch(m, n, Rf)
    u = ws[o:o + 3 * m].reshape((m, 3))
    o += 3 * m
    W = ws[o:o + n * m].reshape((n, m))
    o += n * m
    G = ws[o:o + R * m].reshape((R, m))
    for i in range(m):
        v0, v1, v2 = rf[o_an + 3 * i], rf[o_an + 3 * i + 1], rf[o_an + 3 * i + 2]
        b0 = p0 + R00 * v0 + R01 * v1 + R02 * v2
        b1 = p1 + R10 * v0 + R11 * v1 + R12 * v2
        b2 = p2 + R20 * v0 + R21 * v1 + R22 * v2
        d0 = a[i, 0] - b0
        d1 = a[i, 1] - b1
        d2 = a[i, 2] - b2
        L = np.sqrt(d0 * d0 + d1 * d1 + d2 * d2)
        Li = L if L > 0 else 1.0
        ux, uy, uz = d0 / Li, d1 / Li, d2 / Li
        u[i, 0], u[i, 1], u[i, 2] = ux, uy, uz
        rx, ry, rz = b0 - p0, b1 - p1, b2 - p2
        for k in range(n):  # the platform model's rows of [u; (b - pos) x u]
            row = ri[o_wr + k]
            if row == 0:
                W[k, i] = ux
            elif row == 1:
                W[k, i] = uy
            elif row == 2:
                W[k, i] = uz
            elif row == 3:
                W[k, i] = ry * uz - rz * uy
            elif row == 4:
                W[k, i] = rz * ux - rx * uz
            else:
                W[k, i] = rx * uy - ry * ux
        G[i, i] = -1.0
        G[m + i, i] = 1.0
    for q in range(2 * m, R):
        kind = ri[o_rk + q]
        j = ri[o_rb + q]
        for c in range(ri[o_bs + j], ri[o_bs + j + 1]):
            i = ri[o_bc + c]
            G[q, i] = row_coefficient(kind, rows[q, 0], rows[q, 1], rows[q, 2], rows[q, 3], a[i, 0], a[i, 1], a[i, 2],
                                      u[i, 0], u[i, 1], u[i, 2])
    c0, c1, c2 = rf[o_com], rf[o_com + 1], rf[o_com + 2]
    # R @ com as planner.statics.required_wrench.static_wrench_kernel computes it
    r0 = R00 * c0 + R01 * c1 + R02 * c2
    r1 = R10 * c0 + R11 * c1 + R12 * c2
    return W, G, h_all[:R], r0, r1


def layout(m: int, R: int, r: int) -> dict[str, tuple[int, int]]:
    """Where :func:`tda_single` writes each output in its buffer: name -> (offset, size) for
    ``t`` (m,), ``slack`` (R,), ``lam`` (r,), ``tP`` (m,), ``N`` (m, r) row-major, the
    vertices ``V`` (at most R + 5, r) row-major, then ``info``: the vertex count, the
    degeneracy (0 or 1), the conflict count and the conflicting rows (as floats);
    ``"size"`` the buffer length."""
    out, o = {}, 0
    for name, size in (("t", m), ("slack", R), ("lam", r), ("tP", m), ("N", m * r), ("V", (R + 5) * max(r, 1)),
                       ("info", 5)):  # (as layout_size)
        out[name] = (o, size)
        o += size
    out["size"] = (o, 0)
    return out


@njit(cache=True)
def tda_single(rf, ri, pose, bases, mass, external, with_bases, out):
    """The TDA at one configuration: platform ``pose`` (n_pose,), ``bases`` (p, 3), for the
    weight of ``mass`` [kg] (platform and payload) at the platform's com plus the
    ``external`` wrench (6,) on the platform; ``rf``, ``ri`` from :func:`robot_tables`
    (``rf`` also holds the memo of the last base layout and the scratch: single calls
    hold the GIL, so they never overlap).

    Writes t, the slack h - G t, lam, t_P, N, the vertices and the info block into ``out``
    as :func:`layout` places them (one buffer: returning six new arrays to Python would
    cost more than the whole TDA) and returns the status (BAD_SHAPE when an array has the
    wrong size)."""
    m, p, n, Rf = ri[_I_M], ri[_I_P], ri[_I_N], ri[_I_RFULL]
    R = Rf if with_bases else 2 * m
    if pose.shape[0] != ri[_I_NPOSE] or bases.shape[0] != p or bases.shape[1] != 3 or external.shape[0] != 6 \
            or out.shape[0] != layout_size(m, R, m - n):
        return BAD_SHAPE
    om = ri[_I_MEMO]
    ms = memo_size(m, p, Rf)
    memo = rf[om:om + ms]
    ws = rf[om + ms:om + ms + scratch_size(m, n, Rf)]
    g = rf[_F_GRAVITY]
    W, G, h, r0, r1 = _statics(rf, ri, g, pose, bases, with_bases, memo, ws)
    # the required wrench as planner.statics.required_wrench.static_wrench_kernel computes it
    fz = -mass * g
    o = scratch_size(m, n, Rf) - n
    w = ws[o:o + n]
    o_wr = ri[_I_OFF]
    for k in range(n):
        row = ri[o_wr + k]
        if row == 0:
            w[k] = -external[0]
        elif row == 1:
            w[k] = -external[1]
        elif row == 2:
            w[k] = -(fz + external[2])
        elif row == 3:
            w[k] = -(r1 * fz + external[3])
        elif row == 4:
            w[k] = -(-r0 * fz + external[4])
        else:
            w[k] = -external[5]
    status, degenerate, nv, nc, c0, c1 = solve_sparse(W, w, G, h, rf, ri, out, True, ws)
    o = out.shape[0] - 5
    out[o] = nv
    out[o + 1] = 1.0 if degenerate else 0.0
    out[o + 2] = nc
    out[o + 3] = c0
    out[o + 4] = c1
    return status


@njit(cache=True)
def layout_size(m, R, r):
    """The length of :func:`layout`'s buffer."""
    return m + R + r + m + m * r + (R + 5) * max(r, 1) + 5


@njit(cache=True, parallel=True)
def tda_batch(rf, ri, poses, bases, wrenches, with_bases, nchunk, out_t, out_status):
    """Tensions of K configurations: ``poses`` (K, n_pose), ``bases`` (K, p, 3), required
    wrenches ``wrenches`` (K, n) (given: they may include inertial terms); into ``out_t``
    (K, m) (NaN unless FEASIBLE) and ``out_status`` (K,), split over ``nchunk`` chunks (each
    with its own scratch buffer and base-layout memo)."""
    K = poses.shape[0]
    m, p, n = ri[_I_M], ri[_I_P], ri[_I_N]
    R = ri[_I_RFULL] if with_bases else 2 * m
    size = layout_size(m, R, m - n)
    msize = memo_size(m, p, ri[_I_RFULL])
    wsize = scratch_size(m, n, ri[_I_RFULL])
    g = rf[_F_GRAVITY]
    nchunk = max(1, min(K, nchunk))
    for ch in prange(nchunk):
        buf = np.empty(size)
        memo = np.zeros(msize)
        ws = np.empty(wsize)
        for k in range(ch * K // nchunk, (ch + 1) * K // nchunk):
            W, G, h, _, _ = _statics(rf, ri, g, poses[k], bases[k], with_bases, memo, ws)
            status, _, _, _, _, _ = solve_sparse(W, wrenches[k], G, h, rf, ri, buf, False, ws)
            out_status[k] = status
            for i in range(m):
                out_t[k, i] = buf[i] if status == FEASIBLE else np.nan


__all__ = ["FEASIBLE", "INFEASIBLE", "GENERAL", "RANK", "BAD_SHAPE", "robot_tables", "layout", "tda_single",
           "tda_batch", "reduce_by_qr", "singular_value_ratio"]
