"""The task of thesis 6.2: one degree of kinematic redundancy (FASTKIT in task mode).

One base moves along the world x axis (mobility ``x-only``), its position is ``rho_2``;
every other base stands still. The platform follows a two-segment straight-line path
``P_0 -> P_1`` (picking segment, total moving mass ``m_1``) and ``P_1 -> P_2`` (placing
segment, ``m_2``), rest to rest on each segment, without rotation. The segment times
``t_1, t_2`` and the schedule ``beta = [rho_2 at every path point]`` are the decision
variables of the bi-objective problem (Eq. 6.10).

Defaults (thesis 6.2.2, kept here because the scenario and robot files do not carry them):
``k_2 = 2 k_1 = 100`` path points, ``t_i <= 10 s``, masses ``m_1 = 1 kg`` and
``m_2 = 2.5 kg`` (the thesis' *total moving masses* of the two segments, Eq. 6.12),
``rho_2 in [1.1, 4] m``. The base speed (0.2 m/s) and the cable speeds (2 m/s) and
tensions (0-45 N) come from the robot file, which carries the thesis' values.

Path (chosen here; the thesis' Fig. 6.2 is a picture the text does not describe beyond
"linear", "the platform height is increased" on the first segment and decreased on the
second): ``P_1`` and ``P_2`` are the scenario's first two way-points (pick, place). ``P_0``
is the stowed configuration of Eq. 6.8, ``rho_2 = rho_min``: the platform midway (in x)
between the innermost exit points of the fixed base and of the moving base at
``rho_min``, at the y, z and orientation of the scenario's start pose (the scenario's start
has the moving base at 2.2 m, not stowed).

Time law: on each segment ``s(tau) = 10 tau^3 - 15 tau^4 + 6 tau^5`` (zero velocity and
acceleration at both ends), ``tau`` the normalised time. Path points are uniform in time:
segment 1 has ``k_1`` points at ``tau = 0, 1/(k_1 - 1), ..., 1`` (from ``P_0`` to ``P_1``
included), segment 2 ``k_2 - k_1`` points at ``tau = 1/(k_2 - k_1), ..., 1`` (just after
``P_1`` to ``P_2``), so the poses do not depend on the times and the spacing is
``dt_1 = t_1 / (k_1 - 1)``, ``dt_2 = t_2 / (k_2 - k_1)`` (the step from point ``k_1`` to
``k_1 + 1`` belongs to segment 2). The required wrench at a point is what the cables supply
to the mass of its segment under gravity and the platform's acceleration there (thesis:
"RWS depends on the mass and the acceleration"), optionally widened by a box.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from planner.errors import InputError
from planner.model.robot import Robot
from planner.scenario.model import Scenario
from planner.statics.frames import base_point, platform_frame

#: thesis 6.2.2 defaults
K1 = 50
K2 = 100
T_MAX = 10.0
MASSES = (1.0, 2.5)
RHO_BOUNDS = (1.1, 4.0)

#: indices of the position coordinates in each platform model's pose, and which world axes
#: they are (point2 / planar3 pose [x, z, ...], point3 / spatial6 [x, y, z, ...])
_POSITION = {"point2": ((0, 0), (1, 2)), "planar3": ((0, 0), (1, 2)),
             "point3": ((0, 0), (1, 1), (2, 2)), "spatial6": ((0, 0), (1, 1), (2, 2))}


def quintic(tau: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Rest-to-rest time law on ``tau`` in [0, 1]: ``(s, ds/dtau, d2s/dtau2)`` (same shape)."""
    t = np.asarray(tau, dtype=float)
    s = t ** 3 * (10.0 - 15.0 * t + 6.0 * t * t)
    ds = 30.0 * t * t * (1.0 - t) ** 2
    dds = 60.0 * t * (1.0 - t) * (1.0 - 2.0 * t)
    return s, ds, dds


@dataclass(frozen=True, eq=False)
class RedundancyTask:
    """The 6.2 problem for one robot.

    ``waypoints`` (3, n_pose) P_0, P_1, P_2; ``masses`` (2,) [kg] per segment; ``bases``
    (p, 3) the base poses, the moving base's x replaced by rho_2; ``moving`` its index;
    ``rho_bounds`` (2,) [m]; ``rho_speed`` the bound on |rho_2 dot| [m/s]; ``t_max`` (2,)
    the largest segment times [s]; ``k1``, ``k2`` path points; ``rws_box`` (n,) half-widths
    of a box around the required wrench (model components) or None; ``obstacles``,
    ``clearance``, ``d_min`` from the scenario (used only for the collision report);
    ``source`` a description for messages.
    """

    robot: Robot
    waypoints: np.ndarray
    masses: np.ndarray
    bases: np.ndarray
    moving: int
    rho_bounds: np.ndarray
    rho_speed: float
    t_max: np.ndarray
    k1: int = K1
    k2: int = K2
    rws_box: np.ndarray | None = None
    obstacles: tuple = ()
    clearance: float = 0.0
    d_min: float = 0.0
    source: str = "<memory>"

    # --- geometry of the path
    @property
    def n_pose(self) -> int:
        return int(self.waypoints.shape[1])

    def segment_of(self) -> np.ndarray:
        """(k2,) segment index (0 or 1) of every path point."""
        return (np.arange(self.k2) >= self.k1).astype(np.int64)

    def taus(self) -> np.ndarray:
        """(k2,) normalised time of every path point on its own segment."""
        k1, k2 = self.k1, self.k2
        return np.concatenate([np.arange(k1) / (k1 - 1), np.arange(1, k2 - k1 + 1) / (k2 - k1)])

    def poses(self) -> np.ndarray:
        """(k2, n_pose) platform poses of the path points (independent of the times)."""
        s, _, _ = quintic(self.taus())
        seg = self.segment_of()
        a, b = self.waypoints[seg], self.waypoints[seg + 1]
        return a + s[:, None] * (b - a)

    def displacements(self) -> np.ndarray:
        """(2, 3) world displacement of the platform origin on each segment [m]."""
        out = np.zeros((2, 3))
        for g in range(2):
            d = self.waypoints[g + 1] - self.waypoints[g]
            for i, axis in _POSITION[self.robot.platform.model.name]:
                out[g, axis] = d[i]
        return out

    def dt(self, t1: float, t2: float) -> np.ndarray:
        """(k2 - 1,) time steps between consecutive path points [s]."""
        return np.concatenate([np.full(self.k1 - 1, t1 / (self.k1 - 1)),
                               np.full(self.k2 - self.k1, t2 / (self.k2 - self.k1))])

    def times(self, t1: float, t2: float) -> np.ndarray:
        """(k2,) time of every path point [s], 0 at P_0."""
        return np.concatenate([[0.0], np.cumsum(self.dt(t1, t2))])

    def kinematics(self, t1: float, t2: float) -> tuple[np.ndarray, np.ndarray]:
        """Platform velocity and acceleration of the path points, each (k2, 3) world [m/s,
        m/s^2]."""
        _, ds, dds = quintic(self.taus())
        seg = self.segment_of()
        T = np.where(seg == 0, t1, t2)
        D = self.displacements()[seg]
        return D * (ds / T)[:, None], D * (dds / T ** 2)[:, None]

    def point_masses(self) -> np.ndarray:
        """(k2,) moving mass at every path point [kg]."""
        return self.masses[self.segment_of()]

    def weights(self) -> np.ndarray:
        """(k2,) weight of each point's mu in f_2 (Eq. 6.2): m_1 / k_1, m_2 / (k_2 - k_1)."""
        seg = self.segment_of()
        return np.where(seg == 0, self.masses[0] / self.k1, self.masses[1] / (self.k2 - self.k1))

    def bases_at(self, rho) -> np.ndarray:
        """(..., p, 3) base poses with the moving base at x = ``rho`` (...)."""
        rho = np.asarray(rho, dtype=float)
        out = np.broadcast_to(self.bases, rho.shape + self.bases.shape).copy()
        out[..., self.moving, 0] = rho
        return out

    def f2(self, mu: np.ndarray) -> float:
        """Eq. 6.2 of the mu (k2,) at the path points."""
        return float(np.dot(self.weights(), mu))


def _fail(source: str, field: str, problem: str):
    raise InputError(source, field, problem)


def stowed_platform(robot: Robot, bases: np.ndarray, moving: int, template: np.ndarray) -> np.ndarray:
    """The stowed platform pose (Eq. 6.8): ``template`` (n_pose,) with x set midway between
    the largest exit-point x of the fixed bases' cables and the smallest of the moving
    base's cables, for the base poses ``bases`` (p, 3)."""
    ra = robot.arrays
    xs_fixed, xs_moving = [], []
    for i in range(robot.m):
        j = int(ra.cable_base[i])
        x = base_point(np.asarray(bases[j], dtype=float), np.asarray(ra.exit_local[i]))[0]
        (xs_moving if j == moving else xs_fixed).append(x)
    pose = np.array(template, dtype=float)
    pose[0] = 0.5 * (max(xs_fixed) + min(xs_moving))
    return pose


def task_from_scenario(scenario: Scenario, masses=None, rho_bounds=RHO_BOUNDS, t_max=T_MAX,
                       k1: int = K1, k2: int = K2, rws_box=None, start=None) -> RedundancyTask:
    """The 6.2 task of ``scenario`` (module docstring).

    ``masses`` (2,) [kg] per segment (default the thesis' 1 and 2.5 kg; the string
    ``"scenario"`` takes the robot's platform mass plus the scenario's payload of each
    segment); ``rho_bounds`` (2,) [m]; ``t_max`` one or two largest segment times [s];
    ``rws_box`` (6,) half-widths [N, N m] around the required wrench, or the string
    ``"scenario"`` for the scenario's ``planning.rws_box`` (default: none, a single
    wrench); ``start`` (n_pose,) replaces the stowed start pose. Raises InputError when the
    scenario does not fit (one ``x-only`` base, the others ``fixed``, two way-points,
    no rotation along the path, the start pose inside the bounds).
    """
    src = scenario.source
    robot = scenario.robot
    mob = [b.mobility for b in robot.bases]
    moving = [j for j, m in enumerate(mob) if m == "x-only"]
    if len(moving) != 1 or any(m != "fixed" for j, m in enumerate(mob) if j != moving[0]):
        _fail(src, "robot.bases", f"6.2 needs exactly one 'x-only' base and 'fixed' others, got {mob}")
    moving = moving[0]
    if robot.bases[moving].speed <= 0:
        _fail(src, f"robot.bases[{moving}].speed", "the moving base needs a positive speed")
    if len(scenario.waypoints) < 2:
        _fail(src, "waypoints", f"6.2 needs two way-points (pick, place), got {len(scenario.waypoints)}")
    lo, hi = (float(v) for v in rho_bounds)
    if not (np.isfinite(lo) and np.isfinite(hi) and hi > lo):
        _fail("rho bounds", "", f"need finite bounds with max > min, got {rho_bounds}")
    tm = np.broadcast_to(np.asarray(t_max, dtype=float), (2,)).copy()
    if not np.all(np.isfinite(tm) & (tm > 0)):
        _fail("t_max", "", f"need positive segment times, got {t_max}")
    if not (isinstance(k1, (int, np.integer)) and isinstance(k2, (int, np.integer)) and k1 >= 2 and k2 - k1 >= 1):
        _fail("path points", "", f"need k1 >= 2 and k2 > k1, got k1 = {k1}, k2 = {k2}")
    bases = np.array(scenario.start.bases, dtype=float)
    if abs(np.sin(bases[moving, 2])) > 1e-9:
        _fail(src, "start.bases", f"the x-only base must face along the world x axis (yaw 0 or pi), "
              f"got yaw {bases[moving, 2]}")
    bases[moving, 0] = lo
    n_pose = len(robot.platform.model.pose_coords)
    if start is None:
        p0 = stowed_platform(robot, bases, moving, np.asarray(scenario.start.platform, dtype=float))
    else:
        p0 = np.asarray(start, dtype=float).reshape(-1)
        if p0.shape != (n_pose,) or not np.all(np.isfinite(p0)):
            _fail("start", "", f"need {n_pose} finite numbers, got {start}")
    wps = np.array([p0, scenario.waypoints[0].platform, scenario.waypoints[1].platform], dtype=float)
    pos_idx = [i for i, _ in _POSITION[robot.platform.model.name]]
    rot = np.delete(wps, pos_idx, axis=1)
    if rot.size and np.ptp(rot, axis=0).max() > 1e-12:
        _fail(src, "waypoints", "6.2's path has no rotation: the start and both way-points need the same orientation")
    if masses is None:
        ms = np.array(MASSES, dtype=float)
    elif isinstance(masses, str):
        if masses != "scenario":
            _fail("masses", "", f"expected two numbers or 'scenario', got {masses!r}")
        pl = scenario.payloads()
        ms = robot.platform.mass + np.array([pl[0], pl[1]], dtype=float)
    else:
        ms = np.asarray(masses, dtype=float).reshape(-1)
    if ms.shape != (2,) or not np.all(np.isfinite(ms) & (ms > 0)):
        _fail("masses", "", f"need two positive masses [kg], got {masses}")
    box = None
    if isinstance(rws_box, str):
        if rws_box != "scenario":
            _fail("rws box", "", f"expected six half-widths or 'scenario', got {rws_box!r}")
        rws_box = np.asarray(scenario.planning.rws_box, dtype=float)
    if rws_box is not None:
        b6 = np.abs(np.asarray(rws_box, dtype=float).reshape(-1))
        if b6.shape != (6,) or not np.all(np.isfinite(b6)):
            _fail("rws box", "", f"need six finite half-widths [N, N m], got {rws_box}")
        box = b6[np.asarray(robot.arrays.wrench_rows)] if np.any(b6 > 0) else None
    return RedundancyTask(robot=robot, waypoints=wps, masses=ms, bases=bases, moving=moving,
                          rho_bounds=np.array([lo, hi]), rho_speed=float(robot.bases[moving].speed),
                          t_max=tm, k1=int(k1), k2=int(k2), rws_box=box,
                          obstacles=tuple(scenario.obstacles), clearance=float(scenario.planning.clearance),
                          d_min=float(scenario.planning.d_min), source=src)


def platform_rotation(task: RedundancyTask) -> np.ndarray:
    """(3, 3) the platform's (constant) rotation along the path."""
    _, R = platform_frame(task.robot.platform.model.code, np.asarray(task.waypoints[0], dtype=float))
    return R


def positions(task: RedundancyTask, poses: np.ndarray) -> np.ndarray:
    """(K, 3) world positions of the platform origin for poses (K, n_pose)."""
    poses = np.atleast_2d(poses)
    out = np.zeros((len(poses), 3))
    for i, axis in _POSITION[task.robot.platform.model.name]:
        out[:, axis] = poses[:, i]
    return out
