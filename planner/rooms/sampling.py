"""Seeded sampling of a room's floor, obstacles and way-points (pure: a numpy generator
in, model values out).

Two families of rooms, by the platform model:

- **spatial** (platform with x and y: ``point3``, ``spatial6``): a rectangular floor with
  station tables (low boxes the platform picks from and places on), shelves (long boxes
  taller than the cable exits) and pillars (tall cylinders); the bases must drive round
  them and keep the cables clear of them.
- **planar** (``point2``, ``planar3``: the x-z plane): a strip along x with crates (the
  stations) and low posts in the cables' plane, below the exits so that cables can pass
  over them.

Sizes scale with the highest cable exit ``z_exit`` (MoPICK: 1.2 m), so the same request
makes sense for robots of other sizes. Obstacle footprints keep at least ``gap`` between
one another (shapely distances), so that a base can pass between any two.
"""

from __future__ import annotations

import numpy as np
from shapely.geometry import Point, Polygon, box

from planner.errors import InputError
from planner.scenario.model import Box, Cylinder, Obstacle

#: tries to place one obstacle before the room is given up as too dense
PLACEMENT_TRIES = 300


class TooDense(Exception):
    """The obstacles asked for do not fit on the floor with the gaps asked for."""


def family(pose_coords: tuple[str, ...]) -> str:
    """``spatial`` when the platform moves in x and y, ``planar`` (the x-z plane) otherwise."""
    return "spatial" if "x" in pose_coords and "y" in pose_coords else "planar"


def footprint(ob: Obstacle) -> Polygon:
    """The obstacle's floor projection (shapely polygon, world x-y)."""
    if isinstance(ob, Box):
        return Polygon(ob.footprint())
    return Point(float(ob.center[0]), float(ob.center[1])).buffer(ob.radius, quad_segs=16)


def sample_floor(rng: np.random.Generator, kind: str, size: tuple[float, float] | None) -> np.ndarray:
    """Floor bounds (2, 2) [[0, ymin], [lx, ymax]] [m]: ``size`` (lx, ly) or drawn
    (spatial 6-10 x 4-7 m; planar 7-10 m along x, 1 m across, centred on y = 0)."""
    if kind == "planar":
        lx = float(size[0]) if size else float(rng.uniform(7.0, 10.0))
        ly = float(size[1]) if size else 1.0
        return np.array([[0.0, -ly / 2], [lx, ly / 2]])
    lx, ly = (float(size[0]), float(size[1])) if size else (float(rng.uniform(6.0, 10.0)), float(rng.uniform(4.0, 7.0)))
    return np.array([[0.0, 0.0], [lx, ly]])


def _shape(rng: np.random.Generator, kind: str, what: str, z_exit: float, name: str, at: np.ndarray) -> Obstacle:
    """One obstacle of kind ``what`` (table | shelf | pillar) centred (x-y) at ``at``."""
    x, y = float(at[0]), float(at[1])
    if kind == "planar":
        if what == "pillar":  # a post in the cables' plane, below the exits
            return Cylinder(name, np.array([x, 0.0]), float(rng.uniform(0.1, 0.25)), float(rng.uniform(0.15, 0.35) * z_exit))
        h = float(rng.uniform(0.15, 0.25) if what == "table" else rng.uniform(0.25, 0.4)) * z_exit
        lx = float(rng.uniform(0.4, 1.0) if what == "table" else rng.uniform(0.8, 1.6))
        return Box(name, np.array([x, 0.0, h / 2]), np.array([lx, 0.8, h]))
    if what == "table":
        h = float(rng.uniform(0.25, 0.33)) * z_exit
        size = np.array([rng.uniform(0.5, 0.9), rng.uniform(0.5, 0.9), h])
        yaw = float(rng.uniform(-np.pi, np.pi)) if rng.random() < 0.3 else 0.0
    elif what == "shelf":
        h = float(rng.uniform(1.3, 1.8)) * z_exit
        size = np.array([rng.uniform(1.2, 2.4), rng.uniform(0.4, 0.8), h])
        yaw = float(rng.choice([0.0, np.pi / 2])) if rng.random() < 0.8 else float(rng.uniform(-np.pi, np.pi))
    else:
        return Cylinder(name, np.array([x, y]), float(rng.uniform(0.12, 0.3)), float(rng.uniform(1.5, 2.5) * z_exit))
    return Box(name, np.array([x, y, size[2] / 2]), size, yaw)


def sample_obstacles(rng: np.random.Generator, kind: str, floor: np.ndarray, count: int, gap: float,
                     z_exit: float, shares: dict[str, float] | None = None) -> list[Obstacle]:
    """``count`` obstacles on ``floor``: the first two are the station tables
    (``station-1`` where the pick happens, ``station-2`` for the place), the others drawn
    from ``shares`` (default: a third each of table, shelf, pillar); each footprint lies on
    the floor (planar strips: centred in its middle 60 %) and at least ``gap`` [m] from the
    others. Raises :class:`TooDense` when one
    does not fit in :data:`PLACEMENT_TRIES` tries."""
    shares = shares or {"table": 1 / 3, "shelf": 1 / 3, "pillar": 1 / 3}
    names = list(shares)
    weights = np.array([shares[n] for n in names], dtype=float)
    weights /= weights.sum()
    floor_poly = box(floor[0, 0], floor[0, 1], floor[1, 0], floor[1, 1])
    placed: list[Obstacle] = []
    shapes: list[Polygon] = []
    counters: dict[str, int] = {}
    for k in range(count):
        what = "table" if k < 2 else str(rng.choice(names, p=weights))
        if k < 2:
            name = f"station-{k + 1}"
        else:
            counters[what] = counters.get(what, 0) + 1
            name = f"{what}-{counters[what]}"
        lo, hi = floor[0].copy(), floor[1].copy()
        if kind == "planar":  # the middle of the strip: x-only bases stand on both sides and cannot pass them
            span = hi[0] - lo[0]
            lo[0], hi[0] = lo[0] + 0.2 * span, hi[0] - 0.2 * span
        for _ in range(PLACEMENT_TRIES):
            at = rng.uniform(lo, hi)
            ob = _shape(rng, kind, what, z_exit, name, at)
            fp = footprint(ob)
            if not floor_poly.contains(fp):
                continue
            if all(fp.distance(s) >= gap for s in shapes):
                placed.append(ob)
                shapes.append(fp)
                break
        else:
            raise TooDense(f"obstacle {k + 1} ({what}) does not fit: {len(placed)} placed with {gap:g} m between them")
    return placed


def free_point(rng: np.random.Generator, floor: np.ndarray, obstacles: list[Obstacle], keep: float,
               inset: float = 0.5, tries: int = 500) -> np.ndarray | None:
    """A floor point (2,) at least ``keep`` [m] from every obstacle footprint and ``inset``
    from the floor's edge (planar strips: on y = 0), or None when none is found."""
    lo = floor[0] + inset
    hi = floor[1] - inset
    planar = floor[1, 1] - floor[0, 1] <= 2 * inset
    shapes = [footprint(o) for o in obstacles]
    for _ in range(tries):
        x = float(rng.uniform(lo[0], hi[0]))
        y = 0.0 if planar else float(rng.uniform(lo[1], hi[1]))
        pt = Point(x, y)
        if all(pt.distance(s) >= keep for s in shapes):
            return np.array([x, y])
    return None


def station_pose(rng: np.random.Generator, table: Obstacle, z_exit: float) -> tuple[float, float, float]:
    """(x, y, z) of the platform above a station table: near its centre, 0.08-0.17
    ``z_exit`` above its top."""
    x, y = float(table.center[0]), float(table.center[1])
    return x, y, float(table.top + rng.uniform(0.08, 0.17) * z_exit)


def pose_vector(coords: tuple[str, ...], x: float, y: float, z: float) -> list[float]:
    """The platform pose in the model's coordinates (angles 0)."""
    named = {"x": x, "y": y, "z": z}
    return [float(named.get(c, 0.0)) for c in coords]


def check_kind(coords: tuple[str, ...], source: str) -> None:
    """Refuse platform models the generator cannot place way-points for."""
    if "z" not in coords or "x" not in coords:
        raise InputError(source, "platform.model", "the room generator needs a platform with x and z coordinates")
