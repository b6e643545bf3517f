"""Timed trajectories: pieces of a geometric path (each from rest to rest) laid end to end
in time, evaluated at any times.

Each timed piece maps local time tau in [0, duration] to configurations X and their time
derivatives; :class:`Trajectory` concatenates them. Three kinds:

* :class:`PathTimedPiece` - a path-parameter profile on the piece's curve X(s): grid
  s_i with path speeds sd_i and constant path acceleration between grid points (toppra's
  ``ParametrizeConstAccel``); ``dX = X' sd``, ``ddX = X' sdd + X'' sd^2``,
  ``dddX = X''' sd^3 + 3 X'' sd sdd``;
* :class:`CubicTimedPiece` - a clamped cubic spline in time through knot configurations
  (thesis 6.4.1.2; the samples come from
  :func:`planner.planning.transcription.profile.motion_profile`);
* :class:`RuckigTimedPiece` - a ruckig state-to-state trajectory of the configuration
  coordinates.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from scipy.interpolate import CubicSpline

from planner.model.robot import Robot
from planner.timing.geometric import Piece


@dataclass
class State:
    """Samples: times t (K,) [s]; configurations X (K, d) and their first, second and third
    time derivatives (dddX None when unknown); segment (K,) and payload (K,) [kg]."""

    t: np.ndarray
    X: np.ndarray
    dX: np.ndarray
    ddX: np.ndarray
    dddX: np.ndarray | None
    segment: np.ndarray
    payload: np.ndarray


class PathTimedPiece:
    """A piece timed by path speeds ``sd`` (N+1,) at grid points ``grid`` (N+1,) of s."""

    def __init__(self, piece: Piece, grid: np.ndarray, sd: np.ndarray):
        self.piece = piece
        self.grid = np.asarray(grid, dtype=float)
        self.sd = np.maximum(np.asarray(sd, dtype=float), 0.0)
        ds = np.diff(self.grid)
        x = self.sd ** 2
        self.u = (x[1:] - x[:-1]) / (2.0 * ds)
        vs = self.sd[1:] + self.sd[:-1]
        if np.any(vs <= 0):
            raise ValueError("path speed zero on a whole grid interval: the piece cannot be traversed")
        self.dt = 2.0 * ds / vs
        self.tgrid = np.concatenate([[0.0], np.cumsum(self.dt)])
        self.duration = float(self.tgrid[-1])

    def times_at(self, s) -> np.ndarray:
        """Local times (K,) [s] at which the path parameter reaches s (K,) [m] (inverse of
        :meth:`path_state`: s = s_i + sd_i r + u_i r^2 / 2 on grid interval i)."""
        s = np.clip(np.asarray(s, dtype=float), self.grid[0], self.grid[-1])
        i = np.clip(np.searchsorted(self.grid, s, side="right") - 1, 0, len(self.dt) - 1)
        ds, v, u = s - self.grid[i], self.sd[i], self.u[i]
        disc = np.sqrt(np.maximum(v * v + 2.0 * u * ds, 0.0))
        with np.errstate(divide="ignore", invalid="ignore"):
            r = np.where(np.abs(u) > 1e-12, 2.0 * ds / (v + disc), ds / np.where(v > 0, v, np.inf))
        r = np.where(np.isfinite(r), r, 0.0)
        return self.tgrid[i] + np.clip(r, 0.0, self.dt[i])

    def path_state(self, tau):
        """(s, sd, sdd) at local times tau (K,)."""
        tau = np.clip(np.asarray(tau, dtype=float), 0.0, self.duration)
        i = np.clip(np.searchsorted(self.tgrid, tau, side="right") - 1, 0, len(self.dt) - 1)
        r = tau - self.tgrid[i]
        s = self.grid[i] + self.sd[i] * r + 0.5 * self.u[i] * r * r
        sd = np.maximum(self.sd[i] + self.u[i] * r, 0.0)
        return np.clip(s, self.grid[0], self.grid[-1]), sd, self.u[i]

    def evaluate(self, tau):
        s, sd, sdd = self.path_state(tau)
        d1, d2, d3 = self.piece(s, 1), self.piece(s, 2), self.piece(s, 3)
        X = self.piece(s, 0)
        dX = d1 * sd[:, None]
        ddX = d1 * sdd[:, None] + d2 * (sd * sd)[:, None]
        dddX = d3 * (sd ** 3)[:, None] + 3.0 * d2 * (sd * sdd)[:, None]
        return X, dX, ddX, dddX, self.piece.segment_at(s)


class CubicTimedPiece:
    """A clamped cubic spline in time through knots ``X`` (k, d) at ``times`` (k,) from 0
    (zero velocity at both ends), the curve of
    :func:`planner.planning.transcription.profile.motion_profile`."""

    def __init__(self, piece: Piece, times: np.ndarray, X: np.ndarray, segment: np.ndarray):
        self.piece = piece
        self.times = np.asarray(times, dtype=float)
        self.X = np.asarray(X, dtype=float)
        self.segment = np.asarray(segment)
        self.spline = CubicSpline(self.times, self.X, axis=0, bc_type="clamped")
        self.duration = float(self.times[-1])

    def profile(self, rate: float):
        """(t, positions, velocities) every 1/rate s through the project's motion_profile."""
        from planner.planning.transcription.profile import motion_profile

        return motion_profile(self.X, self.times, rate)

    def evaluate(self, tau):
        tau = np.clip(np.asarray(tau, dtype=float), 0.0, self.duration)
        i = np.clip(np.searchsorted(self.times, tau, side="left"), 1, len(self.times) - 1)
        return (self.spline(tau), self.spline(tau, 1), self.spline(tau, 2), self.spline(tau, 3), self.segment[i])


class RuckigTimedPiece:
    """A ruckig trajectory (``ruckig.Trajectory``) of the d configuration coordinates."""

    def __init__(self, piece: Piece, traj, d: int):
        self.piece = piece
        self.traj = traj
        self.d = d
        self.duration = float(traj.duration)

    def _at(self, tau):
        tau = np.clip(np.asarray(tau, dtype=float), 0.0, self.duration)
        X = np.empty((len(tau), self.d))
        V = np.empty_like(X)
        A = np.empty_like(X)
        at = self.traj.at_time
        for k, t in enumerate(tau):
            p, v, a = at(float(t))
            X[k], V[k], A[k] = p, v, a
        return X, V, A

    def evaluate(self, tau):
        tau = np.asarray(tau, dtype=float)
        X, V, A = self._at(tau)
        h = 1e-5
        Ap = self._at(np.minimum(tau + h, self.duration))[2]
        Am = self._at(np.maximum(tau - h, 0.0))[2]
        span = np.minimum(tau + h, self.duration) - np.maximum(tau - h, 0.0)
        J = (Ap - Am) / np.where(span > 0, span, 1.0)[:, None]
        seg = np.full(len(tau), self.piece.segment[-1])
        return X, V, A, J, seg


@dataclass
class Trajectory:
    """Timed pieces end to end (each starts and ends at rest). ``method`` names the
    parametrization; ``limits`` the :class:`planner.timing.limits.JointLimits` used."""

    robot: Robot
    method: str
    pieces: list
    payloads: list[float]
    limits: object = None
    info: dict = field(default_factory=dict)

    def __post_init__(self):
        self.starts = np.concatenate([[0.0], np.cumsum([p.duration for p in self.pieces])])

    @property
    def duration(self) -> float:
        return float(self.starts[-1])

    def evaluate(self, t) -> State:
        """Configurations and derivatives at times t (K,) [s] (clipped to the duration)."""
        t = np.atleast_1d(np.asarray(t, dtype=float))
        K = len(t)
        d = self.pieces[0].piece.X.shape[1]
        X, dX, ddX, dddX = (np.zeros((K, d)) for _ in range(4))
        seg = np.zeros(K, dtype=int)
        tc = np.clip(t, 0.0, self.duration)
        idx = np.clip(np.searchsorted(self.starts, tc, side="right") - 1, 0, len(self.pieces) - 1)
        for k in np.unique(idx):
            sel = np.where(idx == k)[0]
            x, v, a, j, g = self.pieces[k].evaluate(tc[sel] - self.starts[k])
            X[sel], dX[sel], ddX[sel] = x, v, a
            dddX[sel] = j if j is not None else np.nan
            seg[sel] = g
        pay = np.asarray(self.payloads, dtype=float)[seg]
        return State(t, X, dX, ddX, dddX, seg, pay)

    def sample_times(self, rate: float) -> np.ndarray:
        """Times every 1/rate s from 0, the end included."""
        T = self.duration
        ts = np.arange(0.0, T, 1.0 / rate)
        if len(ts) == 0 or ts[-1] < T - 1e-12:
            ts = np.r_[ts, T]
        return ts

    def dense_times(self, dt: float = 0.002, min_per_piece: int = 400, max_per_piece: int = 200_000) -> np.ndarray:
        """Times for checking limits: per piece uniformly every ``dt`` s (between
        ``min_per_piece`` and ``max_per_piece`` samples) plus the piece's own grid points
        and the midpoints between them. The cap is high enough that a long piece is still
        checked every ``dt`` (with a cap of 5,000 a 100 s piece was checked every 20 ms and
        a 6 ms wide yaw-acceleration peak 4 % over its limit reached the exported file).
        Grid times come with a time 0.1 us before each (the other side of an acceleration
        jump), and path-timed pieces with the times of their curve's knots (where the
        spline's second derivative has kinks: a 100 Hz sample at one of mopick_iterative's
        stop-and-turn export was 0.12 % over a cable's acceleration limit that no dense
        time showed)."""
        parts = [[self.duration]]
        for k, p in enumerate(self.pieces):
            n = int(np.clip(np.ceil(p.duration / dt), min_per_piece, max_per_piece))
            parts.append(self.starts[k] + np.linspace(0.0, p.duration, n + 1))
            g = getattr(p, "tgrid", None)
            if g is None:
                g = getattr(p, "times", None)
            if g is not None:
                parts.append(self.starts[k] + g)
                parts.append(self.starts[k] + 0.5 * (g[1:] + g[:-1]))
                # just before each grid time: the acceleration jumps there (toppra's path
                # acceleration is constant per interval) and a grid time shows only the
                # interval after it, while a 100 Hz sample may land just before it
                parts.append(self.starts[k] + g[1:] - np.minimum(1e-7, 0.25 * np.diff(g)))
            if hasattr(p, "times_at"):  # the curve's knots: its acceleration has kinks there
                parts.append(self.starts[k] + p.times_at(p.piece.knots()))
        return np.unique(np.concatenate(parts))
