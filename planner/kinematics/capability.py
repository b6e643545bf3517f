"""Wrench and twist capability along the axes (thesis Figs. 4.8 and 5.3b): the largest
wrench or twist component the platform can produce along (about) each world axis.

Definitions (a 1-D line search against the facets of a polytope ``normals @ x <= offsets``):

* wrench capability along component k, sign s: the largest ``lam >= 0`` such that
  ``w0 + s lam e_k`` lies in the AWS, where ``w0`` is the static wrench the cables supply
  to hold the platform (and payload) still, the other components staying at ``w0``'s. It is
  the largest extra force along (moment about) that axis the cables can supply while
  holding the weight, i.e. the largest external load ``-s lam e_k`` the platform can hold.
  NaN when ``w0`` itself is outside the AWS. [N or N m]
* twist capability along component k, sign s: the largest ``lam`` with ``s lam e_k`` in the
  ATS (pure translation along, or rotation about, that axis; the ATS is centrally
  symmetric, so both signs agree). inf along a direction the ATS does not bound.
  [m/s or rad/s]

"fixed" against "moving" bases: for the wrenches the thesis compares the classical CDPR
(bases bolted down, cable limits only, ``with_bases=False``) with the MCDPR (the bases'
tipping and sliding rows, ``with_bases=True``), which can only shrink the AWS; for the
twists, locked base joints (``moving_bases=False``) against joints following each base's
mobility, which can only grow the ATS.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from planner.kinematics.first_order import first_order_model
from planner.kinematics.twist_set import available_twist_set
from planner.model.config import Configuration
from planner.model.robot import Robot
from planner.statics.snapshot import Statics, statics_at


@dataclass(frozen=True)
class AxisCapability:
    """``names`` (n,) components; ``positive`` and ``negative`` (n,) the largest extent
    along +e_k and -e_k from ``origin`` (n,) [component units]; ``positive_binding`` and
    ``negative_binding`` (n,) the constraint names of the facet that stops each ray (cable
    limits and base rows for wrenches, joints at a velocity limit for twists; empty when
    unknown or unbounded)."""

    names: tuple[str, ...]
    positive: np.ndarray
    negative: np.ndarray
    origin: np.ndarray
    positive_binding: tuple[tuple[str, ...], ...] = ()
    negative_binding: tuple[tuple[str, ...], ...] = ()

    @property
    def absolute(self) -> np.ndarray:
        """(n,) the larger of the two signs: the thesis' "maximum absolute" value."""
        return np.fmax(self.positive, self.negative)

    @property
    def symmetric(self) -> np.ndarray:
        """(n,) the smaller of the two signs: available in both directions."""
        return np.fmin(self.positive, self.negative)


def ray_extent(normals: np.ndarray, offsets: np.ndarray, origin: np.ndarray,
               directions: np.ndarray, tol: float = 1e-9, return_facet: bool = False):
    """Largest ``lam >= 0`` (K,) with ``normals @ (origin + lam d) <= offsets`` for each
    direction d in ``directions`` (K, n): ``inf`` where no row bounds the ray, NaN (all of
    them) when ``origin`` (n,) violates a row by more than ``tol`` (scaled). With
    ``return_facet`` also the index (K,) of the row that stops each ray (-1: none)."""
    normals = np.asarray(normals, dtype=float)
    offsets = np.asarray(offsets, dtype=float)
    D = np.atleast_2d(np.asarray(directions, dtype=float))
    none = np.full(len(D), -1, dtype=np.int64)
    if len(offsets) == 0:
        lam = np.full(len(D), np.inf)
        return (lam, none) if return_facet else lam
    slack = offsets - normals @ np.asarray(origin, dtype=float)  # (F,)
    scale = max(1.0, float(np.abs(offsets).max()))
    if np.any(slack < -tol * scale):
        lam = np.full(len(D), np.nan)
        return (lam, none) if return_facet else lam
    slack = np.maximum(slack, 0.0)
    rate = D @ normals.T  # (K, F)
    with np.errstate(divide="ignore", invalid="ignore"):
        lam = np.where(rate > tol, slack[None, :] / rate, np.inf)
    idx = np.argmin(lam, axis=1)
    out = lam[np.arange(len(D)), idx]
    if not return_facet:
        return out
    return out, np.where(np.isfinite(out), idx, -1)


def axis_capability(normals: np.ndarray, offsets: np.ndarray, origin: np.ndarray,
                    names: tuple[str, ...], binding=None) -> AxisCapability:
    """Extents along +-e_k of every component from ``origin`` in the polytope
    ``normals @ x <= offsets``; ``binding`` (F,) optional constraint names per row."""
    n = len(names)
    I = np.eye(n)
    pos, fp = ray_extent(normals, offsets, origin, I, return_facet=True)
    neg, fn = ray_extent(normals, offsets, origin, -I, return_facet=True)
    if binding is None:
        bp = bn = ()
    else:
        bp = tuple(tuple(binding[f]) if f >= 0 else () for f in fp)
        bn = tuple(tuple(binding[f]) if f >= 0 else () for f in fn)
    return AxisCapability(tuple(names), pos, neg, np.asarray(origin, dtype=float).copy(), bp, bn)


def wrench_capability(robot: Robot, config: Configuration, payload: float = 0.0,
                      with_bases: bool = True, statics: Statics | None = None,
                      method: str = "hsm") -> AxisCapability:
    """Wrench capability along the axes (module docstring) from the AWS facets, by the
    hyperplane shifting method (``method="hsm"``) or Qhull's hull (``"hull"``)."""
    from planner.wrench.aws_hrep import aws_facets
    from planner.wrench.aws_vrep import aws_hull
    from planner.wrench.capacity_margin import required_wrench_set
    from planner.wrench.tension_space import tension_spaces

    s = statics if statics is not None else statics_at(robot, config)
    spaces = tension_spaces(robot, s, with_bases)
    if method == "hsm":
        f = aws_facets(s.W, spaces, robot.m)
        normals, offsets, binding = f.normals, f.offsets, f.binding
    elif method == "hull":
        hull = aws_hull(s.W, spaces)
        normals, offsets, binding = hull.normals, hull.offsets, None
    else:
        raise ValueError(f"unknown method {method!r} (hsm or hull)")
    w0 = required_wrench_set(robot, config, payload)[0]
    if len(offsets) == 0:  # empty or flat AWS
        nan = np.full(robot.n, np.nan)
        return AxisCapability(robot.platform.model.wrench_names, nan, nan.copy(), w0)
    return axis_capability(normals, offsets, w0, robot.platform.model.wrench_names, binding)


def twist_capability(robot: Robot, config: Configuration, moving_bases: bool = True,
                     statics: Statics | None = None) -> AxisCapability:
    """Twist capability along the axes (module docstring) from the exact ATS."""
    model = first_order_model(robot, config, statics, moving_bases)
    ats = available_twist_set(model)
    return axis_capability(ats.normals, ats.offsets, np.zeros(model.n), model.twist_names, ats.binding)
