"""All statics quantities of one configuration, computed once."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit

from planner.model.config import Configuration
from planner.model.robot import Robot
from planner.statics.base_stability import (contact_resultants, normalized_zmp, tension_constraints,
                                            zmp_from_resultants)
from planner.statics.frames import platform_frame
from planner.statics.geometry import cable_geometry_of, kernel_array
from planner.statics.wrench_matrix import select_rows, wrench_matrix_full


@dataclass(frozen=True)
class Statics:
    """Statics at one configuration (world frame).

    ``exits``, ``anchors``, ``units`` (m, 3); ``lengths`` (m,); ``W`` (n, m) wrench matrix;
    ``G`` (R, m), ``h`` (R,) the tension constraints ``G t <= h`` (cable limits, then base
    tipping, sliding and lift-off rows), labelled by ``robot.constraint_labels``.
    """

    robot: Robot
    config: Configuration
    exits: np.ndarray
    anchors: np.ndarray
    lengths: np.ndarray
    units: np.ndarray
    W: np.ndarray
    G: np.ndarray
    h: np.ndarray

    @property
    def labels(self) -> tuple[str, ...]:
        return self.robot.constraint_labels

    def slack(self, t: np.ndarray) -> np.ndarray:
        """h - G t (R,): non-negative where a constraint holds."""
        return self.h - self.G @ np.asarray(t, dtype=float)

    def contact_resultants(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Ground contact force (p, 3) and moment about the world origin (p, 3)."""
        return contact_resultants(self.robot.arrays, self.config.bases, self.exits, self.units,
                                  np.asarray(t, dtype=float))

    def zmp(self, t: np.ndarray) -> np.ndarray:
        """ZMP of each base (p, 2), world frame; NaN where the base has no ground force."""
        return zmp_from_resultants(*self.contact_resultants(t))

    def zmp_normalized(self, t: np.ndarray) -> np.ndarray:
        """Normalised ZMP of each base (p, 2) in its footprint, see :func:`normalized_zmp`."""
        z = self.zmp(t)
        out = np.empty_like(z)
        for j, base in enumerate(self.robot.bases):
            x, y, yaw = self.config.bases[j]
            c, s = np.cos(yaw), np.sin(yaw)
            d = z[j] - (x, y)
            local = np.array([c * d[0] + s * d[1], -s * d[0] + c * d[1]])
            out[j] = normalized_zmp(base.contacts, local)
        return out


@njit(cache=True)
def statics_kernel(ra, pose: np.ndarray, bases: np.ndarray, with_bases: bool):
    """Exits, anchors, lengths, unit vectors, W (n, m), G (R, m), h (R,) in one call."""
    a, b, L, u = cable_geometry_of(ra.model_code, ra.cable_base, ra.exit_local, ra.anchor_local, pose, bases)
    pos, _ = platform_frame(ra.model_code, pose)
    W = select_rows(wrench_matrix_full(b, u, pos), ra.wrench_rows)
    G, h = tension_constraints(ra, bases, a, u, with_bases)
    return a, b, L, u, W, G, h


def statics_at(robot: Robot, config: Configuration, with_bases: bool = True) -> Statics:
    """Compute the cable geometry, wrench matrix and tension constraints at ``config``."""
    out = statics_kernel(robot.arrays, kernel_array(config.platform), kernel_array(config.bases), with_bases)
    return Statics(robot, config, *out)
