"""Motion profiles from the transcription's discrete states (thesis 6.4.1.2): one clamped
cubic spline per state coordinate through the N states (zero velocity at both ends,
Eq. 6.39), C2 in between (Eq. 6.38), via scipy's ``CubicSpline(bc_type="clamped")``."""

from __future__ import annotations

import numpy as np
from scipy.interpolate import CubicSpline

from planner.planning.path import Path


def motion_profile(states: np.ndarray, times: np.ndarray, rate: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Sample the clamped splines through ``states`` (N, d) at ``times`` (N,) [s],
    strictly increasing, every ``1 / rate`` seconds from the first time to the last (the
    last time included). Returns (t (K,), positions (K, d), velocities (K, d)); the
    velocities are the splines' derivatives (zero at both ends)."""
    X = np.asarray(states, dtype=float)
    t = np.asarray(times, dtype=float)
    if X.ndim != 2 or t.shape != (X.shape[0],) or X.shape[0] < 2:
        raise ValueError(f"expected states (N, d) and times (N,) with N >= 2, got {X.shape} and {t.shape}")
    if not np.all(np.diff(t) > 0):
        raise ValueError("times must increase strictly")
    if not rate > 0:
        raise ValueError(f"rate must be > 0, got {rate}")
    spline = CubicSpline(t, X, axis=0, bc_type="clamped")
    ts = np.arange(t[0], t[-1], 1.0 / rate)
    if len(ts) == 0 or ts[-1] < t[-1]:
        ts = np.r_[ts, t[-1]]
    return ts, spline(ts), spline(ts, 1)


def path_profile(path: Path, total_time: float | None = None, rate: float = 20.0):
    """The motion profile of a transcription path: its states (platform position, base x,
    y) at equally spaced times over ``total_time`` (default: the path's own step times
    ``extra["dt"] * (N - 1)``). Returns (t, positions (K, 3 + 2p), velocities)."""
    X = np.array([np.r_[np.asarray(s.platform, dtype=float)[:3], np.asarray(s.bases, dtype=float)[:, :2].ravel()]
                  for s in path.states])
    N = len(X)
    if total_time is None:
        total_time = float(path.extra.get("dt", 1.0)) * (N - 1)
    return motion_profile(X, np.linspace(0.0, float(total_time), N), rate)
