"""The bi-objective problem of Eq. 6.10 over a grid of segment times.

For every pair (t_1, t_2) of the grid the best schedule (:mod:`planner.redundancy.schedule`)
gives the largest f_2 (Eq. 6.2) or shows that no schedule satisfies the constraints: the
feasible and unfeasible time sets (thesis Fig. 6.3a). ``f_1 = t_1 + t_2`` (Eq. 6.1). The
non-dominated feasible pairs (minimise f_1, maximise f_2) are the Pareto set and front
(Fig. 6.3b). The thesis, too, searches the times and obtains beta for each of them.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from planner.redundancy.cells import evaluate_cells
from planner.redundancy.pareto import non_dominated
from planner.redundancy.schedule import (H_TARGET, N_SUB_MAX, SegmentTable, join, schedule_of,
                                         solve_segment1, solve_segment2)
from planner.redundancy.task import RedundancyTask

#: why a pair of times is unfeasible
FEASIBLE, NO_SEGMENT1, NO_SEGMENT2, NO_JUNCTION = 0, 1, 2, 3
REASONS = {FEASIBLE: "feasible", NO_SEGMENT1: "segment 1 has no feasible schedule",
           NO_SEGMENT2: "segment 2 has no feasible schedule from any position",
           NO_JUNCTION: "the two segments' schedules cannot be joined"}


def time_grid(step: float, t_max: float) -> np.ndarray:
    """(N,) times ``step, 2 step, ..., t_max`` [s] (``t_max`` rounded to a multiple of ``step``)."""
    n = int(round(t_max / step))
    return np.round(step * np.arange(1, n + 1), 9)  # 0.1 * 3 is 0.30000000000000004


def lean(t: SegmentTable) -> SegmentTable:
    """A segment table keeping only what joining and back-tracking need: the per-point rows
    of the point at the junction (segment 1: its last point, segment 2: its first; one row,
    so index 0 and -1 both reach it), the moves and the nodes."""
    r = slice(t.value.shape[0] - 1, None) if t.segment == 0 else slice(0, 1)
    return SegmentTable(t.segment, t.T, t.points, t.rho, t.h, t.n_sub, t.dt, t.mu[r].copy(),
                        t.feasible[r].copy(), t.vlo[r].copy(), t.vhi[r].copy(), t.value[r].copy(),
                        t.step, t.evaluated)


@dataclass
class RedundancyResult:
    """The solved grid.

    ``t1``, ``t2`` (N1,), (N2,) [s]; ``f2`` (N1, N2) best f_2 (-inf where unfeasible);
    ``reason`` (N1, N2) codes of :data:`REASONS`; ``pareto`` (P, 2) grid indices (a, b) of
    the Pareto set ordered by f_1; ``schedules`` {(a, b): beta (k2,)} for the Pareto set;
    ``mu`` {(a, b): mu (k2,)} re-evaluated along those schedules; ``cells`` evaluated;
    ``seconds`` wall time; ``settings`` the grid settings.
    """

    task: RedundancyTask
    t1: np.ndarray
    t2: np.ndarray
    f2: np.ndarray
    reason: np.ndarray
    pareto: np.ndarray
    schedules: dict = field(default_factory=dict)
    mu: dict = field(default_factory=dict)
    cells: int = 0
    seconds: float = 0.0
    settings: dict = field(default_factory=dict)

    @property
    def feasible(self) -> np.ndarray:
        return self.reason == FEASIBLE

    def f1(self) -> np.ndarray:
        """(N1, N2) total time t_1 + t_2 [s]."""
        return self.t1[:, None] + self.t2[None, :]

    def front(self) -> list[dict]:
        """The Pareto points ordered by f_1: dicts of t1, t2, f1, f2, min_mu, beta."""
        out = []
        for a, b in self.pareto:
            key = (int(a), int(b))
            out.append({"t1": float(self.t1[a]), "t2": float(self.t2[b]), "f1": round(float(self.t1[a] + self.t2[b]), 9),
                        "f2": float(self.f2[a, b]), "min_mu": float(np.min(self.mu[key])),
                        "beta": self.schedules[key]})
        return out


def _f1_exact(t1: np.ndarray, t2: np.ndarray, step1: float, step2: float) -> np.ndarray:
    """t_1 + t_2 rounded to the grid steps, so that equal sums compare equal."""
    s = t1[:, None] + t2[None, :]
    q = min(step1, step2) * 1e-6
    return np.round(s / q) * q


def solve(task: RedundancyTask, t1_values, t2_values, h_target: float = H_TARGET,
          n_max: int = N_SUB_MAX, progress=None) -> RedundancyResult:
    """Solve the grid ``t1_values`` x ``t2_values`` [s] (each within (0, t_max]).

    ``h_target`` [m] and ``n_max`` set the rho grids (:func:`schedule.grid_spacing`);
    ``progress(done, total)`` is called after each segment solve."""
    t0 = time.perf_counter()
    t1v = np.asarray(t1_values, dtype=float)
    t2v = np.asarray(t2_values, dtype=float)
    total = len(t1v) + len(t2v)
    s1s: list[SegmentTable] = []
    cells = 0
    for q, t1 in enumerate(t1v):
        s = solve_segment1(task, float(t1), h_target, n_max)
        cells += s.evaluated
        s1s.append(lean(s))
        if progress:
            progress(q + 1, total)
    # segment 2 only needs the nodes reachable from a feasible end of segment 1
    ends = [s.rho[np.isfinite(s.value[-1])] for s in s1s]
    ends = np.concatenate(ends) if ends else np.zeros(0)
    rho_from, reach = (float(ends.min()), float(ends.max())) if len(ends) else (None, None)
    s2s: list[SegmentTable | None] = []
    for q, t2 in enumerate(t2v):
        if reach is None:  # no feasible segment 1 at all: nothing to join
            s2s.append(None)
            continue
        s = solve_segment2(task, float(t2), reach, h_target, n_max, rho_from)
        cells += s.evaluated
        s2s.append(lean(s))
        if progress:
            progress(len(t1v) + q + 1, total)
    N1, N2 = len(t1v), len(t2v)
    f2 = np.full((N1, N2), -np.inf)
    reason = np.full((N1, N2), FEASIBLE, dtype=np.int64)
    joins = {}
    for a, s1 in enumerate(s1s):
        end_ok = bool(np.any(np.isfinite(s1.value[-1])))
        for b, s2 in enumerate(s2s):
            if not end_ok or s2 is None:
                reason[a, b] = NO_SEGMENT1
                continue
            if not np.any(np.isfinite(s2.value[0])):
                reason[a, b] = NO_SEGMENT2
                continue
            jn = join(task, s1, s2)
            if jn.j < 0:
                reason[a, b] = NO_JUNCTION
                continue
            f2[a, b] = jn.f2
            joins[(a, b)] = jn
    f1 = _f1_exact(t1v, t2v, _step(t1v), _step(t2v))
    feas = reason == FEASIBLE
    mask = non_dominated(np.where(feas, f1, np.nan).ravel(), np.where(feas, f2, np.nan).ravel()).reshape(N1, N2)
    pa, pb = np.nonzero(mask)
    order = np.lexsort((-f2[pa, pb], f1[pa, pb]))
    pareto = np.stack([pa[order], pb[order]], axis=1) if len(pa) else np.zeros((0, 2), dtype=np.int64)
    res = RedundancyResult(task, t1v, t2v, f2, reason, pareto, cells=cells,
                           settings={"h_target": h_target, "n_max": n_max})
    for a, b in pareto:
        key = (int(a), int(b))
        beta = schedule_of(s1s[a], s2s[b], joins[key])
        res.schedules[key] = beta
        res.mu[key] = schedule_mu(task, float(t1v[a]), float(t2v[b]), beta)
    res.seconds = time.perf_counter() - t0
    return res


def _step(v: np.ndarray) -> float:
    return float(np.min(np.diff(np.sort(v)))) if len(v) > 1 else float(v[0])


def schedule_mu(task: RedundancyTask, t1: float, t2: float, beta: np.ndarray) -> np.ndarray:
    """mu (k2,) along a schedule (batch evaluator; -inf where a per-point constraint fails)."""
    vel, acc = task.kinematics(t1, t2)
    c = evaluate_cells(task, task.poses(), vel, acc, task.point_masses(), np.asarray(beta, dtype=float))
    return np.where(c.feasible, c.mu, -np.inf)
