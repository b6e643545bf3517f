"""Helpers shared by the kinematics tests: mobility overrides of random robot cases."""

from __future__ import annotations

import dataclasses

import planner

MOBILITIES = ("holonomic", "diff-drive", "fixed", "x-only")


def with_mobilities(case, mobilities, speed=0.4, yaw_rate=0.7):
    """The case with base j's mobility ``mobilities[j % len]`` (and the given limits)."""
    bases = tuple(dataclasses.replace(b, mobility=mobilities[j % len(mobilities)], speed=speed,
                                      yaw_rate=yaw_rate) for j, b in enumerate(case.robot.bases))
    robot = dataclasses.replace(case.robot, bases=bases)
    config = planner.Configuration.of(robot, case.platform, case.bases)
    return dataclasses.replace(case, robot=robot, config=config)


def small_joint_count(case, mobilities, k_max: int = 4):
    """Mobilities for the case, locking bases from the last one until k <= k_max (keeps the
    brute force small)."""
    from planner.kinematics import first_order_model

    case = with_mobilities(case, list(mobilities))
    while first_order_model(case.robot, case.config).k > k_max:
        mob = [b.mobility for b in case.robot.bases]
        j = max(j for j in range(case.robot.p) if mob[j] != "fixed")
        mob[j] = "fixed"
        case = with_mobilities(case, mob)
    return case
