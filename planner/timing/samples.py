"""Samples of a timed trajectory at a controller rate, with everything a controller needs:
configurations and rates, cable lengths, speeds and tensions, base wheel speeds, winch
angles and the capacity margin.

Tensions come from the project's tension distribution (the batched compiled TDA,
:meth:`planner.tensions.evaluator.TdaEvaluator.batch`, base conditions included) at each sample, for the wrench the cables must supply there: the weight of platform and payload of
the sample's segment plus the inertial term of the platform's acceleration
(:func:`planner.timing.dynamics.required_wrenches`); NaN where no tensions exist (the
sample is then reported by the verifier). The margin is the capacity margin of the
scenario's required wrench set (static weight and payload with ``rws_box``) by the fast
evaluator, batched.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from planner.scenario.model import Scenario
from planner.tensions.evaluator import tda_evaluator
from planner.timing.dynamics import required_wrenches, static_wrench6
from planner.timing.joint_space import base_kinematics, cable_kinematics, unpack, winch_angles
from planner.timing.trajectory import Trajectory
from planner.wrench.fast_margin import evaluator


@dataclass
class TrajectorySamples:
    """Samples (K,) of a trajectory, SI units, world frame.

    ``t`` [s]; ``platform``, ``platform_rate``, ``platform_accel`` (K, n_pose); ``bases``,
    ``base_rate``, ``base_accel`` (K, p, 3) [x, y, yaw] and derivatives; ``cable_length``,
    ``cable_speed``, ``cable_accel``, ``tension`` (K, m); ``wheels`` (K, p, 2) [left, right]
    rad/s (NaN where not a diff-drive base with wheel data); ``winch`` (K, m) rad (NaN
    without drum radius); ``margin`` (K,); ``segment`` (K,) int; ``payload`` (K,) kg;
    ``tda_feasible`` (K,) bool."""

    t: np.ndarray
    platform: np.ndarray
    platform_rate: np.ndarray
    platform_accel: np.ndarray
    bases: np.ndarray
    base_rate: np.ndarray
    base_accel: np.ndarray
    cable_length: np.ndarray
    cable_speed: np.ndarray
    cable_accel: np.ndarray
    tension: np.ndarray
    wheels: np.ndarray
    winch: np.ndarray
    margin: np.ndarray
    segment: np.ndarray
    payload: np.ndarray
    tda_feasible: np.ndarray

    def __len__(self) -> int:
        return len(self.t)


def tensions_along(scenario: Scenario, X: np.ndarray, w: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """TDA tensions (K, m) for configurations X (K, d) and required wrenches w (K, n), and
    a (K,) feasibility mask (infeasible rows NaN): the batched compiled TDA, in parallel."""
    robot = scenario.robot
    n_pose = len(robot.platform.model.pose_coords)
    P, B = unpack(X, n_pose)
    return tda_evaluator(robot).batch(P, B, w)


def margins_along(scenario: Scenario, X: np.ndarray, payload: np.ndarray) -> np.ndarray:
    """Capacity margins (K,) of the scenario's required wrench set (static weight and
    payload, box ``rws_box``), fast evaluator batch."""
    import itertools

    robot = scenario.robot
    n_pose = len(robot.platform.model.pose_coords)
    P, B = unpack(X, n_pose)
    w0 = static_wrench6(robot, X, payload)[:, robot.arrays.wrench_rows]
    hw = np.abs(np.asarray(scenario.planning.rws_box, dtype=float))[robot.arrays.wrench_rows]
    corners = np.array(list(itertools.product(*[(-v, v) if v > 0 else (0.0,) for v in hw])))
    rws = w0[:, None, :] + corners[None, :, :]
    return evaluator(robot).batch(np.ascontiguousarray(P), np.ascontiguousarray(B), rws)


def sample_trajectory(scenario: Scenario, traj: Trajectory, rate: float = 100.0, times=None,
                      with_statics: bool = True) -> TrajectorySamples:
    """The trajectory every ``1 / rate`` s (the end included), or at ``times``."""
    robot = scenario.robot
    t = traj.sample_times(rate) if times is None else np.asarray(times, dtype=float)
    st = traj.evaluate(t)
    n_pose = len(robot.platform.model.pose_coords)
    P, B = unpack(st.X, n_pose)
    dP, dB = unpack(st.dX, n_pose)
    ddP, ddB = unpack(st.ddX, n_pose)
    ck = cable_kinematics(robot, st.X, st.dX, st.ddX)
    bk = base_kinematics(robot, B, dB, ddB)
    K = len(t)
    if with_statics:
        w = required_wrenches(robot, st.X, st.dX, st.ddX, st.payload)
        T, ok = tensions_along(scenario, st.X, w)
        mu = margins_along(scenario, st.X, st.payload)
    else:
        T, ok, mu = np.full((K, robot.m), np.nan), np.zeros(K, dtype=bool), np.full(K, np.nan)
    return TrajectorySamples(t, P.copy(), dP.copy(), ddP.copy(), B.copy(), dB.copy(), ddB.copy(),
                             ck.length, ck.rate, ck.accel, T, bk.wheels, winch_angles(robot, ck.length),
                             mu, st.segment.astype(int), st.payload, ok)
