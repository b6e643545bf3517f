"""The floor plan on a matplotlib axis: floor bounds, obstacle footprints with their names
and, optionally, the obstacles inflated by a base radius (x, y in metres)."""

from __future__ import annotations

from shapely.geometry.base import BaseGeometry

from planner.collision.floor_plan import footprint, inflated
from planner.scenario.model import Scenario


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
