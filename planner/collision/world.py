"""3-D collision checking with python-fcl: obstacles, base bodies, the platform and each
cable as a thin capsule from its exit point to its anchor.

Checks, each reported with the pair that touches (names ``obstacle:<name>``,
``base:<name>``, ``platform``, ``cable:<name>``):

* base - obstacle, platform - obstacle, cable - obstacle;
* base - base bodies, and base centres closer than ``d_min``;
* platform - base bodies, cable - base bodies;
* cable - cable, for cables that can cross (distinct exit points and distinct anchors;
  cables meeting at a point-mass platform cannot cross without being collinear and are
  not paired).

Obstacles are inflated by ``clearance``; robot-robot checks use the real sizes. A cable is
never checked against what it is attached to (its own base, the platform); its capsule is
trimmed by ``END_TRIM`` at the exit and, at the anchor, by the platform sphere's radius plus
``END_TRIM`` (point masses) or ``END_TRIM`` (box platforms).
"""

from __future__ import annotations

from dataclasses import dataclass

import fcl
import numpy as np

from planner.model.config import Configuration
from planner.model.robot import Robot
from planner.scenario.model import Box, Cylinder, Obstacle
from planner.statics.frames import platform_frame
from planner.statics.geometry import cable_geometry
from planner.collision.broad_phase import may_collide, obstacle_boxes, obstacle_grid, obstacle_shapes

#: length [m] cut from each end of a cable capsule, see the module docstring
END_TRIM = 0.02


@dataclass(frozen=True)
class Contact:
    """Two things that touch (or base centres closer than d_min: kind ``d_min``)."""

    a: str
    b: str
    kind: str = "collision"

    def __str__(self) -> str:
        return f"{self.a} / {self.b}" + (" (closer than d_min)" if self.kind == "d_min" else "")


def _quat_z_to(d: np.ndarray) -> np.ndarray:
    """Unit quaternion (w, x, y, z) rotating +z onto the unit vector d."""
    w = 1.0 + d[2]
    if w < 1e-12:  # d = -z
        return np.array([0.0, 1.0, 0.0, 0.0])
    q = np.array([w, -d[1], d[0], 0.0])
    return q / np.linalg.norm(q)


def _quat_yaw(yaw: float) -> np.ndarray:
    return np.array([np.cos(0.5 * yaw), 0.0, 0.0, np.sin(0.5 * yaw)])


def _rot_to_quat(R: np.ndarray) -> np.ndarray:
    t = np.trace(R)
    if t > 0:
        s = 0.5 / np.sqrt(t + 1.0)
        return np.array([0.25 / s, (R[2, 1] - R[1, 2]) * s, (R[0, 2] - R[2, 0]) * s, (R[1, 0] - R[0, 1]) * s])
    i = int(np.argmax(np.diag(R)))
    j, k = (i + 1) % 3, (i + 2) % 3
    s = 2.0 * np.sqrt(1.0 + R[i, i] - R[j, j] - R[k, k])
    q = np.empty(4)
    q[0] = (R[k, j] - R[j, k]) / s
    q[1 + i] = 0.25 * s
    q[1 + j] = (R[j, i] + R[i, j]) / s
    q[1 + k] = (R[k, i] + R[i, k]) / s
    return q


def _prism(polygon: np.ndarray, height: float) -> fcl.BVHModel:
    """A convex polygon (k, 2) extruded from z = -height/2 to +height/2 as a mesh."""
    k = len(polygon)
    verts = np.vstack([np.c_[polygon, np.full(k, -0.5 * height)], np.c_[polygon, np.full(k, 0.5 * height)]])
    tris = []
    for i in range(1, k - 1):
        tris.append([0, i + 1, i])
        tris.append([k, k + i, k + i + 1])
    for i in range(k):
        j = (i + 1) % k
        tris.append([i, j, k + j])
        tris.append([i, k + j, k + i])
    m = fcl.BVHModel()
    m.beginModel(len(verts), len(tris))
    m.addSubModel(verts, np.array(tris, dtype=np.int64))
    m.endModel()
    return m


class CollisionWorld:
    """The collision scene of one robot among fixed obstacles.

    ``clearance`` inflates the obstacles (boxes by ``clearance`` on every side, cylinders
    in radius and height), so robot-obstacle checks keep that distance while robot-robot
    checks (bases, cables) use the real sizes. The FCL objects are built once and moved
    for each check (cable capsules change their length in place), so the world is not
    thread-safe: build one per worker. ``check(config)`` returns the first
    :class:`Contact` or None; ``contacts(config)`` all of them.

    The compiled broad phase (:mod:`planner.collision.broad_phase`, also called from the
    validity kernel) reads these arrays: ``base_reach``, ``base_height`` (p,) [m] and
    ``base_exact`` (p,) (round bodies), ``platform_reach`` [m] and ``platform_exact``,
    ``cable_radii`` (m,) [m], ``anchor_trim`` [m], ``crossable_matrix`` (m, m),
    ``box_table`` (k, 6) and ``shape_table`` (k, 9) of the inflated obstacles, ``grid``
    indexing them (:func:`planner.collision.broad_phase.obstacle_grid`).
    """

    def __init__(self, robot: Robot, obstacles: tuple[Obstacle, ...] = (), clearance: float = 0.0,
                 d_min: float = 0.0):
        self.robot = robot
        self.clearance = c = float(clearance)
        self.d_min = float(d_min)
        self._names: dict[int, str] = {}
        env = []
        for o in obstacles:
            if isinstance(o, Box):
                g = fcl.Box(*[float(v) + 2 * c for v in o.size])
                tf = fcl.Transform(_quat_yaw(o.yaw), np.asarray(o.center, dtype=float))
            elif isinstance(o, Cylinder):
                g = fcl.Cylinder(float(o.radius) + c, float(o.height) + c)
                tf = fcl.Transform(np.array([o.center[0], o.center[1], 0.5 * (o.height + c)]))
            else:  # pragma: no cover
                raise TypeError(o)
            self._names[id(g)] = f"obstacle:{o.name}"
            env.append(fcl.CollisionObject(g, tf))
        self._env_objects = env
        self.env = fcl.DynamicAABBTreeCollisionManager()
        if env:
            self.env.registerObjects(env)
        self.env.setup()
        self._bases = []
        self._owner: dict[int, int] = {}  # id(geometry) -> base index (bases and their cables)
        for j, b in enumerate(robot.bases):
            g = fcl.Cylinder(b.radius, b.height) if b.radius is not None else _prism(np.asarray(b.footprint), b.height)
            self._names[id(g)] = f"base:{b.name}"
            self._owner[id(g)] = j
            self._bases.append(fcl.CollisionObject(g, fcl.Transform()))
        pl = robot.platform
        if pl.size is not None:
            g = fcl.Box(*[float(v) for v in pl.size])
            self.anchor_trim = END_TRIM
        else:
            g = fcl.Sphere(float(pl.radius))
            self.anchor_trim = float(pl.radius) + END_TRIM
        self._platform_geom = g
        self._names[id(g)] = "platform"
        self._platform = fcl.CollisionObject(g, fcl.Transform())
        self.bodies = fcl.DynamicAABBTreeCollisionManager()
        self.bodies.registerObjects(self._bases + [self._platform])
        self.bodies.setup()
        self._cable_geoms = []
        self._cable_objs = []
        for i, cb in enumerate(robot.cables):
            g = fcl.Capsule(0.5 * cb.diameter, 1.0)
            self._names[id(g)] = f"cable:{cb.name}"
            self._owner[id(g)] = int(robot.arrays.cable_base[i])
            self._cable_geoms.append(g)
            self._cable_objs.append(fcl.CollisionObject(g, fcl.Transform()))
        self.cables = fcl.DynamicAABBTreeCollisionManager()
        self.cables.registerObjects(self._cable_objs)
        self.cables.setup()
        ra = robot.arrays
        self._cable_index = {id(g): i for i, g in enumerate(self._cable_geoms)}
        self._crossable: set[tuple[int, int]] = set()
        if not robot.platform.model.name.startswith("point"):
            for i in range(robot.m):
                for k in range(i + 1, robot.m):
                    same_anchor = np.allclose(ra.anchor_local[i], ra.anchor_local[k])
                    same_exit = ra.cable_base[i] == ra.cable_base[k] and np.allclose(ra.exit_local[i], ra.exit_local[k])
                    if not (same_anchor or same_exit):
                        self._crossable.add((i, k))
        self._request = fcl.CollisionRequest(num_max_contacts=1, enable_contact=True)
        self._request_all = fcl.CollisionRequest(num_max_contacts=10000, enable_contact=True)
        # arrays of the compiled broad phase
        self.box_table = obstacle_boxes(obstacles, c) if obstacles else np.zeros((0, 6))
        self.shape_table = obstacle_shapes(obstacles, c) if obstacles else np.zeros((0, 9))
        self.grid = obstacle_grid(self.box_table)
        self.base_reach = np.array([b.radius if b.radius is not None else float(np.max(np.linalg.norm(b.footprint, axis=1)))
                                     for b in robot.bases])
        self.base_height = np.array([b.height for b in robot.bases])
        self.base_exact = np.array([b.radius is not None for b in robot.bases], dtype=np.bool_)
        self.platform_exact = pl.size is None
        self._obstacle_names = [f"obstacle:{o.name}" for o in obstacles]
        self.platform_reach = float(pl.radius) if pl.size is None else 0.5 * float(np.linalg.norm(pl.size))
        self.cable_radii = np.array([0.5 * cb.diameter for cb in robot.cables])
        self.crossable_matrix = np.zeros((robot.m, robot.m), dtype=np.bool_)
        for i, k in self._crossable:
            self.crossable_matrix[i, k] = True
        #: the compiled broad phase's tables, one tuple (order: :func:`planner.collision.broad_phase.may_collide`)
        self.tables = (self.base_reach, self.base_height, self.base_exact, float(self.platform_reach),
                       bool(self.platform_exact), self.cable_radii, END_TRIM, float(self.anchor_trim),
                       self.crossable_matrix, self.box_table, self.shape_table, self.grid, float(self.d_min))

    # ------------------------------------------------------------------ poses
    def _place(self, config: Configuration) -> np.ndarray:
        """Move every FCL object to ``config``; returns the cable lengths (m,)."""
        ra = self.robot.arrays
        pose = np.ascontiguousarray(config.platform, dtype=float)
        bases = np.ascontiguousarray(config.bases, dtype=float)
        a, b, L, u = cable_geometry(ra, pose, bases)
        for obj, base, (x, y, yaw) in zip(self._bases, self.robot.bases, bases):
            obj.setQuatRotation(_quat_yaw(yaw))
            obj.setTranslation(np.array([x, y, 0.5 * base.height]))
        pos, R = platform_frame(ra.model_code, pose)
        self._platform.setQuatRotation(_rot_to_quat(R))
        self._platform.setTranslation(pos)
        self.bodies.update()
        for i, (g, obj) in enumerate(zip(self._cable_geoms, self._cable_objs)):
            length = max(L[i] - END_TRIM - self.anchor_trim, 1e-6)
            g.lz = float(length)
            g.computeLocalAABB()
            # u points from the anchor b to the exit a
            obj.setQuatRotation(_quat_z_to(u[i]))
            obj.setTranslation(b[i] + u[i] * (self.anchor_trim + 0.5 * length))
        self.cables.update()
        return L

    # ------------------------------------------------------------------ checks
    def _name(self, geom) -> str:
        return self._names.get(id(geom), "?")

    def _collide(self, mgr, other, found: list, first_only: bool, ignore=None) -> None:
        """Append the contacts between two managers (``other`` None: within ``mgr``).
        Pairs for which ``ignore(id(geom1), id(geom2))`` holds are skipped; the filter runs
        in a Python callback, called by FCL's broad phase for overlapping bounding boxes only."""
        request = self._request if first_only else self._request_all
        if ignore is None:
            data = fcl.CollisionData(request=request)
            if other is None:
                mgr.collide(data, fcl.defaultCollisionCallback)
            else:
                mgr.collide(other, data, fcl.defaultCollisionCallback)
            seen = set()
            for ct in data.result.contacts:
                pair = Contact(self._name(ct.o1), self._name(ct.o2))
                if pair not in seen:
                    seen.add(pair)
                    found.append(pair)
            return

        def callback(o1, o2, _cdata):
            res = fcl.CollisionResult()
            if fcl.collide(o1, o2, request, res):
                ct = res.contacts[0]
                if not ignore(id(ct.o1), id(ct.o2)):
                    found.append(Contact(self._name(ct.o1), self._name(ct.o2)))
                    return first_only
            return False

        if other is None:
            mgr.collide(fcl.CollisionData(), callback)
        else:
            mgr.collide(other, fcl.CollisionData(), callback)

    def _cable_body_attached(self, g1: int, g2: int) -> bool:
        """A cable touching its own base or the platform (it is attached to both)."""
        if g1 not in self._cable_index:
            g1, g2 = g2, g1
        return g2 == id(self._platform_geom) or self._owner.get(g1) == self._owner.get(g2)

    def _cables_adjacent(self, g1: int, g2: int) -> bool:
        i, k = sorted((self._cable_index[g1], self._cable_index[g2]))
        return (i, k) not in self._crossable

    def contacts(self, config: Configuration, first_only: bool = False) -> list[Contact]:
        """The contacts at ``config``: every touching pair, or the first one found."""
        found: list[Contact] = []
        xy = np.asarray(config.bases)[:, :2]
        names = [b.name for b in self.robot.bases]
        for j in range(len(xy)):
            for k in range(j + 1, len(xy)):
                if np.linalg.norm(xy[j] - xy[k]) < self.d_min:
                    found.append(Contact(f"base:{names[j]}", f"base:{names[k]}", "d_min"))
                    if first_only:
                        return found
        self._place(config)
        steps = [
            lambda: self._collide(self.bodies, self.env, found, first_only),
            lambda: self._collide(self.bodies, None, found, first_only),
            lambda: self._collide(self.cables, self.env, found, first_only),
            lambda: self._collide(self.cables, self.bodies, found, first_only, self._cable_body_attached),
        ]
        if self._crossable:
            steps.append(lambda: self._collide(self.cables, None, found, first_only, self._cables_adjacent))
        for step in steps:
            step()
            if found and first_only:
                return found[:1]
        return found

    def obstacle_distance(self, config: Configuration) -> float:
        """Least distance [m] between the robot (bases, platform, cables) and the obstacles
        at ``config`` (FCL's distance query; obstacles as inflated by the clearance, so a world
        built with clearance 0 gives the real clearance); 0 where they touch, inf without
        obstacles."""
        if not self._env_objects:
            return float("inf")
        self._place(config)
        best = float("inf")
        for mgr in (self.bodies, self.cables):
            data = fcl.DistanceData()
            mgr.distance(self.env, data, fcl.defaultDistanceCallback)
            best = min(best, float(data.result.min_distance))
        return max(best, 0.0)

    def check(self, config: Configuration) -> Contact | None:
        """The first contact at ``config``, or None when it is collision-free.

        The compiled broad phase answers first (see :mod:`planner.collision.broad_phase`);
        FCL's narrow phase runs only where a bounding shape meets something."""
        status, j, k = may_collide(self.robot.arrays, np.ascontiguousarray(config.platform, dtype=float),
                                   np.ascontiguousarray(config.bases, dtype=float), self.tables)
        return self.resolve(config, status, j, k)

    def resolve(self, config: Configuration, status: int, j: int, k: int) -> Contact | None:
        """The contact for a broad-phase answer ``(status, j, k)`` at ``config`` (FCL decides
        status 2)."""
        if status == 0:
            return None
        if status == 1:
            return Contact(f"base:{self.robot.bases[j].name}", f"base:{self.robot.bases[k].name}", "d_min")
        if status in (3, 4):
            def part(i):
                return "platform" if i == self.robot.p else f"base:{self.robot.bases[i].name}"
            return Contact(part(j), self._obstacle_names[k] if status == 3 else part(k))
        c = self.contacts(config, first_only=True)
        return c[0] if c else None
