"""Cheap estimates of how long the robot takes between two platform poses, for sequencing a
shift before anything is planned.

The estimate of going from pose ``a`` to pose ``b`` [s] is the larger of the platform's
shortest floor route round the obstacles that rise above the lower of the two platform
heights (:func:`planner.collision.floor_plan.floor_route`, on a 0.2 m lattice), driven at
the slowest mobile base's ``speed``, and the height change at the slowest cable's
``speed``. Where no floor route joins them the straight line is used (``routed`` False).
It ignores the bases' own detours, accelerations and the time to choose base layouts: the
real planning and timing of the chosen sequence measure those.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from planner.scenario.model import Scenario

#: lattice cell [m] of the estimate's floor routes
CELL = 0.2


@dataclass(frozen=True)
class TravelTimes:
    """``seconds`` (K, K) estimated durations [s] between the poses (row: from);
    ``lengths`` (K, K) the floor routes' lengths [m]; ``routed`` (K, K) False where the
    straight line stood in for a route; ``speed`` [m/s] the driving speed used."""

    seconds: np.ndarray
    lengths: np.ndarray
    routed: np.ndarray
    speed: float


def driving_speed(scenario: Scenario) -> tuple[float, float]:
    """(slowest mobile base's speed, slowest cable's speed) [m/s] of the scenario's robot."""
    robot = scenario.robot
    bases = [b.speed for b in robot.bases if b.mobility != "fixed" and b.speed > 0]
    cables = [c.speed for c in robot.cables if c.speed > 0]
    v_cable = min(cables) if cables else 1.0
    return (min(bases) if bases else v_cable), v_cable


def travel_times(scenario: Scenario, poses: np.ndarray) -> TravelTimes:
    """Estimated durations between every pair of platform ``poses`` (K, n_pose) (world
    frame; x, y and, for spatial models, z first), symmetric, zero on the diagonal."""
    import shapely

    from planner.collision.floor_plan import floor_route, free_space

    P = np.asarray(poses, dtype=float)
    K = len(P)
    v_base, v_cable = driving_speed(scenario)
    spatial = scenario.robot.platform.model.name in ("point3", "spatial6")
    z = P[:, 2] if spatial else np.zeros(K)
    lengths = np.zeros((K, K))
    routed = np.ones((K, K), dtype=bool)
    frees: dict[float, object] = {}
    for i in range(K):
        for j in range(i + 1, K):
            low = float(min(z[i], z[j]))
            if low not in frees:
                frees[low] = free_space(scenario, 0.0, above=low if spatial else None)
                shapely.prepare(frees[low])
            route = floor_route(frees[low], P[i, :2], P[j, :2], cell=CELL)
            if route is None:
                route = np.stack([P[i, :2], P[j, :2]])
                routed[i, j] = routed[j, i] = False
            lengths[i, j] = lengths[j, i] = float(np.sum(np.linalg.norm(np.diff(route, axis=0), axis=1)))
    dz = np.abs(z[:, None] - z[None, :])
    seconds = np.maximum(lengths / v_base, dz / v_cable)
    return TravelTimes(seconds, lengths, routed, float(v_base))
