"""A compiled broad phase in front of FCL: axis-aligned bounding boxes of every robot part
(bases, platform, trimmed cables) tested against each other and against the obstacles'
boxes. Disjoint boxes cannot collide, so a configuration whose boxes overlap nowhere is
collision-free without moving a single FCL object; any overlap sends the configuration to
FCL's exact narrow phase. The answer is exact either way: the filter only skips work."""

from __future__ import annotations

import numpy as np
from numba import njit

from planner.statics.geometry import cable_geometry
from planner.statics.frames import platform_frame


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


@njit(cache=True)
def _overlap(A, i, B, k) -> bool:
    return (A[i, 0] <= B[k, 3] and B[k, 0] <= A[i, 3] and A[i, 1] <= B[k, 4] and B[k, 1] <= A[i, 4]
            and A[i, 2] <= B[k, 5] and B[k, 2] <= A[i, 5])


@njit(cache=True)
def may_collide(ra, pose, bases, base_reach, base_height, platform_reach, cable_radius,
                exit_trim, anchor_trim, crossable, obstacles, d_min):
    """(status, a, b): status 0 = certainly free, 1 = base centres closer than d_min,
    2 = some bounding boxes overlap (ask FCL). ``base_reach`` (p,) bounds each base's
    footprint radius about its origin; ``platform_reach`` the platform's radius about its
    origin; ``crossable`` (m, m) marks the cable pairs to test."""
    p = bases.shape[0]
    m = ra.cable_base.shape[0]
    for j in range(p):
        for k in range(j + 1, p):
            dx = bases[j, 0] - bases[k, 0]
            dy = bases[j, 1] - bases[k, 1]
            if dx * dx + dy * dy < d_min * d_min:
                return 1, j, k
    a, b, L, u = cable_geometry(ra, pose, bases)
    pos, _ = platform_frame(ra.model_code, pose)
    parts = np.empty((p + 1 + m, 6))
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
        length = L[i] - exit_trim - anchor_trim
        for d in range(3):
            s0 = b[i, d] + u[i, d] * anchor_trim
            s1 = b[i, d] + u[i, d] * (anchor_trim + max(length, 0.0))
            parts[q, d] = min(s0, s1) - cable_radius[i]
            parts[q, d + 3] = max(s0, s1) + cable_radius[i]
    n_parts = p + 1 + m
    for q in range(n_parts):
        for o in range(obstacles.shape[0]):
            if _overlap(parts, q, obstacles, o):
                return 2, q, o
    # bodies with each other
    for j in range(p + 1):
        for k in range(j + 1, p + 1):
            if _overlap(parts, j, parts, k):
                return 2, j, k
    # cables with the bases they are not attached to
    for i in range(m):
        for j in range(p):
            if j != ra.cable_base[i] and _overlap(parts, p + 1 + i, parts, j):
                return 2, p + 1 + i, j
    for i in range(m):
        for k in range(i + 1, m):
            if crossable[i, k] and _overlap(parts, p + 1 + i, parts, p + 1 + k):
                return 2, p + 1 + i, p + 1 + k
    return 0, -1, -1
