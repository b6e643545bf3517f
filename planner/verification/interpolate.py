"""Interpolation between exported samples, as a controller would: quintic Hermite when the
file gives positions, velocities and accelerations (ROS' joint_trajectory_controller does the
same), cubic Hermite (scipy ``CubicHermiteSpline``) from positions and velocities only."""

from __future__ import annotations

import numpy as np
from scipy.interpolate import CubicHermiteSpline


def fine_times(t: np.ndarray, substeps: int) -> np.ndarray:
    """Every sample time and ``substeps - 1`` equally spaced times inside each interval."""
    t = np.asarray(t, dtype=float)
    f = np.arange(substeps) / substeps
    inner = (t[:-1, None] + f[None, :] * np.diff(t)[:, None]).ravel()
    return np.r_[inner, t[-1]]


def quintic_hermite(t: np.ndarray, p: np.ndarray, v: np.ndarray, a: np.ndarray, tq: np.ndarray):
    """Values, first and second derivatives (Kq, d) at tq of the C2 piecewise quintic through
    samples (K, d) with given first and second derivatives."""
    t = np.asarray(t, dtype=float)
    i = np.clip(np.searchsorted(t, tq, side="right") - 1, 0, len(t) - 2)
    h = (t[i + 1] - t[i])[:, None]
    u = ((tq - t[i])[:, None] / h)
    u2, u3, u4, u5 = u * u, u ** 3, u ** 4, u ** 5
    p0, p1, v0, v1, a0, a1 = p[i], p[i + 1], v[i] * h, v[i + 1] * h, a[i] * h * h, a[i + 1] * h * h
    H = (1 - 10 * u3 + 15 * u4 - 6 * u5, u - 6 * u3 + 8 * u4 - 3 * u5, 0.5 * u2 - 1.5 * u3 + 1.5 * u4 - 0.5 * u5,
         0.5 * u3 - u4 + 0.5 * u5, -4 * u3 + 7 * u4 - 3 * u5, 10 * u3 - 15 * u4 + 6 * u5)
    dH = (-30 * u2 + 60 * u3 - 30 * u4, 1 - 18 * u2 + 32 * u3 - 15 * u4, u - 4.5 * u2 + 6 * u3 - 2.5 * u4,
          1.5 * u2 - 4 * u3 + 2.5 * u4, -12 * u2 + 28 * u3 - 15 * u4, 30 * u2 - 60 * u3 + 30 * u4)
    ddH = (-60 * u + 180 * u2 - 120 * u3, -36 * u + 96 * u2 - 60 * u3, 1 - 9 * u + 18 * u2 - 10 * u3,
           3 * u - 12 * u2 + 10 * u3, -24 * u + 84 * u2 - 60 * u3, 60 * u - 180 * u2 + 120 * u3)
    coef = (p0, v0, a0, a1, v1, p1)
    val = sum(Hk * c for Hk, c in zip(H, coef))
    d1 = sum(Hk * c for Hk, c in zip(dH, coef)) / h
    d2 = sum(Hk * c for Hk, c in zip(ddH, coef)) / (h * h)
    return val, d1, d2


def hermite(t: np.ndarray, p: np.ndarray, v: np.ndarray, a: np.ndarray | None, tq: np.ndarray):
    """(values, first, second derivatives) at tq: quintic with accelerations, else cubic."""
    if a is not None:
        return quintic_hermite(t, p, v, a, tq)
    sp = CubicHermiteSpline(t, p, v, axis=0)
    return sp(tq), sp(tq, 1), sp(tq, 2)
