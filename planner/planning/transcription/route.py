"""A floor-routed initial guess of the transcription (a departure from the thesis' straight
lines; :func:`routed_guess`, chosen by :func:`choose_guess`).

The thesis starts the NLP from straight lines between the way-points, each base keeping its
start offset from the platform (:func:`planner.planning.transcription.initial.default_initial`).
Where an obstacle stands across that motion the start point is far from feasible (on the
generated rooms of ``scripts/bench_robustness.py``: hundreds of clearance rows violated by
up to 0.9 m) and IPOPT spends its iterations pushing the robot through the obstacle with
tiny steps, or stops at a point of local infeasibility.

:func:`routed_guess` sends every part round the obstacles on the floor instead: in each
segment the platform follows :func:`planner.collision.floor_plan.floor_route` in the free
floor of a disc of its radius among the obstacles that rise above it (as the iterative
planner's ``platform_route``), and each base follows its own floor route, in the free
space of its body (obstacles inflated by its radius, the clearance and :data:`MARGIN`),
from where it is to the way-point plus its start offset (moved to the nearest free point
when that is inside an obstacle or off the floor). All parts move together: at a common
fraction of their own routes' lengths. The guess is not certified (cables, margins and the
bases' distances are not considered); it goes to
:func:`planner.planning.transcription.seed.fit_to_seed` like a seed path (way-point
steps, ``dt`` and height range fitted to the speed limits; the auxiliary variables from
their exact values).
"""

from __future__ import annotations

import numpy as np

from planner.planning.path import Path, PathState
from planner.scenario.model import Scenario

#: [m] extra distance kept from the obstacles by the routed base centres
MARGIN = 0.05
#: [m] a base target inside an obstacle is moved this far inside the free space
INSIDE = 0.02


def _free_target(free, q: np.ndarray) -> np.ndarray:
    """q (2,) if ``free`` covers it, else the nearest point of ``free`` shrunk by INSIDE
    (of ``free`` itself when that is empty)."""
    import shapely
    from shapely.geometry import Point
    from shapely.ops import nearest_points

    pt = Point(q)
    if shapely.covers(free, pt):
        return np.asarray(q, dtype=float)
    inner = free.buffer(-INSIDE)
    region = inner if not inner.is_empty else free
    if region.is_empty:
        return np.asarray(q, dtype=float)
    near = nearest_points(region, pt)[0]
    return np.array([near.x, near.y])


def _fractions(route: np.ndarray) -> np.ndarray:
    seg = np.linalg.norm(np.diff(route, axis=0), axis=1)
    cum = np.r_[0.0, np.cumsum(seg)]
    return cum / cum[-1] if cum[-1] > 0 else np.linspace(0.0, 1.0, len(route))


def _at(route: np.ndarray, s: np.ndarray) -> np.ndarray:
    f = _fractions(route)
    return np.column_stack([np.interp(s, f, route[:, c]) for c in range(route.shape[1])])


def routed_guess(scenario: Scenario) -> tuple[Path, dict]:
    """(guess path, record) of the module docstring; the path's states are the routes'
    vertices (every part moves on straight lines between them); the record has per
    segment the number of platform and base route vertices beyond the straight line
    (``detours``) and the bases whose target was moved (``moved``)."""
    from planner.collision.floor_plan import floor_route, free_space

    robot = scenario.robot
    start = scenario.start
    p_prev = np.asarray(start.platform, dtype=float)
    b_prev = np.asarray(start.bases, dtype=float)[:, :2].copy()
    offsets = b_prev - p_prev[:2]
    yaw = np.asarray(start.bases, dtype=float)[:, 2]
    radii = [float(b.radius) for b in robot.bases]
    frees = {r: free_space(scenario, r, margin=MARGIN) for r in set(radii)}
    rp = float(robot.platform.radius or 0.0)
    states = [PathState(p_prev.copy(), np.asarray(start.bases, dtype=float).copy(), float("nan"), "", 0)]
    record = []
    for k, wp in enumerate(scenario.waypoints):
        target = np.asarray(wp.platform, dtype=float)
        high = max(float(p_prev[2]), float(target[2])) - rp
        plat = floor_route(free_space(scenario, rp, margin=MARGIN, above=high), p_prev[:2], target[:2])
        if plat is None:
            plat = np.stack([p_prev[:2], target[:2]])
        routes, moved = [], []
        for j, b in enumerate(robot.bases):
            if wp.bases is not None:
                goal = np.asarray(wp.bases, dtype=float)[j, :2]
            elif b.mobility == "fixed":
                goal = b_prev[j]
            else:
                goal = _free_target(frees[radii[j]], target[:2] + offsets[j])
                if np.any(goal != target[:2] + offsets[j]):
                    moved.append(b.name)
            r = None if b.mobility == "fixed" else floor_route(frees[radii[j]], b_prev[j], goal)
            routes.append(r if r is not None else np.stack([b_prev[j], goal]))
        s = np.unique(np.concatenate([_fractions(plat)] + [_fractions(r) for r in routes]))
        s = s[s > 0]
        P = np.column_stack([_at(plat, s), p_prev[2] + s * (target[2] - p_prev[2])])
        Bs = [_at(r, s) for r in routes]
        for i in range(len(s)):
            bases = np.column_stack([np.array([Bj[i] for Bj in Bs]), yaw])
            states.append(PathState(P[i].copy(), bases, float("nan"), "", k))
        record.append({"detours": int(len(plat) - 2 + sum(len(r) - 2 for r in routes)), "moved": moved})
        p_prev, b_prev = target, np.array([r[-1] for r in routes])
    path = Path(robot=robot.name, scenario=scenario.name, planner="floor routes", seed=None, planning_time=0.0,
                status="guess", reason="", objective="", states=states, extra={})
    return path, {"segments": record}


def violation_score(report) -> float:
    """Sum of the check's violations [m, N] other than speeds (which the seed fit's dt
    meets): how far a guess's states are from valid."""
    return float(sum(by for _, what, by in report.violations if by == by and "speed" not in what))


def choose_guess(scenario: Scenario, st, fixed: set[str], guess: str):
    """(settings, states X (N, 3 + 2p), record) of the initial guess ``guess``:
    ``"routed"`` the fitted :func:`routed_guess`; ``"best"`` whichever of it and the
    thesis' straight lines (:func:`~planner.planning.transcription.initial.default_initial`
    with the unchanged settings) has the smaller :func:`violation_score` by the
    independent check (ties: the straight lines, so a scenario they already serve is
    solved as before). The record names the ``chosen`` guess and both ``scores``."""
    import numpy as np

    from planner.planning.transcription.check import check_states
    from planner.planning.transcription.initial import default_initial
    from planner.planning.transcription.seed import fit_to_seed
    from planner.planning.transcription.tables import step_rws

    def score(s, X) -> float:
        P = X[:, :3]
        B = np.concatenate([X[:, 3:].reshape(len(X), -1, 2), np.broadcast_to(
            np.asarray(scenario.start.bases, dtype=float)[:, 2][None, :, None], (len(X), scenario.robot.p, 1))], axis=2)
        rws = step_rws(scenario, s.segment_of_step(), s.waypoint_steps)
        return violation_score(check_states(scenario, s, P, B, rws, tol=s.tol))

    path, info = routed_guess(scenario)
    st_r, X_r, fit = fit_to_seed(scenario, st, path, fixed)
    info["seed_fit"] = fit
    if guess == "routed":
        return st_r, X_r, {**info, "chosen": "floor routes"}
    X_s = default_initial(scenario, st.steps, st.waypoint_steps)
    scores = {"straight lines": score(st, X_s), "floor routes": score(st_r, X_r)}
    info["scores"] = scores
    if scores["floor routes"] < scores["straight lines"]:
        return st_r, X_r, {**info, "chosen": "floor routes"}
    return st, X_s, {**info, "chosen": "straight lines"}
