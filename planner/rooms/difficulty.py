"""The recorded difficulty of a room (MotionBenchMaker records its scenes' parameters the
same way): how cluttered it is and how close to its limits its way-points are."""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np
from shapely.geometry import LineString, box
from shapely.ops import unary_union

from planner.rooms.certify import Certificate
from planner.rooms.sampling import footprint
from planner.scenario.model import Scenario


@dataclass(frozen=True)
class Difficulty:
    """``obstacles`` count; ``free_area`` fraction of the floor no obstacle stands on;
    ``least_margin`` [N] the least certified capacity margin (start and way-points: the
    closer to ``margin_min``, the harder); ``margin_min`` [N] the room's floor for it;
    ``blocked_segments`` segments whose straight platform line (x-y) crosses an obstacle
    taller than the platform there, so a planner must go round; ``path_length`` [m] of the
    straight platform lines through the way-points."""

    obstacles: int
    free_area: float
    least_margin: float
    margin_min: float
    blocked_segments: int
    path_length: float

    def as_dict(self) -> dict:
        return {k: (round(v, 4) if isinstance(v, float) else v) for k, v in asdict(self).items()}


def _xyz(coords: tuple[str, ...], pose) -> tuple[float, float, float]:
    named = dict(zip(coords, (float(v) for v in pose)))
    return named.get("x", 0.0), named.get("y", 0.0), named.get("z", 0.0)


def difficulty(scenario: Scenario, cert: Certificate) -> Difficulty:
    """The :class:`Difficulty` of a certified room."""
    floor = np.asarray(scenario.floor, dtype=float)
    region = box(floor[0, 0], floor[0, 1], floor[1, 0], floor[1, 1])
    shapes = [footprint(o) for o in scenario.obstacles]
    covered = unary_union(shapes).intersection(region).area if shapes else 0.0
    coords = scenario.robot.platform.model.pose_coords
    poses = [_xyz(coords, scenario.start.platform)] + [_xyz(coords, w.platform) for w in scenario.waypoints]
    blocked = 0
    length = 0.0
    for (x0, y0, z0), (x1, y1, z1) in zip(poses[:-1], poses[1:]):
        length += float(np.linalg.norm([x1 - x0, y1 - y0, z1 - z0]))
        line = LineString([(x0, y0), (x1, y1)]) if (x0, y0) != (x1, y1) else None
        if line is None:
            continue
        if any(o.top > min(z0, z1) and s.intersects(line) for o, s in zip(scenario.obstacles, shapes)):
            blocked += 1
    return Difficulty(len(scenario.obstacles), float(1.0 - covered / region.area), cert.least_margin,
                      float(scenario.planning.margin_min), blocked, length)
