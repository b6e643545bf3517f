"""The general path of the compiled capacity margin (bases with several cables: FASTKIT, the
planar and spatial 8-cable robots): per-configuration statics, tension-set vertices and
candidate normals, single and batched; see :mod:`planner.wrench.fast_margin`."""

from __future__ import annotations

import numpy as np
from numba import njit, prange

from planner.statics.snapshot import statics_kernel
from planner.tensions.interval import feasible_interval
from planner.tensions.polygon import clip_polygon
from planner.wrench.hsm_linalg import FACE_ARG_TOL, FACE_RANK_TOL, FLAT_TOL, TOUCH_TOL, _null_vector, _rank, _solve_square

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


@njit(cache=True, inline="always")
def _next_combination(idx, d, n) -> bool:
    """Advance ``idx[:d]`` (ascending indices into range(n)) to the next combination in
    lexicographic order; False after the last one."""
    a = d - 1
    while a >= 0 and idx[a] == n - d + a:
        a -= 1
    if a < 0:
        return False
    idx[a] += 1
    for c in range(a + 1, d):
        idx[c] = idx[c - 1] + 1
    return True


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
        if not _next_combination(idx, d, nk):
            break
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
def _general_eval(ra, with_bases, tables, pose, bases, rws, facets_only, e_out):
    """Margin at one configuration for any robot: (mu, candidate index, RWS vertex index),
    the binding unit normal in ``e_out`` (n,). ``tables`` is the robot's tuple
    :attr:`planner.wrench.fast_margin.MarginEvaluator.general_tables`: n; per base with
    cables, its cables ``cab_idx[cab_start[j]:cab_start[j + 1]]``, its largest t_max
    ``extent[j]`` and its constraint rows ``brow_idx[brow_start[j]:brow_start[j + 1]]``; the
    free-cable subsets ``fsub`` (F, m) with their sizes ``fsize`` (F,), cables per base
    ``fcount`` (F, pb) and the offsets ``foff`` of each size."""
    n, cab_start, cab_idx, extent, brow_start, brow_idx, fsub, fsize, fcount, foff = tables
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
            if not _next_combination(Cidx, nc, nt):
                break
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
def _general_batch(ra, with_bases, tables, poses, bases, rws, facets_only, out_mu, out_idx, out_vert, out_e):
    """:func:`_general_eval` of K configurations (``bases`` (Kb, p, 3), ``rws`` (Kr, q, n),
    Kb, Kr in {1, K}), in parallel."""
    K = poses.shape[0]
    step_b = 0 if bases.shape[0] == 1 else 1
    step_r = 0 if rws.shape[0] == 1 else 1
    for k in prange(K):
        kb = k * step_b
        kr = k * step_r
        mu, idx, vert = _general_eval(ra, with_bases, tables, poses[k], bases[kb], rws[kr], facets_only, out_e[k])
        out_mu[k] = mu
        out_idx[k] = idx
        out_vert[k] = vert

