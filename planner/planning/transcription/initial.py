"""Initial guesses of the transcription: state trajectories X (N, 3 + 2p) (platform
position, then each base's x, y) and the full decision vector they imply.

* :func:`default_initial`: the platform on straight lines between the start and the
  way-points, reached at their steps (linear in the step index within a segment); each
  base keeps its start offset from the platform (pinned way-point layouts are met at their
  steps by the same linear blend).
* :func:`initial_from_path`: any planner's :class:`~planner.planning.path.Path` resampled
  to N steps with its way-point states at the given steps (by arc length inside each
  segment), e.g. an OMPL or iterative path as a warm start.
* :func:`decision_vector`: velocities by finite differences, the margin epigraph's
  intervals, tensions and mu from the geometry, and the separating directions of every
  step interval.
"""

from __future__ import annotations

import numpy as np

from planner.errors import InputError
from planner.planning.path import Path
from planner.planning.transcription import clearance as clr
from planner.planning.transcription.margin import numeric_margin
from planner.planning.transcription.tables import tension_intervals
from planner.scenario.model import Scenario
from planner.statics.geometry import cable_geometry


def state_of(platform: np.ndarray, bases: np.ndarray) -> np.ndarray:
    """The transcription state (3 + 2p,) of a platform position and base poses (p, 3)."""
    return np.r_[np.asarray(platform, dtype=float)[:3], np.asarray(bases, dtype=float)[:, :2].ravel()]


def default_initial(scenario: Scenario, steps: int, waypoint_steps: tuple[int, ...]) -> np.ndarray:
    """(N, 3 + 2p) straight-line guess (see the module docstring)."""
    start = scenario.start
    p0 = np.asarray(start.platform, dtype=float)
    offsets = np.asarray(start.bases, dtype=float)[:, :2] - p0[:2]
    X = np.empty((steps, 3 + 2 * scenario.robot.p))
    X[0] = state_of(p0, start.bases)
    prev_step, prev_state = 1, X[0]
    for k, wp in enumerate(scenario.waypoints):
        s = waypoint_steps[k]
        pw = np.asarray(wp.platform, dtype=float)
        if wp.bases is not None:
            target = state_of(pw, wp.bases)
        else:
            target = np.r_[pw, (pw[:2] + offsets).ravel()]
        for e in range(prev_step + 1, s + 1):
            lam = (e - prev_step) / (s - prev_step)
            X[e - 1] = (1 - lam) * prev_state + lam * target
        prev_step, prev_state = s, target
    return X


def _arc(Y: np.ndarray) -> np.ndarray:
    d = np.linalg.norm(np.diff(Y, axis=0), axis=1)
    return np.r_[0.0, np.cumsum(d)]


def initial_from_path(path: Path, steps: int, waypoint_steps) -> np.ndarray:
    """Resample ``path`` to (N, 3 + 2p) states with its way-point states at the 1-based
    ``waypoint_steps`` (the last = N).

    The way-point states are the last state of each segment (``PathState.segment``); a
    segment's states (from the previous way-point state, or the first state) are
    resampled uniformly in arc length of the full state (platform and base positions) to
    the segment's number of steps. The path needs a state for every way-point (a failed
    path whose last segments are missing is refused)."""
    ws = [int(s) for s in waypoint_steps]
    if not path.states:
        raise InputError("initial path", "states", "the path has no states")
    if ws[-1] != steps or any(b <= a for a, b in zip(ws, ws[1:])) or ws[0] < 2:
        raise InputError("initial path", "waypoint_steps", f"need increasing steps from 2 to {steps}, got {ws}")
    Y = np.array([state_of(s.platform, s.bases) for s in path.states])
    seg = np.array([s.segment for s in path.states])
    ends = []
    for k in range(len(ws)):
        idx = np.where(seg == k)[0]
        if len(idx) == 0:
            raise InputError("initial path", "states", f"the path has no state of segment {k} "
                             f"(way-point {k + 1}); it covers {len(set(seg.tolist()))} of {len(ws)} segments")
        ends.append(int(idx[-1]))
    X = np.empty((steps, Y.shape[1]))
    X[0] = Y[0]
    prev_i, prev_step = 0, 1
    for k, end in enumerate(ends):
        part = Y[prev_i:end + 1]
        n = ws[k] - prev_step
        s_arc = _arc(part)
        if s_arc[-1] <= 0 or len(part) < 2:
            samples = np.repeat(part[-1:], n, axis=0)
        else:
            target = np.linspace(0.0, s_arc[-1], n + 1)[1:]
            samples = np.column_stack([np.interp(target, s_arc, part[:, c]) for c in range(part.shape[1])])
        X[prev_step:ws[k]] = samples
        prev_i, prev_step = end, ws[k]
    return X


def decision_vector(built, scenario: Scenario, X: np.ndarray, rws: np.ndarray, dt: float,
                    margin_min: float) -> np.ndarray:
    """The full decision vector (steps 2..N) implied by the states X (N, 3 + 2p)."""
    lay = built.layout
    robot = scenario.robot
    ra = robot.arrays
    yaw = built.yaw
    S = built.steps - 1
    w = np.zeros((S, lay.size))
    for k in range(S):
        x = X[k + 1]
        w[k, lay.x:lay.x + lay.nx] = x
        w[k, lay.v:lay.v + lay.nx] = (X[k + 1] - X[k]) / dt
        bases = np.c_[x[3:].reshape(-1, 2), yaw]
        a, b, L, u = cable_geometry(ra, np.ascontiguousarray(x[:3]), np.ascontiguousarray(bases))
        lo, hi = tension_intervals(built.rows, u)
        bad = lo > hi
        lo[bad] = hi[bad] = np.clip(0.5 * (lo[bad] + hi[bad]), ra.t_min[bad], ra.t_max[bad])
        mu, T = numeric_margin(u, lo, hi, built.pairs, rws[k + 1])
        w[k, lay.mu] = max(mu, margin_min)
        w[k, lay.hi:lay.hi + lay.m] = hi
        for r, i in enumerate(lay.lo_var):
            w[k, lay.lo + r] = lo[i]
        w[k, lay.t:lay.t + T.size] = T.ravel()
    fill_directions(w, built, robot, X, built.active)
    return w.ravel()


def fill_directions(w: np.ndarray, built, robot, X: np.ndarray, mask: np.ndarray | None) -> None:
    """Set, in the blocks ``w`` (N - 1, size), the separating direction of every clearance
    pair selected by ``mask`` (N - 1, n_items) (None: all) to
    :func:`~planner.planning.transcription.clearance.initial_direction` at the states X
    (N, 3 + 2p); the others are left as they are."""
    lay = built.layout
    g0 = clr.parts_at(robot, built.yaw, X[0])
    for k in range(len(X) - 1):
        g1 = clr.parts_at(robot, built.yaw, X[k + 1])
        for i, (it, (ao, na)) in enumerate(zip(built.items, lay.aux)):
            if na and (mask is None or mask[k, i]):
                w[k, ao:ao + na] = clr.initial_direction(it, g0, g1)
        g0 = g1
