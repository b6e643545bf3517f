"""Jerk-limited timing with ruckig: state-to-state segments between the planned states,
chained, and an online mode that streams setpoints at a controller rate.

Offline (``ruckig_trajectory``). The pip build of ruckig computes state-to-state motions
only (intermediate way-points are a Ruckig Pro feature that needs its cloud service), so
the trajectory is a chain of segments, one per planned straight edge, each from rest to
rest: the robot stops at every planned state. Within a segment all configuration
coordinates move with ruckig's *phase synchronization* (every coordinate follows the same
normalised profile sigma(t) in [0, 1]), so the motion is exactly the planned straight edge
X0 + sigma (X1 - X0) - the edge the planner validated. Aligned diff-drive bases turn on the
spot to the edge's heading first (a segment where only their yaws move, see
:func:`planner.timing.geometric.polyline_path`).

Limits. Along an edge every joint is a function of sigma: a cable's rate is
``l' sigma_dot``, its acceleration ``l' sigma_ddot + l'' sigma_dot^2`` and its jerk
``l' sigma_dddot + 3 l'' sigma_dot sigma_ddot + l''' sigma_dot^3``. With g1, g2, g3 the largest
|l'|, |l''|, |l'''| on the edge (65 samples), the bounds on sigma's velocity, acceleration and
jerk are chosen so that these sums stay within the cable limits (the base speed, yaw rate
and their derivatives are linear in sigma's); ruckig then gets per-coordinate limits
``sigma_limit * |X1_k - X0_k|``. The result is checked densely and recomputed with
tightened limits if a joint still exceeds its own.

Online (:class:`OnlineStreamer`). From the current state (position, velocity,
acceleration: any, not necessarily at rest) towards a list of target configurations, one
``Ruckig.update`` per control period (``1 / rate``), with the limits of the straight edge
from the current position to the target; each target is reached at rest before the next.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np
from ruckig import InputParameter, OutputParameter, Result, Ruckig, Synchronization, Trajectory as RTrajectory

from planner.errors import InputError
from planner.model.robot import Robot
from planner.timing.geometric import GeometricPath
from planner.timing.joint_space import joint_vector
from planner.timing.limits import JointLimits
from planner.timing.report import TimingReport, limit_use
from planner.timing.trajectory import RuckigTimedPiece, Trajectory

#: samples of sigma per edge for the derivative bounds
EDGE_SAMPLES = 65
REFINE = 5


@dataclass(frozen=True)
class SigmaLimits:
    """Bounds on the normalised edge profile sigma(t): velocity [1/s], acceleration [1/s^2],
    jerk [1/s^3]."""

    v: float
    a: float
    j: float


def _edge_derivatives(robot: Robot, X0: np.ndarray, X1: np.ndarray):
    """Largest |dJ/dsigma|, |d2J/dsigma2|, |d3J/dsigma3| per joint (m + 3 p,) along the edge."""
    sig = np.linspace(0.0, 1.0, EDGE_SAMPLES)
    D = X1 - X0
    X = X0 + sig[:, None] * D
    _, d1, d2 = joint_vector(robot, X, np.broadcast_to(D, X.shape), np.zeros_like(X))
    d3 = np.gradient(d2, sig, axis=0)
    return np.abs(d1).max(axis=0), np.abs(d2).max(axis=0), np.abs(d3).max(axis=0)


def sigma_limits(robot: Robot, limits: JointLimits, X0: np.ndarray, X1: np.ndarray) -> SigmaLimits:
    """Bounds on sigma keeping every joint within its limits along the edge X0 -> X1."""
    m, p = robot.m, robot.p
    g1, g2, g3 = _edge_derivatives(robot, X0, X1)
    n = len(robot.platform.model.pose_coords)
    D = (X1 - X0)[n:].reshape(p, 3)
    # per "joint": cables, base horizontal norms, yaws
    G1 = np.concatenate([g1[:m], np.hypot(D[:, 0], D[:, 1]), np.abs(D[:, 2])])
    G2 = np.concatenate([g2[:m], np.zeros(2 * p)])
    G3 = np.concatenate([g3[:m], np.zeros(2 * p)])
    V = np.concatenate([limits.cable_speed, limits.base_speed, limits.yaw_rate])
    A = np.concatenate([limits.cable_accel, limits.base_accel, limits.yaw_accel])
    J = np.concatenate([limits.cable_jerk, limits.base_jerk, limits.yaw_jerk])
    mv = G1 > 1e-12
    if not np.any(mv):
        raise InputError("path", "", "an edge of zero length")
    if np.any(mv & ~(V > 0)):
        k = int(np.where(mv & ~(V > 0))[0][0])
        raise InputError("path", "", f"a joint with a zero limit must move on an edge (joint {k})")
    v = float(np.min(V[mv] / G1[mv]))
    # room for the curvature terms: keep l'' v^2 <= a / 2 and l''' v^3 <= j / 4
    c2, c3 = mv & (G2 > 1e-12), mv & (G3 > 1e-12)
    if np.any(c2):
        v = min(v, float(np.min(np.sqrt(0.5 * A[c2] / G2[c2]))))
    if np.any(c3):
        v = min(v, float(np.min(np.cbrt(0.25 * J[c3] / G3[c3]))))
    a = float(np.min((A[mv] - G2[mv] * v * v) / G1[mv]))
    for _ in range(30):
        jj = float(np.min((J[mv] - 3 * G2[mv] * v * a - G3[mv] * v ** 3) / G1[mv]))
        if jj > 0.2 * float(np.min(J[mv] / G1[mv])):
            return SigmaLimits(v, a, jj)
        v *= 0.8
        a *= 0.8
    return SigmaLimits(v, a, max(jj, 1e-6))


def edge_trajectory(X0: np.ndarray, X1: np.ndarray, sl: SigmaLimits, otg: Ruckig | None = None) -> RTrajectory:
    """Phase-synchronised rest-to-rest ruckig trajectory X0 -> X1 with per-coordinate limits
    sigma_limit * |X1 - X0|."""
    d = len(X0)
    otg = Ruckig(d) if otg is None else otg
    inp = InputParameter(d)
    D = np.abs(X1 - X0)
    scale = np.where(D > 1e-12, D, 1.0)
    inp.current_position = X0.tolist()
    inp.target_position = X1.tolist()
    inp.current_velocity = [0.0] * d
    inp.current_acceleration = [0.0] * d
    inp.target_velocity = [0.0] * d
    inp.target_acceleration = [0.0] * d
    inp.max_velocity = (sl.v * scale).tolist()
    inp.max_acceleration = (sl.a * scale).tolist()
    inp.max_jerk = (sl.j * scale).tolist()
    inp.synchronization = Synchronization.Phase
    traj = RTrajectory(d)
    res = otg.calculate(inp, traj)
    if res not in (Result.Working, Result.Finished):
        raise InputError("path", "", f"ruckig could not compute an edge ({res})")
    return traj


def ruckig_trajectory(geo: GeometricPath, limits: JointLimits, payloads: list[float],
                      duration: float | None = None) -> tuple[Trajectory, TimingReport]:
    """The chained rest-to-rest ruckig trajectory along the straight pieces of ``geo``
    (from :func:`planner.timing.geometric.polyline_path`); with ``duration`` slowed down
    uniformly in time."""
    robot = geo.robot
    t0 = time.perf_counter()
    d = geo.pieces[0].X.shape[1]
    otg = Ruckig(d)
    timed = []
    calc = []
    for piece in geo.pieces:
        X0, X1 = piece.X[0], piece.X[-1]
        sl = sigma_limits(robot, limits, X0, X1)
        for _ in range(REFINE):
            c0 = time.perf_counter()
            tr = edge_trajectory(X0, X1, sl, otg)
            calc.append(time.perf_counter() - c0)
            tp = RuckigTimedPiece(piece, tr, d)
            one = Trajectory(robot, "ruckig", [tp], payloads, limits)
            v, a, j = limit_use(robot, limits, one.evaluate(one.dense_times(min_per_piece=200, max_per_piece=2000)),
                                with_jerk=True)
            worst = max(v.ratio, a.ratio, j.ratio)
            if worst <= 1.0 + 1e-3:
                break
            sl = SigmaLimits(sl.v * min(1.0, 0.999 / v.ratio), sl.a * min(1.0, 0.999 / a.ratio),
                             sl.j * min(1.0, 0.999 / j.ratio))
        timed.append(tp)
    compute = time.perf_counter() - t0
    traj = Trajectory(robot, "ruckig", timed, payloads, limits,
                      info={"segment_calc_median_s": float(np.median(calc)) if calc else 0.0})
    notes = [f"{len(timed)} rest-to-rest state-to-state segments (phase synchronised straight edges); "
             f"median ruckig calculation {1e6 * np.median(calc):.1f} us"]
    if duration is not None:
        from planner.timing.scaling import stretch

        traj = stretch(traj, duration)
        notes.append(f"slowed down uniformly to the requested {duration:g} s")
    v, a, j = limit_use(robot, limits, traj.evaluate(traj.dense_times(min_per_piece=200)), with_jerk=True)
    return traj, TimingReport("ruckig", traj.duration, v, a, j, compute, len(timed), notes)


class OnlineStreamer:
    """Online ruckig: setpoints every ``1 / rate`` s from the current state to each target
    configuration in turn (see the module docstring). ``update_times`` collects the
    duration [s] of every ``Ruckig.update`` call."""

    def __init__(self, robot: Robot, limits: JointLimits, rate: float = 100.0):
        if not rate > 0:
            raise InputError("rate", "", f"must be > 0 Hz, got {rate}")
        self.robot, self.limits, self.rate = robot, limits, float(rate)
        self.d = len(robot.platform.model.pose_coords) + 3 * robot.p
        self.otg = Ruckig(self.d, 1.0 / self.rate)
        self.update_times: list[float] = []

    def stream(self, targets, start=None, max_steps: int = 10_000_000):
        """Yield (t, X, dX, ddX) setpoints; ``start`` = (X, dX, ddX) or None (at rest at the
        first target, which is then skipped)."""
        targets = [np.asarray(x, dtype=float) for x in targets]
        if start is None:
            X, V, A = targets[0], np.zeros(self.d), np.zeros(self.d)
            targets = targets[1:]
        else:
            X, V, A = (np.asarray(v, dtype=float) for v in start)
        inp = InputParameter(self.d)
        out = OutputParameter(self.d)
        inp.current_position, inp.current_velocity, inp.current_acceleration = X.tolist(), V.tolist(), A.tolist()
        inp.synchronization = Synchronization.Phase
        t = 0.0
        yield t, X.copy(), V.copy(), A.copy()
        steps = 0
        for target in targets:
            cur = np.array(inp.current_position)
            sl = sigma_limits(self.robot, self.limits, cur, target)
            D = np.abs(target - cur)
            scale = np.where(D > 1e-12, D, 1.0)
            inp.target_position = target.tolist()
            inp.target_velocity = [0.0] * self.d
            inp.target_acceleration = [0.0] * self.d
            inp.max_velocity = (sl.v * scale).tolist()
            inp.max_acceleration = (sl.a * scale).tolist()
            inp.max_jerk = (sl.j * scale).tolist()
            while True:
                c0 = time.perf_counter()
                res = self.otg.update(inp, out)
                self.update_times.append(time.perf_counter() - c0)
                if res not in (Result.Working, Result.Finished):
                    raise InputError("ruckig", "", f"online update failed ({res})")
                t += 1.0 / self.rate
                yield t, np.array(out.new_position), np.array(out.new_velocity), np.array(out.new_acceleration)
                out.pass_to_input(inp)
                steps += 1
                if res == Result.Finished or steps >= max_steps:
                    break
