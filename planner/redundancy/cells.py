"""Per-point constraints of Eq. 6.10 on batches of cells (a path point with its platform
pose, velocity, acceleration and moving mass, and a position rho_2 of the moving base).

For a cell this gives, vectorised over any number of cells:

* ``mu``: the capacity margin (Eq. 4.31, constraint 6.5a) of the required wrench set,
  from the compiled evaluator :mod:`planner.wrench.fast_margin` in one batch call (cells
  whose cable lengths are out of range or whose twist is unreachable are not evaluated
  and get ``-inf``);
* ``length_ok``: every cable length within its limits;
* ``[vlo, vhi]``: the base velocities ``rho_2 dot`` [m/s] with which every cable speed
  stays within its limit and ``|rho_2 dot| <= rho_speed`` (constraints 6.7 and 6.14). The
  cable rate is ``l_dot_i = u_i . (a_dot_i - v)`` (``u_i`` from the platform anchor to the
  exit point, ``v`` the platform velocity, no rotation, ``a_dot_i = rho_2 dot e_x`` for the
  moving base's exit points, zero for the others). The interval is empty (``vlo > vhi``)
  exactly when the required twist lies outside the available twist set with the base
  moving within its limits, i.e. ``nu < 0`` (constraint 6.5b; tested against
  :func:`planner.kinematics.twist_margin`).
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass

import numpy as np

from planner.redundancy.task import RedundancyTask, platform_rotation, positions
from planner.wrench.fast_margin import evaluator

#: cells per call of the compiled batch (bounds the memory of per-cell RWS arrays)
CHUNK = 20000
#: relative slack on the velocity intervals (round-off of the interval ends)
VEL_TOL = 1e-9


@dataclass(frozen=True, eq=False)
class Cells:
    """Per-cell results, each (N,): ``mu``; ``length_ok``; ``vlo``, ``vhi`` [m/s]."""

    mu: np.ndarray
    length_ok: np.ndarray
    vlo: np.ndarray
    vhi: np.ndarray

    @property
    def twist_ok(self) -> np.ndarray:
        """Some admissible base velocity exists (nu >= 0)."""
        return self.vlo <= self.vhi

    @property
    def feasible(self) -> np.ndarray:
        """All per-point constraints hold: lengths, twist, mu >= 0."""
        return self.length_ok & self.twist_ok & (self.mu >= 0.0)


def cable_vectors(task: RedundancyTask, poses: np.ndarray, rho: np.ndarray):
    """Cable geometry of N cells: lengths (N, m) and unit vectors u (N, m, 3) from the
    platform anchor to the exit point, world frame; ``poses`` (N, n_pose), ``rho`` (N,)."""
    ra = task.robot.arrays
    R = platform_rotation(task)
    p = positions(task, poses)  # (N, 3)
    anchors = p[:, None, :] + (np.asarray(ra.anchor_local) @ R.T)[None]  # (N, m, 3)
    bases = task.bases_at(np.asarray(rho, dtype=float))  # (N, p, 3)
    cb = np.asarray(ra.cable_base)
    bp = bases[:, cb, :]  # (N, m, 3)
    ex = np.asarray(ra.exit_local)
    c, s = np.cos(bp[..., 2]), np.sin(bp[..., 2])
    exits = np.stack([bp[..., 0] + c * ex[:, 0] - s * ex[:, 1],
                      bp[..., 1] + s * ex[:, 0] + c * ex[:, 1],
                      np.broadcast_to(ex[:, 2], c.shape)], axis=-1)
    d = exits - anchors
    L = np.linalg.norm(d, axis=-1)
    return L, d / np.where(L > 0, L, 1.0)[..., None]


def velocity_interval(task: RedundancyTask, u: np.ndarray, vel: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Admissible ``rho_2 dot`` interval (vlo, vhi), each (N,), for unit vectors u (N, m, 3)
    and platform velocities ``vel`` (N, 3) (module docstring)."""
    ra = task.robot.arrays
    lim = np.array([c.speed for c in task.robot.cables], dtype=float)  # (m,)
    moving = np.asarray(ra.cable_base) == task.moving
    r = np.einsum("nmk,nk->nm", u, vel)  # u . v
    cx = np.where(moving[None, :], u[..., 0], 0.0)  # d l_dot / d rho_dot
    vmax = task.rho_speed
    vlo = np.full(len(vel), -vmax)
    vhi = np.full(len(vel), vmax)
    tol = VEL_TOL * np.maximum(1.0, lim)
    with np.errstate(divide="ignore", invalid="ignore"):
        a = (r - lim) / cx  # l_dot = cx rho_dot - r  in [-lim, lim]
        b = (r + lim) / cx
    lo_i = np.where(cx > 0, a, np.where(cx < 0, b, -np.inf))
    hi_i = np.where(cx > 0, b, np.where(cx < 0, a, np.inf))
    vlo = np.maximum(vlo, lo_i.max(axis=1))
    vhi = np.minimum(vhi, hi_i.min(axis=1))
    fixed_bad = np.any((cx == 0) & (np.abs(r) > lim + tol), axis=1)
    vhi = np.where(fixed_bad, -np.inf, vhi)
    # round-off: an interval narrower than the tolerance is a single velocity
    slack = VEL_TOL * max(1.0, vmax)
    close = (vlo > vhi) & (vlo - vhi <= slack)
    mid = 0.5 * (vlo + vhi)
    return np.where(close, mid, vlo), np.where(close, mid, vhi)


def required_wrenches(task: RedundancyTask, acc: np.ndarray, mass: np.ndarray) -> np.ndarray:
    """(N, n) wrench the cables supply (model components) for platform accelerations
    ``acc`` (N, 3) [m/s^2] of moving masses ``mass`` (N,) [kg] at the platform com:
    ``f = m (a - g)``, ``m = r_G x f`` (no rotation, so no inertia torque)."""
    g = task.robot.gravity
    f = mass[:, None] * (acc + np.array([0.0, 0.0, g]))
    rG = platform_rotation(task) @ np.asarray(task.robot.platform.com, dtype=float)
    w6 = np.concatenate([f, np.cross(np.broadcast_to(rG, f.shape), f)], axis=1)
    return w6[:, np.asarray(task.robot.arrays.wrench_rows)]


def rws_vertices(task: RedundancyTask, w: np.ndarray) -> np.ndarray:
    """(N, q, n) RWS vertices: the wrenches ``w`` (N, n) and, with ``task.rws_box``, the
    box of those half-widths around each."""
    if task.rws_box is None:
        return w[:, None, :]
    axes = [(-v, v) if v > 0 else (0.0,) for v in task.rws_box]
    offs = np.array(list(itertools.product(*axes)))
    return w[:, None, :] + offs[None]


def evaluate_cells(task: RedundancyTask, poses: np.ndarray, vel: np.ndarray, acc: np.ndarray,
                   mass: np.ndarray, rho: np.ndarray) -> Cells:
    """The per-point constraints of N cells: ``poses`` (N, n_pose), ``vel``, ``acc`` (N, 3),
    ``mass`` (N,) [kg], ``rho`` (N,) [m]."""
    poses = np.ascontiguousarray(poses, dtype=float)
    rho = np.asarray(rho, dtype=float)
    N = len(rho)
    lmin = np.array([c.length[0] for c in task.robot.cables])
    lmax = np.array([c.length[1] for c in task.robot.cables])
    mu = np.full(N, -np.inf)
    length_ok = np.zeros(N, dtype=bool)
    vlo = np.zeros(N)
    vhi = np.zeros(N)
    ev = evaluator(task.robot)
    for s in range(0, N, CHUNK):
        sl = slice(s, min(N, s + CHUNK))
        L, u = cable_vectors(task, poses[sl], rho[sl])
        length_ok[sl] = np.all((L >= lmin) & (L <= lmax), axis=1)
        lo, hi = velocity_interval(task, u, vel[sl])
        vlo[sl], vhi[sl] = lo, hi
        todo = np.where(length_ok[sl] & (lo <= hi))[0]
        if len(todo):
            idx = todo + s
            w = required_wrenches(task, acc[idx], mass[idx])
            mu[idx] = ev.batch(poses[idx], task.bases_at(rho[idx]), rws_vertices(task, w))
    return Cells(mu, length_ok, vlo, vhi)
