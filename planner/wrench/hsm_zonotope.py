"""The zonotope path of the compiled capacity margin (every base that carries cables carries
exactly one, e.g. MoPICK): allocation-free kernels over per-robot tables, single and
batched; see :mod:`planner.wrench.fast_margin`.

Every kernel takes the robot's ``tables``, one plain tuple built once per robot
(:attr:`planner.wrench.fast_margin.MarginEvaluator.zonotope_tables`; a tuple rather than a
NamedTuple, which numba neither caches nor unboxes cheaply), in this order: platform model
code (int), wrench rows (n,) int64, the per-cable table ``cab`` (m, 9) (exit, anchor, t_min,
t_max, tolerance), each cable's base (m,) int64, the base rows ``rowtab`` (m, R, 4) and their
counts (m,) int64, and the (n - 1)-subsets of the cables (S, n - 1) int64."""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from planner.wrench.hsm_linalg import FACE_ARG_TOL, FACE_RANK_TOL, FLAT_TOL, RANK_TOL, _null_vector, _rank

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
def _zono_setup(tables, poses, kp, bases, kb, cb, sb, W, lo, hi):
    """Wrench matrix W (n, m) and tension intervals [lo, hi] of every cable at the
    configuration ``poses[kp]``, ``bases[kb]`` (cos and sin of the base yaws in cb, sb);
    ``tables`` the robot's tables; False when a tension interval is empty."""
    model_code, wrench_rows, cab, cable_base, rowtab, row_cnt, _ = tables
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
def _zono_eval(tables, poses, kp, bases, kb, cb, sb, rws, kr, facets_only, scratch, e_out):
    """Margin at the configuration ``poses[kp]``, ``bases[kb]`` for the RWS ``rws[kr]``:
    (mu, candidate index 2 s + sign, RWS vertex index), the binding unit normal in
    ``e_out[kp]``; candidate -1 when mu = -inf. ``scratch``:
    :func:`_zono_scratch`."""
    wrench_rows, cab, subsets = tables[1], tables[2], tables[6]
    W, lo, hi, vals, verts, ework, D, work, perm, z, M = scratch
    n = wrench_rows.shape[0]
    m = cab.shape[0]
    for k in range(n):
        e_out[kp, k] = np.nan
    if not _zono_setup(tables, poses, kp, bases, kb, cb, sb, W, lo, hi):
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
    """The work arrays of :func:`_zono_eval` (one set per thread): W, lo, hi, vals,
    verts, ework, D, work, perm, z, M."""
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
def zono_single(tables, pose, bases, rws, facets_only, e_out):
    """One configuration: pose (n_pose,), bases (p, 3), rws (q, n), normal out (n,)."""
    n = tables[1].shape[0]
    m = tables[2].shape[0]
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
    out = _zono_eval(tables, P1, 0, B1, 0, cb, sb, R1, 0, facets_only, _zono_scratch(n, m, tables[6].shape[0]), E1)
    return out


@njit(cache=True, parallel=True)
def _zono_batch(tables, poses, bases, rws, facets_only, nchunk, out_mu, out_idx, out_vert, out_e):
    """``bases`` (Kb, p, 3) and ``rws`` (Kr, q, n) with Kb, Kr in {1, K}; the K
    configurations are split into ``nchunk`` chunks (scratch arrays allocated per chunk)."""
    K = poses.shape[0]
    n = tables[1].shape[0]
    m = tables[2].shape[0]
    p = bases.shape[1]
    S = tables[6].shape[0]
    nchunk = max(1, min(K, nchunk))
    for ch in prange(nchunk):
        k0 = ch * K // nchunk
        k1 = (ch + 1) * K // nchunk
        scratch = _zono_scratch(n, m, S)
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
            mu, idx, vert = _zono_eval(tables, poses, k, bases, kb, cb, sb, rws, kr, facets_only, scratch, out_e)
            out_mu[k] = mu
            out_idx[k] = idx
            out_vert[k] = vert


@njit(cache=True)
def zonotope_intervals(tables, pose, bases):
    """(ok, W (n, m), lo (m,), hi (m,)) of the zonotope path at one configuration (for
    tests: the same values as statics_kernel plus feasible_interval)."""
    n = tables[1].shape[0]
    m = tables[2].shape[0]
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
    ok = _zono_setup(tables, P1, 0, B1, 0, cb, sb, W, lo, hi)
    return ok, W, lo, hi

