"""A compiled broad phase in front of FCL.

Two layers, both conservative (they only skip work, never change FCL's answer):

1. axis-aligned bounding boxes of every robot part (bases, platform, trimmed cables)
   against each other and against the obstacles' boxes;
2. where boxes overlap, a bounding-shape test: each base as the vertical cylinder of its
   reach (its footprint lies inside), the platform as the sphere of its reach, each
   cable as its trimmed segment thickened by the cable radius, against the inflated
   obstacle itself (a box in its own yawed frame, or a vertical cylinder). A part whose
   bounding shape misses the obstacle cannot touch it.

A configuration that passes both layers everywhere is collision-free without moving a
single FCL object. Where the bounding shape is the body itself (a base whose body is a
cylinder, ``radius`` in the robot file; a spherical platform) the layer-2 test is exact
(to ``SLACK``) and a hit is reported as a contact directly; anything else goes to FCL's
exact narrow phase.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from planner.statics.geometry import cable_geometry
from planner.statics.frames import platform_frame

#: slack [m] added to every bounding-shape test so rounding can never drop a contact FCL sees
SLACK = 1e-7
BOX, CYLINDER = 0, 1


def obstacle_boxes(obstacles, clearance: float) -> np.ndarray:
    """(O, 6) [xmin, ymin, zmin, xmax, ymax, zmax] of the obstacles inflated by ``clearance``."""
    from planner.scenario.model import Box

    out = np.empty((len(obstacles), 6))
    for k, o in enumerate(obstacles):
        if isinstance(o, Box):
            c, s = abs(np.cos(o.yaw)), abs(np.sin(o.yaw))
            hx = 0.5 * (c * o.size[0] + s * o.size[1]) + clearance
            hy = 0.5 * (s * o.size[0] + c * o.size[1]) + clearance
            hz = 0.5 * o.size[2] + clearance
            out[k] = [o.center[0] - hx, o.center[1] - hy, o.center[2] - hz,
                      o.center[0] + hx, o.center[1] + hy, o.center[2] + hz]
        else:
            r = o.radius + clearance
            out[k] = [o.center[0] - r, o.center[1] - r, 0.0, o.center[0] + r, o.center[1] + r, o.height + clearance]
    return out


def obstacle_shapes(obstacles, clearance: float) -> np.ndarray:
    """(O, 9) rows describing the inflated obstacles as FCL holds them:
    box ``[0, cx, cy, cz, hx, hy, hz, cos yaw, sin yaw]`` (half sizes);
    cylinder ``[1, cx, cy, zmin, radius, zmax, 0, 0, 0]``."""
    from planner.scenario.model import Box

    out = np.zeros((len(obstacles), 9))
    for k, o in enumerate(obstacles):
        if isinstance(o, Box):
            h = 0.5 * np.asarray(o.size, dtype=float) + clearance
            out[k] = [BOX, o.center[0], o.center[1], o.center[2], h[0], h[1], h[2], np.cos(o.yaw), np.sin(o.yaw)]
        else:
            out[k] = [CYLINDER, o.center[0], o.center[1], 0.0, o.radius + clearance, o.height + clearance, 0, 0, 0]
    return out


@njit(cache=True, inline="always")
def _overlap(A, i, B, k) -> bool:
    return (A[i, 0] <= B[k, 3] and B[k, 0] <= A[i, 3] and A[i, 1] <= B[k, 4] and B[k, 1] <= A[i, 4]
            and A[i, 2] <= B[k, 5] and B[k, 2] <= A[i, 5])


@njit(cache=True, inline="always")
def _to_box_frame(sh, x, y):
    dx, dy = x - sh[1], y - sh[2]
    return sh[7] * dx + sh[8] * dy, -sh[8] * dx + sh[7] * dy


@njit(cache=True)
def column_hits(sh, x, y, r, h) -> bool:
    """Whether the vertical cylinder of radius r from z = 0 to h at (x, y) meets obstacle ``sh``."""
    if sh[0] == BOX:
        if h < sh[3] - sh[6] - SLACK or 0.0 > sh[3] + sh[6] + SLACK:
            return False
        lx, ly = _to_box_frame(sh, x, y)
        ex = max(abs(lx) - sh[4], 0.0)
        ey = max(abs(ly) - sh[5], 0.0)
        return ex * ex + ey * ey <= (r + SLACK) ** 2
    if h < sh[3] - SLACK or 0.0 > sh[5] + SLACK:
        return False
    dx, dy = x - sh[1], y - sh[2]
    return dx * dx + dy * dy <= (r + sh[4] + SLACK) ** 2


@njit(cache=True)
def sphere_hits(sh, c, r) -> bool:
    """Whether the ball of radius r at c (3,) meets obstacle ``sh``."""
    if sh[0] == BOX:
        lx, ly = _to_box_frame(sh, c[0], c[1])
        ex = max(abs(lx) - sh[4], 0.0)
        ey = max(abs(ly) - sh[5], 0.0)
        ez = max(abs(c[2] - sh[3]) - sh[6], 0.0)
        return ex * ex + ey * ey + ez * ez <= (r + SLACK) ** 2
    ez = max(c[2] - sh[5], sh[3] - c[2], 0.0)
    er = max(math.hypot(c[0] - sh[1], c[1] - sh[2]) - sh[4], 0.0)
    return er * er + ez * ez <= (r + SLACK) ** 2


@njit(cache=True, inline="always")
def _clip(s, d, lo, hi, t0, t1):
    """[t0, t1] cut to where s + t d lies in [lo, hi] (empty: t0 > t1)."""
    if abs(d) < 1e-15:
        return (t0, t1) if lo <= s <= hi else (1.0, 0.0)
    ta = (lo - s) / d
    tb = (hi - s) / d
    if ta > tb:
        ta, tb = tb, ta
    return max(t0, ta), min(t1, tb)


@njit(cache=True)
def segment_hits(sh, p0, p1, r) -> bool:
    """Whether the segment p0-p1 thickened by r may meet obstacle ``sh`` (conservative:
    the thickening is taken as a cube for boxes and as a slab plus a disc for cylinders)."""
    r = r + SLACK
    if sh[0] == BOX:
        a0, b0 = _to_box_frame(sh, p0[0], p0[1])
        a1, b1 = _to_box_frame(sh, p1[0], p1[1])
        s0 = (a0, b0, p0[2] - sh[3])
        d = (a1 - a0, b1 - b0, p1[2] - p0[2])
        half = (sh[4] + r, sh[5] + r, sh[6] + r)
        t0, t1 = 0.0, 1.0
        for k in range(3):
            t0, t1 = _clip(s0[k], d[k], -half[k], half[k], t0, t1)
            if t0 > t1:
                return False
        return True
    # cylinder: clip to the slab zmin - r <= z <= zmax + r, then the distance in plan
    zlo, zhi = sh[3] - r, sh[5] + r
    t0, t1 = _clip(p0[2], p1[2] - p0[2], zlo, zhi, 0.0, 1.0)
    if t0 > t1:
        return False
    ax, ay = p0[0] + t0 * (p1[0] - p0[0]) - sh[1], p0[1] + t0 * (p1[1] - p0[1]) - sh[2]
    bx, by = p0[0] + t1 * (p1[0] - p0[0]) - sh[1], p0[1] + t1 * (p1[1] - p0[1]) - sh[2]
    ex, ey = bx - ax, by - ay
    ee = ex * ex + ey * ey
    t = 0.0 if ee < 1e-30 else min(max(-(ax * ex + ay * ey) / ee, 0.0), 1.0)
    qx, qy = ax + t * ex, ay + t * ey
    return qx * qx + qy * qy <= (sh[4] + r) ** 2


@njit(cache=True, inline="always")
def _column_shape(x, y, r, h):
    """A base body as an obstacle row (vertical cylinder) for cable-base tests."""
    sh = np.zeros(9)
    sh[0] = CYLINDER
    sh[1], sh[2], sh[3], sh[4], sh[5] = x, y, 0.0, r, h
    return sh


@njit(cache=True)
def may_collide_at(a, b, L, u, pos, bases, cable_base, base_reach, base_height, base_exact,
                   platform_reach, platform_exact, cable_radius, exit_trim, anchor_trim, crossable,
                   obstacles, shapes, d_min):
    """(status, a, b) from the configuration's cable geometry (exits ``a`` (m, 3), anchors
    ``b`` (m, 3), lengths ``L`` (m,), unit vectors ``u`` (m, 3)), platform origin ``pos``
    (3,) and ``bases`` (p, 3): status 0 = certainly free, 1 = base centres ``a``, ``b``
    closer than d_min, 2 = ask FCL (the indices name the first suspect pair), 3 = part
    ``a`` (base index, or p for the platform) touches obstacle ``b``, 4 = base ``a``
    touches base or platform (index p) ``b`` (3 and 4 only between exact shapes:
    ``base_exact`` (p,) bool, ``platform_exact`` bool)."""
    p = bases.shape[0]
    m = cable_base.shape[0]
    for j in range(p):
        for k in range(j + 1, p):
            dx = bases[j, 0] - bases[k, 0]
            dy = bases[j, 1] - bases[k, 1]
            if dx * dx + dy * dy < d_min * d_min:
                return 1, j, k
    parts = np.empty((p + 1 + m, 6))
    seg0 = np.empty((m, 3))
    seg1 = np.empty((m, 3))
    for j in range(p):
        r = base_reach[j]
        parts[j, 0] = bases[j, 0] - r
        parts[j, 1] = bases[j, 1] - r
        parts[j, 2] = 0.0
        parts[j, 3] = bases[j, 0] + r
        parts[j, 4] = bases[j, 1] + r
        parts[j, 5] = base_height[j]
    for d in range(3):
        parts[p, d] = pos[d] - platform_reach
        parts[p, d + 3] = pos[d] + platform_reach
    for i in range(m):
        q = p + 1 + i
        length = max(L[i] - exit_trim - anchor_trim, 0.0)
        for d in range(3):
            s0 = b[i, d] + u[i, d] * anchor_trim
            s1 = b[i, d] + u[i, d] * (anchor_trim + length)
            seg0[i, d] = s0
            seg1[i, d] = s1
            parts[q, d] = min(s0, s1) - cable_radius[i]
            parts[q, d + 3] = max(s0, s1) + cable_radius[i]
    for o in range(obstacles.shape[0]):
        sh = shapes[o]
        for j in range(p):
            if _overlap(parts, j, obstacles, o) and column_hits(sh, bases[j, 0], bases[j, 1], base_reach[j], base_height[j]):
                return (3 if base_exact[j] else 2), j, o
        if _overlap(parts, p, obstacles, o) and sphere_hits(sh, pos, platform_reach):
            return (3 if platform_exact else 2), p, o
        for i in range(m):
            if _overlap(parts, p + 1 + i, obstacles, o) and segment_hits(sh, seg0[i], seg1[i], cable_radius[i]):
                return 2, p + 1 + i, o
    # bodies with each other (bases as columns, the platform as a ball)
    for j in range(p):
        col = _column_shape(bases[j, 0], bases[j, 1], base_reach[j], base_height[j])
        for k in range(j + 1, p + 1):
            if not _overlap(parts, j, parts, k):
                continue
            if k == p:
                hit = sphere_hits(col, pos, platform_reach)
                exact = base_exact[j] and platform_exact
            else:
                hit = column_hits(col, bases[k, 0], bases[k, 1], base_reach[k], base_height[k])
                exact = base_exact[j] and base_exact[k]
            if hit:
                return (4 if exact else 2), j, k
    # cables with the bases they are not attached to
    for i in range(m):
        for j in range(p):
            if j != cable_base[i] and _overlap(parts, p + 1 + i, parts, j):
                col = _column_shape(bases[j, 0], bases[j, 1], base_reach[j], base_height[j])
                if segment_hits(col, seg0[i], seg1[i], cable_radius[i]):
                    return 2, p + 1 + i, j
    for i in range(m):
        for k in range(i + 1, m):
            if crossable[i, k] and _overlap(parts, p + 1 + i, parts, p + 1 + k):
                return 2, p + 1 + i, p + 1 + k
    return 0, -1, -1


def may_collide(ra, pose, bases, base_reach, base_height, base_exact, platform_reach, platform_exact,
                cable_radius, exit_trim, anchor_trim, crossable, obstacles, shapes, d_min):
    """:func:`may_collide_at` at a configuration: platform ``pose`` (n_pose,), ``bases``
    (p, 3); ``base_reach`` (p,) bounds each base's footprint radius about its origin,
    ``platform_reach`` the platform's radius about its origin; ``crossable`` (m, m) marks
    the cable pairs to test; ``obstacles`` (O, 6) boxes and ``shapes`` (O, 9) rows from
    :func:`obstacle_boxes` and :func:`obstacle_shapes`. Three compiled calls from Python
    rather than a compiled kernel of its own: the validity kernels call the same three, and
    a kernel linking them would cost a machine's first run another LLVM optimisation of
    the whole broad phase."""
    a, b, L, u = cable_geometry(ra, pose, bases)
    pos, _ = platform_frame(ra.model_code, pose)
    return may_collide_at(a, b, L, u, pos, bases, ra.cable_base, base_reach, base_height, base_exact,
                          platform_reach, platform_exact, cable_radius, exit_trim, anchor_trim, crossable,
                          obstacles, shapes, d_min)
