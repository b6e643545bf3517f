"""Wrenches the cables must supply (the ``w`` of ``W t = w``), world frame, moments about
the platform origin."""

from __future__ import annotations

import numpy as np
from numba import njit

from planner.errors import InputError
from planner.model.robot import Robot
from planner.statics.frames import platform_frame


@njit(cache=True)
def static_wrench_kernel(model_code: int, pose: np.ndarray, com: np.ndarray, mass: float,
                         gravity: float, external: np.ndarray) -> np.ndarray:
    """(6,) wrench the cables supply to hold ``mass`` [kg] at the platform com (platform
    frame) against gravity and the ``external`` wrench (6,)."""
    _, R = platform_frame(model_code, pose)
    r0 = R[0, 0] * com[0] + R[0, 1] * com[1] + R[0, 2] * com[2]  # R @ com, without BLAS
    r1 = R[1, 0] * com[0] + R[1, 1] * com[1] + R[1, 2] * com[2]
    fz = -mass * gravity
    w = np.empty(6)
    # external wrench of the weight: [0, 0, fz; r x (0, 0, fz)]
    w[0] = -external[0]
    w[1] = -external[1]
    w[2] = -(fz + external[2])
    w[3] = -(r1 * fz + external[3])
    w[4] = -(-r0 * fz + external[4])
    w[5] = -external[5]
    return w


def static_wrench(robot: Robot, pose: np.ndarray, payload: float = 0.0,
                  external: np.ndarray | None = None) -> np.ndarray:
    """The 6-D wrench (6,) the cables must supply to hold the platform still.

    The platform (mass ``robot.platform.mass``) and the carried ``payload`` [kg] both act at
    the platform's centre of mass; ``external`` (6,) is any further wrench applied to the
    platform by its surroundings ([fx, fy, fz, mx, my, mz], N and N m, moments about the
    platform origin). The cables supply minus the sum of all external wrenches.
    """
    if not payload >= 0:
        raise InputError("payload", "", f"must be a number >= 0 kg, got {payload}")
    ext = np.zeros(6) if external is None else np.asarray(external, dtype=float)
    # the pose as a writeable float64 copy: the array type the other compiled kernels pass
    # to platform_frame (a read-only one would compile another specialisation of it)
    return static_wrench_kernel(robot.platform.model.code, np.array(pose, dtype=np.float64),
                                robot.platform.com, robot.platform.mass + payload,
                                robot.gravity, ext)


def reduce_wrench(robot: Robot, w6: np.ndarray) -> np.ndarray:
    """The platform model's components (n,) of a 6-D wrench."""
    return np.asarray(w6, dtype=float)[robot.arrays.wrench_rows]
