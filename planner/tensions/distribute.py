"""The tension distribution algorithm: centroid of the feasible cable tension domain.

Given ``W t = w`` and the constraints ``G t <= h`` (cable limits and, for an MCDPR, base
tipping, sliding and lift-off; thesis Eq. 3.44), the feasible tensions form a polytope of
dimension r = m - n in the affine set ``t = t_P + N lam``. The solution is its centroid
(midpoint for r = 1, area centroid for r = 2, volume centroid for r >= 3), mapped back by
Eq. 3.24.

Guarantees: when the set is non-empty the result satisfies ``W t = w`` and every row to
round-off; the centroid does not depend on the choice of the null-space basis (centroids
commute with the isometry lam -> t_P + N lam), and it moves continuously with the
configuration and the wrench wherever the set keeps a non-empty interior, so tensions along
a smooth trajectory are continuous. An empty set is reported with the constraints that
conflict, not raised.
"""

from __future__ import annotations


import numpy as np

from planner.errors import RankDeficientError
from planner.model.config import Configuration
from planner.model.robot import Robot
from planner.statics.required_wrench import reduce_wrench, static_wrench
from planner.statics.snapshot import Statics, statics_at
from planner.tensions.conflicts import conflicting_rows
from planner.tensions.evaluator import _CACHE as _EVALUATORS, tda_evaluator
from planner.tensions.interval import feasible_interval
from planner.tensions.lambda_space import RANK_TOL, drop_constant_rows, reduce_to_lambda, search_half_width
from planner.tensions.polygon import clip_polygon, polygon_centroid
from planner.tensions.polytope import chebyshev_centre, polytope_centroid
from planner.tensions.result import TensionDistribution

#: relative tolerance on the constraints (scaled by the largest tension bound)
FEAS_TOL = 1e-10


def distribute_tensions(W: np.ndarray, w: np.ndarray, G: np.ndarray, h: np.ndarray,
                        t_min: np.ndarray, t_max: np.ndarray,
                        labels: tuple[str, ...] | None = None) -> TensionDistribution:
    """Centroid tension distribution for ``W t = w``, ``G t <= h``.

    W (n, m) full row rank, w (n,), G (R, m), h (R,); t_min, t_max (m,) the cable limits
    (they bound the search region; they must also appear among the rows of G).
    Raises :class:`RankDeficientError` if W has rank < n.
    """
    W = np.ascontiguousarray(W, dtype=float)
    G = np.ascontiguousarray(G, dtype=float)
    w = np.ascontiguousarray(w, dtype=float)
    h = np.ascontiguousarray(h, dtype=float)
    n, m = W.shape
    r = m - n
    labels = tuple(labels) if labels is not None else tuple(f"row{k}" for k in range(G.shape[0]))
    tP, N, A, b, ratio = reduce_to_lambda(W, w, G, h)
    if ratio < RANK_TOL:
        raise RankDeficientError("configuration", "", f"the wrench matrix has rank < {n} here "
                                 f"(singular-value ratio {ratio:.1e}): the cables cannot hold the platform")
    bound = search_half_width(tP, t_min, t_max)
    tol = FEAS_TOL * max(1.0, float(np.abs(t_max).max()))

    def done(lam, method, degenerate, vertices):
        t = tP + N @ lam
        return TensionDistribution(True, t, h - G @ t, labels, (), method, degenerate,
                                   lam, tP, N, vertices)

    def infeasible(method, rows):
        return TensionDistribution(False, None, None, labels, tuple(labels[k] for k in rows),
                                   method, False, None, tP, N, None)

    method = {0: "exact", 1: "interval", 2: "polygon"}.get(r, "polytope")
    # Rows constant on W t = w (e.g. a base's total vertical pull when the null space cannot
    # change it) have A_k = 0 up to round-off: decide them alone and drop them, so that
    # neither the interval nor the LPs divide by round-off.
    A, b, keep, worst = drop_constant_rows(A, b, G, tol)
    if worst >= 0:
        return infeasible(method, [int(worst)])

    if r == 0:
        return done(np.zeros(0), method, True, np.zeros((1, 0)))
    if r == 1:
        lo, hi, k_lo, k_hi = feasible_interval(A[:, 0], b, tol)
        if lo > hi + tol:
            return infeasible(method, sorted({int(keep[k_lo]), int(keep[k_hi])}))
        degenerate = hi - lo <= tol
        return done(np.array([0.5 * (lo + hi)]), method, degenerate, np.array([[lo], [hi]]))
    if r == 2:
        V, _ = clip_polygon(A, b, bound)
        if len(V):
            c, area = polygon_centroid(V)
            return done(c, method, area <= 1e-12 * bound * bound, V)
    else:
        centre, radius = chebyshev_centre(A, b, bound)
        if centre is not None and radius > tol:
            V, c = polytope_centroid(A, b, centre)
            return done(c, method, False, V)
    # empty, or without interior: name the conflict, or return a point of the flat set
    rows = conflicting_rows(A, b)
    if rows:
        return infeasible(method, [int(keep[k]) for k in rows])
    centre, radius = chebyshev_centre(A, b, bound)
    if centre is None or radius < -tol:
        viol = np.where(A @ centre - b > tol)[0] if centre is not None else np.arange(len(b))
        return infeasible(method, [int(keep[k]) for k in viol])
    return done(centre, method, True, centre[None, :])


def required_wrench(robot: Robot, config: Configuration, payload: float = 0.0,
                    external: np.ndarray | None = None) -> np.ndarray:
    """The wrench (n,) the cables must supply: weight of platform and payload plus
    ``external`` (6,) applied to the platform, in the platform model's components."""
    return reduce_wrench(robot, static_wrench(robot, config.platform, payload, external))


def tension_distribution(robot: Robot, config: Configuration, payload: float = 0.0,
                         external: np.ndarray | None = None, base_conditions: bool = True,
                         statics: Statics | None = None) -> TensionDistribution:
    """Run the TDA at ``config`` for the static weight of platform plus ``payload`` [kg] and
    an optional ``external`` wrench (6,) on the platform.

    ``base_conditions=False`` gives the classical CDPR distribution (cable limits only).
    Without ``statics``, robots with r <= 2 take one compiled call
    (:mod:`planner.tensions.evaluator`: the same answer, the null space in another basis);
    given the statics, or for r >= 3, :func:`general_tension_distribution`.
    """
    if statics is None:
        hit = _EVALUATORS.get(id(robot))  # tda_evaluator(robot), without its call
        ev = hit[1] if hit is not None and hit[0]() is robot else tda_evaluator(robot)
        return ev(config, payload, external, base_conditions)  # (the general path for r >= 3)
    return general_tension_distribution(robot, config, payload, external, base_conditions, statics)


def general_tension_distribution(robot: Robot, config: Configuration, payload: float = 0.0,
                                 external: np.ndarray | None = None, base_conditions: bool = True,
                                 statics: Statics | None = None) -> TensionDistribution:
    """:func:`tension_distribution` step by step: the statics (or the given ones), the
    required wrench, then :func:`distribute_tensions`."""
    s = statics if statics is not None else statics_at(robot, config, with_bases=base_conditions)
    if base_conditions and s.G.shape[0] != len(robot.constraint_labels):
        raise ValueError("statics were computed without the base rows (with_bases=False) "
                         "but base_conditions=True was asked for")
    G, h = (s.G, s.h) if base_conditions else (s.G[: 2 * robot.m], s.h[: 2 * robot.m])
    labels = robot.constraint_labels if base_conditions else robot.constraint_labels[: 2 * robot.m]
    ra = robot.arrays
    w = required_wrench(robot, config, payload, external)
    try:
        return distribute_tensions(s.W, w, G, h, ra.t_min, ra.t_max, labels)
    except RankDeficientError as exc:
        raise RankDeficientError(
            "configuration", "", f"{exc.problem} (platform {list(config.platform)})") from None


__all__ = ["distribute_tensions", "tension_distribution", "general_tension_distribution", "required_wrench"]
