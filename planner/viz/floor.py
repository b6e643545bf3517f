"""The floor plan on a matplotlib axis: floor bounds, obstacle footprints with their names
and, optionally, the obstacles inflated by a base radius (x, y in metres). Every mark
carries a legend label (the first of its kind)."""

from __future__ import annotations

from shapely.geometry.base import BaseGeometry

from planner.collision.floor_plan import footprint, inflated
from planner.scenario.model import Scenario


def draw_floor_plan(ax, scenario: Scenario, base_radius: float | None = None) -> None:
    """Draw the floor bounds, the obstacles (names just below their footprints) and, with
    ``base_radius``, their inflated regions (where a base's centre may not go: the obstacle
    grown by the base radius and the planning clearance) on a matplotlib axis (x, y in m)."""
    from matplotlib.patches import Polygon as Patch

    (x0, y0), (x1, y1) = scenario.floor
    ax.plot([x0, x1, x1, x0, x0], [y0, y0, y1, y1, y0], ls="--", color="0.5", lw=1, label="floor bounds")
    for k, o in enumerate(scenario.obstacles):
        if base_radius is not None:
            for j, ring in enumerate(_rings(inflated(o, base_radius, scenario.planning.clearance))):
                ax.add_patch(Patch(ring, closed=True, color="0.87", zorder=1,
                                   label=f"no-go for a base centre (obstacle + base radius {base_radius:g} m + "
                                   f"clearance {scenario.planning.clearance:g} m)" if k == 0 and j == 0 else None))
        fp = footprint(o)
        ax.add_patch(Patch(list(fp.exterior.coords), closed=True, color="0.55", alpha=0.9, zorder=2,
                           label="obstacle (name below it)" if k == 0 else None))
        minx, miny, maxx, _ = fp.bounds
        ax.annotate(o.name, (0.5 * (minx + maxx), miny), xytext=(0, -2), textcoords="offset points", fontsize=7,
                    ha="center", va="top", zorder=6, bbox={"boxstyle": "round,pad=0.15", "fc": "white", "ec": "none",
                                                            "alpha": 0.8})
    ax.set_aspect("equal", adjustable="datalim")


def _rings(geom: BaseGeometry):
    geoms = getattr(geom, "geoms", [geom])
    return [list(g.exterior.coords) for g in geoms if not g.is_empty]
