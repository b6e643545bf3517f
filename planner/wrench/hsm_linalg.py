"""Small dense linear algebra for the compiled capacity margin (in place, no allocation:
rank, null vector, square solve) and the tolerances both margin paths share; see
:mod:`planner.wrench.fast_margin`."""

from __future__ import annotations

import math

import numpy as np
from numba import njit

#: the column permutation :func:`_rank` does not track
_NO_PERM = np.zeros(1, dtype=np.int64)


#: an AWS whose width along a candidate normal is below this (relative) is flat: mu = -inf,
#: as the reference HSM and the V-representation give
FLAT_TOL = 1e-9
#: batches smaller than this run on one thread (see MarginEvaluator.batch)
SMALL_BATCH = 256
#: rank decisions of the generator systems (the reference uses 1e-9 on singular values;
#: a looser pivot threshold only admits extra, still valid, supporting planes)
NULL_PIVOT_TOL = 1e-11
#: relative threshold on singular values, as the reference's ``RANK_TOL``
RANK_TOL = 1e-9
#: the reference's tolerances in ``face_info`` (argmax and rank of the face's extent)
FACE_ARG_TOL = 1e-9
FACE_RANK_TOL = 1e-8
#: a base row touches T_j when its largest value on T_j is within this (times the largest
#: |b| of the base) of its bound (as in the reference's candidate_normals)
TOUCH_TOL = 1e-9


# =======================================================================================
# small dense linear algebra (in place, no allocation)


@njit(cache=True, inline="always")
def _eliminate(work, nr, nc, tol, perm, track):
    """Gaussian elimination of work[:nr, :nc] in place with complete pivoting, stopping at
    the first pivot not larger than ``tol``; returns the number of pivots taken. With
    ``track`` the column swaps are applied to ``perm`` (nc,) too."""
    for step in range(min(nr, nc)):
        # pivot search over the remaining block
        bi, bk, bv = -1, -1, 0.0
        for i in range(step, nr):
            for k in range(step, nc):
                v = abs(work[i, k])
                if v > bv:
                    bv, bi, bk = v, i, k
        if bv <= tol:
            return step
        if bi != step:
            for k in range(nc):
                tmp = work[step, k]
                work[step, k] = work[bi, k]
                work[bi, k] = tmp
        if bk != step:
            for i in range(nr):
                tmp = work[i, step]
                work[i, step] = work[i, bk]
                work[i, bk] = tmp
            if track:
                t = perm[step]
                perm[step] = perm[bk]
                perm[bk] = t
        piv = work[step, step]
        for i in range(step + 1, nr):
            f = work[i, step] / piv
            if f != 0.0:
                for k in range(step, nc):
                    work[i, k] -= f * work[step, k]
    return min(nr, nc)


@njit(cache=True, inline="always")
def _rank(D, nr, nc, tol, work):
    """Rank of D[:nr, :nc] by Gaussian elimination with complete pivoting: the number of
    pivots larger than ``tol`` (``work`` >= (nr, nc) is overwritten)."""
    for i in range(nr):
        for k in range(nc):
            work[i, k] = D[i, k]
    return _eliminate(work, nr, nc, tol, _NO_PERM, False)


@njit(cache=True)
def _null_vector(M, nr, nc, ne, work, perm, z, e_out):
    """Unit e-part (the first ``ne`` entries, normalised) of the null vector of the
    ``nr x nc`` matrix M (nc = nr + 1) when its null space is one-dimensional.

    Gaussian elimination with complete pivoting; False when a pivot is below
    ``NULL_PIVOT_TOL`` times max(1, max |M|) (rank-deficient rows) or the e-part vanishes."""
    scale = 1.0
    for i in range(nr):
        for k in range(nc):
            work[i, k] = M[i, k]
            a = abs(M[i, k])
            if a > scale:
                scale = a
    for k in range(nc):
        perm[k] = k
    if _eliminate(work, nr, nc, NULL_PIVOT_TOL * scale, perm, True) < nr:
        return False
    # free variable: the last permuted column (the remaining nc - nr = 1 column)
    for k in range(nc):
        z[k] = 0.0
    z[perm[nr]] = 1.0
    for step in range(nr - 1, -1, -1):
        s = work[step, nr]  # coefficient of the free variable (value 1)
        for k in range(step + 1, nr):
            s += work[step, k] * z[perm[k]]
        z[perm[step]] = -s / work[step, step]
    zn = 0.0
    for k in range(nc):
        zn += z[k] * z[k]
    zn = math.sqrt(zn)
    en = 0.0
    for k in range(ne):
        en += z[k] * z[k]
    en = math.sqrt(en)
    if en <= RANK_TOL * zn:
        return False
    for k in range(ne):
        e_out[k] = z[k] / en
    return True


@njit(cache=True)
def _solve_square(A, rows, d, b, work, x):
    """Solve A[rows] x = b[rows] (d x d) by partial pivoting; False when singular."""
    scale = 1.0
    for i in range(d):
        r = rows[i]
        for k in range(d):
            work[i, k] = A[r, k]
            a = abs(A[r, k])
            if a > scale:
                scale = a
        work[i, d] = b[r]
    tol = 1e-12 * scale
    for step in range(d):
        bi, bv = -1, 0.0
        for i in range(step, d):
            v = abs(work[i, step])
            if v > bv:
                bv, bi = v, i
        if bv <= tol:
            return False
        if bi != step:
            for k in range(d + 1):
                tmp = work[step, k]
                work[step, k] = work[bi, k]
                work[bi, k] = tmp
        piv = work[step, step]
        for i in range(step + 1, d):
            f = work[i, step] / piv
            if f != 0.0:
                for k in range(step, d + 1):
                    work[i, k] -= f * work[step, k]
    for i in range(d - 1, -1, -1):
        s = work[i, d]
        for k in range(i + 1, d):
            s -= work[i, k] * x[k]
        x[i] = s / work[i, i]
    return True


# =======================================================================================
# zonotope path (one cable per base): allocation-free per configuration
