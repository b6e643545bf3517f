"""Way-points no base layout can serve, refused before any planning.

A way-point whose platform pose lies off the floor, below it, above the highest cable exit
(a suspended platform hangs below its cables' exits), or with the platform inside an obstacle (inflated by the planning clearance, as
every check inflates them) cannot be reached whatever the bases do; planning the segments
before it would only waste their time. :func:`check_waypoints` raises an
:class:`~planner.errors.InputError` naming the way-point (1-based, as the scenario file
lists them), the field and the obstacle.
"""

from __future__ import annotations

import numpy as np

from planner.collision.world import CollisionWorld
from planner.errors import InputError
from planner.model.config import Configuration
from planner.planning.state_space import platform_bounds
from planner.scenario.model import Scenario

_WHERE = {"x": "off the floor", "y": "off the floor", "z": "outside the cables' reach"}


def check_waypoints(scenario: Scenario) -> None:
    """Raise :class:`InputError` for the first way-point no layout can serve (see the
    module docstring); return None when every way-point may be reachable."""
    robot = scenario.robot
    coords = robot.platform.model.pose_coords
    low, high = platform_bounds(scenario)
    world = CollisionWorld(robot, scenario.obstacles, scenario.planning.clearance, 0.0)
    start_bases = np.array(scenario.start.bases, dtype=float)
    start_plat = np.asarray(scenario.start.platform, dtype=float)
    zmax = high[coords.index("z")] if "z" in coords else None
    for k, wp in enumerate(scenario.waypoints):
        field = f"waypoints[{k}].platform"
        label = f"way-point {k + 1}"
        pose = np.asarray(wp.platform, dtype=float)
        if pose.shape != low.shape:
            raise InputError(scenario.source, field, f"{label} has {pose.size} coordinates; the {robot.platform.model.name} "
                             f"platform needs {len(coords)} ({', '.join(coords)})")
        for i, c in enumerate(coords):
            if low[i] - 1e-9 <= pose[i] <= high[i] + 1e-9:
                continue
            if c == "z" and pose[i] > high[i]:
                why = f"z = {pose[i]:g} m lies above the highest cable exit ({zmax:g} m): no cable can hold it there"
            elif c == "z":
                why = f"z = {pose[i]:g} m lies below the floor"
            else:
                why = f"{c} = {pose[i]:g} m lies {_WHERE.get(c, 'outside its range')} ({low[i]:g} .. {high[i]:g} m)"
            raise InputError(scenario.source, field, f"{label} is unreachable: {why}")
        hit = _platform_obstacles(world, robot, pose, start_plat, start_bases)
        if hit:
            c = scenario.planning.clearance
            inflated = f" (obstacles inflated by the planning clearance, {c:g} m)" if c > 0 else ""
            raise InputError(scenario.source, field, f"{label} puts the platform inside obstacle "
                             f"{', '.join(repr(h) for h in hit)}{inflated}: move the way-point or the obstacle")


def _platform_obstacles(world: CollisionWorld, robot, pose: np.ndarray, start_plat: np.ndarray,
                        start_bases: np.ndarray) -> list[str]:
    """Names of the obstacles the platform touches at ``pose`` (any base layout: the bases
    are put at the start layout, moved with the platform where it moves in x-y)."""
    coords = robot.platform.model.pose_coords
    bases = start_bases.copy()
    for i, c in enumerate(coords):
        if c in ("x", "y"):
            bases[:, "xy".index(c)] += pose[i] - start_plat[i]
    found = world.contacts(Configuration(pose, bases))
    names = []
    for ct in found:
        pair = {ct.a, ct.b}
        if "platform" in pair:
            other = (pair - {"platform"}).pop() if len(pair) == 2 else ""
            if other.startswith("obstacle:") and other[9:] not in names:
                names.append(other[9:])
    return names
