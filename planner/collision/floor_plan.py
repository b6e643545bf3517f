"""Floor-plan geometry with shapely: obstacle footprints, their inflation by a base's
radius (plus clearance) as in thesis 6.3, and the free space where a base's centre may
stand."""

from __future__ import annotations

import math

import numpy as np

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


def free_space(scenario: Scenario, base_radius: float, margin: float = 0.0, above: float | None = None) -> BaseGeometry:
    """Where the centre of a circular base of ``base_radius`` may stand: the floor bounds
    (shrunk by the radius) minus every obstacle inflated by radius plus clearance (and
    ``margin`` [m] more, see :func:`inflated`). With ``above`` [m], only the obstacles
    whose top plus clearance rises above that height count (e.g. what a body moving at
    that height must go round)."""
    (x0, y0), (x1, y1) = scenario.floor
    floor = box(x0 + base_radius, y0 + base_radius, x1 - base_radius, y1 - base_radius)
    c = scenario.planning.clearance
    obstacles = [o for o in scenario.obstacles if above is None or o.top + c > above]
    if not obstacles:
        return floor
    return floor.difference(unary_union([inflated(o, base_radius, c, margin) for o in obstacles]))


def floor_route(free: BaseGeometry, a, b, cell: float = 0.1) -> np.ndarray | None:
    """A short polyline (k, 2) [m] from ``a`` to ``b`` (2,) that stays within ``free`` (a
    shapely region, e.g. :func:`free_space`), or None when they are not connected there.

    The straight segment when ``free`` covers it; otherwise the shortest path on an
    8-connected lattice of ``cell`` [m] over the region (scipy's Dijkstra; lattice edges
    kept where ``free`` covers them; once more at ``cell / 2.5`` when that finds none),
    pulled taut (each vertex joined to the farthest later one it sees)."""
    import shapely

    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    shapely.prepare(free)
    if shapely.covers(free, shapely.linestrings([a, b])):
        return np.stack([a, b])
    if not (shapely.covers(free, shapely.points(a)) and shapely.covers(free, shapely.points(b))):
        return None
    route = _lattice_route(free, a, b, cell)
    if route is None and cell > 0.03:  # a passage narrower than the lattice: once more, finer
        route = _lattice_route(free, a, b, cell / 2.5)
    return route


def _lattice_route(free: BaseGeometry, a: np.ndarray, b: np.ndarray, cell: float) -> np.ndarray | None:
    import shapely
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import dijkstra

    x0, y0, x1, y1 = free.bounds
    gx = np.arange(x0 + cell / 2, x1, cell)
    gy = np.arange(y0 + cell / 2, y1, cell)
    X, Y = np.meshgrid(gx, gy, indexing="ij")
    pts = np.stack([X.ravel(), Y.ravel()], axis=1)
    inside = shapely.covers(free, shapely.points(pts))
    nodes = np.concatenate([pts[inside], a[None], b[None]])
    n = len(nodes)
    ia, ib = n - 2, n - 1
    idx = -np.ones(X.shape, dtype=np.int64)
    idx.ravel()[np.nonzero(inside)[0]] = np.arange(int(inside.sum()))
    src, dst = [], []
    I, J = np.nonzero(idx >= 0)
    for di, dj in ((1, 0), (0, 1), (1, 1), (1, -1)):
        I2, J2 = I + di, J + dj
        valid = (I2 >= 0) & (I2 < X.shape[0]) & (J2 >= 0) & (J2 < X.shape[1])
        s_, t_ = idx[I[valid], J[valid]], idx[I2[valid], J2[valid]]
        keep = t_ >= 0
        src.append(s_[keep])
        dst.append(t_[keep])
    near_a = np.nonzero(np.linalg.norm(nodes[:-2] - a, axis=1) <= 2.5 * cell)[0]
    near_b = np.nonzero(np.linalg.norm(nodes[:-2] - b, axis=1) <= 2.5 * cell)[0]
    src += [np.full(len(near_a), ia), np.full(len(near_b), ib)]
    dst += [near_a, near_b]
    src, dst = np.concatenate(src), np.concatenate(dst)
    ok = shapely.covers(free, shapely.linestrings(np.stack([nodes[src], nodes[dst]], axis=1)))
    src, dst = src[ok], dst[ok]
    w = np.linalg.norm(nodes[src] - nodes[dst], axis=1)
    graph = coo_matrix((w, (src, dst)), shape=(n, n)).tocsr()
    dist, pred = dijkstra(graph, directed=False, indices=ia, return_predecessors=True)
    if not np.isfinite(dist[ib]):
        return None
    chain = [ib]
    while chain[-1] != ia:
        chain.append(int(pred[chain[-1]]))
    route = nodes[chain[::-1]]
    taut = [0]
    while taut[-1] < len(route) - 1:
        i = taut[-1]
        seen = shapely.covers(free, shapely.linestrings(np.stack([np.broadcast_to(route[i], route[i + 1:].shape),
                                                                   route[i + 1:]], axis=1)))
        taut.append(i + 1 + int(np.nonzero(seen)[0].max()))
    return route[taut]
