"""Efficiency maps (thesis Figs. 6.4-6.7): mu over (path point x rho_2) for given segment
times, with the cells where a per-point constraint of Eq. 6.10 fails marked unfeasible."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from planner.redundancy.cells import evaluate_cells
from planner.redundancy.task import RedundancyTask


@dataclass(frozen=True, eq=False)
class EfficiencyMap:
    """``rho`` (R,) [m]; ``mu`` (k2, R); ``feasible`` (k2, R) (mu >= 0, twist reachable
    with the base within its speed, cable lengths); ``t1``, ``t2`` [s]."""

    t1: float
    t2: float
    rho: np.ndarray
    mu: np.ndarray
    feasible: np.ndarray


def efficiency_map(task: RedundancyTask, t1: float, t2: float, rho_step: float = 0.01) -> EfficiencyMap:
    """The map on ``rho_min, rho_min + rho_step, ..., rho_max`` (one batch of k2 x R cells)."""
    lo, hi = task.rho_bounds
    R = int(np.floor((hi - lo) / rho_step + 1e-9)) + 1
    rho = lo + rho_step * np.arange(R)
    vel, acc = task.kinematics(t1, t2)
    k2 = task.k2
    kk = np.repeat(np.arange(k2), R)
    rr = np.tile(rho, k2)
    c = evaluate_cells(task, task.poses()[kk], vel[kk], acc[kk], task.point_masses()[kk], rr)
    return EfficiencyMap(float(t1), float(t2), rho, c.mu.reshape(k2, R), c.feasible.reshape(k2, R))
