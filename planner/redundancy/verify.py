"""Independent check of a schedule against every constraint of Eq. 6.10, with the project's
own evaluators rather than the batch code that produced it:

* mu at every path point from the single-configuration compiled evaluator, or with
  ``reference=True`` from the reference hyperplane shifting method
  :func:`planner.wrench.capacity_margin.capacity_margin`, of a required wrench built by
  :func:`planner.statics.required_wrench.static_wrench_kernel` (gravity plus the
  d'Alembert force of the platform's acceleration as an external wrench);
* nu at every path point from :func:`planner.kinematics.twist_margin` (bases moving within
  their limits), when ``twists=True`` (17 ms a point for FASTKIT);
* the cable rates of the actual schedule from the first-order model
  :meth:`planner.kinematics.FirstOrderModel.cable_rates` (platform twist and the base
  joint velocity of each adjacent step), the base velocity bound, the rho bounds and
  ``rho_1 = rho_min``, the cable lengths from :func:`planner.statics.geometry.cable_geometry`;
* collisions with the scenario's obstacles (:class:`planner.collision.world.CollisionWorld`),
  reported but not a constraint of Eq. 6.10 (``collision_free``).
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass, field

import numpy as np

from planner.kinematics import first_order_model, required_twist_set, twist_margin
from planner.model.config import Configuration
from planner.redundancy.task import RedundancyTask, platform_rotation
from planner.statics.geometry import cable_geometry
from planner.statics.required_wrench import static_wrench_kernel
from planner.wrench.capacity_margin import capacity_margin
from planner.wrench.fast_margin import evaluator

TOL = 1e-9


@dataclass
class ScheduleCheck:
    """Per-point values of one schedule: ``mu`` (k2,), ``nu`` (k2,) (NaN when not
    computed), ``cable_rate`` (k2,) largest |l_dot| over the cables and both adjacent steps
    [m/s], ``lengths_ok`` (k2,); ``rho_dot`` (k2 - 1,) [m/s]; ``f2`` (Eq. 6.2);
    ``violations`` human-readable failures (empty when every constraint holds);
    ``contacts`` (point index, contact) pairs found by the collision check."""

    mu: np.ndarray
    nu: np.ndarray
    cable_rate: np.ndarray
    lengths_ok: np.ndarray
    rho_dot: np.ndarray
    f2: float
    violations: list[str] = field(default_factory=list)
    contacts: list[tuple[int, str]] = field(default_factory=list)

    @property
    def ok(self) -> bool:
        return not self.violations

    @property
    def collision_free(self) -> bool:
        return not self.contacts


def twist_of(task: RedundancyTask, vel: np.ndarray) -> np.ndarray:
    """Platform twist (n,) in the model's components for a linear velocity (3,), no rotation."""
    return np.concatenate([vel, np.zeros(3)])[np.asarray(task.robot.arrays.wrench_rows)]


def rws_at(task: RedundancyTask, pose: np.ndarray, acc: np.ndarray, mass: float) -> np.ndarray:
    """RWS vertices (q, n) at one point from the statics kernel: weight of ``mass`` and the
    d'Alembert wrench ``-m a`` (at the com) as the external wrench."""
    robot = task.robot
    rG = platform_rotation(task) @ np.asarray(robot.platform.com, dtype=float)
    f = -mass * np.asarray(acc, dtype=float)
    ext = np.concatenate([f, np.cross(rG, f)])
    w = static_wrench_kernel(robot.platform.model.code, np.asarray(pose, dtype=float),
                             np.asarray(robot.platform.com, dtype=float), float(mass), robot.gravity, ext)
    w = w[np.asarray(robot.arrays.wrench_rows)]
    if task.rws_box is None:
        return w[None, :]
    axes = [(-v, v) if v > 0 else (0.0,) for v in task.rws_box]
    return w + np.array(list(itertools.product(*axes)))


def check_schedule(task: RedundancyTask, t1: float, t2: float, beta, reference: bool = False,
                   twists: bool = True, collisions: bool = True) -> ScheduleCheck:
    """Check the schedule ``beta`` (k2,) [m] for segment times ``t1``, ``t2`` [s]."""
    robot = task.robot
    beta = np.asarray(beta, dtype=float)
    k2 = task.k2
    viol: list[str] = []
    if beta.shape != (k2,):
        raise ValueError(f"beta must have {k2} entries, got {beta.shape}")
    lo, hi = task.rho_bounds
    if abs(beta[0] - lo) > TOL:
        viol.append(f"rho_1 = {beta[0]:.6f} m, not rho_min = {lo} m (Eq. 6.8)")
    if np.any(beta < lo - TOL) or np.any(beta > hi + TOL):
        viol.append(f"rho outside [{lo}, {hi}] m (Eq. 6.6)")
    if not (0 < t1 <= task.t_max[0] + TOL and 0 < t2 <= task.t_max[1] + TOL):
        viol.append(f"times ({t1}, {t2}) s outside (0, t_max] (Eq. 6.9)")
    dt = task.dt(t1, t2)
    rho_dot = np.diff(beta) / dt
    vmax = task.rho_speed
    if np.any(np.abs(rho_dot) > vmax * (1 + 1e-9)):
        k = int(np.argmax(np.abs(rho_dot)))
        viol.append(f"|rho_dot| = {abs(rho_dot[k]):.6f} m/s > {vmax} m/s on step {k} (Eq. 6.7)")
    poses = task.poses()
    vel, acc = task.kinematics(t1, t2)
    mass = task.point_masses()
    yaw = float(task.bases[task.moving, 2])
    joint_dir = np.cos(yaw)  # the x-only joint moves along the base's own x axis
    ev = evaluator(robot)
    lim = np.array([c.speed for c in robot.cables])
    lmin = np.array([c.length[0] for c in robot.cables])
    lmax = np.array([c.length[1] for c in robot.cables])
    mu = np.empty(k2)
    nu = np.full(k2, np.nan)
    rate = np.empty(k2)
    lengths_ok = np.empty(k2, dtype=bool)
    contacts: list[tuple[int, str]] = []
    world = None
    if collisions:
        from planner.collision.world import CollisionWorld

        world = CollisionWorld(robot, task.obstacles, task.clearance, task.d_min)
    bases_all = task.bases_at(beta)
    for k in range(k2):
        config = Configuration(np.asarray(poses[k], dtype=float), bases_all[k])
        rws = rws_at(task, poses[k], acc[k], mass[k])
        if reference:
            mu[k] = capacity_margin(robot, config, rws).margin
        else:
            mu[k] = ev(poses[k], bases_all[k], rws)
        tw = twist_of(task, vel[k])
        model = first_order_model(robot, config)
        steps = np.array([rho_dot[s] for s in (k - 1, k) if 0 <= s < k2 - 1])
        rates = np.abs(model.cable_rates(tw, (steps / joint_dir)[:, None]))  # (steps, m)
        rate[k] = float(rates.max())
        if np.any(rates > lim * (1 + 1e-9)):
            viol.append(f"cable speed {rate[k]:.4f} m/s above its limit at point {k} (Eq. 6.14)")
        _, _, L, _ = cable_geometry(robot.arrays, np.asarray(poses[k], dtype=float), bases_all[k])
        lengths_ok[k] = bool(np.all((L >= lmin - TOL) & (L <= lmax + TOL)))
        if not lengths_ok[k]:
            viol.append(f"cable length out of range at point {k}")
        if not mu[k] >= 0:
            viol.append(f"mu = {mu[k]:.6f} < 0 at point {k} (Eq. 6.5a)")
        if twists:
            nu[k] = twist_margin(robot, config, required_twist_set(tw), moving_bases=True).margin
            if not nu[k] >= 0:
                viol.append(f"nu = {nu[k]:.6f} < 0 at point {k} (Eq. 6.5b)")
        if world is not None:
            c = world.check(config)
            if c is not None:
                contacts.append((k, str(c)))
    return ScheduleCheck(mu, nu, rate, lengths_ok, rho_dot, task.f2(mu), viol, contacts)
