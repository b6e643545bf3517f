"""The best schedule ``beta`` (rho_2 at every path point) for given segment times, by dynamic
programming over a grid of rho_2 (the inner problem of Eq. 6.10 for fixed t_1, t_2).

Objective and constraints are those of Eq. 6.10: maximise ``f_2 = sum_k w_k mu_k``
(Eq. 6.2) subject to the per-point constraints of :mod:`planner.redundancy.cells`
(``mu >= 0``, ``nu >= 0``, cable lengths, ``rho_min <= rho <= rho_max``), ``rho_21 =
rho_min`` (Eq. 6.8) and, on every step between consecutive points, a constant base
velocity ``(rho_{k+1} - rho_k) / dt`` within ``+-rho_speed`` with which the cable speeds are
within their limits at both ends of the step. ``f_2`` is a sum over points of a function of
one point's rho and the coupling is between neighbours only, so a DP over a rho grid gives
the exact optimum over that grid.

Grids. On a segment of time T with step ``dt``, the rho grid has spacing
``h = rho_speed dt / n_sub`` (``n_sub = round(rho_speed dt / h_target)``, between 1 and
``n_max``): a move of ``d`` nodes per step is a base speed ``d rho_speed / n_sub``, so the
full speed is on the grid and every node move respects the bound exactly. Segment 1's grid
starts at ``rho_min`` (where the path starts); segment 2 has its own spacing, and the step
from the pick (last point of segment 1) to the first point of segment 2 joins the two grids
(any pair closer than ``rho_speed dt_2`` whose velocity is admissible at both ends).

Segments are solved separately (segment 1 forward for each t_1, segment 2 backward for each
t_2) and joined per pair (t_1, t_2): the cost grows with the number of time values, not with
their product.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from planner.redundancy.cells import Cells, evaluate_cells
from planner.redundancy.task import RedundancyTask

#: default target spacing of the rho grid [m] and largest number of nodes per full-speed step
H_TARGET = 0.01
N_SUB_MAX = 8
#: tolerance on velocity comparisons [m/s]
V_TOL = 1e-12


@dataclass(frozen=True, eq=False)
class SegmentTable:
    """One segment solved for one time ``T`` [s].

    ``points`` (P,) path point indices; ``rho`` (J,) grid nodes [m]; ``h`` spacing; ``n_sub``
    nodes per full-speed step; ``dt`` step [s]; ``mu``, ``feasible``, ``vlo``, ``vhi`` (P, J)
    the per-point constraints (cells never evaluated: infeasible, mu = -inf); ``value``
    (P, J) best partial f_2 (segment 1: over points up to this one, ending at this node;
    segment 2: over this point and the later ones, starting at this node), -inf when none;
    ``step`` (P, J) int8 node move to the previous point (segment 1) or to the next point
    (segment 2) of the best partial schedule; ``evaluated`` how many cells were evaluated.
    """

    segment: int
    T: float
    points: np.ndarray
    rho: np.ndarray
    h: float
    n_sub: int
    dt: float
    mu: np.ndarray
    feasible: np.ndarray
    vlo: np.ndarray
    vhi: np.ndarray
    value: np.ndarray
    step: np.ndarray
    evaluated: int


def grid_spacing(speed: float, dt: float, h_target: float = H_TARGET, n_max: int = N_SUB_MAX) -> tuple[float, int]:
    """(h, n_sub): ``h = speed dt / n_sub`` with ``n_sub`` the nearest integer to
    ``speed dt / h_target``, clipped to [1, n_max]."""
    full = speed * dt
    n = int(min(n_max, max(1, round(full / h_target))))
    return full / n, n


def _cells_for(task: RedundancyTask, points: np.ndarray, T: float, segment: int) -> tuple:
    """Poses (P, n_pose), velocities and accelerations (P, 3), masses (P,) of ``points``."""
    t1, t2 = (T, 1.0) if segment == 0 else (1.0, T)
    vel, acc = task.kinematics(t1, t2)
    return task.poses()[points], vel[points], acc[points], task.point_masses()[points]


def _evaluate(task, points, rho, mask, T, segment) -> tuple[Cells, np.ndarray]:
    """Evaluate the cells (P, J) where ``mask`` is True; the others infeasible."""
    P, J = mask.shape
    poses, vel, acc, mass = _cells_for(task, points, T, segment)
    kk, jj = np.nonzero(mask)
    c = evaluate_cells(task, poses[kk], vel[kk], acc[kk], mass[kk], rho[jj])
    mu = np.full((P, J), -np.inf)
    feas = np.zeros((P, J), dtype=bool)
    vlo = np.full((P, J), np.inf)
    vhi = np.full((P, J), -np.inf)
    mu[kk, jj] = c.mu
    feas[kk, jj] = c.feasible
    vlo[kk, jj] = c.vlo
    vhi[kk, jj] = c.vhi
    return (mu, feas, vlo, vhi), kk


def _step_ok(feas, vlo, vhi, k, k2, src, dst, v):
    """Mask of the moves src -> dst (node index arrays) between points k and k2 at velocity v."""
    return (feas[k, src] & feas[k2, dst] & (vlo[k, src] <= v + V_TOL) & (v - V_TOL <= vhi[k, src])
            & (vlo[k2, dst] <= v + V_TOL) & (v - V_TOL <= vhi[k2, dst]))


def solve_segment1(task: RedundancyTask, t1: float, h_target: float = H_TARGET,
                   n_max: int = N_SUB_MAX) -> SegmentTable:
    """Segment 1 (points 0 .. k1 - 1) for time ``t1``: forward DP from rho_min."""
    k1 = task.k1
    dt = t1 / (k1 - 1)
    h, n = grid_spacing(task.rho_speed, dt, h_target, n_max)
    lo, hi = task.rho_bounds
    J = min(int(np.floor((hi - lo) / h + 1e-9)) + 1, (k1 - 1) * n + 1)
    rho = lo + h * np.arange(J)
    points = np.arange(k1)
    mask = np.arange(J)[None, :] <= (points[:, None] * n)  # reachable from rho_min
    (mu, feas, vlo, vhi), kk = _evaluate(task, points, rho, mask, t1, 0)
    w = task.weights()[points]
    value = np.full((k1, J), -np.inf)
    step = np.zeros((k1, J), dtype=np.int8)
    if feas[0, 0]:
        value[0, 0] = w[0] * mu[0, 0]
    vmax = task.rho_speed
    for k in range(k1 - 1):
        best = np.full(J, -np.inf)
        arg = np.zeros(J, dtype=np.int8)
        for d in range(-n, n + 1):
            dst = np.arange(max(0, d), min(J, J + d))
            src = dst - d
            ok = _step_ok(feas, vlo, vhi, k, k + 1, src, dst, d * vmax / n) & np.isfinite(value[k, src])
            cand = np.where(ok, value[k, src], -np.inf)
            better = cand > best[dst]
            best[dst] = np.where(better, cand, best[dst])
            arg[dst] = np.where(better, d, arg[dst])
        reach = np.isfinite(best)
        value[k + 1] = np.where(reach, best + w[k + 1] * np.where(reach, mu[k + 1], 0.0), -np.inf)
        step[k + 1] = arg
    return SegmentTable(0, float(t1), points, rho, h, n, dt, mu, feas, vlo, vhi, value, step, len(kk))


def solve_segment2(task: RedundancyTask, t2: float, rho_reach: float, h_target: float = H_TARGET,
                   n_max: int = N_SUB_MAX, rho_from: float | None = None) -> SegmentTable:
    """Segment 2 (points k1 .. k2 - 1) for time ``t2``: backward DP. The base is at the
    pick somewhere in [``rho_from``, ``rho_reach``] (default ``rho_from``: rho_min), e.g. the
    range of segment 1's feasible end positions; nodes the base cannot reach from there are
    not evaluated (they cannot be on a feasible schedule)."""
    k1, k2 = task.k1, task.k2
    P = k2 - k1
    dt = t2 / P
    h, n = grid_spacing(task.rho_speed, dt, h_target, n_max)
    lo, hi = task.rho_bounds
    J = int(np.floor((hi - lo) / h + 1e-9)) + 1
    rho = lo + h * np.arange(J)
    points = np.arange(k1, k2)
    spread = task.rho_speed * dt * np.arange(1, P + 1)
    reach = np.minimum(hi, rho_reach + spread)
    low = np.maximum(lo, (lo if rho_from is None else rho_from) - spread)
    mask = (rho[None, :] <= reach[:, None] + 1e-9) & (rho[None, :] >= low[:, None] - 1e-9)
    (mu, feas, vlo, vhi), kk = _evaluate(task, points, rho, mask, t2, 1)
    w = task.weights()[points]
    value = np.full((P, J), -np.inf)
    step = np.zeros((P, J), dtype=np.int8)
    value[P - 1] = np.where(feas[P - 1], w[P - 1] * np.where(feas[P - 1], mu[P - 1], 0.0), -np.inf)
    vmax = task.rho_speed
    for k in range(P - 2, -1, -1):
        best = np.full(J, -np.inf)
        arg = np.zeros(J, dtype=np.int8)
        for d in range(-n, n + 1):
            src = np.arange(max(0, -d), min(J, J - d))  # node at point k
            dst = src + d  # node at point k + 1
            ok = _step_ok(feas, vlo, vhi, k, k + 1, src, dst, d * vmax / n) & np.isfinite(value[k + 1, dst])
            cand = np.where(ok, value[k + 1, dst], -np.inf)
            better = cand > best[src]
            best[src] = np.where(better, cand, best[src])
            arg[src] = np.where(better, d, arg[src])
        good = np.isfinite(best) & feas[k]
        value[k] = np.where(good, best + w[k] * np.where(good, mu[k], 0.0), -np.inf)
        step[k] = arg
    return SegmentTable(1, float(t2), points, rho, h, n, dt, mu, feas, vlo, vhi, value, step, len(kk))


@dataclass(frozen=True)
class Junction:
    """The best join of two segment tables: ``f2`` (-inf when none), ``j`` node of segment
    1 at the pick, ``i`` node of segment 2 at the next point."""

    f2: float
    j: int
    i: int


def join(task: RedundancyTask, s1: SegmentTable, s2: SegmentTable) -> Junction:
    """Best f_2 over the step from the pick (last point of ``s1``) to the first point of
    ``s2`` (module docstring)."""
    a = s1.value[-1]
    b = s2.value[0]
    js = np.where(np.isfinite(a))[0]
    if len(js) == 0 or not np.any(np.isfinite(b)):
        return Junction(-np.inf, -1, -1)
    vmax = task.rho_speed
    reach = vmax * s2.dt
    r1 = s1.rho[js]
    base = np.floor((r1 - s2.rho[0]) / s2.h).astype(np.int64)
    best, bj, bi = -np.inf, -1, -1
    J2 = len(s2.rho)
    for off in range(-s2.n_sub - 1, s2.n_sub + 2):
        i = base + off
        inside = (i >= 0) & (i < J2)
        if not np.any(inside):
            continue
        jj, ii, rr = js[inside], i[inside], r1[inside]
        v = (s2.rho[ii] - rr) / s2.dt
        ok = (np.abs(s2.rho[ii] - rr) <= reach * (1 + 1e-9)) & np.isfinite(b[ii])
        ok &= (s1.vlo[-1, jj] <= v + V_TOL) & (v - V_TOL <= s1.vhi[-1, jj])
        ok &= (s2.vlo[0, ii] <= v + V_TOL) & (v - V_TOL <= s2.vhi[0, ii])
        if not np.any(ok):
            continue
        tot = np.where(ok, a[jj] + b[ii], -np.inf)
        q = int(np.argmax(tot))
        if tot[q] > best:
            best, bj, bi = float(tot[q]), int(jj[q]), int(ii[q])
    return Junction(best, bj, bi)


def schedule_of(s1: SegmentTable, s2: SegmentTable, junction: Junction) -> np.ndarray:
    """The schedule beta (k2,) [m] of a feasible junction, by following the DP's moves."""
    if junction.j < 0:
        raise ValueError("no feasible schedule for these times")
    P1, P2 = len(s1.points), len(s2.points)
    idx1 = np.empty(P1, dtype=np.int64)
    idx1[-1] = junction.j
    for k in range(P1 - 1, 0, -1):
        idx1[k - 1] = idx1[k] - int(s1.step[k, idx1[k]])
    idx2 = np.empty(P2, dtype=np.int64)
    idx2[0] = junction.i
    for k in range(P2 - 1):
        idx2[k + 1] = idx2[k] + int(s2.step[k, idx2[k]])
    return np.concatenate([s1.rho[idx1], s2.rho[idx2]])


def best_schedule(task: RedundancyTask, t1: float, t2: float, h_target: float = H_TARGET,
                  n_max: int = N_SUB_MAX) -> tuple[float, np.ndarray | None]:
    """(f_2, beta) of the best schedule for one pair of times (None when infeasible)."""
    s1 = solve_segment1(task, t1, h_target, n_max)
    ends = s1.rho[np.isfinite(s1.value[-1])]
    if len(ends) == 0:
        return -np.inf, None
    s2 = solve_segment2(task, t2, float(ends.max()), h_target, n_max, float(ends.min()))
    jn = join(task, s1, s2)
    if jn.j < 0:
        return -np.inf, None
    return jn.f2, schedule_of(s1, s2, jn)
