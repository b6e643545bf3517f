"""Clearance constraints of the transcription: exact and smooth, by separating planes.

The robot's parts are convex: a base body is a vertical cylinder (radius r_j, height h_j)
standing at its position m_j, the platform a sphere of radius r_p, a cable the segment
from its anchor b_i to its exit a_i, thickened by its radius r_c. Obstacles are inflated
by the clearance as the collision checker does (:class:`planner.collision.world.CollisionWorld`:
boxes by ``clearance`` on every side, cylinders in radius and height).

* Point-like parts against a disc (a base or the platform against a cylinder, the platform
  against a base body): ``|q - o|^2 >= R^2``, smooth and exact.
* Anything against a box, and a cable against a disc: two convex sets are at least R apart
  iff some unit direction n separates them by R: ``n . (x - y) >= R`` for every vertex x of
  the part and y of the obstacle, ``|n|^2 <= 1``. The direction n is a decision variable
  of the step (2-D for floor-plan checks, 3-D otherwise). Bilinear, smooth and exact (no
  smoothed distance, no corner rounding beyond the checker's own geometry); a thesis-style
  ``|m - o|^2 - r >= 0`` (Eq. 6.27c, which mixes a squared distance with a radius) is
  replaced by these.

Pairs that cannot meet are left out, from the heights alone: the platform moves in
``platform_z`` = [z_lo, z_hi], every cable point lies between the platform and the exit
height (the platform stays below the exits), a base body occupies [0, h_j].
A cylinder against the platform or a cable is checked in the floor plan (horizontal n),
exact while the part is below the cylinder's top and conservative above it. A cable is
checked against the other bases' bodies only if the platform may go below their top
(``z_lo < h_j``): above it, the cable rises from the platform and reaches a body's top
height only within ``r_c cot(elevation)`` of the platform, which the platform's own
distance ``r_j + r_p`` from the body covers (and the checker trims the cable there).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from planner.model.robot import Robot
from planner.scenario.model import Box, Cylinder, Scenario

#: slack [m] on the height comparisons that prune pairs: a pair is dropped only if the
#: heights keep the parts at least this far apart (at an exact touch FCL may report a
#: contact, so touching pairs must stay constrained)
Z_TOL = -1e-3


@dataclass(frozen=True)
class Item:
    """One clearance pair. ``kind``: ``base-disc``, ``base-box``, ``platform-disc``,
    ``platform-box``, ``cable-disc``, ``cable-box``, ``platform-base``, ``cable-base``;
    ``part`` the base or cable index (-1 for the platform); ``other`` the obstacle index
    (or the base index for ``*-base``); ``center`` (2,) of a disc; ``corners`` (k, 2) or
    (8, 3) of an inflated box; ``R`` the distance to keep [m]; ``n_aux`` the separating
    direction's dimension (0: none); ``name`` for reports."""

    kind: str
    part: int
    other: int
    center: np.ndarray | None
    corners: np.ndarray | None
    R: float
    n_aux: int
    name: str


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
                items.append(Item("base-disc", j, q, ctr, None, float(o.radius) + c + float(b.radius), 0,
                                  f"base:{b.name} / obstacle:{o.name}"))
            if top + rp > z_lo + Z_TOL:
                items.append(Item("platform-disc", -1, q, ctr, None, float(o.radius) + c + rp, 0,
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
            items.append(Item("platform-base", -1, j, None, None, float(b.radius) + rp, 0,
                              f"platform / base:{b.name}"))
        if z_lo < h - Z_TOL:
            for i, cb in enumerate(robot.cables):
                if int(ra.cable_base[i]) == j:
                    continue
                items.append(Item("cable-base", i, j, None, None, float(b.radius) + 0.5 * float(cb.diameter), 2,
                                  f"cable:{cb.name} / base:{b.name}"))
    return tuple(items)


def rows(item: Item, p, m, a, b, n):
    """Symbolic rows (each ``>= 0``) of ``item`` (casadi SX): platform ``p`` (3,), base
    positions ``m`` list of (2,), cable exits ``a`` and anchors ``b`` lists of (3,), ``n``
    the separating direction (n_aux,) or None."""
    import casadi as ca

    def sq(v):
        return ca.dot(v, v)

    k = item.kind
    R = item.R
    if k == "base-disc":
        return [sq(m[item.part] - item.center) - R * R]
    if k == "platform-disc":
        return [sq(p[:2] - item.center) - R * R]
    if k == "platform-base":
        return [sq(p[:2] - m[item.other]) - R * R]
    out = []
    if k == "base-box":
        for v in item.corners:
            out.append(ca.dot(n, m[item.part] - v) - R)
    elif k == "platform-box":
        for v in item.corners:
            out.append(ca.dot(n, p - v) - R)
    elif k == "cable-disc":
        for x in (a[item.part], b[item.part]):
            out.append(ca.dot(n, x[:2] - item.center) - R)
    elif k == "cable-base":
        for x in (a[item.part], b[item.part]):
            out.append(ca.dot(n, x[:2] - m[item.other]) - R)
    elif k == "cable-box":
        for x in (a[item.part], b[item.part]):
            for v in item.corners:
                out.append(ca.dot(n, x - v) - R)
    else:  # pragma: no cover
        raise ValueError(k)
    out.append(1.0 - sq(n))
    return out


def initial_direction(item: Item, p: np.ndarray, m: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """A unit separating direction guess (n_aux,) at numeric geometry (p (3,), m (p, 2),
    a, b (m, 3)): from the obstacle's nearest point towards the part."""
    k = item.kind
    if k == "base-box":
        x = m[item.part]
        y = _closest_in_polygon(item.corners, x)
        d = x - y
    elif k == "platform-box":
        d = p - _closest_in_box(item.corners, p)
    elif k == "cable-box":
        ctr = item.corners.mean(axis=0)
        x = _closest_on_segment(b[item.part], a[item.part], ctr)
        d = x - _closest_in_box(item.corners, x)
    else:
        o = item.center if k == "cable-disc" else m[item.other]
        x = _closest_on_segment(b[item.part][:2], a[item.part][:2], o)
        d = x - o
    nrm = float(np.linalg.norm(d))
    if nrm < 1e-9:
        d = np.zeros(item.n_aux)
        d[0] = 1.0
        return d
    return d / nrm


def _closest_on_segment(x0: np.ndarray, x1: np.ndarray, q: np.ndarray) -> np.ndarray:
    d = x1 - x0
    dd = float(d @ d)
    s = 0.0 if dd == 0 else min(1.0, max(0.0, float((q - x0) @ d) / dd))
    return x0 + s * d


def _closest_in_polygon(P: np.ndarray, q: np.ndarray) -> np.ndarray:
    from shapely.geometry import Point, Polygon
    from shapely.ops import nearest_points

    poly = Polygon(P)
    if poly.contains(Point(q)):
        return np.asarray(poly.centroid.coords[0])
    return np.asarray(nearest_points(poly.exterior, Point(q))[0].coords[0])


def _closest_in_box(corners: np.ndarray, q: np.ndarray) -> np.ndarray:
    """Nearest point of the (yawed) box with these corners to q (the centre if inside)."""
    ctr = corners.mean(axis=0)
    ex = corners[4] - corners[0]
    ey = corners[2] - corners[0]
    ez = corners[1] - corners[0]
    out = ctr.copy()
    inside = True
    for e in (ex, ey, ez):
        L = float(np.linalg.norm(e))
        u = e / L
        s = float((q - ctr) @ u)
        if abs(s) > 0.5 * L:
            inside = False
        out = out + np.clip(s, -0.5 * L, 0.5 * L) * u
    return ctr if inside else out
