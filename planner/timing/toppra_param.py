"""Time-optimal parametrization with toppra (reachability analysis, ``seidel`` solver) of
each rest-to-rest piece of a geometric path.

toppra's path is the joint vector J(s) = [cable lengths, base x, y, yaw] along the
piece's curve X(s) (:func:`planner.timing.joint_space.joint_vector`, exact derivatives
dJ/ds and d2J/ds2 by the chain rule: the cable rates are ``dl/ds * sd``). Constraints, per
grid point s_i, on the path speed sd and acceleration sdd:

* velocity (an upper bound on x = sd^2): ``|dl_i/ds| sd <= cable speed``,
  ``|d(x, y)_j/ds| sd <= base speed`` (the norm), ``|dyaw_j/ds| sd <= yaw rate``, a
  diff-drive base's fastest wheel rim ``(|v'| + |yaw'| track / 2) sd <= base speed``, with the
  rates' largest values over the neighbouring grid intervals (so they hold between grid
  points too, see :class:`VelocityBound`);
* acceleration (``J'' x + J' u`` with u = sdd, interpolation discretization): cable and
  yaw boxes, and the base's horizontal acceleration inside a regular octagon inscribed
  in the circle of radius ``base_accel`` (the norm bound, to 8 %);
* optionally (``dynamic``) the wrench the cables must supply, ``w = A(s) u + B(s) x + C(s)``
  (weight, payload and inertia, :mod:`planner.timing.dynamics`), inside the available wrench
  set with base tipping and sliding, whose H-representation ``F w <= g`` (the generalised
  hyperplane shifting method's planes, :func:`planner.wrench.aws_hrep.candidate_normals`
  with their exact support values :func:`planner.wrench.aws_hrep.support`) is toppra's
  canonical linear form, shrunk by ``dynamic_margin``.

toppra enforces the constraints at grid points (the knots of the piece and the midpoints
between them, at least ``MIN_GRID``) with 99.9 % of the velocity and 97 % of the
acceleration limits (``SAFETY_V``, ``SAFETY_A``: room for the variation between grid points);
the result is checked on every grid interval and, where a limit is still exceeded, those
intervals are bisected and the piece solved again (up to ``REFINE`` rounds), then, if
needed, the limits reduced by the excess and, as a last resort, the piece slowed down
uniformly in time, so that no limit is exceeded at the dense check times and at times
``CHECK_DT`` (0.5 ms) apart.
"""

from __future__ import annotations

import time

import numpy as np
import toppra
from toppra.constraint import DiscretizationType
from toppra.constraint.linear_constraint import LinearConstraint, canlinear_colloc_to_interpolate
from toppra.interpolator import AbstractGeometricPath

from planner.errors import InputError
from planner.model.robot import Robot
from planner.timing.geometric import GeometricPath, Piece
from planner.timing.joint_space import joint_vector, wheel_rims
from planner.timing.limits import JointLimits
from planner.timing.report import TimingReport, limit_use
from planner.timing.trajectory import PathTimedPiece, Trajectory

MIN_GRID = 100
MAX_GRID = 1000
REFINE = 3
#: toppra runs with these fractions of the velocity and acceleration limits, so that the
#: limits also hold between its grid points (where they are not enforced) without re-solving
SAFETY_V = 0.999
SAFETY_A = 0.97
#: spacing [s] of the final limit check of a solved piece: a diff-drive base's yaw
#: acceleration along a blended curve can peak between checks 2 ms apart by more than the
#: verifier's 0.1 % (a 100 Hz sample of a generated room's export did, by 0.12 %)
CHECK_DT = 5e-4
#: octagon: 8 directions, bound scaled by cos(pi / 8) so the polygon lies inside the circle
OCTAGON = np.array([[np.cos(a), np.sin(a)] for a in np.arange(8) * np.pi / 4])
OCT_SCALE = np.cos(np.pi / 8)


class JointPath(AbstractGeometricPath):
    """The joint vector along a piece, as a toppra geometric path: the joints ``cols`` of
    :func:`planner.timing.joint_space.joint_vector` (default all m + 3 p; toppra's cost grows
    with the dof, so only the joints that move are passed)."""

    def __init__(self, robot: Robot, piece: Piece, cols: np.ndarray | None = None):
        self.robot = robot
        self.piece = piece
        self.cols = np.arange(robot.m + 3 * robot.p) if cols is None else np.asarray(cols, dtype=int)
        self._cache: tuple | None = None

    def _eval(self, s):
        s = np.atleast_1d(np.asarray(s, dtype=float))
        if self._cache is not None and self._cache[0].shape == s.shape and np.array_equal(self._cache[0], s):
            return self._cache[1]
        J = tuple(v[:, self.cols] for v in joint_vector(self.robot, self.piece(s, 0), self.piece(s, 1), self.piece(s, 2)))
        self._cache = (s.copy(), J)
        return J

    def __call__(self, path_positions, order: int = 0):
        scalar = np.isscalar(path_positions)
        out = self._eval(path_positions)[order]
        return out[0] if scalar else out

    @property
    def dof(self) -> int:
        return len(self.cols)

    @property
    def path_interval(self):
        return np.array([0.0, self.piece.length])

    @property
    def waypoints(self):
        return self.piece.s, self._eval(self.piece.s)[0]


class VelocityBound(LinearConstraint):
    """Upper bound on sd^2 from the cable, base-speed (norm), yaw-rate and wheel-rim
    (:func:`planner.timing.joint_space.wheel_rims`, at most the base speed) limits.

    At grid point i the joint rates |dJ/ds| are taken as their largest value over the two
    neighbouring grid intervals (``SUB`` samples each): with toppra's constant path
    acceleration sd^2 is linear in s between grid points, so sd never exceeds its value at
    one of the interval's ends and the velocity limits then hold all along, not only at
    the grid points."""

    SUB = 4

    def __init__(self, robot: Robot, limits: JointLimits, piece: Piece):
        super().__init__()
        self.robot, self.limits, self.piece = robot, limits, piece
        self.dof = robot.m + 3 * robot.p
        self._format_string = "    velocity limits (cables, base speed norms, yaw rates, wheel rims)\n"

    def compute_constraint_params(self, path, gridpoints, *args, **kwargs):
        g = np.asarray(gridpoints, dtype=float)
        f = np.arange(self.SUB + 1) / self.SUB
        s = np.r_[(g[:-1, None] + f[None, :-1] * np.diff(g)[:, None]).ravel(), g[-1]]
        J, d, _ = joint_vector(self.robot, self.piece(s, 0), self.piece(s, 1))
        m, p = self.robot.m, self.robot.p
        B = d[:, m:].reshape(len(s), p, 3)
        rims = wheel_rims(self.robot, J[:, m:].reshape(len(s), p, 3), B)
        rates = np.concatenate([np.abs(d[:, :m]), np.hypot(B[..., 0], B[..., 1]), np.abs(B[..., 2]), rims], axis=1)
        N = len(g) - 1
        per = np.maximum.reduceat(rates[:-1], np.arange(0, N * self.SUB, self.SUB), axis=0)  # (N, J) per interval
        per = np.maximum(per, np.maximum(rates[:-1:self.SUB], rates[self.SUB::self.SUB]))
        win = np.empty((N + 1, rates.shape[1]))
        win[0], win[N] = per[0], per[N - 1]
        win[1:N] = np.maximum(per[:-1], per[1:])
        lim = np.concatenate([self.limits.cable_speed, self.limits.base_speed, self.limits.yaw_rate,
                              self.limits.base_speed])
        with np.errstate(divide="ignore", invalid="ignore"):
            bound = np.where(win > 1e-12, lim[None, :] / win, np.inf)
        x_hi = np.minimum(np.min(bound, axis=1) ** 2, 1e8)
        xbound = np.stack([np.zeros_like(x_hi), x_hi], axis=1)
        return None, None, None, None, None, None, xbound


class AccelerationBound(LinearConstraint):
    """Cable and yaw acceleration boxes and base horizontal acceleration octagons on the
    joint accelerations ``J' u + J'' x`` of the path's joints ``cols`` (those that move)."""

    def __init__(self, robot: Robot, limits: JointLimits, cols: np.ndarray, interpolation: bool = True):
        super().__init__()
        self.robot, self.limits = robot, limits
        m = robot.m
        cols = [int(c) for c in cols]
        self.dof = len(cols)
        pos = {c: k for k, c in enumerate(cols)}
        rows, g = [], []

        def row(entries):
            r = np.zeros(self.dof)
            for c, v in entries:
                r[pos[c]] = v
            rows.append(r)

        for c in cols:
            if c < m:
                for sign in (1.0, -1.0):
                    row([(c, sign)])
                    g.append(limits.cable_accel[c])
            elif (c - m) % 3 == 2:
                j = (c - m) // 3
                for sign in (1.0, -1.0):
                    row([(c, sign)])
                    g.append(limits.yaw_accel[j])
        for j in range(robot.p):
            cx, cy = m + 3 * j, m + 3 * j + 1
            if cx in pos or cy in pos:
                for e in OCTAGON:
                    row([(c, v) for c, v in ((cx, e[0]), (cy, e[1])) if c in pos])
                    g.append(limits.base_accel[j] * OCT_SCALE)
        self.F = np.array(rows).reshape(-1, self.dof)
        self.g = np.array(g, dtype=float)
        self.identical = True
        self.set_discretization_type(DiscretizationType.Interpolation if interpolation else DiscretizationType.Collocation)
        self._format_string = "    acceleration limits\n"

    def compute_constraint_params(self, path, gridpoints, *args, **kwargs):
        a = path(gridpoints, 1)
        b = path(gridpoints, 2)
        if self.discretization_type == DiscretizationType.Collocation:
            return a, b, np.zeros_like(a), self.F, self.g, None, None
        return canlinear_colloc_to_interpolate(a, b, np.zeros_like(a), self.F, self.g, None, None,
                                               gridpoints, identical=True)


class WrenchBound(LinearConstraint):
    """The required wrench ``A u + B x + C`` inside the AWS ``F w <= g - margin`` at each
    grid point (collocation)."""

    def __init__(self, robot: Robot, piece: Piece, margin: float):
        super().__init__()
        self.robot, self.piece, self.margin = robot, piece, float(margin)
        self.dof = robot.n
        self._format_string = "    available wrench set (dynamic)\n"

    def compute_constraint_params(self, path, gridpoints, *args, **kwargs):
        from planner.model.config import Configuration
        from planner.statics.snapshot import statics_at
        from planner.timing.dynamics import required_wrenches
        from planner.timing.joint_space import unpack
        from planner.wrench.aws_hrep import candidate_normals, support
        from planner.wrench.tension_space import tension_spaces

        r = self.robot
        s = np.asarray(gridpoints, dtype=float)
        X, d1, d2 = self.piece(s, 0), self.piece(s, 1), self.piece(s, 2)
        z = np.zeros_like(X)
        pay = self.piece.payload
        C = required_wrenches(r, X, z, z, pay)
        A = required_wrenches(r, X, z, d1, pay) - C
        B = required_wrenches(r, X, d1, d2, pay) - C
        n_pose = len(r.platform.model.pose_coords)
        P, Bs = unpack(X, n_pose)
        Fs, gs = [], []
        for k in range(len(s)):
            st = statics_at(r, Configuration(P[k], Bs[k]))
            spaces = tension_spaces(r, st, True)
            # the generalised HSM's candidate normals with their exact support values: every
            # one is a supporting plane of the AWS, so all are valid rows of F w <= g (the
            # facet test of aws_facets only matters for points outside)
            E = candidate_normals(st.W, spaces, r.m) if not any(sp.empty for sp in spaces) else np.zeros((0, r.n))
            if len(E) == 0:
                raise InputError("path", "", f"the available wrench set is empty at s = {s[k]:.3f} m of a piece: "
                                 "the dynamic constraint cannot hold")
            fac = type("H", (), {"normals": E, "offsets": support(st.W, spaces, E)})
            Fs.append(fac.normals)
            gs.append(fac.offsets - self.margin)
        kmax = max(len(g) for g in gs)
        F = np.zeros((len(s), kmax, r.n))
        g = np.ones((len(s), kmax))
        for k in range(len(s)):
            F[k, :len(gs[k])] = Fs[k]
            g[k, :len(gs[k])] = gs[k]
        return A, B, C, F, g, None, None


def grid_for(piece: Piece, min_grid: int = MIN_GRID, max_grid: int = MAX_GRID) -> np.ndarray:
    """Grid points: the piece's knots (heading samples included) and the midpoints between
    them, refined uniformly to
    at least ``min_grid`` points, thinned to at most ``max_grid``."""
    k = piece.knots()
    g = np.unique(np.concatenate([k, 0.5 * (k[1:] + k[:-1])]))
    if len(g) < min_grid:
        g = np.unique(np.concatenate([g, np.linspace(0.0, piece.length, min_grid)]))
    if len(g) > max_grid:
        g = g[np.unique(np.round(np.linspace(0, len(g) - 1, max_grid)).astype(int))]
    return merge_close(g, 1e-7 * max(piece.length, 1e-9))


def merge_close(g: np.ndarray, tol: float) -> np.ndarray:
    """Sorted points with neighbours closer than ``tol`` merged (the ends kept)."""
    keep = [0]
    for k in range(1, len(g)):
        if g[k] - g[keep[-1]] > tol:
            keep.append(k)
    if keep[-1] != len(g) - 1:
        keep[-1] = len(g) - 1
    return g[keep]


def moving_joints(robot: Robot, piece: Piece, grid: np.ndarray) -> np.ndarray:
    """(m + 3 p,) bool: joints whose position changes along the piece."""
    J, d1, d2 = joint_vector(robot, piece(grid, 0), piece(grid, 1), piece(grid, 2))
    return (np.abs(d1).max(axis=0) > 1e-10) | (np.abs(d2).max(axis=0) > 1e-10)


def solve_piece(robot: Robot, piece: Piece, limits: JointLimits, dynamic: bool = False,
                dynamic_margin: float = 0.0, grid: np.ndarray | None = None) -> PathTimedPiece:
    """toppra on one piece from rest to rest; raises InputError when the piece cannot be
    parametrized (a joint with a zero limit must move, or the constraints are
    infeasible)."""
    grid = grid_for(piece) if grid is None else grid
    moving = moving_joints(robot, piece, grid)
    m = robot.m
    for j, b in enumerate(robot.bases):
        for c, lim in ((m + 3 * j, limits.base_speed[j]), (m + 3 * j + 1, limits.base_speed[j]),
                       (m + 3 * j + 2, limits.yaw_rate[j])):
            if moving[c] and not lim > 0:
                raise InputError("path", f"bases[{j}]", f"base {b.name} must move on this path but its limit "
                                 f"({'yaw_rate' if c == m + 3 * j + 2 else 'speed'}) is 0")
    cols = np.where(moving)[0]
    path = JointPath(robot, piece, cols)
    cons = [VelocityBound(robot, limits, piece), AccelerationBound(robot, limits, cols)]
    if dynamic:
        cons.append(WrenchBound(robot, piece, dynamic_margin))
    algo = toppra.algorithm.TOPPRA(cons, path, gridpoints=grid, solver_wrapper="seidel")
    algo.compute_parameterization(0.0, 0.0)
    data = algo.problem_data
    if data.return_code != toppra.algorithm.ParameterizationReturnCode.Ok or data.sd_vec is None:
        raise InputError("path", "", f"toppra found no parametrization of a {piece.kind} piece "
                         f"({data.return_code}): the constraints cannot hold along it")
    return PathTimedPiece(piece, grid, np.asarray(data.sd_vec, dtype=float))


def interval_ratios(robot: Robot, tp: PathTimedPiece, limits: JointLimits, payloads, per: int = 4) -> np.ndarray:
    """Largest velocity or acceleration ratio (value / limit) on each grid interval of a
    solved piece, from ``per`` samples inside it and its ends."""
    from planner.timing.report import joint_rates, limit_vectors

    f = np.arange(per + 1) / per
    tau = (tp.tgrid[:-1, None] + f[None, :] * tp.dt[:, None]).ravel()
    X, dX, ddX, _, seg = tp.evaluate(tau)
    _, vel, acc, _ = joint_rates(robot, X, dX, ddX)
    lv, la, _ = limit_vectors(limits)
    with np.errstate(divide="ignore", invalid="ignore"):
        r = np.maximum(np.where(lv > 0, np.abs(vel) / lv, 0.0).max(axis=1),
                       np.where(la > 0, np.abs(acc) / la, 0.0).max(axis=1))
    return r.reshape(len(tp.dt), per + 1).max(axis=1)


def solve_refined(robot: Robot, piece: Piece, limits: JointLimits, payloads, dynamic: bool = False,
                  dynamic_margin: float = 0.0, tol: float = 1e-3) -> PathTimedPiece:
    """:func:`solve_piece` with the limits reduced by the safety factors ``SAFETY_V``,
    ``SAFETY_A`` (room for what happens between grid points), then grid intervals where a
    limit is exceeded by more than ``tol`` between grid points are bisected and the piece
    solved again (up to ``REFINE`` rounds within ``MAX_GRID`` points); what remains on
    :meth:`Trajectory.dense_times` is removed by reducing the limits by the excess (up to
    ``REFINE`` rounds) and, if any is left, by slowing the piece down uniformly in time
    (velocities scale with 1/k, accelerations with 1/k^2), so that no limit is exceeded at
    the dense times."""
    grid = grid_for(piece)
    lim = limits.scaled(SAFETY_V, SAFETY_A)
    tp = solve_piece(robot, piece, lim, dynamic, dynamic_margin, grid)
    for _ in range(REFINE):
        r = interval_ratios(robot, tp, limits, payloads)
        bad = np.where(r > 1.0 + tol)[0]
        if len(bad) == 0 or len(grid) + len(bad) > MAX_GRID:
            break
        grid = merge_close(np.unique(np.concatenate([grid, 0.5 * (grid[bad] + grid[bad + 1])])),
                           1e-7 * max(piece.length, 1e-9))
        tp = solve_piece(robot, piece, lim, dynamic, dynamic_margin, grid)

    def use(tp):
        one = Trajectory(robot, "toppra", [tp], payloads, limits)
        times = np.union1d(one.dense_times(), one.dense_times(dt=CHECK_DT))  # (the 2 ms ones kept)
        v, a, _ = limit_use(robot, limits, one.evaluate(times))
        return v.ratio, a.ratio

    rv, ra = use(tp)
    for _ in range(REFINE):
        if rv <= 1.0 and ra <= 1.0:
            return tp
        lim = lim.scaled(velocity=min(1.0, 0.9995 / rv), accel=min(1.0, 0.9995 / ra))
        tp = solve_piece(robot, piece, lim, dynamic, dynamic_margin, grid)
        rv, ra = use(tp)
    if rv > 1.0 or ra > 1.0:
        k = max(rv, float(np.sqrt(ra))) * (1.0 + 5e-4)
        tp = PathTimedPiece(piece, tp.grid, tp.sd / k)
    return tp


def toppra_trajectory(geo: GeometricPath, limits: JointLimits, payloads: list[float], dynamic: bool = False,
                      dynamic_margin: float = 0.0, duration: float | None = None) -> tuple[Trajectory, TimingReport]:
    """Time-optimal trajectory through every piece of ``geo`` (see the module docstring);
    with ``duration`` [s] >= the optimum, slowed down uniformly in time to last that long
    (velocities scale with 1/lambda, accelerations 1/lambda^2: the limits and, by convexity of
    the wrench set around the static wrench, the dynamic constraint still hold)."""
    robot = geo.robot
    t0 = time.perf_counter()
    timed = []
    notes = []
    for piece in geo.pieces:
        timed.append(solve_refined(robot, piece, limits, payloads, dynamic, dynamic_margin))
    compute = time.perf_counter() - t0
    traj = Trajectory(robot, "toppra", timed, payloads, limits, info={"dynamic": dynamic, "dynamic_margin": dynamic_margin})
    if duration is not None:
        from planner.timing.scaling import stretch

        traj = stretch(traj, duration)
        notes.append(f"slowed down uniformly to the requested {duration:g} s")
    st = traj.evaluate(traj.dense_times())
    v, a, _ = limit_use(robot, limits, st)
    return traj, TimingReport("toppra", traj.duration, v, a, None, compute, len(geo.pieces), notes)
