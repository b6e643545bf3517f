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
   knot spacing; it passes through every planned state.
3. **Heading of diff-drive bases.** A differential-drive base cannot move sideways. When its
   yaw is mechanically free (every cable exits on its yaw axis and its body is a circle:
   :func:`planner.planning.drive.yaw_is_symmetric`; the planner then holds the yaw),
   its yaw is replaced by the heading of its travel, ``atan2(dy/ds, dx/ds)`` modulo pi (it
   may drive backwards). The robot stops at every planned state where such a base starts or
   stops moving or changes its direction of travel by more than ``corner_angle`` (15 deg by
   default; reversals included), so that within a run each such base either stands still
   (yaw held) or moves all along with a smoothly turning heading; a *turn* piece (the bases
   turn on the spot, nothing else moves) is inserted before a run whose initial heading
   differs from the current yaw. Other diff-drive bases keep the planned yaw (a sideways motion is
   then reported by the verifier as non-holonomic).
4. **Validation.** Every piece is checked every ``FINE`` (:data:`planner.tolerance.RESOLUTION`,
   5 mm) of s with the project's kernels (:class:`planner.checks.configs.ConfigChecks`:
   cable lengths, capacity margin >= margin_min for the segment's payload with the fast
   evaluator, collisions with the real obstacles and d_min through
   :class:`planner.collision.world.CollisionWorld`). Where the smooth curve fails, the run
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


def build_geometric_path(scenario: Scenario, path: Path, step: float = STEP, validate: bool = True,
                         align_heading: bool = True, corner_angle: float = CORNER_ANGLE, max_rounds: int = 200,
                         source: str = "path") -> GeometricPath:
    """The smooth rest-to-rest pieces of ``path`` (see the module docstring)."""
    if not step > 0:
        raise InputError("step", "", f"must be > 0 m, got {step}")
    robot = scenario.robot
    X, seg = path_states(scenario, path, source)
    X, seg, _ = _drop_repeats(robot, X, seg, np.arange(len(X)))
    payloads = scenario.payloads()
    aligned = aligned_bases(robot) if align_heading else ()
    splits = sorted(set(stop_indices(scenario, seg)) | set(heading_splits(robot, X, aligned, corner_angle)))
    from planner.checks.configs import ConfigChecks

    checks = ConfigChecks(scenario) if validate else None
    exact: set[int] = set()  # edges a -> a + 1 driven as the planners check them (turn, drive, turn)
    for _ in range(max_rounds):
        pieces, owners = _pieces_for(robot, scenario, X, seg, splits, step, aligned, payloads, exact)
        if not validate:
            return GeometricPath(robot, pieces, aligned, None, splits, step)
        bad = []
        for k, pc in enumerate(pieces):
            s_fail = validate_piece(scenario, pc, checks)
            if s_fail is not None:
                bad.append((k, s_fail))
        if not bad:
            return GeometricPath(robot, pieces, aligned, [], splits, step)
        new, new_exact = set(splits), set(exact)
        failures = []
        last = len(X) - 1
        for k, s_fail in bad:
            role, idx, s_planned = owners[k]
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
        if new == set(splits) and new_exact == exact:
            return GeometricPath(robot, pieces, aligned, failures, splits, step)
        splits, exact = sorted(new), new_exact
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


def _pieces_for(robot, scenario, X, seg, splits, step, aligned, payloads, exact=frozenset()):
    """Pieces between consecutive stops and, per piece, ``(role, planned-state indices,
    their s)``: role ``run`` (a run or edge), ``turn`` (the turn before a run),
    ``pre`` (the turn to the rest yaw before an exact edge) or ``exact``."""
    n = len(robot.platform.model.pose_coords)
    pieces, owners = [], []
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
            yaws = X[b, n + 2::3].copy()
            continue
        V, g, idx = _drop_repeats(robot, X[a:b + 1].copy(), seg[a:b + 1].copy(), idx)
        if len(V) < 2:
            continue
        V = V.copy()
        for j in aligned:
            V[:, n + 3 * j + 2] = yaws[j]
        new, yaws = _run_piece(robot, V, g, step, aligned, yaws, payloads)
        planned_s = np.concatenate([[0.0], np.cumsum(displacement(robot, np.diff(V, axis=0)))])
        for pc in new:
            pieces.append(pc)
            owners.append(("run", idx, planned_s) if pc.kind != "turn" else ("turn", idx, None))
    return pieces, owners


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
