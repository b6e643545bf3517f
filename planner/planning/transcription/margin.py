"""The capacity margin as an exact, smooth epigraph (thesis Eq. 4.31 inside Eq. 6.22).

For a point3 platform whose bases each carry one cable the available wrench set is the
zonotope ``sum_i u_i [lo_i, hi_i]``: ``T_i(x)`` is an interval (:mod:`.tables`). Its facet
normals are ``e = +-(u_i x u_k) / |u_i x u_k|`` for each cable pair (i, k) (smooth in the
cable directions while no two cables are parallel; for a platform below the exits two
cables are parallel only if their exits coincide, which the base distance forbids), and

    mu(x) = min over normals e, RWS vertices w of  max_{t in T(x)} e . (W(x) t) - e . w.

mu is a min of maxima, so neither a plain epigraph nor a smoothed minimum is exact. Here
every maximum gets its own maximiser as decision variables: per step, per normal e and per
cable j not generating e (e . u_i = e . u_k = 0) a tension ``t_ej``, with

    mu <= sum_j (e . u_j) t_ej - e . w      for every RWS vertex w,
    lo_j <= t_ej <= hi_j,   lo_j, hi_j in T_j(x)  (the base rows (c_r . u_j) t <= h_r),

``hi_j``/``lo_j`` shared by all normals (so each base's rows appear twice per step, not
once per normal). Any such point has mu <= mu(x); for fixed x the remaining problem is a
linear program in (mu, lo, hi, t) whose optimum is exactly mu(x) (take lo, hi the interval
ends and t_ej the end that e . u_j selects), so at a solution that maximises mu the
epigraph variable equals the capacity margin, and ``mu_e >= margin_min`` bounds the true
margin. Where ``lo_j`` is the constant t_min (:attr:`TensionRows.lo_fixed`) it is no
variable and ``t_ej >= t_min`` is a variable bound.
"""

from __future__ import annotations

import numpy as np

from planner.planning.transcription.tables import TensionRows


def others(pair: tuple[int, int], m: int) -> list[int]:
    """The cables not generating the normals of ``pair``."""
    return [j for j in range(m) if j not in pair]


def t_index(s: int, sign: int, o: int, n_other: int) -> int:
    """Offset of the tension of pair ``s``, normal sign ``sign`` (0: +, 1: -) and the
    ``o``-th non-generating cable inside the step's tension block."""
    return (2 * s + sign) * n_other + o


def normals(u, pair):
    """Symbolic unit normal ``(u_i x u_k) / |u_i x u_k|`` (casadi) of a pair."""
    import casadi as ca

    i, k = pair
    c = ca.cross(u[i], u[k])
    return c / ca.sqrt(ca.dot(c, c))


def margin_rows(u, mu, hi, lo, tt, rows: TensionRows, pairs, rws, lo_var):
    """Yield the epigraph rows as (expression, kind) with every expression ``<= 0``; the
    kind is the problem's LE. ``u`` list of (3,) unit vectors, ``hi``/``lo`` lists (lo
    entries are numbers where fixed), ``tt`` the step's tension block, ``rws`` (q, 3)
    symbolic or numeric vertices."""
    import casadi as ca

    from planner.planning.transcription.problem import LE

    m = len(u)
    n_other = m - 2
    # the tension intervals: hi_j (and lo_j) inside T_j(x)
    for j in range(m):
        C = rows.C[j]
        if len(C):
            g = ca.mtimes(ca.DM(C), u[j])  # (R_j,)
            h = ca.DM(rows.h[j])
            yield hi[j] * g - h, LE
            if j in lo_var:
                yield lo[j] * g - h, LE
    q = rws.shape[0]
    for s, pair in enumerate(pairs):
        e = normals(u, pair)
        oth = others(pair, m)
        sj = [ca.dot(e, u[j]) for j in oth]
        for sign in (0, 1):
            sg = 1.0 if sign == 0 else -1.0
            ts = [tt[t_index(s, sign, o, n_other)] for o in range(n_other)]
            for o, j in enumerate(oth):
                yield ts[o] - hi[j], LE
                if j in lo_var:
                    yield lo[j] - ts[o], LE
            support = sg * sum(sj[o] * ts[o] for o in range(n_other))
            for r in range(q):
                yield mu - support + sg * ca.dot(e, rws[r, :].T), LE


def numeric_margin(u: np.ndarray, lo: np.ndarray, hi: np.ndarray, pairs, rws: np.ndarray):
    """(mu, per-normal tensions (2 len(pairs), m - 2)) of the epigraph at numeric unit
    vectors ``u`` (m, 3) and intervals: the value the epigraph attains with the maximising
    tensions (used for initial guesses; the reported margins come from the project's
    fast evaluator)."""
    m = len(u)
    n_other = m - 2
    T = np.zeros((2 * len(pairs), n_other))
    mu = np.inf
    for s, pair in enumerate(pairs):
        c = np.cross(u[pair[0]], u[pair[1]])
        e = c / np.linalg.norm(c)
        oth = others(pair, m)
        for sign in (0, 1):
            sg = 1.0 if sign == 0 else -1.0
            sj = sg * np.array([e @ u[j] for j in oth])
            ts = np.where(sj > 0, hi[oth], lo[oth])
            T[2 * s + sign] = ts
            val = float(sj @ ts) - float(np.max(sg * (rws @ e)))
            mu = min(mu, val)
    return mu, T
