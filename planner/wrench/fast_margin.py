"""Fast capacity margin: the hyperplane shifting method compiled with numba, batched over
configurations (thesis Eq. 4.31; the planners' inner loop).

Same mathematics as the reference :func:`planner.wrench.capacity_margin.capacity_margin`
(``method="hsm"``, itself checked against Qhull), evaluated without Python objects:

``mu = min over candidate unit normals e and RWS vertices x of h(e) - e . x`` with the exact
support function ``h(e) = sum_j max_{v in vert(T_j)} (W_j^T e) . v`` of the AWS.

Two compiled paths, chosen once per robot:

* **zonotope** (every base that carries cables carries exactly one, e.g. MoPICK): each
  ``T_j`` is an interval ``[lo_j, hi_j]`` (the cable limits intersected with that base's
  tipping, sliding and lift-off rows, which for one cable are bounds on its tension), the
  AWS is a zonotope, the candidate normals are the unit normals of the ``C(m, n - 1)``
  subsets of wrench-matrix columns (cross products of pairs for n = 3), and
  ``h(e) = sum_j max(lo_j W_j.e, hi_j W_j.e)``. This path is allocation-free: the cable
  geometry and the base rows are evaluated from per-robot tables in each base's own frame
  (a tipping row ``u_C . ((c_k - a) x u)`` is ``u_local . (u_C x (c_k - a))_local``, a
  constant vector per edge; a friction face is ``(+-1, 0, -mu) . u_local``), because the
  general statics kernels allocate a dozen small arrays per call, which alone caps them
  below a million configurations per second on two cores. The tests check these values
  against :func:`planner.statics.snapshot.statics_kernel` to round-off.
* **general** (bases with several cables: FASTKIT, the planar and spatial 8-cable robots):
  per configuration :func:`~planner.statics.snapshot.statics_kernel` gives ``W``, ``G``,
  ``h``; the vertices of each ``T_j`` come from :func:`~planner.tensions.interval.feasible_interval`
  (one cable), :func:`~planner.tensions.polygon.clip_polygon` (two cables) or, for more cables,
  the corners of the cable-limit box when no base row reaches it and otherwise an
  enumeration of row subsets (base rows that cannot reach the box dropped first); the
  candidate normals are the null vectors of ``[W_F^T, -A_{C,F}^T]`` over the choices of
  touching base rows C and free cables F with ``|F| = n - 1 + |C|``
  (:func:`planner.wrench.aws_hrep.candidate_normals`), pruned where the choice cannot give
  a new normal: a base's rows in C must be fewer than its cables in F (with as many, its
  multipliers are fixed by e and the same normal comes from the smaller choice without
  them; with more, the system has a null vector with e = 0).

Extra candidate planes never change the margin of an inside RWS (every unit e gives a
supporting plane with the exact h(e), and the smallest ``h(e) - e.x`` over all unit e is
the distance to the boundary). Outside, ``facets_only=True`` (the default, as the
reference) reports the value over facets only: when the minimum is negative the binding
candidates are checked lazily, in increasing order, for the dimension of the face they
support (the reference's ``face_info`` rule and tolerances) until a facet is found.
Empty tension sets give ``-inf``; a flat AWS gives what the reference HSM gives (``-inf``
when no candidate supports an (n - 1)-face; Qhull's path returns ``-inf`` for every flat AWS).

Design: :class:`MarginEvaluator` holds the per-robot tables and calls one compiled function
per evaluation (``ev(pose, bases, rws)`` or ``ev.batch(poses, bases, rws)``, the batch in
parallel over configurations with ``prange``). :func:`evaluator` caches one evaluator per
robot object (keyed by ``id`` with a weak reference, so a new robot at a recycled address is
never confused with a dead one); :func:`capacity_margins` and :func:`capacity_margin_fast`
are the functional entry points on top of that cache. The batch uses numba's thread pool
(``numba.get_num_threads()``, set by ``NUMBA_NUM_THREADS`` or ``numba.set_num_threads``).
The first use on a machine compiles the kernels (about half a minute for both paths);
numba caches them on disk, later processes load them in about a second.

Rank decisions (a generator system with a one-dimensional null space) use pivots of
Gaussian elimination rather than the reference's singular values; near the threshold the
fast path may keep a plane the reference drops, which, being a supporting plane, cannot
change an inside margin.
"""

from __future__ import annotations

import itertools
import math
import weakref
from dataclasses import dataclass

import numba
import numpy as np
from numba import njit, prange

from planner.model.robot import Robot
from planner.statics.snapshot import statics_kernel
from planner.tensions.interval import feasible_interval
from planner.tensions.polygon import clip_polygon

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
def _rank(D, nr, nc, tol, work):
    """Rank of D[:nr, :nc] by Gaussian elimination with complete pivoting: the number of
    pivots larger than ``tol`` (``work`` >= (nr, nc) is overwritten)."""
    for i in range(nr):
        for k in range(nc):
            work[i, k] = D[i, k]
    rank = 0
    kmax = min(nr, nc)
    for step in range(kmax):
        # pivot search over the remaining block
        bi, bk, bv = -1, -1, 0.0
        for i in range(step, nr):
            for k in range(step, nc):
                v = abs(work[i, k])
                if v > bv:
                    bv, bi, bk = v, i, k
        if bv <= tol:
            break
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
        piv = work[step, step]
        for i in range(step + 1, nr):
            f = work[i, step] / piv
            if f != 0.0:
                for k in range(step, nc):
                    work[i, k] -= f * work[step, k]
        rank += 1
    return rank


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
    tol = NULL_PIVOT_TOL * scale
    for step in range(nr):
        bi, bk, bv = -1, -1, 0.0
        for i in range(step, nr):
            for k in range(step, nc):
                v = abs(work[i, k])
                if v > bv:
                    bv, bi, bk = v, i, k
        if bv <= tol:
            return False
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
            t = perm[step]
            perm[step] = perm[bk]
            perm[bk] = t
        piv = work[step, step]
        for i in range(step + 1, nr):
            f = work[i, step] / piv
            if f != 0.0:
                for k in range(step, nc):
                    work[i, k] -= f * work[step, k]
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

# columns of the per-cable float table ``cab``
_EX, _AN, _TMIN, _TMAX, _TOL = 0, 3, 6, 7, 8
_CAB_COLS = 9


@njit(cache=True, inline="always")
def _frame(model_code, poses, kp):
    """Platform origin and rotation as scalars (as planner.statics.frames.platform_frame)
    of the pose ``poses[kp]`` (indexed in place: views of shared arrays cost reference
    counting in the parallel loop)."""
    pose0 = poses[kp, 0]
    pose1 = poses[kp, 1]
    r00, r01, r02 = 1.0, 0.0, 0.0
    r10, r11, r12 = 0.0, 1.0, 0.0
    r20, r21, r22 = 0.0, 0.0, 1.0
    if model_code == 0:
        px, py, pz = pose0, 0.0, pose1
    elif model_code == 1:
        px, py, pz = pose0, 0.0, pose1
        c, s = math.cos(poses[kp, 2]), math.sin(poses[kp, 2])
        r00, r02, r20, r22 = c, s, -s, c
    elif model_code == 2:
        px, py, pz = pose0, pose1, poses[kp, 2]
    else:
        px, py, pz = pose0, pose1, poses[kp, 2]
        cr, sr = math.cos(poses[kp, 3]), math.sin(poses[kp, 3])
        cp, sp = math.cos(poses[kp, 4]), math.sin(poses[kp, 4])
        cy, sy = math.cos(poses[kp, 5]), math.sin(poses[kp, 5])
        r00 = cy * cp
        r01 = cy * sp * sr - sy * cr
        r02 = cy * sp * cr + sy * sr
        r10 = sy * cp
        r11 = sy * sp * sr + cy * cr
        r12 = sy * sp * cr - cy * sr
        r20 = -sp
        r21 = cp * sr
        r22 = cp * cr
    return px, py, pz, r00, r01, r02, r10, r11, r12, r20, r21, r22


@njit(cache=True, inline="always")
def _zono_setup(model_code, wrench_rows, cab, cable_base, rowtab, row_cnt, poses, kp, bases,
                kb, cb, sb, W, lo, hi):
    """Wrench matrix W (n, m) and tension intervals [lo, hi] of every cable at the
    configuration ``poses[kp]``, ``bases[kb]`` (cos and sin of the base yaws in cb, sb);
    False when a tension interval is empty."""
    m = cab.shape[0]
    n = wrench_rows.shape[0]
    px, py, pz, r00, r01, r02, r10, r11, r12, r20, r21, r22 = _frame(model_code, poses, kp)
    for i in range(m):
        j = cable_base[i]
        c, s = cb[j], sb[j]
        ex, ey, ez = cab[i, _EX], cab[i, _EX + 1], cab[i, _EX + 2]
        ax = bases[kb, j, 0] + c * ex - s * ey
        ay = bases[kb, j, 1] + s * ex + c * ey
        az = ez
        qx, qy, qz = cab[i, _AN], cab[i, _AN + 1], cab[i, _AN + 2]
        rx = r00 * qx + r01 * qy + r02 * qz
        ry = r10 * qx + r11 * qy + r12 * qz
        rz = r20 * qx + r21 * qy + r22 * qz
        dx, dy, dz = ax - (px + rx), ay - (py + ry), az - (pz + rz)
        L = math.sqrt(dx * dx + dy * dy + dz * dz)
        if L > 0.0:
            ux, uy, uz = dx / L, dy / L, dz / L
        else:
            ux, uy, uz = dx, dy, dz
        for k in range(n):
            rw = wrench_rows[k]
            if rw == 0:
                v = ux
            elif rw == 1:
                v = uy
            elif rw == 2:
                v = uz
            elif rw == 3:
                v = ry * uz - rz * uy
            elif rw == 4:
                v = rz * ux - rx * uz
            else:
                v = rx * uy - ry * ux
            W[k, i] = v
        # the cable's tension interval: limits, then the base rows g t <= h
        # (bounds kept as fractions num / den with den > 0, compared by cross-multiplying:
        # one division per bound instead of one per row)
        tol = cab[i, _TOL]
        ln, ld = cab[i, _TMIN], 1.0
        hn, hd = cab[i, _TMAX], 1.0
        ulx = c * ux + s * uy
        uly = -s * ux + c * uy
        bad = False
        for r in range(row_cnt[i]):
            g = rowtab[i, r, 0] * ulx + rowtab[i, r, 1] * uly + rowtab[i, r, 2] * uz
            hr = rowtab[i, r, 3]
            up = g > 0.0 and hr * hd < hn * g  # hr / g < hn / hd
            hn = hr if up else hn
            hd = g if up else hd
            dn = -g
            dw = g < 0.0 and -hr * ld > ln * dn  # hr / g > ln / ld
            ln = -hr if dw else ln
            ld = dn if dw else ld
            bad = bad or (g == 0.0 and hr < -tol)
        if bad:
            return False
        lo_i = ln / ld if ld != 1.0 else ln
        hi_i = hn / hd if hd != 1.0 else hn
        if lo_i > hi_i + tol:
            return False
        if hi_i - lo_i <= tol:
            mid = 0.5 * (lo_i + hi_i)
            lo_i = mid
            hi_i = mid
        lo[i] = lo_i
        hi[i] = hi_i
    return True


@njit(cache=True, inline="always")
def _zono_normal(W, subsets, s, n, e, work, perm, z, M):
    """Unit normal of the columns W[:, subsets[s]]; False when they are rank-deficient."""
    if n == 3:
        i, k = subsets[s, 0], subsets[s, 1]
        a0, a1, a2 = W[0, i], W[1, i], W[2, i]
        b0, b1, b2 = W[0, k], W[1, k], W[2, k]
        c0 = a1 * b2 - a2 * b1
        c1 = a2 * b0 - a0 * b2
        c2 = a0 * b1 - a1 * b0
        cn2 = c0 * c0 + c1 * c1 + c2 * c2
        # singular values of the 2 x 3 matrix [a; b]: s1^2 + s2^2 = tr, s1 s2 = |a x b|
        tr = a0 * a0 + a1 * a1 + a2 * a2 + b0 * b0 + b1 * b1 + b2 * b2
        disc = tr * tr - 4.0 * cn2
        s1 = math.sqrt(0.5 * (tr + math.sqrt(disc if disc > 0.0 else 0.0)))
        cn = math.sqrt(cn2)
        if s1 <= 0.0 or cn / s1 <= RANK_TOL * max(1.0, s1):
            return False
        e[0], e[1], e[2] = c0 / cn, c1 / cn, c2 / cn
        return True
    if n == 1:
        e[0] = 1.0
        return True
    for r in range(n - 1):
        i = subsets[s, r]
        for k in range(n):
            M[r, k] = W[k, i]
    return _null_vector(M, n - 1, n, n, work, perm, z, e)


@njit(cache=True, inline="always")
def _zono_values(W, lo, hi, e, n, m, rws, kr):
    """h(e) - max_x e.x and h(-e) + min_x e.x, and the RWS vertices attaining them."""
    hp = 0.0
    hm = 0.0
    for j in range(m):
        cj = 0.0
        for k in range(n):
            cj += W[k, j] * e[k]
        a = lo[j] * cj
        b = hi[j] * cj
        if a > b:
            hp += a
            hm -= b
        else:
            hp += b
            hm -= a
    xmax, xmin = -np.inf, np.inf
    imax, imin = 0, 0
    for x in range(rws.shape[1]):
        v = 0.0
        for k in range(n):
            v += e[k] * rws[kr, x, k]
        if v > xmax:
            xmax, imax = v, x
        if v < xmin:
            xmin, imin = v, x
    return hp - xmax, hm + xmin, imax, imin


@njit(cache=True)
def _zono_face_is_facet(W, lo, hi, e, n, m, D, work):
    """Whether the face of the zonotope with outward normal e has dimension n - 1 (the
    reference's face_info on intervals: both ends are maximisers when their values agree
    to FACE_ARG_TOL times the scale, the face spans those cables' extents)."""
    nr = 0
    dmax = 0.0
    for j in range(m):
        if hi[j] == lo[j]:
            continue  # a single vertex: no extent
        cj = 0.0
        for k in range(n):
            cj += W[k, j] * e[k]
        a = lo[j] * cj
        b = hi[j] * cj
        scale = max(1.0, abs(a), abs(b), abs(lo[j]), abs(hi[j]))
        if min(a, b) >= max(a, b) - FACE_ARG_TOL * scale:
            w = hi[j] - lo[j]
            for k in range(n):
                v = w * W[k, j]
                D[nr, k] = v
                if abs(v) > dmax:
                    dmax = abs(v)
            nr += 1
    if nr < n - 1:
        return False
    return _rank(D, nr, n, FACE_RANK_TOL * max(1.0, dmax), work) >= n - 1


@njit(cache=True, inline="always")
def _zono_eval(model_code, wrench_rows, cab, cable_base, rowtab, row_cnt, subsets, poses,
               kp, bases, kb, cb, sb, rws, kr, facets_only, W, lo, hi, vals, verts, ework, D,
               work, perm, z, M, e_out):
    """Margin at the configuration ``poses[kp]``, ``bases[kb]`` for the RWS ``rws[kr]``:
    (mu, candidate index 2 s + sign, RWS vertex index), the binding unit normal in
    ``e_out[kp]``; candidate -1 when mu = -inf."""
    n = wrench_rows.shape[0]
    m = cab.shape[0]
    for k in range(n):
        e_out[kp, k] = np.nan
    if not _zono_setup(model_code, wrench_rows, cab, cable_base, rowtab, row_cnt, poses, kp,
                       bases, kb, cb, sb, W, lo, hi):
        return -np.inf, -1, -1
    S = subsets.shape[0]
    best = np.inf
    bidx = -1
    bvert = -1
    for s in range(S):
        if not _zono_normal(W, subsets, s, n, ework, work, perm, z, M):
            vals[2 * s] = np.inf
            vals[2 * s + 1] = np.inf
            continue
        # width of the zonotope along e: zero means a flat AWS, which has no facets
        width = 0.0
        size = 0.0
        for i in range(m):
            c = 0.0
            for k in range(n):
                c += W[k, i] * ework[k]
            width += abs(c) * (hi[i] - lo[i])
            size += abs(c) * max(abs(lo[i]), abs(hi[i]))
        if width <= FLAT_TOL * max(1.0, size):
            return -np.inf, -1, -1
        vp, vm, ip, im = _zono_values(W, lo, hi, ework, n, m, rws, kr)
        vals[2 * s] = vp
        vals[2 * s + 1] = vm
        verts[2 * s] = ip
        verts[2 * s + 1] = im
        if vp < best:
            best, bidx, bvert = vp, 2 * s, ip
        if vm < best:
            best, bidx, bvert = vm, 2 * s + 1, im
    if bidx < 0:
        return -np.inf, -1, -1
    if facets_only and best < 0.0:
        # lazily drop binding candidates that support lower-dimensional faces
        while True:
            s = bidx // 2
            _zono_normal(W, subsets, s, n, ework, work, perm, z, M)
            if bidx % 2 == 1:
                for k in range(n):
                    ework[k] = -ework[k]
            if _zono_face_is_facet(W, lo, hi, ework, n, m, D, work):
                break
            vals[bidx] = np.inf
            best, bidx = np.inf, -1
            for c in range(2 * S):
                if vals[c] < best:
                    best, bidx = vals[c], c
            if bidx < 0:
                return -np.inf, -1, -1
            bvert = verts[bidx]
            if best >= 0.0:
                break
    s = bidx // 2
    _zono_normal(W, subsets, s, n, ework, work, perm, z, M)
    sg = -1.0 if bidx % 2 == 1 else 1.0
    for k in range(n):
        e_out[kp, k] = sg * ework[k]
    return best, bidx, bvert


@njit(cache=True, inline="always")
def _zono_scratch(n, m, S):
    W = np.empty((n, m))
    lo = np.empty(m)
    hi = np.empty(m)
    vals = np.empty(2 * max(S, 1))
    verts = np.zeros(2 * max(S, 1), dtype=np.int64)
    ework = np.empty(n)
    D = np.empty((m, n))
    work = np.empty((max(m, n), n + 1))
    perm = np.empty(n + 1, dtype=np.int64)
    z = np.empty(n + 1)
    M = np.empty((n, n))
    return W, lo, hi, vals, verts, ework, D, work, perm, z, M


@njit(cache=True)
def zono_single(model_code, wrench_rows, cab, cable_base, rowtab, row_cnt, subsets, pose,
                 bases, rws, facets_only, e_out):
    """One configuration: pose (n_pose,), bases (p, 3), rws (q, n), normal out (n,)."""
    n = wrench_rows.shape[0]
    m = cab.shape[0]
    p = bases.shape[0]
    # batch-of-one views: no copies, and no row assignment (whose shape-mismatch error path
    # numba would compile too)
    P1 = pose.reshape((1, pose.shape[0]))
    B1 = bases.reshape((1, p, 3))
    R1 = rws.reshape((1, rws.shape[0], rws.shape[1]))
    E1 = e_out.reshape((1, n))
    cb = np.empty(p)
    sb = np.empty(p)
    for j in range(p):
        cb[j] = math.cos(bases[j, 2])
        sb[j] = math.sin(bases[j, 2])
    W, lo, hi, vals, verts, ework, D, work, perm, z, M = _zono_scratch(n, m, subsets.shape[0])
    out = _zono_eval(model_code, wrench_rows, cab, cable_base, rowtab, row_cnt, subsets, P1, 0,
                     B1, 0, cb, sb, R1, 0, facets_only, W, lo, hi, vals, verts, ework, D, work,
                     perm, z, M, E1)
    return out


@njit(cache=True, parallel=True)
def _zono_batch(model_code, wrench_rows, cab, cable_base, rowtab, row_cnt, subsets, poses,
                bases, rws, facets_only, nchunk, out_mu, out_idx, out_vert, out_e):
    """``bases`` (Kb, p, 3) and ``rws`` (Kr, q, n) with Kb, Kr in {1, K}; the K
    configurations are split into ``nchunk`` chunks (scratch arrays allocated per chunk)."""
    K = poses.shape[0]
    n = wrench_rows.shape[0]
    m = cab.shape[0]
    p = bases.shape[1]
    S = subsets.shape[0]
    nchunk = max(1, min(K, nchunk))
    for ch in prange(nchunk):
        k0 = ch * K // nchunk
        k1 = (ch + 1) * K // nchunk
        W, lo, hi, vals, verts, ework, D, work, perm, z, M = _zono_scratch(n, m, S)
        cb = np.empty(p)
        sb = np.empty(p)
        yaw = np.full(p, np.nan)  # cos and sin recomputed only when a base's yaw changes
        shared = bases.shape[0] == 1
        for k in range(k0, k1):
            kb = 0 if shared else k
            for j in range(p):
                y = bases[kb, j, 2]
                if y != yaw[j]:
                    yaw[j] = y
                    cb[j] = math.cos(y)
                    sb[j] = math.sin(y)
            kr = 0 if rws.shape[0] == 1 else k
            mu, idx, vert = _zono_eval(model_code, wrench_rows, cab, cable_base, rowtab,
                                       row_cnt, subsets, poses, k, bases, kb, cb, sb, rws, kr,
                                       facets_only, W, lo, hi, vals, verts, ework, D, work,
                                       perm, z, M, out_e)
            out_mu[k] = mu
            out_idx[k] = idx
            out_vert[k] = vert


@njit(cache=True)
def zonotope_intervals(model_code, wrench_rows, cab, cable_base, rowtab, row_cnt, pose, bases):
    """(ok, W (n, m), lo (m,), hi (m,)) of the zonotope path at one configuration (for
    tests: the same values as statics_kernel plus feasible_interval)."""
    n = wrench_rows.shape[0]
    m = cab.shape[0]
    p = bases.shape[0]
    cb = np.empty(p)
    sb = np.empty(p)
    for j in range(p):
        cb[j] = math.cos(bases[j, 2])
        sb[j] = math.sin(bases[j, 2])
    W = np.empty((n, m))
    lo = np.full(m, np.nan)
    hi = np.full(m, np.nan)
    P1 = np.empty((1, pose.shape[0]))
    P1[0] = pose
    B1 = np.empty((1, p, 3))
    B1[0] = bases
    ok = _zono_setup(model_code, wrench_rows, cab, cable_base, rowtab, row_cnt, P1, 0, B1, 0,
                     cb, sb, W, lo, hi)
    return ok, W, lo, hi


# =======================================================================================
# general path (bases with several cables)


@njit(cache=True)
def _unique_points(V, k, tol):
    """The reference's _unique_points on V[:k]: keep a point when it differs from every
    kept one by more than tol in some coordinate."""
    d = V.shape[1]
    keep = np.empty(k, dtype=np.int64)
    nk = 0
    for i in range(k):
        dup = False
        for a in range(nk):
            mx = 0.0
            for c in range(d):
                v = abs(V[keep[a], c] - V[i, c])
                if v > mx:
                    mx = v
            if mx <= tol:
                dup = True
                break
        if not dup:
            keep[nk] = i
            nk += 1
    out = np.empty((nk, d))
    for a in range(nk):
        out[a] = V[keep[a]]
    return out


@njit(cache=True)
def _box_corners(lo, hi, tol):
    d = lo.shape[0]
    nv = 1
    for i in range(d):
        if hi[i] - lo[i] > tol:
            nv *= 2
    V = np.empty((nv, d))
    for v in range(nv):
        bit = 0
        for i in range(d):
            if hi[i] - lo[i] > tol:
                V[v, i] = hi[i] if (v >> bit) & 1 else lo[i]
                bit += 1
            else:
                V[v, i] = 0.5 * (lo[i] + hi[i])
    return V


@njit(cache=True)
def _polytope_vertices(A, b, extent):
    """Vertices (v, d) of ``A x <= b`` whose first 2d rows are the cable limits
    (``-x_i <= -t_min_i`` then ``x_i <= t_max_i``); (0, d) when empty."""
    R, d = A.shape
    tol = 1e-10 * max(1.0, extent)
    if d == 1:
        lo, hi, _, _ = feasible_interval(np.ascontiguousarray(A[:, 0]), b, tol)
        if lo > hi + tol:
            return np.zeros((0, 1))
        if hi - lo <= tol:
            V = np.empty((1, 1))
            V[0, 0] = 0.5 * (lo + hi)
            return V
        V = np.empty((2, 1))
        V[0, 0] = lo
        V[1, 0] = hi
        return V
    if d == 2:
        P, _ = clip_polygon(A, b, 2.0 * extent + 1.0)
        return _unique_points(P, P.shape[0], tol)
    lo = np.empty(d)
    hi = np.empty(d)
    for i in range(d):
        lo[i] = b[i] / A[i, i]  # row -x_i <= -t_min_i
        hi[i] = b[d + i] / A[d + i, i]
        if lo[i] > hi[i] + tol:
            return np.zeros((0, d))
    scale = 1.0
    for r in range(R):
        if abs(b[r]) > scale:
            scale = abs(b[r])
    keep = np.empty(R, dtype=np.int64)
    nk = 0
    for r in range(2 * d):
        keep[nk] = r
        nk += 1
    nbase = 0
    for r in range(2 * d, R):
        mx = 0.0
        mn = 0.0
        for i in range(d):
            a1 = A[r, i] * lo[i]
            a2 = A[r, i] * hi[i]
            mx += max(a1, a2)
            mn += min(a1, a2)
        if mn > b[r] + tol * max(1.0, abs(b[r])):
            return np.zeros((0, d))  # violated on the whole box
        if mx >= b[r] - TOUCH_TOL * scale:
            keep[nk] = r
            nk += 1
            nbase += 1
    if nbase == 0:
        return _box_corners(lo, hi, tol)
    # enumerate d-subsets of the kept rows (never both limits of one cable)
    work = np.empty((d, d + 1))
    x = np.empty(d)
    rows = np.empty(d, dtype=np.int64)
    cap = 64
    P = np.empty((cap, d))
    npts = 0
    idx = np.arange(d)
    while True:
        ok = True
        for a in range(d):
            ra = keep[idx[a]]
            if ra < d:
                for c in range(a + 1, d):
                    if keep[idx[c]] == ra + d:
                        ok = False
            rows[a] = ra
        if ok and _solve_square(A, rows, d, b, work, x):
            feas = True
            for r in range(R):
                s = 0.0
                an = 0.0
                for i in range(d):
                    s += A[r, i] * x[i]
                    an += abs(A[r, i])
                if s - b[r] > tol * max(1.0, an):
                    feas = False
                    break
            if feas:
                if npts == cap:
                    cap *= 2
                    P2 = np.empty((cap, d))
                    P2[:npts] = P[:npts]
                    P = P2
                P[npts] = x
                npts += 1
        # next combination of d out of nk
        a = d - 1
        while a >= 0 and idx[a] == nk - d + a:
            a -= 1
        if a < 0:
            break
        idx[a] += 1
        for c in range(a + 1, d):
            idx[c] = idx[c - 1] + 1
    return _unique_points(P, npts, tol * 10.0)


@njit(cache=True)
def _general_face_is_facet(W, e, n, cab_start, cab_idx, Vflat, voff, D, work):
    """The reference's face_info dimension test on the tension-space vertices."""
    pb = cab_start.shape[0] - 1
    nr = 0
    dmax = 0.0
    for jj in range(pb):
        c0, c1 = cab_start[jj], cab_start[jj + 1]
        d = c1 - c0
        v0, v1 = voff[jj], voff[jj + 1]
        cj = np.zeros(d)
        for a in range(d):
            i = cab_idx[c0 + a]
            for k in range(n):
                cj[a] += W[k, i] * e[k]
        vmax = -np.inf
        scale = 1.0
        for v in range(v0, v1):
            s = 0.0
            for a in range(d):
                s += Vflat[v, a] * cj[a]
                if abs(Vflat[v, a]) > scale:
                    scale = abs(Vflat[v, a])
            if s > vmax:
                vmax = s
            if abs(s) > scale:
                scale = abs(s)
        first = -1
        for v in range(v0, v1):
            s = 0.0
            for a in range(d):
                s += Vflat[v, a] * cj[a]
            if s >= vmax - FACE_ARG_TOL * scale:
                if first < 0:
                    first = v
                    continue
                if nr == D.shape[0]:
                    continue  # more extent rows than needed: they cannot raise the rank past n
                for k in range(n):
                    acc = 0.0
                    for a in range(d):
                        acc += (Vflat[v, a] - Vflat[first, a]) * W[k, cab_idx[c0 + a]]
                    D[nr, k] = acc
                    if abs(acc) > dmax:
                        dmax = abs(acc)
                nr += 1
    if nr < n - 1:
        return False
    return _rank(D, nr, n, FACE_RANK_TOL * max(1.0, dmax), work) >= n - 1


@njit(cache=True)
def _general_eval(ra, with_bases, n, cab_start, cab_idx, extent, brow_start, brow_idx,
                  fsub, fsize, fcount, foff, pose, bases, rws, facets_only, e_out):
    """Margin at one configuration for any robot: (mu, candidate index, RWS vertex index),
    the binding unit normal in ``e_out``."""
    for k in range(n):
        e_out[k] = np.nan
    a_, b_, L_, u_, W, G, h = statics_kernel(ra, pose, bases, with_bases)
    m = W.shape[1]
    pb = cab_start.shape[0] - 1
    # --- vertices of each T_j
    Vs = []
    total = 0
    dmax = 1
    for jj in range(pb):
        c0, c1 = cab_start[jj], cab_start[jj + 1]
        d = c1 - c0
        nb = brow_start[jj + 1] - brow_start[jj] if with_bases else 0
        A = np.empty((2 * d + nb, d))
        bb = np.empty(2 * d + nb)
        rr = 0
        for part in range(2):
            for a in range(d):
                g = (0 if part == 0 else m) + cab_idx[c0 + a]
                for c in range(d):
                    A[rr, c] = G[g, cab_idx[c0 + c]]
                bb[rr] = h[g]
                rr += 1
        for q in range(nb):
            g = brow_idx[brow_start[jj] + q]
            for c in range(d):
                A[rr, c] = G[g, cab_idx[c0 + c]]
            bb[rr] = h[g]
            rr += 1
        V = _polytope_vertices(A, bb, extent[jj])
        if V.shape[0] == 0:
            return -np.inf, -1, -1
        Vs.append(V)
        total += V.shape[0]
        if d > dmax:
            dmax = d
    Vflat = np.zeros((total, dmax))
    voff = np.zeros(pb + 1, dtype=np.int64)
    for jj in range(pb):
        V = Vs[jj]
        voff[jj + 1] = voff[jj] + V.shape[0]
        Vflat[voff[jj]:voff[jj + 1], :V.shape[1]] = V
    # --- touching base rows of bases with two or more cables
    nbr = brow_idx.shape[0] if with_bases else 0
    AT = np.zeros((max(nbr, 1), m))
    tbase = np.empty(max(nbr, 1), dtype=np.int64)
    nt = 0
    if with_bases:
        for jj in range(pb):
            c0, c1 = cab_start[jj], cab_start[jj + 1]
            d = c1 - c0
            if d < 2:
                continue
            scale = 1.0
            for a in range(d):
                i = cab_idx[c0 + a]
                scale = max(scale, abs(h[i]), abs(h[m + i]))
            for q in range(brow_start[jj], brow_start[jj + 1]):
                scale = max(scale, abs(h[brow_idx[q]]))
            for q in range(brow_start[jj], brow_start[jj + 1]):
                g = brow_idx[q]
                smax = -np.inf
                for v in range(voff[jj], voff[jj + 1]):
                    s = -h[g]
                    for a in range(d):
                        s += G[g, cab_idx[c0 + a]] * Vflat[v, a]
                    if s > smax:
                        smax = s
                if smax >= -TOUCH_TOL * scale:
                    for a in range(d):
                        AT[nt, cab_idx[c0 + a]] = G[g, cab_idx[c0 + a]]
                    tbase[nt] = jj
                    nt += 1
    # --- candidates
    cap = 256
    E = np.empty((cap, n))
    vals = np.empty(cap)
    verts = np.empty(cap, dtype=np.int64)
    ncand = 0
    # at most m_j - 1 rows of base j in C (see the module doc)
    per_base = np.zeros(pb, dtype=np.int64)
    for t in range(nt):
        per_base[tbase[t]] += 1
    ncap = 0
    for jj in range(pb):
        ncap += min(per_base[jj], cab_start[jj + 1] - cab_start[jj] - 1)
    ncmax = min(ncap, m - n + 1)
    Nmax = n + ncmax
    M = np.empty((Nmax, Nmax + 1))
    work = np.empty((Nmax, Nmax + 1))
    perm = np.empty(Nmax + 1, dtype=np.int64)
    z = np.empty(Nmax + 1)
    e = np.empty(n)
    cw = np.empty(m)
    ccount = np.zeros(pb, dtype=np.int64)
    bsize = np.empty(pb, dtype=np.int64)
    for jj in range(pb):
        bsize[jj] = cab_start[jj + 1] - cab_start[jj]
    Cidx = np.empty(max(ncmax, 1), dtype=np.int64)
    best = np.inf
    bidx = -1
    bvert = -1
    for nc in range(ncmax + 1):
        nf = n - 1 + nc
        if nf > m:
            break
        for c in range(nc):
            Cidx[c] = c
        while True:
            # admissible C: fewer rows of a base than its cables
            for jj in range(pb):
                ccount[jj] = 0
            okc = True
            for c in range(nc):
                jj = tbase[Cidx[c]]
                ccount[jj] += 1
                if ccount[jj] >= bsize[jj]:
                    okc = False
            if okc:
                for f in range(foff[nf], foff[nf + 1]):
                    okf = True
                    for c in range(nc):
                        jj = tbase[Cidx[c]]
                        if fcount[f, jj] <= ccount[jj]:
                            okf = False
                            break
                    if not okf:
                        continue
                    # M = [W_F^T, -A_{C,F}^T]
                    for r in range(nf):
                        i = fsub[f, r]
                        for k in range(n):
                            M[r, k] = W[k, i]
                        for c in range(nc):
                            M[r, n + c] = -AT[Cidx[c], i]
                    if not _null_vector(M, nf, n + nc, n, work, perm, z, e):
                        continue
                    # support in +e and -e
                    for i in range(m):
                        s = 0.0
                        for k in range(n):
                            s += W[k, i] * e[k]
                        cw[i] = s
                    hp = 0.0
                    hm = 0.0
                    for jj in range(pb):
                        c0 = cab_start[jj]
                        d = bsize[jj]
                        vmax, vmin = -np.inf, np.inf
                        for v in range(voff[jj], voff[jj + 1]):
                            s = 0.0
                            for a in range(d):
                                s += Vflat[v, a] * cw[cab_idx[c0 + a]]
                            if s > vmax:
                                vmax = s
                            if s < vmin:
                                vmin = s
                        hp += vmax
                        hm -= vmin
                    if hp + hm <= FLAT_TOL * max(1.0, abs(hp), abs(hm)):
                        return -np.inf, -1, -1  # zero width along e: a flat AWS has no facets
                    xmax, xmin = -np.inf, np.inf
                    imax, imin = 0, 0
                    for x in range(rws.shape[0]):
                        s = 0.0
                        for k in range(n):
                            s += e[k] * rws[x, k]
                        if s > xmax:
                            xmax, imax = s, x
                        if s < xmin:
                            xmin, imin = s, x
                    if ncand + 2 > cap:
                        cap *= 2
                        E2 = np.empty((cap, n))
                        E2[:ncand] = E[:ncand]
                        E = E2
                        v2 = np.empty(cap)
                        v2[:ncand] = vals[:ncand]
                        vals = v2
                        i2 = np.empty(cap, dtype=np.int64)
                        i2[:ncand] = verts[:ncand]
                        verts = i2
                    for k in range(n):
                        E[ncand, k] = e[k]
                        E[ncand + 1, k] = -e[k]
                    vals[ncand] = hp - xmax
                    vals[ncand + 1] = hm + xmin
                    verts[ncand] = imax
                    verts[ncand + 1] = imin
                    if vals[ncand] < best:
                        best, bidx, bvert = vals[ncand], ncand, imax
                    if vals[ncand + 1] < best:
                        best, bidx, bvert = vals[ncand + 1], ncand + 1, imin
                    ncand += 2
            # next combination of nc out of nt
            a = nc - 1
            while a >= 0 and Cidx[a] == nt - nc + a:
                a -= 1
            if a < 0:
                break
            Cidx[a] += 1
            for c in range(a + 1, nc):
                Cidx[c] = Cidx[c - 1] + 1
    if bidx < 0:
        return -np.inf, -1, -1
    if facets_only and best < 0.0:
        D = np.empty((total + n, n))
        fw = np.empty((total + n, n))
        while not _general_face_is_facet(W, E[bidx], n, cab_start, cab_idx, Vflat, voff, D, fw):
            vals[bidx] = np.inf
            best, bidx = np.inf, -1
            for c in range(ncand):
                if vals[c] < best:
                    best, bidx = vals[c], c
            if bidx < 0:
                return -np.inf, -1, -1
            bvert = verts[bidx]
            if best >= 0.0:
                break
    for k in range(n):
        e_out[k] = E[bidx, k]
    return best, bidx, bvert


@njit(cache=True, parallel=True)
def _general_batch(ra, with_bases, n, cab_start, cab_idx, extent, brow_start, brow_idx,
                   fsub, fsize, fcount, foff, poses, bases, rws, facets_only,
                   out_mu, out_idx, out_vert, out_e):
    K = poses.shape[0]
    step_b = 0 if bases.shape[0] == 1 else 1
    step_r = 0 if rws.shape[0] == 1 else 1
    for k in prange(K):
        kb = k * step_b
        kr = k * step_r
        mu, idx, vert = _general_eval(ra, with_bases, n, cab_start, cab_idx, extent, brow_start,
                                      brow_idx, fsub, fsize, fcount, foff, poses[k], bases[kb],
                                      rws[kr], facets_only, out_e[k])
        out_mu[k] = mu
        out_idx[k] = idx
        out_vert[k] = vert


# =======================================================================================
# Python API


@dataclass(frozen=True)
class FastBinding:
    """Margins with what binds them: ``mu`` (K,), ``normal`` (K, n) the unit outward normal
    of the binding facet (NaN where mu = -inf), ``vertex`` (K,) the index of the binding
    RWS vertex, ``candidate`` (K,) the index of the binding candidate plane, -1 where
    mu = -inf. On the zonotope path ``candidate = 2 s + sign``: the facet is parallel to
    the wrench-matrix columns of the cables ``MarginEvaluator.subsets[s]`` (all other cables
    at a bound), sign 1 for the negated normal. On the general path it indexes that
    configuration's own enumeration; name the constraints with
    :func:`planner.wrench.aws_hrep.face_info` and the normal instead."""

    mu: np.ndarray
    normal: np.ndarray
    vertex: np.ndarray
    candidate: np.ndarray


_F64 = np.dtype(np.float64)


def _f64(x) -> np.ndarray:
    """A float64 ndarray (writeable: numba compiles read-only arrays, such as a
    Configuration's, as another type, so they are copied rather than compiled for)."""
    if type(x) is np.ndarray and (x.dtype is _F64 or x.dtype == _F64) and x.flags.writeable:
        return x
    x = np.asarray(x, dtype=np.float64)
    return x if x.flags.writeable else x.copy()


def _f64c(x) -> np.ndarray:
    """A C-contiguous, writeable float64 ndarray."""
    x = np.ascontiguousarray(x, dtype=np.float64)
    return x if x.flags.writeable else x.copy()


class MarginEvaluator:
    """Compiled capacity margin of one robot.

    ``ev(pose, bases, rws)`` -> float; ``ev.batch(poses, bases, rws)`` -> (K,) in parallel.
    ``pose`` (n_pose,), ``bases`` (p, 3) [x, y, yaw]; ``rws`` (q, n) vertices of the required
    wrench set in the platform model's wrench components (see
    :func:`planner.wrench.capacity_margin.required_wrench_set`). For the batch ``poses``
    (K, n_pose), ``bases`` (K, p, 3) or (p, 3) shared, ``rws`` (q, n) shared or (K, q, n).
    ``with_bases=False`` gives the classical CDPR margin (cable limits only).
    ``facets_only`` as the reference (affects outside values only).
    """

    def __init__(self, robot: Robot, with_bases: bool = True, facets_only: bool = True):
        self._robot_ref = weakref.ref(robot)
        self.name = robot.name
        self.with_bases = bool(with_bases)
        self.facets_only = bool(facets_only)
        ra = robot.arrays
        self.n = robot.n
        self.m = robot.m
        self.p = robot.p
        self.n_pose = len(robot.platform.model.pose_coords)
        counts = np.bincount(ra.cable_base, minlength=robot.p)
        #: True when every base with cables carries exactly one (the zonotope path)
        self.zonotope = bool(np.all(counts[counts > 0] == 1))
        self._ra = ra
        self.subsets = np.zeros((0, max(self.n - 1, 1)), dtype=np.int64)
        if self.zonotope:
            self._build_zonotope(robot)
        else:
            self._build_general(robot)

    @property
    def robot(self) -> Robot | None:
        """The robot (held weakly: None once it is gone)."""
        return self._robot_ref()

    # --- tables
    def _build_zonotope(self, robot: Robot) -> None:
        ra = robot.arrays
        m, n = self.m, self.n
        cab = np.zeros((m, _CAB_COLS))
        cab[:, _EX:_EX + 3] = ra.exit_local
        cab[:, _AN:_AN + 3] = ra.anchor_local
        cab[:, _TMIN] = ra.t_min
        cab[:, _TMAX] = ra.t_max
        cab[:, _TOL] = 1e-10 * np.maximum(1.0, ra.t_max)
        rows: list[list[list[float]]] = []
        g = ra.gravity
        for c in robot.cables:
            j = c.base
            base = robot.bases[j]
            out = []
            if self.with_bases:
                Wj = base.mass * g
                P = np.asarray(base.contacts, dtype=float)
                com = np.asarray(base.com, dtype=float)
                ex = np.asarray(c.exit, dtype=float)
                nc = len(P)
                for k in range(nc):
                    ck, cn = P[k], P[(k + 1) % nc]
                    edge = cn - ck
                    uc = np.array([edge[0], edge[1], 0.0]) / np.hypot(edge[0], edge[1])
                    d = np.array([ck[0] - ex[0], ck[1] - ex[1], -ex[2]])
                    # u_C . (d x u) = u . (u_C x d), all in the base frame
                    nv = np.cross(uc, d)
                    hk = Wj * (uc[0] * (com[1] - ck[1]) - uc[1] * (com[0] - ck[0]))
                    out.append([nv[0], nv[1], nv[2], hk])
                mu = base.friction
                if np.isfinite(mu):
                    for lx, ly in ((1.0, 0.0), (-1.0, 0.0), (0.0, 1.0), (0.0, -1.0)):
                        out.append([lx, ly, -mu, mu * Wj])
                out.append([0.0, 0.0, -1.0, Wj])
            rows.append(out)
        rmax = max(1, max(len(r) for r in rows))
        rowtab = np.zeros((m, rmax, 4))
        row_cnt = np.zeros(m, dtype=np.int64)
        for i, r in enumerate(rows):
            row_cnt[i] = len(r)
            if r:
                rowtab[i, :len(r)] = r
        subsets = np.array(list(itertools.combinations(range(m), max(n - 1, 0))), dtype=np.int64)
        if n == 1:
            subsets = np.zeros((1, 1), dtype=np.int64)
        self.subsets = subsets.reshape(-1, max(n - 1, 1))
        self._zargs = (int(ra.model_code), np.ascontiguousarray(ra.wrench_rows, dtype=np.int64),
                       cab, np.ascontiguousarray(ra.cable_base, dtype=np.int64), rowtab, row_cnt,
                       self.subsets)

    def _build_general(self, robot: Robot) -> None:
        ra = robot.arrays
        m, n = self.m, self.n
        bases_with = [j for j in range(robot.p) if ra.base_has_cables[j]]
        cab_start = [0]
        cab_idx: list[int] = []
        extent = []
        brow_start = [0]
        brow_idx: list[int] = []
        cbase = robot.constraint_base
        for j in bases_with:
            cables = [i for i in range(m) if ra.cable_base[i] == j]
            cab_idx += cables
            cab_start.append(len(cab_idx))
            extent.append(float(ra.t_max[cables].max()))
            brow_idx += [int(r) for r in np.where(cbase == j)[0]]
            brow_start.append(len(brow_idx))
        pb = len(bases_with)
        # free-cable subsets of the sizes n - 1 + |C| that can occur (a base's rows in C are
        # fewer than its cables), grouped by size, with their number of cables per base
        nc_max = min(m - n + 1, sum(max(0, cab_start[jj + 1] - cab_start[jj] - 1) for jj in range(pb)))
        if self.with_bases is False:
            nc_max = 0
        top = min(m, n - 1 + max(nc_max, 0))
        total = sum(math.comb(m, k) for k in range(n - 1, top + 1))
        if total > 1 << 20:
            raise ValueError(f"{robot.name}: {total} free-cable subsets, too many for the general fast path")
        subs, sizes = [], []
        for size in range(0, top + 1):
            if size < n - 1:
                continue
            for F in itertools.combinations(range(m), size):
                subs.append(F)
                sizes.append(size)
        fsub = np.zeros((len(subs), max(m, 1)), dtype=np.int64)
        fcount = np.zeros((len(subs), max(pb, 1)), dtype=np.int64)
        pos_of = {i: jj for jj in range(pb) for i in cab_idx[cab_start[jj]:cab_start[jj + 1]]}
        for f, F in enumerate(subs):
            fsub[f, :len(F)] = F
            for i in F:
                fcount[f, pos_of[i]] += 1
        fsize = np.array(sizes, dtype=np.int64)
        foff = np.searchsorted(fsize, np.arange(m + 2)).astype(np.int64)  # sizes above top: empty
        self._gargs = (int(n), np.array(cab_start, dtype=np.int64), np.array(cab_idx, dtype=np.int64),
                       np.array(extent, dtype=float), np.array(brow_start, dtype=np.int64),
                       np.array(brow_idx, dtype=np.int64), fsub, fsize, fcount, foff)

    # --- evaluation
    def _check(self, pose, bases, rws):
        pose = _f64(pose)
        bases = _f64(bases)
        rws = _f64(rws)
        if rws.ndim == 1:
            rws = rws.reshape(1, -1)
        if pose.shape != (self.n_pose,) or bases.shape != (self.p, 3) or rws.ndim != 2 \
                or rws.shape[1] != self.n or rws.shape[0] == 0:
            raise ValueError(f"expected pose ({self.n_pose},), bases ({self.p}, 3), rws (q, {self.n}); "
                             f"got {pose.shape}, {bases.shape}, {rws.shape}")
        return pose, bases, rws

    def __call__(self, pose, bases, rws) -> float:
        """Capacity margin at one configuration (float; -inf for an empty tension set)."""
        pose, bases, rws = self._check(pose, bases, rws)
        e = np.empty(self.n)
        if self.zonotope:
            mu, _, _ = zono_single(*self._zargs, pose, bases, rws, self.facets_only, e)
        else:
            mu, _, _ = _general_eval(self._ra, self.with_bases, *self._gargs, pose, bases, rws,
                                     self.facets_only, e)
        return mu

    def binding(self, pose, bases, rws) -> tuple[float, np.ndarray, int]:
        """(mu, unit normal (n,) of the binding facet, binding RWS vertex index); the
        constraint names follow from :func:`planner.wrench.aws_hrep.face_info` with it."""
        pose, bases, rws = self._check(pose, bases, rws)
        e = np.empty(self.n)
        if self.zonotope:
            mu, _, x = zono_single(*self._zargs, pose, bases, rws, self.facets_only, e)
        else:
            mu, _, x = _general_eval(self._ra, self.with_bases, *self._gargs, pose, bases, rws,
                                     self.facets_only, e)
        return mu, e, int(x)

    def batch(self, poses, bases, rws, return_binding: bool = False):
        """Margins (K,) of K configurations (see the class doc for shapes); with
        ``return_binding`` a :class:`FastBinding`."""
        poses = _f64c(poses)
        if poses.ndim == 1:
            poses = poses.reshape(1, -1)
        K = poses.shape[0]
        bases = _f64c(bases)
        if bases.ndim == 2:
            bases = bases[None]
        rws = _f64c(rws)
        if rws.ndim == 1:
            rws = rws[None, None, :]
        elif rws.ndim == 2:
            rws = rws[None]
        if poses.shape[1] != self.n_pose or bases.shape[1:] != (self.p, 3) \
                or bases.shape[0] not in (1, K) or rws.ndim != 3 or rws.shape[2] != self.n \
                or rws.shape[0] not in (1, K) or rws.shape[1] == 0:
            raise ValueError(f"expected poses (K, {self.n_pose}), bases (K, {self.p}, 3) or ({self.p}, 3), "
                             f"rws (q, {self.n}) or (K, q, {self.n}); got {poses.shape}, {bases.shape}, {rws.shape}")
        mu = np.empty(K)
        idx = np.empty(K, dtype=np.int64)
        vert = np.empty(K, dtype=np.int64)
        e = np.empty((K, self.n))
        if K:
            # small batches (an edge's few samples) run on one thread: handing a handful of
            # configurations to the thread pool costs far more than it saves
            threads = numba.get_num_threads()
            if K < SMALL_BATCH and threads > 1:
                numba.set_num_threads(1)
            try:
                if self.zonotope:
                    nchunk = 8 * numba.get_num_threads()
                    _zono_batch(*self._zargs, poses, bases, rws, self.facets_only, nchunk, mu, idx, vert, e)
                else:
                    _general_batch(self._ra, self.with_bases, *self._gargs, poses, bases, rws,
                                   self.facets_only, mu, idx, vert, e)
            finally:
                if numba.get_num_threads() != threads:
                    numba.set_num_threads(threads)
        if return_binding:
            return FastBinding(mu, e, vert, idx)
        return mu

    def warm_up(self, batch: bool = True) -> None:
        """Compile (or load from numba's cache) the kernels of this evaluator's path: the
        single-configuration one and, with ``batch``, the batched one."""
        pose = np.zeros(self.n_pose)
        pose[min(2, self.n_pose - 1)] = 0.5
        bases = np.zeros((self.p, 3))
        bases[:, 0] = np.arange(self.p)
        rws = np.zeros((1, self.n))
        self(pose, bases, rws)
        if batch:
            self.batch(pose[None], bases, rws)


_CACHE: dict[tuple[int, bool, bool], tuple[weakref.ref, MarginEvaluator]] = {}


def evaluator(robot: Robot, with_bases: bool = True, facets_only: bool = True) -> MarginEvaluator:
    """The cached :class:`MarginEvaluator` of ``robot`` (built on first use)."""
    key = (id(robot), with_bases, facets_only)
    hit = _CACHE.get(key)
    if hit is not None and hit[0]() is robot:
        return hit[1]
    ev = MarginEvaluator(robot, with_bases, facets_only)
    # the entry goes when the robot does (and the weak reference guards against id reuse)
    _CACHE[key] = (weakref.ref(robot, lambda _r, k=key: _CACHE.pop(k, None)), ev)
    return ev


def capacity_margins(robot: Robot, poses, bases, rws, with_bases: bool = True,
                     facets_only: bool = True, return_binding: bool = False):
    """Capacity margins (K,) of K configurations: ``poses`` (K, n_pose), ``bases`` (K, p, 3)
    or (p, 3) shared, ``rws`` (q, n) shared or (K, q, n) RWS vertices in the platform
    model's wrench components. Identical to
    ``capacity_margin(robot, config, rws, method="hsm").margin`` (``margin_cdpr`` with
    ``with_bases=False``) at every configuration."""
    return evaluator(robot, with_bases, facets_only).batch(poses, bases, rws, return_binding)


def capacity_margin_fast(robot: Robot, pose, bases, rws, with_bases: bool = True) -> float:
    """Capacity margin at one configuration through the cached compiled evaluator."""
    key = (id(robot), with_bases, True)
    hit = _CACHE.get(key)
    if hit is None or hit[0]() is not robot:
        return evaluator(robot, with_bases, True)(pose, bases, rws)
    return hit[1](pose, bases, rws)
