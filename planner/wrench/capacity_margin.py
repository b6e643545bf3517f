"""Capacity margin (thesis Eq. 4.31): how far the required wrench set (RWS) lies inside the
available wrench set (AWS).

``mu = min over RWS vertices x and AWS facets (e, d) of d - e . x``: positive iff the RWS is
strictly inside, and then the Euclidean distance from the RWS to the AWS boundary. The
binding facet is reported by the constraints active on the face of the tension set it comes
from (cable limits, base edges, friction faces). The cable-limits-only margin is computed
alongside, so the cost of base stability is visible.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass

import numpy as np

from planner.model.config import Configuration
from planner.model.robot import Robot
from planner.statics.required_wrench import reduce_wrench, static_wrench
from planner.statics.snapshot import Statics, statics_at
from planner.wrench.aws_hrep import WrenchFacets, aws_facets
from planner.wrench.aws_vrep import aws_hull
from planner.wrench.tension_space import tension_spaces


@dataclass(frozen=True)
class CapacityMargin:
    """``margin`` mu [N or N m mixed, as the wrench components]; ``binding`` the constraint
    names of the binding facet; ``normal`` (n,) its unit normal; ``vertex`` (n,) the RWS
    vertex closest to it; ``margin_cdpr`` and ``binding_cdpr`` for cable limits only."""

    margin: float
    binding: tuple[str, ...]
    normal: np.ndarray | None
    vertex: np.ndarray | None
    margin_cdpr: float
    binding_cdpr: tuple[str, ...]


def required_wrench_set(robot: Robot, config: Configuration, payload: float = 0.0,
                        half_widths: np.ndarray | None = None,
                        external: np.ndarray | None = None) -> np.ndarray:
    """Vertices (q, n) of the RWS: the static wrench of platform plus ``payload`` (and
    ``external``), and, with ``half_widths`` (6,) [fx, fy, fz, mx, my, mz], the box of those
    half-widths around it in the platform model's components (2^n vertices; zero widths
    collapse)."""
    w0 = reduce_wrench(robot, static_wrench(robot, config.platform, payload, external))
    if half_widths is None:
        return w0[None, :]
    hw = reduce_wrench(robot, np.abs(np.asarray(half_widths, dtype=float)))
    axes = [(-v, v) if v > 0 else (0.0,) for v in hw]
    return w0 + np.array(list(itertools.product(*axes)))


def margin_from_facets(facets: WrenchFacets, rws: np.ndarray):
    """(mu, facet index, RWS vertex index); mu = -inf when the AWS is empty or flat."""
    if len(facets.offsets) == 0:
        return -np.inf, -1, -1
    vals = facets.offsets[:, None] - facets.normals @ rws.T  # (F, q)
    k, x = np.unravel_index(np.argmin(vals), vals.shape)
    return float(vals[k, x]), int(k), int(x)


def required_wrench_sets(robot: Robot, poses: np.ndarray, bases: np.ndarray, payload=0.0,
                         half_widths: np.ndarray | None = None) -> np.ndarray:
    """RWS vertices (K, q, n) of K configurations (``poses`` (K, n_pose), ``bases`` (K, p, 3)),
    ``payload`` [kg] scalar or (K,): :func:`required_wrench_set` at each, computed once per
    payload when the platform's centre of mass is its origin (the set then does not depend
    on the pose)."""
    P = np.asarray(poses, dtype=float)
    B = np.asarray(bases, dtype=float)
    payload = np.broadcast_to(np.asarray(payload, dtype=float), (len(P),))
    out = None
    cache: dict[float, np.ndarray] = {}
    constant = not np.any(robot.platform.com)
    for k in range(len(P)):
        key = float(payload[k])
        if constant and key in cache:
            v = cache[key]
        else:
            v = required_wrench_set(robot, Configuration(P[k], B[k]), key, half_widths)
            cache[key] = v
        if out is None:
            out = np.empty((len(P),) + v.shape)
        out[k] = v
    return out if out is not None else np.zeros((0, 1, robot.n))


def capacity_margin(robot: Robot, config: Configuration, rws: np.ndarray | None = None,
                    payload: float = 0.0, statics: Statics | None = None,
                    method: str = "hsm") -> CapacityMargin:
    """Capacity margin of ``rws`` (q, n) (default: the static weight of platform and payload)
    at ``config``, by the hyperplane shifting method (``method="hsm"``) or from Qhull's hull
    of the tension-space vertices (``method="hull"``, the reference)."""
    s = statics if statics is not None else statics_at(robot, config)
    if rws is None:
        rws = required_wrench_set(robot, config, payload)
    rws = np.atleast_2d(np.asarray(rws, dtype=float))
    results = []
    for with_bases in (True, False):
        spaces = tension_spaces(robot, s, with_bases)
        if method == "hull":
            hull = aws_hull(s.W, spaces)
            facets = WrenchFacets(hull.normals, hull.offsets, tuple(() for _ in hull.offsets))
        elif method == "hsm":
            facets = aws_facets(s.W, spaces, robot.m)
        else:
            raise ValueError(f"unknown method {method!r} (hsm or hull)")
        mu, k, x = margin_from_facets(facets, rws)
        if k < 0:
            results.append((mu, ("aws_empty_or_flat",), None, None))
        else:
            results.append((mu, facets.binding[k], facets.normals[k], rws[x]))
    (mu, binding, normal, vertex), (mu_c, binding_c, _, _) = results
    return CapacityMargin(mu, binding, normal, vertex, mu_c, binding_c)


def binding_names(robot: Robot, config: Configuration, rws: np.ndarray, evaluator=None) -> tuple[float, tuple[str, ...]]:
    """(margin, names of the constraints binding it) at ``config`` for ``rws`` (q, n): the
    binding facet's normal from the fast evaluator (:mod:`planner.wrench.fast_margin`),
    named by :func:`planner.wrench.aws_hrep.face_info` (one face instead of every candidate
    plane :func:`capacity_margin` names); where the fast evaluator finds no facet (an empty
    or flat AWS), :func:`capacity_margin`'s answer."""
    from planner.wrench.aws_hrep import face_info
    from planner.wrench.fast_margin import evaluator as fast_evaluator

    ev = evaluator if evaluator is not None else fast_evaluator(robot)
    mu, e, _ = ev.binding(config.platform, config.bases, rws)
    if not (np.isfinite(mu) and np.all(np.isfinite(e))):
        res = capacity_margin(robot, config, rws)
        return float(res.margin), res.binding
    s = statics_at(robot, config)
    return float(mu), face_info(s.W, tension_spaces(robot, s, True), e)[1]
