"""Floor-plan geometry with shapely: obstacle footprints, their inflation by a base's
radius (plus clearance) as in thesis 6.3, and the free space where a base's centre may
stand."""

from __future__ import annotations

import math

from shapely.geometry import Point, Polygon, box
from shapely.geometry.base import BaseGeometry
from shapely.ops import unary_union

from planner.scenario.model import Box, Cylinder, Obstacle, Scenario


#: segments per quarter circle of the polygonised circles
QUAD_SEGS = 32
#: a polygonised circle (vertices on it) of radius r / CIRCUMSCRIBE contains the true circle of radius r
CIRCUMSCRIBE = math.cos(math.pi / (4 * QUAD_SEGS))


def footprint(obstacle: Obstacle) -> Polygon:
    """The obstacle's projection on the floor."""
    if isinstance(obstacle, Box):
        return Polygon(obstacle.footprint())
    if isinstance(obstacle, Cylinder):
        return Point(obstacle.center).buffer(obstacle.radius, quad_segs=QUAD_SEGS)
    raise TypeError(obstacle)


def inflated(obstacle: Obstacle, base_radius: float, clearance: float = 0.0, margin: float = 0.0) -> BaseGeometry:
    """The footprint grown as the collision checker sees it, then by a circular base's
    radius (and ``margin`` [m] more): a base centre outside it keeps the base body clear of
    the obstacle.

    The checker inflates a box by ``clearance`` on every side (a bigger box: square
    corners, hence a mitred buffer here) and a cylinder in radius; the base radius then
    rounds every corner. The polygon's arcs circumscribe the true ones (radii divided by
    ``CIRCUMSCRIBE``), so the polygon contains the true region."""
    grow = (base_radius + margin) / CIRCUMSCRIBE
    if isinstance(obstacle, Cylinder):
        return Point(obstacle.center[:2]).buffer((obstacle.radius + clearance) / CIRCUMSCRIBE + grow,
                                                 quad_segs=QUAD_SEGS)
    grown = footprint(obstacle).buffer(clearance, join_style="mitre") if clearance > 0 else footprint(obstacle)
    return grown.buffer(grow, quad_segs=QUAD_SEGS)


def free_space(scenario: Scenario, base_radius: float, margin: float = 0.0) -> BaseGeometry:
    """Where the centre of a circular base of ``base_radius`` may stand: the floor bounds
    (shrunk by the radius) minus every obstacle inflated by radius plus clearance (and
    ``margin`` [m] more, see :func:`inflated`)."""
    (x0, y0), (x1, y1) = scenario.floor
    floor = box(x0 + base_radius, y0 + base_radius, x1 - base_radius, y1 - base_radius)
    c = scenario.planning.clearance
    if not scenario.obstacles:
        return floor
    return floor.difference(unary_union([inflated(o, base_radius, c, margin) for o in scenario.obstacles]))


def draw_floor_plan(ax, scenario: Scenario, base_radius: float | None = None) -> None:
    """Draw the floor bounds, the obstacles and, with ``base_radius``, their inflated
    regions on a matplotlib axis (x, y in metres)."""
    from matplotlib.patches import Polygon as Patch

    (x0, y0), (x1, y1) = scenario.floor
    ax.plot([x0, x1, x1, x0, x0], [y0, y0, y1, y1, y0], ls="--", color="0.5", lw=1)
    for o in scenario.obstacles:
        if base_radius is not None:
            for ring in _rings(inflated(o, base_radius, scenario.planning.clearance)):
                ax.add_patch(Patch(ring, closed=True, color="0.85", zorder=1))
        ring = list(footprint(o).exterior.coords)
        ax.add_patch(Patch(ring, closed=True, color="0.55", alpha=0.9, zorder=2))
        c = footprint(o).centroid
        ax.annotate(o.name, (c.x, c.y), fontsize=7, ha="center", va="center", zorder=3)
    ax.set_aspect("equal", adjustable="datalim")


def _rings(geom: BaseGeometry):
    geoms = getattr(geom, "geoms", [geom])
    return [list(g.exterior.coords) for g in geoms if not g.is_empty]
