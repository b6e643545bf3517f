"""The thesis' baseline (6.4.1.2): per rest-to-rest piece, one clamped cubic spline per
configuration coordinate through the piece's knot configurations (zero velocity at both
ends, C2 in between), at times proportional to the path parameter s, over a total time.

The curve and its samples are those of
:func:`planner.planning.transcription.profile.motion_profile` (the knots and times are
handed to it; :class:`planner.timing.trajectory.CubicTimedPiece` evaluates the same clamped
spline at any time, derivatives included).

Duration: velocities scale with 1/T and accelerations with 1/T^2 when a spline's times are
scaled by T, so each piece's shortest feasible time is ``T_min = max(r_v, sqrt(r_a))`` with
r_v, r_a its largest velocity and acceleration ratios at T = 1 s. Without a total time
every piece gets its T_min (the fastest cubic within the limits); with a total time D the
pieces share it in proportion to T_min. A D below the sum of the T_min gives a trajectory
over the limits: the report says so (and the verifier rejects it).
"""

from __future__ import annotations

import time

import numpy as np

from planner.errors import InputError
from planner.timing.geometric import GeometricPath, Piece
from planner.timing.limits import JointLimits
from planner.timing.report import TimingReport, limit_use
from planner.timing.trajectory import CubicTimedPiece, Trajectory


def piece_knots(piece: Piece) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(s (k,), X (k, d), segment (k,)) knots of a piece: its own knots and the heading
    samples of aligned bases, X from the piece's curve."""
    s = piece.knots()
    keep = np.concatenate([[True], np.diff(s) > 1e-9 * max(piece.length, 1e-12)])
    s = s[keep]
    s[-1] = piece.length
    return s, piece(s), piece.segment_at(s)


def cubic_piece(piece: Piece, duration: float) -> CubicTimedPiece:
    """The clamped cubic of a piece over ``duration`` [s]."""
    s, X, g = piece_knots(piece)
    return CubicTimedPiece(piece, s / piece.length * duration, X, g)


def min_duration(robot, piece: Piece, limits: JointLimits) -> float:
    """Shortest time [s] of the piece's clamped cubic within the velocity and acceleration
    limits (see the module docstring)."""
    unit = cubic_piece(piece, 1.0)
    tr = Trajectory(robot, "cubic", [unit], [piece.payload] * (int(piece.segment.max()) + 1), limits)
    v, a, _ = limit_use(robot, limits, tr.evaluate(tr.dense_times(dt=1e-3, min_per_piece=1000, max_per_piece=4000)))
    return max(v.ratio, np.sqrt(a.ratio), 1e-6)


def cubic_trajectory(geo: GeometricPath, limits: JointLimits, payloads: list[float],
                     duration: float | None = None) -> tuple[Trajectory, TimingReport]:
    """Clamped cubic splines through every piece of ``geo`` (see the module docstring)."""
    if duration is not None and not duration > 0:
        raise InputError("duration", "", f"must be > 0 s, got {duration}")
    robot = geo.robot
    t0 = time.perf_counter()
    tmin = np.array([min_duration(robot, p, limits) for p in geo.pieces])
    notes = [f"fastest cubic within the limits: {tmin.sum():.3f} s"]
    if duration is None:
        T = tmin * (1.0 + 1e-6)
    else:
        T = duration * tmin / tmin.sum()
        if duration < tmin.sum():
            notes.append(f"the requested {duration:g} s is shorter than {tmin.sum():.3f} s: the limits are exceeded")
    pieces = [cubic_piece(p, float(Tk)) for p, Tk in zip(geo.pieces, T)]
    compute = time.perf_counter() - t0
    traj = Trajectory(robot, "cubic", pieces, payloads, limits, info={"min_duration": float(tmin.sum())})
    v, a, _ = limit_use(robot, limits, traj.evaluate(traj.dense_times()))
    return traj, TimingReport("cubic", traj.duration, v, a, None, compute, len(pieces), notes)
