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

Layer 1 against the obstacles goes through a uniform grid on (x, y) over the obstacles'
inflated boxes (:func:`obstacle_grid`, built once per world) from
:data:`INDEX_MIN_OBSTACLES` obstacles on: only the obstacles registered in the cells under
the robot's bounding rectangle are tested, each once, and the answer (verdict and the
indices naming the pair) is the one a scan of every obstacle in order gives; below that
count, and for an empty grid, every obstacle is scanned.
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


#: obstacle count from which :func:`obstacle_grid` indexes the obstacles. MoPICK's broad
#: phase per call, scan against grid (scripts/bench_grid_threshold.py, load 2.8-3.1):
#: 4-8 obstacles 0.42-0.43 against 0.56 us, the warehouse's 22 0.36 against 0.47 us, 20 around
#: the robot 0.87 against 0.84 us, 36 1.28 against 0.96 us, 1,004 11.5 against 0.52 us
INDEX_MIN_OBSTACLES = 32


@njit(cache=True, inline="always")
def _cell(v, v0, inv, n):
    """The grid column (or row) of coordinate ``v``: floor((v - v0) * inv) clamped to
    [0, n - 1] (NaN: 0). Monotone in ``v``, so a box overlapping another in x covers a
    column range meeting the other's: the build and the query use this same function."""
    t = (v - v0) * inv
    if t >= 0.0:
        if t < n:
            return int(t)
        return n - 1
    return 0


@njit(cache=True)
def _grid_cells(boxes, x0, y0, inv, nx, ny):
    """CSR table of the obstacles (O, 6) in the nx x ny grid: entries 0..nx*ny of the
    result are offsets into the result itself, cell k = ix * ny + iy holding the obstacle
    indices at [start[k], start[k + 1]) in increasing order."""
    nc = nx * ny
    count = np.zeros(nc + 1, dtype=np.int64)
    for o in range(boxes.shape[0]):
        ix0, ix1 = _cell(boxes[o, 0], x0, inv, nx), _cell(boxes[o, 3], x0, inv, nx)
        iy0, iy1 = _cell(boxes[o, 1], y0, inv, ny), _cell(boxes[o, 4], y0, inv, ny)
        for ix in range(ix0, ix1 + 1):
            for iy in range(iy0, iy1 + 1):
                count[ix * ny + iy + 1] += 1
    out = np.empty(nc + 1 + count.sum(), dtype=np.int64)
    out[0] = nc + 1
    for k in range(nc):
        out[k + 1] = out[k] + count[k + 1]
    fill = out[:nc].copy()
    for o in range(boxes.shape[0]):
        ix0, ix1 = _cell(boxes[o, 0], x0, inv, nx), _cell(boxes[o, 3], x0, inv, nx)
        iy0, iy1 = _cell(boxes[o, 1], y0, inv, ny), _cell(boxes[o, 4], y0, inv, ny)
        for ix in range(ix0, ix1 + 1):
            for iy in range(iy0, iy1 + 1):
                k = ix * ny + iy
                out[fill[k]] = o
                fill[k] += 1
    return out


def obstacle_grid(boxes: np.ndarray, min_count: int | None = None,
                  cell: float | None = None) -> tuple[np.ndarray, np.ndarray]:
    """(params (5,) ``[x0, y0, 1 / cell size, nx, ny]``, cells (int64)) indexing the obstacle
    boxes (O, 6) of :func:`obstacle_boxes`, the ``grid`` argument of
    :func:`may_collide_at` (one argument: Python passes a call of more than 30 arguments
    as ``*args``, which numba cannot inline into the validity kernels); ``cells`` is the
    CSR table of :func:`_grid_cells`. Cells are square, about one obstacle per cell on the
    boxes' bounding rectangle and no smaller than the median box's larger side, at most
    1024 a side (``cell`` [m]: that size instead, within the same limit). Fewer than
    ``min_count`` boxes (default :data:`INDEX_MIN_OBSTACLES`), or boxes not all finite: an
    empty grid (nx = ny = 0), which makes the kernel scan every obstacle."""
    boxes = np.ascontiguousarray(boxes, dtype=float).reshape(-1, 6)
    n = len(boxes)
    if n == 0 or n < (INDEX_MIN_OBSTACLES if min_count is None else min_count) or not np.all(np.isfinite(boxes)):
        return np.zeros(5), np.zeros(1, dtype=np.int64)
    x0, y0 = float(boxes[:, 0].min()), float(boxes[:, 1].min())
    w = max(float(boxes[:, 3].max()) - x0, 1e-9)
    h = max(float(boxes[:, 4].max()) - y0, 1e-9)
    side = float(np.median(np.maximum(boxes[:, 3] - boxes[:, 0], boxes[:, 4] - boxes[:, 1])))
    size = max(math.sqrt(w * h / n), side) if cell is None else float(cell)
    size = max(size, max(w, h) / 1024.0, 1e-9)
    nx, ny = min(int(w / size) + 1, 1024), min(int(h / size) + 1, 1024)
    inv = 1.0 / size
    return np.array([x0, y0, inv, float(nx), float(ny)]), _grid_cells(boxes, x0, y0, inv, nx, ny)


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
def may_collide_at(a, b, L, u, pos, bases, cable_base, tables):
    """(status, a, b) from the configuration's cable geometry (exits ``a`` (m, 3), anchors
    ``b`` (m, 3), lengths ``L`` (m,), unit vectors ``u`` (m, 3)), platform origin ``pos``
    (3,), ``bases`` (p, 3), each cable's base and the world's ``tables``
    (:attr:`planner.collision.world.CollisionWorld.tables`, see :func:`may_collide`): status 0 = certainly free, 1 = base centres ``a``, ``b``
    closer than d_min, 2 = ask FCL (the indices name the first suspect pair), 3 = part
    ``a`` (base index, or p for the platform) touches obstacle ``b``, 4 = base ``a``
    touches base or platform (index p) ``b`` (3 and 4 only between exact shapes:
    ``base_exact`` (p,) bool, ``platform_exact`` bool). Against the obstacles the answer
    names the first obstacle (in index order) a bounding shape meets; ``grid``
    (:func:`obstacle_grid`) restricts the search to the cells under the robot's bounding
    rectangle (an empty grid: every obstacle)."""
    (base_reach, base_height, base_exact, platform_reach, platform_exact, cable_radius, exit_trim, anchor_trim,
     crossable, obstacles, shapes, grid, d_min) = tables
    p = bases.shape[0]
    m = cable_base.shape[0]
    for j in range(p):
        for k in range(j + 1, p):
            dx = bases[j, 0] - bases[k, 0]
            dy = bases[j, 1] - bases[k, 1]
            if dx * dx + dy * dy < d_min * d_min:
                return 1, j, k
    parts = np.empty((p + 2 + m, 6))  # the last row: the robot's bounding box (with a grid)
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
    params, cells = grid
    nx, ny = int(params[3]), int(params[4])
    if nx == 0:
        for o in range(obstacles.shape[0]):
            sh = shapes[o]
            for j in range(p):
                if (_overlap(parts, j, obstacles, o)
                        and column_hits(sh, bases[j, 0], bases[j, 1], base_reach[j], base_height[j])):
                    return (3 if base_exact[j] else 2), j, o
            if _overlap(parts, p, obstacles, o) and sphere_hits(sh, pos, platform_reach):
                return (3 if platform_exact else 2), p, o
            for i in range(m):
                if _overlap(parts, p + 1 + i, obstacles, o) and segment_hits(sh, seg0[i], seg1[i], cable_radius[i]):
                    return 2, p + 1 + i, o
    else:
        # the robot's bounding box (NaN bounds skipped: a part with one meets nothing)
        U = p + 1 + m  # its row in parts
        for d in range(3):
            parts[U, d] = np.inf
            parts[U, d + 3] = -np.inf
        for q in range(U):
            for d in range(3):
                if parts[q, d] < parts[U, d]:
                    parts[U, d] = parts[q, d]
                if parts[q, d + 3] > parts[U, d + 3]:
                    parts[U, d + 3] = parts[q, d + 3]
        if parts[U, 0] <= parts[U, 3] and parts[U, 1] <= parts[U, 4]:
            x0, y0, inv = params[0], params[1], params[2]
            cx0, cx1 = _cell(parts[U, 0], x0, inv, nx), _cell(parts[U, 3], x0, inv, nx)
            cy0, cy1 = _cell(parts[U, 1], y0, inv, ny), _cell(parts[U, 4], y0, inv, ny)
            best, best_st, best_a = obstacles.shape[0], 0, -1
            for cx in range(cx0, cx1 + 1):
                for cy in range(cy0, cy1 + 1):
                    k = cx * ny + cy
                    for t in range(cells[k], cells[k + 1]):
                        o = cells[t]
                        if o >= best:  # a cell's obstacles come in increasing order
                            break
                        if not _overlap(parts, U, obstacles, o):
                            continue
                        # each obstacle once: in the first cell it shares with the rectangle
                        if (cx != max(_cell(obstacles[o, 0], x0, inv, nx), cx0)
                                or cy != max(_cell(obstacles[o, 1], y0, inv, ny), cy0)):
                            continue
                        # the scan's body above, in the same order (written out: inlined as a
                        # function it made the scan 3x slower, called it cost 0.1 us a check)
                        sh = shapes[o]
                        st, ja = 0, -1
                        for j in range(p):
                            if (_overlap(parts, j, obstacles, o)
                                    and column_hits(sh, bases[j, 0], bases[j, 1], base_reach[j], base_height[j])):
                                st, ja = (3 if base_exact[j] else 2), j
                                break
                        if st == 0 and _overlap(parts, p, obstacles, o) and sphere_hits(sh, pos, platform_reach):
                            st, ja = (3 if platform_exact else 2), p
                        if st == 0:
                            for i in range(m):
                                if (_overlap(parts, p + 1 + i, obstacles, o)
                                        and segment_hits(sh, seg0[i], seg1[i], cable_radius[i])):
                                    st, ja = 2, p + 1 + i
                                    break
                        if st != 0:
                            best, best_st, best_a = o, st, ja
                            break
            if best < obstacles.shape[0]:
                return best_st, best_a, best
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


def may_collide(ra, pose, bases, tables):
    """:func:`may_collide_at` at a configuration: platform ``pose`` (n_pose,), ``bases``
    (p, 3); ``tables`` one tuple (base_reach, base_height, base_exact, platform_reach,
    platform_exact, cable_radius, exit_trim, anchor_trim, crossable, obstacles, shapes,
    grid, d_min), in which ``base_reach`` (p,) bounds each base's footprint radius about its origin,
    ``platform_reach`` the platform's radius about its origin; ``crossable`` (m, m) marks
    the cable pairs to test; ``obstacles`` (O, 6) boxes and ``shapes`` (O, 9) rows from
    :func:`obstacle_boxes` and :func:`obstacle_shapes`, ``grid`` from :func:`obstacle_grid`.
    Three compiled calls from Python rather than a compiled kernel of its own: the validity
    kernels call the same three, and a kernel linking them would cost a machine's first run
    another LLVM optimisation of the whole broad phase."""
    a, b, L, u = cable_geometry(ra, pose, bases)
    pos, _ = platform_frame(ra.model_code, pose)
    return may_collide_at(a, b, L, u, pos, bases, ra.cable_base, tables)
