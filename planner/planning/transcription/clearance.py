"""Clearance constraints of the transcription: exact and smooth, by separating planes,
for the whole straight motion between consecutive steps (not only at the steps).

The robot's parts are convex: a base body is a vertical cylinder (radius r_j, height h_j)
standing at its position m_j, the platform a sphere of radius r_p, a cable the segment
from its anchor b_i to its exit a_i, thickened by its radius r_c. Obstacles are inflated
by the clearance as the collision checker does (:class:`planner.collision.world.CollisionWorld`:
boxes by ``clearance`` on every side, cylinders in radius and height).

Between steps e - 1 and e every coordinate moves linearly (that is the edge
:meth:`planner.planning.validity.ValidityChecker.motion` checks; the yaws are held), so a
part sweeps the convex hull of its two positions: a base disc a stadium, the platform
sphere a capsule, a cable (each of its points is a convex combination of the four end
points ``a_{e-1}, b_{e-1}, a_e, b_e``) lies in the convex hull of its two end segments,
thickened by r_c. Two convex sets are at least R apart iff some unit direction n
separates them by R, so each pair gets one direction n per step interval (a decision
variable of step e; 2-D for floor-plan checks, 3-D otherwise) and the rows

    n . (x - y) >= R   for every vertex x of the part at BOTH steps and y of the obstacle,
    |n|^2 <= 1.

Bilinear, smooth, and they imply the pair's clearance at the steps themselves (the start
is fixed). Exact for a moving point against a fixed convex set (stadium, capsule); for a
cable the hull of the two end segments contains the swept surface, so the rows are
sufficient and tight where the motion is a translation. Pairs of two moving parts use
the relative vectors, which move linearly too: the platform against a base body
(``p - m_h`` in the floor plan), a cable against another base's body (``a - m_h``,
``b - m_h``), two bases (``m_j - m_h``, at least ``max(d_min, r_j + r_h)`` apart: the
distance of two linearly moving points is convex in time, and the separating rows bound
its minimum, not just its ends), and the cable vector ``a - b`` against the ball of
radius l_min (the cable length is convex along an edge, so l_max at the steps suffices;
l_min needs these rows, added only where the heights do not already keep every cable
longer than l_min). An obstacle cylinder against any point set uses
``n . (x - o) >= R`` (floor plan; R = radius + clearance + part radius).

Pairs that cannot meet are left out, from the heights alone: the platform moves in
``platform_z`` = [z_lo, z_hi] (along the edges too: heights move linearly), every cable
point lies between the platform and the exit height (the platform stays below the
exits), a base body occupies [0, h_j].
A cylinder against the platform or a cable is checked in the floor plan (horizontal n),
exact while the part is below the cylinder's top and conservative above it. A cable is
checked against the other bases' bodies only if the platform may go below their top
(``z_lo < h_j``): above it, the cable rises from the platform and reaches a body's top
height only within ``r_c cot(elevation)`` of the platform, which the platform's own
distance ``r_j + r_p`` from the body covers (at every instant of an edge too, as that
pair is swept).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from planner.model.robot import Robot
from planner.scenario.model import Box, Cylinder, Scenario
from planner.statics.geometry import cable_geometry

#: slack [m] on the height comparisons that prune pairs: a pair is dropped only if the
#: heights keep the parts at least this far apart (at an exact touch FCL may report a
#: contact, so touching pairs must stay constrained)
Z_TOL = -1e-3

#: kinds whose separation rows are base-base distances (kind DIST in the problem, bound
#: ``max(d_min, r_j + r_h)`` given at solve time; their ``R`` is 0)
DISTANCE_KINDS = ("base-base",)


@dataclass(frozen=True)
class Item:
    """One clearance pair. ``kind``: ``base-disc``, ``base-box``, ``platform-disc``,
    ``platform-box``, ``cable-disc``, ``cable-box``, ``platform-base``, ``cable-base``,
    ``base-base``, ``cable-length``; ``part`` the base or cable index (-1 for the
    platform); ``other`` the obstacle index (or the other base's index for ``*-base``);
    ``center`` (2,) of a disc; ``corners`` (4, 2) or (8, 3) of an inflated box; ``R`` the
    distance to keep [m] (0 for ``base-base``, bounded at solve time); ``n_aux`` the
    separating direction's dimension; ``name`` for reports."""

    kind: str
    part: int
    other: int
    center: np.ndarray | None
    corners: np.ndarray | None
    R: float
    n_aux: int
    name: str


class Parts(NamedTuple):
    """The robot's part positions at one step: platform ``p`` (3,), base positions ``m``
    (list of (2,)), cable exits ``a`` and anchors ``b`` (lists of (3,)); symbolic
    (casadi) or numeric (numpy)."""

    p: object
    m: list
    a: list
    b: list


def parts_at(robot: Robot, yaw: np.ndarray, x: np.ndarray) -> Parts:
    """Numeric :class:`Parts` of the transcription state ``x`` (3 + 2p,) with base yaws
    ``yaw`` (p,)."""
    x = np.asarray(x, dtype=float)
    bases = np.ascontiguousarray(np.c_[x[3:].reshape(-1, 2), yaw])
    a, b, _, _ = cable_geometry(robot.arrays, np.ascontiguousarray(x[:3]), bases)
    return Parts(x[:3], list(bases[:, :2]), list(a), list(b))


def box_corners(box: Box, inflate: float) -> np.ndarray:
    """(8, 3) corners of ``box`` grown by ``inflate`` on every side."""
    c, s = np.cos(box.yaw), np.sin(box.yaw)
    R = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    half = 0.5 * np.asarray(box.size, dtype=float) + inflate
    signs = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)], dtype=float)
    return np.asarray(box.center, dtype=float) + (signs * half) @ R.T


def box_z(box: Box, inflate: float) -> tuple[float, float]:
    return (float(box.center[2] - 0.5 * box.size[2] - inflate), float(box.center[2] + 0.5 * box.size[2] + inflate))


def platform_radius(robot: Robot) -> float:
    pl = robot.platform
    return float(pl.radius) if pl.size is None else 0.5 * float(np.linalg.norm(pl.size))


def lengths_need_rows(robot: Robot, z_range: tuple[float, float]) -> list[bool]:
    """Per cable: whether its l_min needs the swept rows (the heights alone do not keep
    ``|a_z - b_z| > l_min`` for every platform height in ``z_range``)."""
    ra = robot.arrays
    z_lo, z_hi = z_range
    out = []
    for i, c in enumerate(robot.cables):
        lmin = float(c.length[0])
        ez, az = float(ra.exit_local[i, 2]), float(ra.anchor_local[i, 2])
        gap = max(ez - (z_hi + az), (z_lo + az) - ez)  # least vertical extent of the cable
        out.append(lmin > 0 and gap < lmin - Z_TOL)
    return out


def clearance_items(scenario: Scenario, z_range: tuple[float, float]) -> tuple[Item, ...]:
    """The clearance pairs of ``scenario`` for a platform in ``z_range``."""
    robot = scenario.robot
    c = float(scenario.planning.clearance)
    z_lo, z_hi = z_range
    rp = platform_radius(robot)
    ra = robot.arrays
    exit_z = ra.exit_local[:, 2]
    items: list[Item] = []
    for q, o in enumerate(scenario.obstacles):
        if isinstance(o, Cylinder):
            ctr = np.asarray(o.center, dtype=float)
            top = float(o.height) + c
            for j, b in enumerate(robot.bases):
                items.append(Item("base-disc", j, q, ctr, None, float(o.radius) + c + float(b.radius), 2,
                                  f"base:{b.name} / obstacle:{o.name}"))
            if top + rp > z_lo + Z_TOL:
                items.append(Item("platform-disc", -1, q, ctr, None, float(o.radius) + c + rp, 2,
                                  f"platform / obstacle:{o.name}"))
            for i, cb in enumerate(robot.cables):
                rc = 0.5 * float(cb.diameter)
                if top + rc > z_lo + Z_TOL:
                    items.append(Item("cable-disc", i, q, ctr, None, float(o.radius) + c + rc, 2,
                                      f"cable:{cb.name} / obstacle:{o.name}"))
        elif isinstance(o, Box):
            corners = box_corners(o, c)
            bottom, top = box_z(o, c)
            for j, b in enumerate(robot.bases):
                if bottom < float(b.height) - Z_TOL:
                    # the floor-plan footprint: the four distinct (x, y) corners, CCW
                    fp = corners[[0, 4, 6, 2], :2]
                    items.append(Item("base-box", j, q, None, fp, float(b.radius), 2,
                                      f"base:{b.name} / obstacle:{o.name}"))
            if top + rp > z_lo + Z_TOL and bottom - rp < z_hi - Z_TOL:
                items.append(Item("platform-box", -1, q, None, corners, rp, 3, f"platform / obstacle:{o.name}"))
            for i, cb in enumerate(robot.cables):
                rc = 0.5 * float(cb.diameter)
                if top + rc > z_lo + Z_TOL and bottom - rc < float(exit_z[i]) - Z_TOL:
                    items.append(Item("cable-box", i, q, None, corners, rc, 3,
                                      f"cable:{cb.name} / obstacle:{o.name}"))
    for j, b in enumerate(robot.bases):
        h = float(b.height)
        if z_lo - rp < h - Z_TOL:
            items.append(Item("platform-base", -1, j, None, None, float(b.radius) + rp, 2,
                              f"platform / base:{b.name}"))
        if z_lo < h - Z_TOL:
            for i, cb in enumerate(robot.cables):
                if int(ra.cable_base[i]) == j:
                    continue
                items.append(Item("cable-base", i, j, None, None, float(b.radius) + 0.5 * float(cb.diameter), 2,
                                  f"cable:{cb.name} / base:{b.name}"))
    for j, b in enumerate(robot.bases):
        for h in range(j + 1, robot.p):
            items.append(Item("base-base", j, h, None, None, 0.0, 2, f"base:{b.name} / base:{robot.bases[h].name}"))
    for i, need in enumerate(lengths_need_rows(robot, z_range)):
        if need:
            items.append(Item("cable-length", i, -1, None, None, float(robot.cables[i].length[0]), 3,
                              f"cable:{robot.cables[i].name} length"))
    return tuple(items)


def part_points(item: Item, g0: Parts, g1: Parts) -> list:
    """The part's vertices at both steps (the end state of the interval before, ``g0``, and
    after, ``g1``), relative to the disc centre or the other moving part where there is
    one; each (n_aux,), symbolic or numeric like the parts."""
    k, i, o = item.kind, item.part, item.other
    out = []
    for g in (g0, g1):
        if k == "base-disc":
            out.append(g.m[i] - item.center)
        elif k == "platform-disc":
            out.append(g.p[:2] - item.center)
        elif k == "platform-base":
            out.append(g.p[:2] - g.m[o])
        elif k == "base-box":
            out.append(g.m[i])
        elif k == "platform-box":
            out.append(g.p)
        elif k == "cable-disc":
            out += [g.a[i][:2] - item.center, g.b[i][:2] - item.center]
        elif k == "cable-base":
            out += [g.a[i][:2] - g.m[o], g.b[i][:2] - g.m[o]]
        elif k == "cable-box":
            out += [g.a[i], g.b[i]]
        elif k == "base-base":
            out.append(g.m[i] - g.m[o])
        elif k == "cable-length":
            out.append(g.a[i] - g.b[i])
        else:  # pragma: no cover
            raise ValueError(k)
    return out


def obstacle_points(item: Item) -> np.ndarray:
    """(l, n_aux) the obstacle's vertices (the origin where the part points are relative)."""
    if item.corners is not None:
        return np.asarray(item.corners, dtype=float)
    return np.zeros((1, item.n_aux))


def rows(item: Item, g0: Parts, g1: Parts, n) -> tuple[list, object]:
    """Symbolic rows (casadi SX) of ``item`` over the interval between the steps with parts
    ``g0`` and ``g1``, ``n`` the interval's separating direction (n_aux,): (separation
    rows ``n . (x - y) - R``, each ``>= 0``, or for ``base-base`` ``n . (m_j - m_h)``, each
    ``>= max(d_min, r_j + r_h)``; the unit row ``1 - |n|^2 >= 0``)."""
    import casadi as ca

    V = obstacle_points(item)
    out = []
    for x in part_points(item, g0, g1):
        for v in V:
            out.append(ca.dot(n, x - v) - item.R if np.any(v) else ca.dot(n, x) - item.R)
    return out, 1.0 - ca.dot(n, n)


_GRIDS: dict[int, np.ndarray] = {}


def direction_grid(dim: int) -> np.ndarray:
    """(G, dim) unit directions: 720 angles in the plane, 2000 Fibonacci points on the
    sphere."""
    g = _GRIDS.get(dim)
    if g is None:
        if dim == 2:
            t = np.linspace(0.0, 2 * np.pi, 720, endpoint=False)
            g = np.c_[np.cos(t), np.sin(t)]
        else:
            k = np.arange(2000) + 0.5
            z = 1.0 - 2.0 * k / 2000
            phi = np.pi * (1.0 + 5 ** 0.5) * k
            r = np.sqrt(1.0 - z * z)
            g = np.c_[r * np.cos(phi), r * np.sin(phi), z]
        _GRIDS[dim] = g
    return g


def separation(item: Item, g0: Parts, g1: Parts, n: np.ndarray) -> np.ndarray:
    """Numeric ``min_x n . x - max_y n . y - R`` of the item's rows for directions ``n``
    (G, n_aux): the least row value per direction (>= 0: n separates the swept part)."""
    X = np.array([np.asarray(x, dtype=float) for x in part_points(item, g0, g1)])
    V = obstacle_points(item)
    return (n @ X.T).min(axis=1) - (n @ V.T).max(axis=1) - item.R


def max_margin_direction(D: np.ndarray) -> np.ndarray | None:
    """The unit direction n (dim,) maximising ``min_i n . D[i]`` over the rows of ``D``
    (M, dim), or None where no direction makes every row positive (the origin is in the
    rows' convex hull).

    That is the least-distance program ``min |x| s.t. D x >= 1`` (then n = x / |x| and
    the least row value is 1 / |x|: the distance of the hull of the rows from the
    origin), solved exactly by Lawson and Hanson's reduction to non-negative least
    squares (``scipy.optimize.nnls``)."""
    from scipy.optimize import nnls

    D = np.asarray(D, dtype=float)
    dim = D.shape[1]
    E = np.vstack([D.T, np.ones((1, len(D)))])
    f = np.zeros(dim + 1)
    f[-1] = 1.0
    u, _ = nnls(E, f)
    r = E @ u - f
    if not np.isfinite(r).all() or r[-1] >= -1e-12:
        return None
    x = -r[:dim] / r[-1]
    nx = float(np.linalg.norm(x))
    return x / nx if nx > 0 else None


def initial_direction(item: Item, g0: Parts, g1: Parts) -> np.ndarray:
    """The separating direction guess (n_aux,) at numeric parts: the one with the largest
    least row value (:func:`max_margin_direction` of the differences of the part's and the
    obstacle's vertices: exact, so a pair that is clear at the guess starts with its rows
    satisfied); where no direction separates, the grid direction
    (:func:`direction_grid`) with the largest least row value (the least violating)."""
    X = np.array([np.asarray(x, dtype=float) for x in part_points(item, g0, g1)])
    V = obstacle_points(item)
    n = max_margin_direction((X[:, None, :] - V[None, :, :]).reshape(-1, item.n_aux))
    if n is not None:
        return n
    G = direction_grid(item.n_aux)
    return G[int(np.argmax(separation(item, g0, g1, G)))].copy()


#: kinds of the pairs of a robot part and an obstacle (the pairs :func:`active_pairs` may leave out)
OBSTACLE_KINDS = ("base-disc", "base-box", "platform-disc", "platform-box", "cable-disc", "cable-box")


def gap_bound(item: Item, g0: Parts, g1: Parts) -> float:
    """A lower bound [m] of the item's slack over the interval (the distance between the
    convex hulls of the part's vertices at both steps and the obstacle's, minus ``R``):
    the distance of the two point sets' centroids less both sets' radii about them."""
    X = np.array([np.asarray(x, dtype=float) for x in part_points(item, g0, g1)])
    V = obstacle_points(item)
    cx, cv = X.mean(axis=0), V.mean(axis=0)
    rx = float(np.linalg.norm(X - cx, axis=1).max())
    rv = float(np.linalg.norm(V - cv, axis=1).max())
    return float(np.linalg.norm(cx - cv)) - rx - rv - item.R


def active_pairs(items: tuple[Item, ...], robot: Robot, yaw: np.ndarray, X: np.ndarray,
                 distance: float) -> np.ndarray:
    """(N - 1, n_items) bool: the pairs to constrain over each step interval of the states
    X (N, 3 + 2p): every pair of the robot's own parts, and each part-obstacle pair whose
    :func:`gap_bound` over that interval is below ``distance`` [m]."""
    X = np.asarray(X, dtype=float)
    out = np.ones((len(X) - 1, len(items)), dtype=bool)
    prunable = [i for i, it in enumerate(items) if it.kind in OBSTACLE_KINDS]
    g0 = parts_at(robot, yaw, X[0])
    for k in range(len(X) - 1):
        g1 = parts_at(robot, yaw, X[k + 1])
        for i in prunable:
            out[k, i] = gap_bound(items[i], g0, g1) < distance
        g0 = g1
    return out
