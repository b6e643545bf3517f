"""Twist margin nu (thesis Eq. 5.27): how far the required twist set (RTS) lies inside the
available twist set (ATS), like the capacity margin of the wrenches (Eq. 4.31).

``nu = min over RTS vertices x and ATS facets (e, d) of d - e . x``: positive iff the RTS
is strictly inside the ATS, and then the Euclidean distance (in mixed twist units, m/s and
rad/s) from the RTS to the ATS boundary. The binding facet is named by the joints held at
a velocity limit on it.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass

import numpy as np

from planner.kinematics.first_order import first_order_model
from planner.kinematics.twist_set import TwistSet, available_twist_set
from planner.model.config import Configuration
from planner.model.robot import Robot


@dataclass(frozen=True)
class TwistMargin:
    """``margin`` nu [twist units]; ``binding`` the joints at a limit on the binding facet;
    ``normal`` (n,) its unit normal; ``vertex`` (n,) the RTS vertex closest to it. An
    unbounded ATS without any limiting row gives ``margin = inf``."""

    margin: float
    binding: tuple[str, ...]
    normal: np.ndarray | None
    vertex: np.ndarray | None


def required_twist_set(center, half_widths=None) -> np.ndarray:
    """Vertices (q, n) of a box RTS: ``center`` (n,) and optional ``half_widths`` (n,) in
    the twist components (zero widths collapse, so the default is the single twist)."""
    c = np.asarray(center, dtype=float).reshape(-1)
    if half_widths is None:
        return c[None, :]
    hw = np.abs(np.asarray(half_widths, dtype=float).reshape(-1))
    axes = [(-v, v) if v > 0 else (0.0,) for v in hw]
    return c + np.array(list(itertools.product(*axes)))


def margin_of(ats: TwistSet, rts: np.ndarray) -> TwistMargin:
    """nu of the RTS vertices ``rts`` (q, n) against the facets of ``ats``."""
    rts = np.atleast_2d(np.asarray(rts, dtype=float))
    if len(ats.offsets) == 0:
        return TwistMargin(np.inf, (), None, None)
    vals = ats.offsets[:, None] - ats.normals @ rts.T  # (F, q)
    f, x = np.unravel_index(np.argmin(vals), vals.shape)
    return TwistMargin(float(vals[f, x]), ats.binding[f], ats.normals[f].copy(), rts[x].copy())


def twist_margin(robot: Robot, config: Configuration, rts, moving_bases: bool = True) -> TwistMargin:
    """nu of the RTS ``rts`` (q, n) at ``config``, with the bases moving within their
    mobility (or locked with ``moving_bases=False``)."""
    ats = available_twist_set(first_order_model(robot, config, moving_bases=moving_bases))
    return margin_of(ats, rts)
