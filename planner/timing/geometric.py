"""The geometric path a timing method follows: pieces from rest to rest, each a smooth
curve X(s) in configuration space (layout of :mod:`planner.timing.joint_space`).

Built from a planner's path (its states, straight edges between them) in four steps:

1. **Stops.** The robot comes to rest at the start, at the end, and at every way-point with
   an ``action`` or a ``payload`` (something is picked or placed there); the path between
   two stops is a *run*.
2. **Densify and spline.** Each run's straight edges are subdivided so that no moving part
   (platform, any base) moves more than ``step`` [m] between knots (angles count with the
   body's reach), and a cubic spline (scipy ``CubicSpline``, not-a-knot) through the knots
   against the cumulative largest displacement ``s`` [m] gives X(s). On dense collinear
   knots the spline follows the straight edges and rounds each corner within about one
   knot spacing; it passes through every planned state (with ``drive="smooth"`` and
   aligned bases, through every stop, and within the blend's half-width of every planned
   state: step 3).
3. **Heading of diff-drive bases.** A differential-drive base cannot move sideways. When its
   yaw is mechanically free (every cable exits on its yaw axis and its body is a circle:
   :func:`planner.planning.drive.yaw_is_symmetric`; the planner then holds the yaw), its
   yaw is replaced by the heading of its travel, ``atan2(dy/ds, dx/ds)`` modulo pi (it may
   drive backwards). How such *aligned* bases are driven is ``drive`` (:data:`DRIVES`):

   * ``smooth`` (default, issue 17): the robot stops only at the task's stops and where an
     aligned base reverses (its direction of travel turns by more than 90 deg between two
     moving edges: :func:`planner.timing.headings.reversal_indices`), after partial
     shortcuts of single bases have removed the reversals they can
     (:func:`planner.timing.base_shortcut.straighten_bases`: a base's positions replaced by a
     straight line where every changed edge passes the planners' own edge check; with
     ``validate`` only). Each run's corners
     are blended into curvature-continuous curves (:func:`planner.timing.headings.blend_corners`,
     half-width ``blend``, by default the bases' turn radius at top speed and yaw rate,
     0.3 m for MoPICK: :func:`default_blend`); each aligned base follows its curve with its heading along the travel and
     turns on the spot only where it stands while the rest of the robot moves
     (:func:`planner.timing.headings.heading_profile`); a turn piece (the bases turn on the
     spot, nothing else moves) comes before a run only where a base moves from its start
     with another heading. The timing then bounds each base's wheel rims
     (``|v| + |yaw rate| track / 2 <= speed``) along with its speed and yaw rate.
   * ``stop`` (the method before issue 17): the robot also stops at every planned state where
     such a base starts or stops moving or changes its direction of travel by more than
     ``corner_angle`` (15 deg by default), so that within a run each such base either stands
     still (yaw held) or moves all along with a smoothly turning heading, and a turn piece
     is inserted before every run whose initial heading differs from the current yaw.

   A robot without aligned bases (holonomic, fixed, x-only) is timed the same either way.
   Other diff-drive bases keep the planned yaw (a sideways motion is then reported by the
   verifier as non-holonomic).
4. **Validation.** Every piece is checked every ``FINE`` (:data:`planner.tolerance.RESOLUTION`,
   5 mm) of s with the project's kernels (:class:`planner.checks.configs.ConfigChecks`:
   cable lengths, capacity margin >= margin_min for the segment's payload with the fast
   evaluator, collisions with the real obstacles and d_min through
   :class:`planner.collision.world.CollisionWorld`), at the commanded yaws (they turn the
   wheel contacts and friction pyramids). Where a blended run fails, it is blended again
   with half the width (``BLEND_LEVELS`` widths, the last 0: the spline through the
   densified knots); where the smooth curve still fails, the run
   is split at the planned state nearest the failure (the robot stops there and the curve
   follows the straight edges into and out of it). A straight edge that fails, or a turn
   between two edges that fails, is then driven exactly as the planners checked it
   (:func:`planner.planning.drive.edge_phases`: turn to the heading from the rest yaw,
   drive, turn back; the edges next to a failing turn too, so the robot arrives at and
   leaves from the rest yaw). This repeats until every piece passes or only such exact
   edges fail, which are then reported (``GeometricPath.failures``): a path the planners
   accepted passes, up to what the margin does between samples ``RESOLUTION`` apart.

``polyline_path`` gives the straight edges themselves (rest at every planned state), each
driven as the planners check it, as the ruckig method uses them.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from scipy.interpolate import CubicSpline

from planner.errors import InputError
from planner.model.config import Configuration
from planner.model.robot import Robot
from planner.planning.drive import aligned_bases, edge_phases
from planner.planning.path import Path
from planner.scenario.model import Scenario
from planner.tolerance import RESOLUTION
from planner.timing.headings import blend_corners, heading_profile, reversal_indices
from planner.timing.joint_space import pack, unpack

#: default largest displacement between spline knots [m]
STEP = 0.05
#: a base "moves" where |d(x, y)/ds| exceeds this fraction of its largest value on the run
MOVING = 1e-3
#: samples of the heading per knot interval
HEADING_SAMPLES = 4
#: direction change [rad] of an aligned base at a planned state beyond which the robot stops there
CORNER_ANGLE = np.radians(15.0)
#: yaw changes below this [rad] need no turn piece
TURN_MIN = 1e-9
#: spacing [m] of the validation samples along a piece (the project's check resolution)
FINE = RESOLUTION
#: how aligned diff-drive bases are driven: ``smooth`` (blended corners, headings along the
#: travel, stops only at task stops and reversals) or ``stop`` (stop and turn at every
#: corner beyond ``corner_angle``, the method before issue 17)
DRIVES = ("smooth", "stop")
#: number of blend half-widths tried on a run (``smooth``): the robot's turn radius
#: (:func:`default_blend`), halved on a run that fails the validity check, the last 0 (the
#: spline through the densified knots) before the robot stops
BLEND_LEVELS = 4
#: spacing [m] of the blended curve's knots (at most; also at most a tenth of the blend width)
BLEND_STEP = 0.02


@dataclass
class Piece:
    """One motion from rest to rest. ``s`` (k,) knot parameters [m] from 0, ``X`` (k, d)
    knot configurations, ``segment`` (k,) the scenario segment (way-point index) of the
    interval ending at each knot, ``payload`` [kg], ``kind`` ``run`` | ``edge`` | ``turn``.
    ``overrides`` maps configuration columns to their own (s, values) samples (the
    heading of aligned bases), splined separately."""

    s: np.ndarray
    X: np.ndarray
    segment: np.ndarray
    payload: float
    kind: str
    overrides: dict = field(default_factory=dict)

    def __post_init__(self):
        self._build()

    def _build(self):
        self.length = float(self.s[-1])
        # (through two knots the not-a-knot spline is the straight line)
        self._splines = [(None, CubicSpline(self.s, self.X, axis=0, bc_type="not-a-knot"))]
        self._over = {c: CubicSpline(s, v, bc_type="not-a-knot") if len(s) > 2 else None
                      for c, (s, v) in self.overrides.items()}

    def __call__(self, s, order: int = 0) -> np.ndarray:
        """X(s) or its ``order``-th derivative, (K, d) for s (K,)."""
        s = np.clip(np.atleast_1d(np.asarray(s, dtype=float)), 0.0, self.length)
        out = np.array(self._splines[0][1](s, order), dtype=float)
        for c, sp in self._over.items():
            if sp is None:
                ss, vv = self.overrides[c]
                out[:, c] = np.interp(s, ss, vv) if order == 0 else (
                    (vv[-1] - vv[0]) / (ss[-1] - ss[0]) if order == 1 else 0.0)
            else:
                out[:, c] = sp(s, order)
        return out

    def knots(self) -> np.ndarray:
        """All knot parameters (the main knots and the override samples), sorted."""
        parts = [self.s] + [s for s, _ in self.overrides.values()]
        return np.unique(np.concatenate(parts))

    def segment_at(self, s) -> np.ndarray:
        """Segment index (K,) at parameters s."""
        i = np.searchsorted(self.s, np.atleast_1d(s), side="left")
        return self.segment[np.clip(i, 1 if len(self.s) > 1 else 0, len(self.s) - 1)]

    @property
    def start(self) -> np.ndarray:
        return self(0.0)[0]

    @property
    def end(self) -> np.ndarray:
        return self(self.length)[0]


@dataclass
class GeometricPath:
    """Pieces in order (each from rest to rest); ``aligned`` the bases whose yaw follows
    their heading; ``failures`` one line per piece that does not pass the validity
    checker (empty when all pass; None when not validated); ``splits`` the planned-state
    indices where the robot stops."""

    robot: Robot
    pieces: list[Piece]
    aligned: tuple[int, ...]
    failures: list[str] | None
    splits: list[int]
    step: float


# ---------------------------------------------------------------------------------------


def path_states(scenario: Scenario, path: Path, source: str = "path") -> tuple[np.ndarray, np.ndarray]:
    """Configuration vectors (N, d) of a path (base yaws unwrapped) and the segment of each
    state; checks that the path belongs to the scenario's robot and succeeded."""
    robot = scenario.robot
    if not path.ok:
        raise InputError(source, "status", f"the path failed ({path.reason or 'no reason given'}): nothing to time")
    if path.robot != robot.name:
        raise InputError(source, "robot", f"path is for robot {path.robot!r}, the scenario's robot is {robot.name!r}")
    if len(path.states) < 2:
        raise InputError(source, "states", f"need at least 2 states, got {len(path.states)}")
    try:
        for k, st in enumerate(path.states):
            Configuration.of(robot, st.platform, st.bases, source=f"{source}: states[{k}]")
    except InputError:
        raise
    P = np.array([np.asarray(s.platform, dtype=float) for s in path.states])
    B = np.array([np.asarray(s.bases, dtype=float) for s in path.states])
    (x0, y0), (x1, y1) = np.asarray(scenario.floor, dtype=float)
    tol = 1e-6 * max(1.0, x1 - x0, y1 - y0)
    off = (B[:, :, 0] < x0 - tol) | (B[:, :, 0] > x1 + tol) | (B[:, :, 1] < y0 - tol) | (B[:, :, 1] > y1 + tol)
    coords = robot.platform.model.pose_coords
    for c, (lo, hi) in (("x", (x0, x1)), ("y", (y0, y1))):
        if c in coords:
            v = P[:, coords.index(c)]
            bad = np.where((v < lo - tol) | (v > hi + tol))[0]
            if len(bad):
                raise InputError(source, f"states[{int(bad[0])}].platform", f"platform {c} = {v[bad[0]]:.6g} is "
                                 f"outside the floor bounds [{lo:g}, {hi:g}] of scenario {scenario.name!r}")
    if np.any(off):
        k, j = map(int, np.argwhere(off)[0])
        raise InputError(source, f"states[{k}].bases[{j}]", f"base {robot.bases[j].name} at "
                         f"({B[k, j, 0]:.6g}, {B[k, j, 1]:.6g}) is outside the floor bounds "
                         f"[{x0:g}, {x1:g}] x [{y0:g}, {y1:g}] of scenario {scenario.name!r}")
    B[:, :, 2] = np.unwrap(B[:, :, 2], axis=0)
    seg = np.array([int(s.segment) for s in path.states])
    if np.any(seg < 0) or np.any(seg >= max(1, len(scenario.waypoints))) or np.any(np.diff(seg) < 0):
        raise InputError(source, "states[].segment", f"segments must be non-decreasing way-point indices "
                         f"0..{len(scenario.waypoints) - 1}")
    return pack(P, B), seg


def displacement_metric(robot: Robot) -> tuple[np.ndarray, np.ndarray]:
    """Index groups for the largest-displacement metric: ``lin`` platform translation
    columns; and per column a weight for the angular ones (platform angles: platform reach;
    base yaw: base reach). Returns (lin_cols (k,), angle_weights (d,))."""
    coords = robot.platform.model.pose_coords
    n = len(coords)
    lin = np.array([k for k, c in enumerate(coords) if c in ("x", "y", "z")], dtype=int)
    w = np.zeros(n + 3 * robot.p)
    ra = robot.arrays
    reach_p = max(float(np.max(np.linalg.norm(ra.anchor_local, axis=1), initial=0.0)),
                  robot.platform.radius or 0.0,
                  0.5 * float(np.linalg.norm(robot.platform.size)) if robot.platform.size is not None else 0.0, 0.05)
    for k, c in enumerate(coords):
        if c not in ("x", "y", "z"):
            w[k] = reach_p
    for j, b in enumerate(robot.bases):
        body = b.radius if b.radius is not None else float(np.max(np.linalg.norm(b.footprint, axis=1)))
        ex = [float(np.hypot(*ra.exit_local[i, :2])) for i in range(robot.m) if ra.cable_base[i] == j]
        w[n + 3 * j + 2] = max([body] + ex)
    return lin, w


def displacement(robot: Robot, dX: np.ndarray) -> np.ndarray:
    """Largest displacement [m] of any moving part for configuration steps dX (K, d)."""
    dX = np.atleast_2d(dX)
    lin, w = displacement_metric(robot)
    n = len(robot.platform.model.pose_coords)
    plat = np.linalg.norm(dX[:, lin], axis=1) + np.abs(dX[:, :n]) @ w[:n]
    B = dX[:, n:].reshape(len(dX), -1, 3)
    base = np.hypot(B[..., 0], B[..., 1]) + np.abs(B[..., 2]) * w[n + 2::3][None, :]
    return np.maximum(plat, base.max(axis=1, initial=0.0))


def stop_indices(scenario: Scenario, seg: np.ndarray) -> list[int]:
    """Planned-state indices where the robot rests: start, end and every way-point with an
    action or a payload (the last state of that way-point's segment)."""
    N = len(seg)
    stops = {0, N - 1}
    for k, wp in enumerate(scenario.waypoints):
        if wp.action is not None or wp.payload is not None:
            idx = np.where(seg == k)[0]
            if len(idx):
                stops.add(int(idx[-1]))
    return sorted(stops)


def heading_splits(robot: Robot, X: np.ndarray, aligned: tuple[int, ...], corner_angle: float) -> list[int]:
    """Planned-state indices where an aligned diff-drive base starts or stops moving, or
    turns its direction of travel by more than ``corner_angle`` [rad] (a reversal counts:
    the robot rests there and the base drives back without turning)."""
    n = len(robot.platform.model.pose_coords)
    out = set()
    for j in aligned:
        d = np.diff(X[:, n + 3 * j:n + 3 * j + 2], axis=0)
        moving = np.hypot(d[:, 0], d[:, 1]) > 1e-9
        for i in range(1, len(X) - 1):
            a, b = moving[i - 1], moving[i]
            if a != b:
                out.add(i)
            elif a and b:
                cosang = float(d[i - 1] @ d[i]) / (np.linalg.norm(d[i - 1]) * np.linalg.norm(d[i]))
                if np.arccos(np.clip(cosang, -1.0, 1.0)) > corner_angle:
                    out.add(i)
    return sorted(out)


def _densify(robot: Robot, V: np.ndarray, seg: np.ndarray, step: float):
    """Knots (s, X, segment) along the straight edges of V (r, d), spacing <= step."""
    Xs, Ss, Gs = [V[:1]], [np.zeros(1)], [seg[:1]]
    s0 = 0.0
    for i in range(len(V) - 1):
        d = float(displacement(robot, (V[i + 1] - V[i])[None])[0])
        k = max(1, int(np.ceil(d / step)))
        f = np.arange(1, k + 1) / k
        Xs.append(V[i] + f[:, None] * (V[i + 1] - V[i]))
        Ss.append(s0 + f * d)
        Gs.append(np.full(k, seg[i + 1]))
        s0 += d
    return np.concatenate(Ss), np.concatenate(Xs), np.concatenate(Gs)


def _drop_repeats(robot: Robot, V: np.ndarray, seg: np.ndarray, idx: np.ndarray):
    keep = [0]
    for i in range(1, len(V)):
        if displacement(robot, (V[i] - V[keep[-1]])[None])[0] > 1e-12:
            keep.append(i)
        else:
            seg[keep[-1]] = seg[i]
    return V[keep], seg[keep], idx[keep]


def _heading(robot: Robot, piece: Piece, j: int, yaw0: float):
    """Heading samples (s, yaw) of base j along a run piece, modulo pi and continuous,
    starting near yaw0; None when the base does not move."""
    n = len(robot.platform.model.pose_coords)
    cx, cy = n + 3 * j, n + 3 * j + 1
    s = np.unique(np.concatenate([np.linspace(piece.s[i], piece.s[i + 1], HEADING_SAMPLES + 1)
                                  for i in range(len(piece.s) - 1)]))
    kd = np.diff(piece.X[:, [cx, cy]], axis=0)
    if np.hypot(kd[:, 0], kd[:, 1]).max(initial=0.0) <= 1e-9:
        return None  # stands still on this run (its spline may ring by round-off: ignored)
    d = piece(s, 1)
    vx, vy = d[:, cx], d[:, cy]
    sp = np.hypot(vx, vy)
    moving = sp > MOVING * sp.max()
    theta = np.arctan2(vy, vx)
    yaw = np.empty_like(theta)
    prev = yaw0
    first = int(np.argmax(moving))
    for k in range(len(s)):
        if moving[k]:
            prev = theta[k] + np.pi * np.round((prev - theta[k]) / np.pi)
        elif k < first:
            t = theta[first]
            prev = t + np.pi * np.round((yaw0 - t) / np.pi)
        yaw[k] = prev
    return s, yaw


def _run_piece(robot, V, seg, step, aligned, yaws, payloads) -> tuple[list[Piece], np.ndarray]:
    """Pieces for one run: a turn piece first where an aligned base must turn to its
    initial heading, then the run itself; and the aligned bases' yaws after it."""
    n = len(robot.platform.model.pose_coords)
    s, X, g = _densify(robot, V, seg, step)
    for j in aligned:
        X[:, n + 3 * j + 2] = yaws[j]
    kind = "run" if len(V) > 2 else "edge"
    payload = payloads[int(g[-1])]
    provisional = Piece(s, X.copy(), g, payload, kind)
    over = {}
    new_yaws = yaws.copy()
    for j in aligned:
        h = _heading(robot, provisional, j, yaws[j])
        if h is not None and np.ptp(h[1]) <= TURN_MIN:  # a constant heading: no override
            c = n + 3 * j + 2
            X[:, c] = h[1][0]
            new_yaws[j] = h[1][0]
        elif h is not None:
            c = n + 3 * j + 2
            over[c] = h
            X[:, c] = np.interp(s, h[0], h[1])
            new_yaws[j] = h[1][-1]
    out = []
    turn_from = X[0].copy()
    for j in aligned:
        turn_from[n + 3 * j + 2] = yaws[j]
    if np.any(np.abs(X[0] - turn_from) > TURN_MIN):
        d = float(displacement(robot, (X[0] - turn_from)[None])[0])
        g1 = g[1] if len(g) > 1 else g[0]
        out.append(Piece(np.array([0.0, d]), np.stack([turn_from, X[0].copy()]), np.array([g1, g1]),
                         payloads[int(g1)], "turn"))
    out.append(Piece(s, X, g, payload, kind, overrides=over))
    return out, new_yaws


def default_blend(robot: Robot, aligned: tuple[int, ...]) -> float:
    """Default blend half-width [m]: the largest turn radius ``speed / yaw_rate`` of the
    aligned bases (a base at top speed and top yaw rate turns on a circle that size; MoPICK:
    0.3 m / s over 1 rad/s = 0.3 m); 0 without aligned bases."""
    r = [robot.bases[j].speed / robot.bases[j].yaw_rate for j in aligned if robot.bases[j].yaw_rate > 0]
    return float(max(r, default=0.0))


def blend_widths(blend: float) -> tuple[float, ...]:
    """The blend half-widths [m] tried on a run, widest first, ending with 0."""
    if not blend > 0:
        return (0.0,)
    return tuple(blend / 2 ** k for k in range(BLEND_LEVELS - 1)) + (0.0,)


def smooth_run_pieces(robot: Robot, V: np.ndarray, seg: np.ndarray, step: float, aligned: tuple[int, ...],
                      yaws: np.ndarray, payloads: list[float], width: float) -> tuple[list[Piece], np.ndarray]:
    """Pieces for one run through the planned configurations V (r, d) (segments ``seg``
    (r,), the aligned bases' yaw columns at their current ``yaws`` (p,) [rad]), knots at most
    ``step`` [m] apart, driven without stopping (``drive="smooth"``): its corners blended
    with half-width ``width`` [m] (:func:`planner.timing.headings.blend_corners`; 0: the
    spline through the densified knots), each aligned base's yaw along its heading
    (:func:`planner.timing.headings.heading_profile`: turning on the spot where it stands
    while the robot moves on); a turn piece first only where an aligned base moves from the
    run's start with another heading. Returns the pieces and the aligned bases' yaws after."""
    n = len(robot.platform.model.pose_coords)
    s, X, g = _densify(robot, V, seg, step)
    if width > 0:
        su, X = blend_corners(s, X, width, min(BLEND_STEP, 0.1 * width))
        g = g[np.clip(np.searchsorted(s, su, side="left"), 0, len(s) - 1)]
        s = su
    for j in aligned:
        X[:, n + 3 * j + 2] = yaws[j]
    kind = "run" if len(V) > 2 else "edge"
    payload = payloads[int(g[-1])]
    provisional = Piece(s, X.copy(), g, payload, kind)
    f = np.arange(HEADING_SAMPLES) / HEADING_SAMPLES
    sh = np.r_[(s[:-1, None] + f[None, :] * np.diff(s)[:, None]).ravel(), s[-1]]
    d = provisional(sh, 1)
    over, new_yaws, turn_to = {}, yaws.copy(), yaws.copy()
    for j in aligned:
        c = n + 3 * j
        if np.hypot(*np.diff(V[:, [c, c + 1]], axis=0).T).max(initial=0.0) <= 1e-9:
            continue  # stands still on this run (its spline may ring by round-off: ignored)
        h = heading_profile(sh, d[:, [c, c + 1]], float(yaws[j]))
        if h is None:
            continue
        yaw, _ = h
        if np.ptp(yaw) <= TURN_MIN:
            X[:, c + 2] = yaw[0]
        else:
            over[c + 2] = (sh, yaw)
            X[:, c + 2] = np.interp(s, sh, yaw)
        new_yaws[j], turn_to[j] = yaw[-1], yaw[0]
    out = []
    if np.any(np.abs(turn_to - yaws) > TURN_MIN):
        here, there = X[0].copy(), X[0].copy()
        here[n + 2::3][list(aligned)] = yaws[list(aligned)]
        d0 = float(displacement(robot, (there - here)[None])[0])
        g1 = g[1] if len(g) > 1 else g[0]
        out.append(Piece(np.array([0.0, d0]), np.stack([here, there]), np.array([g1, g1]), payloads[int(g1)], "turn"))
    out.append(Piece(s, X, g, payload, kind, overrides=over))
    return out, new_yaws


def smooth_splits(robot: Robot, X: np.ndarray, aligned: tuple[int, ...]) -> list[int]:
    """Planned-state indices where an aligned base reverses (``drive="smooth"``: the only
    stops the bases add to the task's): :func:`planner.timing.headings.reversal_indices`."""
    n = len(robot.platform.model.pose_coords)
    return sorted({i for j in aligned for i in reversal_indices(X[:, n + 3 * j:n + 3 * j + 2])})


def build_geometric_path(scenario: Scenario, path: Path, step: float = STEP, validate: bool = True,
                         align_heading: bool = True, corner_angle: float = CORNER_ANGLE, max_rounds: int = 200,
                         source: str = "path", drive: str = "smooth", blend: float | None = None) -> GeometricPath:
    """The smooth rest-to-rest pieces of ``path`` (see the module docstring). ``drive``
    (:data:`DRIVES`): ``smooth`` drives aligned diff-drive bases along blended corners
    (half-width ``blend`` [m], default :func:`default_blend`) without stopping, ``stop`` stops and turns them at every
    corner beyond ``corner_angle`` [rad]; a robot without aligned bases is timed the same
    either way (the spline through the densified knots, stops at the task's stops only)."""
    if not step > 0:
        raise InputError("step", "", f"must be > 0 m, got {step}")
    if drive not in DRIVES:
        raise InputError("drive", "", f"unknown drive {drive!r} (one of {', '.join(DRIVES)})")
    robot = scenario.robot
    X, seg = path_states(scenario, path, source)
    X, seg, _ = _drop_repeats(robot, X, seg, np.arange(len(X)))
    payloads = scenario.payloads()
    aligned = aligned_bases(robot) if align_heading else ()
    smooth = drive == "smooth" and bool(aligned)
    widths = blend_widths(default_blend(robot, aligned) if blend is None else blend) if smooth else None
    if smooth and validate:  # fewer reversals: partial shortcuts of single bases, checked as planned
        from planner.timing.base_shortcut import straighten_bases

        s_planned = np.concatenate([[0.0], np.cumsum(displacement(robot, np.diff(X, axis=0)))])
        X = straighten_bases(scenario, X, seg, stop_indices(scenario, seg), aligned, s_planned)
    extra = smooth_splits(robot, X, aligned) if smooth else heading_splits(robot, X, aligned, corner_angle)
    splits = sorted(set(stop_indices(scenario, seg)) | set(extra))
    from planner.checks.configs import ConfigChecks

    checks = ConfigChecks(scenario) if validate else None
    exact: set[int] = set()  # edges a -> a + 1 driven as the planners check them (turn, drive, turn)
    levels: dict = {}  # (first, last planned state) of a smooth run -> index into widths
    built: dict = {}
    checked: dict = {}
    for _ in range(max_rounds):
        pieces, owners, keys = _pieces_for(robot, scenario, X, seg, splits, step, aligned, payloads, exact,
                                           widths, levels, built)
        if not validate:
            return GeometricPath(robot, pieces, aligned, None, splits, step)
        bad = []
        for k, pc in enumerate(pieces):
            if keys[k] not in checked:
                checked[keys[k]] = validate_piece(scenario, pc, checks)
            if checked[keys[k]] is not None:
                bad.append((k, checked[keys[k]]))
        if not bad:
            return GeometricPath(robot, pieces, aligned, [], splits, step)
        new, new_exact, new_levels = set(splits), set(exact), dict(levels)
        failures = []
        last = len(X) - 1
        for k, s_fail in bad:
            role, idx, s_planned = owners[k]
            run = (keys[k][1], keys[k][2])  # the run's stops (a, b)
            if role == "run" and widths is not None and levels.get(run, 0) < len(widths) - 1:
                new_levels[run] = levels.get(run, 0) + 1  # a narrower blend first
                continue
            if role == "run" and len(idx) > 2:  # stop at the planned state nearest the failure
                interior = idx[1:-1]
                new.add(int(interior[int(np.argmin(np.abs(s_planned[1:-1] - s_fail)))]))
                continue
            if role == "run":  # one straight edge: drive it as the planners checked it
                edges = [int(idx[0])]
            elif role == "turn":  # a turn between two edges: arrive at and leave from the rest yaw
                edges = [e for e in (int(idx[0]) - 1, int(idx[0])) if 0 <= e < last]
            elif role == "pre":  # the turn to the rest yaw before an exact edge
                edges = [int(idx[0]) - 1] if int(idx[0]) > 0 else []
            else:
                edges = []
            edges = [e for e in edges if e not in new_exact]
            if not edges:
                failures.append(f"{pieces[k].kind} piece {k} (planned states {[int(i) for i in idx]}) "
                                f"fails the validity check at s = {s_fail:.3f} m")
                continue
            for e in edges:
                new_exact.add(e)
                new.update((e, e + 1))
        if new == set(splits) and new_exact == exact and new_levels == levels:
            return GeometricPath(robot, pieces, aligned, failures, splits, step)
        splits, exact, levels = sorted(new), new_exact, new_levels
    return GeometricPath(robot, pieces, aligned, ["validation did not settle"], splits, step)


def _config(X: np.ndarray, n: int) -> Configuration:
    return Configuration(X[:n].copy(), X[n:].reshape(-1, 3).copy())


def _vector(c: Configuration) -> np.ndarray:
    return np.concatenate([np.asarray(c.platform, dtype=float), np.asarray(c.bases, dtype=float).reshape(-1)])


def _straight_piece(robot: Robot, a: np.ndarray, b: np.ndarray, g: int, payload: float, kind: str) -> Piece | None:
    d = float(displacement(robot, (b - a)[None])[0])
    if d <= 1e-12:
        return None
    return Piece(np.array([0.0, d]), np.stack([a, b]), np.array([g, g]), payload, kind)


def exact_edge_pieces(robot: Robot, aligned: tuple[int, ...], a: np.ndarray, b: np.ndarray, g: int,
                      payload: float, yaws: np.ndarray) -> list[Piece]:
    """Pieces driving the planned edge a -> b (configuration vectors, aligned bases at
    their rest yaw) exactly as the planners check it (:func:`planner.planning.drive.edge_phases`),
    after a turn from the current ``yaws`` (p,) to the rest yaw where they differ."""
    n = len(robot.platform.model.pose_coords)
    out = []
    here = a.copy()
    for j in aligned:
        here[n + 3 * j + 2] = yaws[j]
    pre = _straight_piece(robot, here, a, g, payload, "turn")
    if pre is not None:
        out.append(pre)
    for kind, c0, c1 in edge_phases(aligned, _config(a, n), _config(b, n)):
        pc = _straight_piece(robot, _vector(c0), _vector(c1), g, payload, "turn" if kind == "turn" else "edge")
        if pc is not None:
            out.append(pc)
    return out


def _pieces_for(robot, scenario, X, seg, splits, step, aligned, payloads, exact=frozenset(), widths=None,
                levels=None, built=None):
    """Pieces between consecutive stops and, per piece, ``(role, planned-state indices,
    their s)``: role ``run`` (a run or edge), ``turn`` (the turn before a run),
    ``pre`` (the turn to the rest yaw before an exact edge) or ``exact``; and per piece a
    key that identifies it (same key, same piece: ``built`` caches the pieces of a run by
    key). ``widths`` (smooth drive) the blend half-widths, ``levels`` the one of each run."""
    n = len(robot.platform.model.pose_coords)
    levels = {} if levels is None else levels
    built = {} if built is None else built
    pieces, owners, keys = [], [], []
    yaws = X[0, n + 2::3].copy()
    for a, b in zip(splits[:-1], splits[1:]):
        idx = np.arange(a, b + 1)
        if b == a + 1 and a in exact:
            g = int(seg[b])
            new = exact_edge_pieces(robot, aligned, X[a], X[b], g, payloads[g], yaws)
            for i, pc in enumerate(new):
                pieces.append(pc)
                first_is_pre = i == 0 and pc.kind == "turn" and np.any(np.abs(X[a, n + 2::3] - yaws) > TURN_MIN)
                owners.append(("pre" if first_is_pre else "exact", idx, None))
                keys.append(("exact", a, b, yaws.tobytes(), i))
            yaws = X[b, n + 2::3].copy()
            continue
        level = levels.get((a, b), 0)
        key = ("run", a, b, yaws.tobytes(), level)
        if key not in built:
            V, g, idx_k = _drop_repeats(robot, X[a:b + 1].copy(), seg[a:b + 1].copy(), idx)
            if len(V) < 2:
                built[key] = ([], idx_k, None, yaws.copy())
            else:
                V = V.copy()
                for j in aligned:
                    V[:, n + 3 * j + 2] = yaws[j]
                if widths is None:
                    new, out_yaws = _run_piece(robot, V, g, step, aligned, yaws, payloads)
                else:
                    new, out_yaws = smooth_run_pieces(robot, V, g, step, aligned, yaws, payloads, widths[level])
                planned_s = np.concatenate([[0.0], np.cumsum(displacement(robot, np.diff(V, axis=0)))])
                built[key] = (new, idx_k, planned_s, out_yaws)
        new, idx_k, planned_s, yaws = built[key]
        yaws = yaws.copy()
        for i, pc in enumerate(new):
            pieces.append(pc)
            owners.append(("run", idx_k, planned_s) if pc.kind != "turn" else ("turn", idx_k, None))
            keys.append(key + (i,))
    return pieces, owners, keys


def validate_piece(scenario: Scenario, piece: Piece, checks=None, fine: float = FINE):
    """Parameter s [m] of the first failure of a piece, None when it passes: cable lengths,
    capacity margin >= margin_min for the piece's payload and collisions with the real
    obstacles (:class:`planner.checks.configs.ConfigChecks`), every ``fine`` m."""
    from planner.checks.configs import ConfigChecks

    checks = ConfigChecks(scenario) if checks is None else checks
    n = len(scenario.robot.platform.model.pose_coords)
    k = max(2, int(np.ceil(piece.length / fine)) + 1)
    s = np.unique(np.concatenate([np.linspace(0.0, piece.length, k), piece.s]))
    P, B = unpack(piece(s), n)
    hit = checks.first_failure(P, B, piece.payload)
    return None if hit is None else float(s[hit[0]])


def polyline_path(scenario: Scenario, path: Path, align_heading: bool = True, source: str = "path") -> GeometricPath:
    """The planned straight edges as pieces (rest at every planned state), each driven as
    the planners check it: aligned diff-drive bases turn to their heading, drive and turn
    back to their rest yaw (:func:`planner.planning.drive.edge_phases`)."""
    robot = scenario.robot
    X, seg = path_states(scenario, path, source)
    n = len(robot.platform.model.pose_coords)
    payloads = scenario.payloads()
    aligned = aligned_bases(robot) if align_heading else ()
    idx = np.arange(len(X))
    X, seg, idx = _drop_repeats(robot, X.copy(), seg.copy(), idx)
    pieces = []
    for i in range(len(X) - 1):
        g = int(seg[i + 1])
        if aligned:
            pieces += exact_edge_pieces(robot, aligned, X[i], X[i + 1], g, payloads[g], X[i, n + 2::3])
        else:
            pc = _straight_piece(robot, X[i], X[i + 1], g, payloads[g], "edge")
            if pc is not None:
                pieces.append(pc)
    return GeometricPath(robot, pieces, aligned, None, [int(i) for i in idx], 0.0)
