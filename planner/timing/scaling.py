"""Uniform time scaling of a trajectory: X(t / lambda) lasts lambda times as long, with
velocities / lambda, accelerations / lambda^2 and jerks / lambda^3."""

from __future__ import annotations

import numpy as np

from planner.errors import InputError
from planner.timing.trajectory import Trajectory


class StretchedPiece:
    """A timed piece played ``lam`` >= 1 times slower."""

    def __init__(self, inner, lam: float):
        self.inner, self.lam = inner, float(lam)
        self.piece = inner.piece
        self.duration = inner.duration * self.lam
        g = getattr(inner, "tgrid", None)
        self.tgrid = None if g is None else g * self.lam

    def evaluate(self, tau):
        X, V, A, J, seg = self.inner.evaluate(np.asarray(tau, dtype=float) / self.lam)
        return X, V / self.lam, A / self.lam ** 2, None if J is None else J / self.lam ** 3, seg


def stretch(traj: Trajectory, duration: float) -> Trajectory:
    """``traj`` slowed down uniformly to last ``duration`` [s]; an InputError when that is
    shorter than it already is (a time-optimal trajectory cannot be made faster)."""
    if not duration > 0:
        raise InputError("duration", "", f"must be > 0 s, got {duration}")
    if duration < traj.duration * (1 - 1e-9):
        raise InputError("duration", "", f"{duration:g} s is shorter than the fastest {traj.method} "
                         f"trajectory ({traj.duration:.3f} s) within the limits")
    lam = duration / traj.duration
    return Trajectory(traj.robot, traj.method, [StretchedPiece(p, lam) for p in traj.pieces], traj.payloads,
                      traj.limits, dict(traj.info, stretched=lam))
