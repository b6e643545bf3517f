"""Floor-plan geometry: inflated obstacles and free space agree with the 3-D collision world
for a base standing on the floor."""

from __future__ import annotations

import numpy as np
from shapely.geometry import Point

from planner.collision import CollisionWorld
from planner.collision.floor_plan import free_space, inflated
from planner.model.config import Configuration
from planner.scenario import load_scenario


def test_start_bases_stand_in_free_space():
    for name in ("mopick_test", "mopick_iterative", "warehouse"):
        sc = load_scenario(name)
        free = free_space(sc, sc.robot.bases[0].radius)
        for x, y, _ in sc.start.bases:
            assert free.contains(Point(x, y)), (name, x, y)


def test_free_space_matches_fcl_for_a_base():
    """A MoPICK base centre in the inflated footprint of an obstacle collides with it in FCL
    (same clearance), and outside it does not (away from the boundary)."""
    sc = load_scenario("mopick_test")
    r = sc.robot.bases[0].radius
    world = CollisionWorld(sc.robot, sc.obstacles, sc.planning.clearance, 0.0)
    zones = [inflated(o, r, sc.planning.clearance) for o in sc.obstacles]
    rng = np.random.default_rng(3)
    far = np.array([[-1.2, -1.2, 0], [-1.2, 5.2, 0], [7.2, 5.2, 0]])  # other bases out of the way
    checked = 0
    for _ in range(300):
        x, y = rng.uniform([0, 0], [7, 4.5])
        d = min(z.exterior.distance(Point(x, y)) for z in zones)
        if d < 0.01:
            continue  # too close to the boundary to compare a polygonised circle
        inside = any(z.contains(Point(x, y)) for z in zones)
        cfg = Configuration.of(sc.robot, [x, y, 3.0], np.vstack([[x, y, 0.0], far]))
        contacts = world.contacts(cfg)
        hit = any(c.a == "base:M1" and c.b.startswith("obstacle:") for c in contacts)
        assert hit == inside, (x, y, contacts)
        checked += 1
    assert checked > 200


def test_box_corner_keeps_the_clearance_square():
    """Diagonally off a box corner, the checker's clearance-grown box reaches further than a
    rounded inflation would: a base centre there collides in FCL and lies in the inflated
    footprint."""
    sc = load_scenario("mopick_test")
    r, c = sc.robot.bases[0].radius, sc.planning.clearance
    table = next(o for o in sc.obstacles if o.name == "table-A")
    corner = table.center[:2] + 0.5 * table.size[:2] + c  # corner of the clearance-grown box
    p = corner + 0.97 * r / np.sqrt(2.0)  # within r of that corner
    assert np.linalg.norm(p - (table.center[:2] + 0.5 * table.size[:2])) > r + c  # outside a rounded inflation
    world = CollisionWorld(sc.robot, sc.obstacles, c, 0.0)
    far = np.array([[-1.2, -1.2, 0], [-1.2, 5.2, 0], [7.2, 5.2, 0]])
    cfg = Configuration.of(sc.robot, [p[0], p[1], 3.0], np.vstack([[p[0], p[1], 0.0], far]))
    assert any(x.b == "obstacle:table-A" or x.a == "obstacle:table-A" for x in world.contacts(cfg))
    assert inflated(table, r, c).contains(Point(*p))


def test_free_space_boundary_is_collision_free():
    """Base centres on the free space's boundary, pushed 0.1 mm outward, are clear of every
    obstacle in FCL: the polygonised arcs circumscribe the true ones (inscribed arcs
    would put the middle of each chord ~0.15 mm inside the true inflated region)."""
    from shapely.geometry import LineString

    sc = load_scenario("mopick_test")
    r, c = sc.robot.bases[0].radius, sc.planning.clearance
    world = CollisionWorld(sc.robot, sc.obstacles, c, 0.0)
    far = np.array([[-1.2, -1.2, 0], [-1.2, 5.2, 0], [7.2, 5.2, 0]])
    checked = 0
    for o in sc.obstacles:
        zone = inflated(o, r, c)
        ring = LineString(zone.exterior.coords)
        ctr = np.asarray(zone.centroid.coords[0])
        # vertices and chord midpoints alike
        for t in np.linspace(0.0, 1.0, 400, endpoint=False):
            q = np.asarray(ring.interpolate(t, normalized=True).coords[0])
            d = q - ctr
            q = q + 1e-4 * d / np.linalg.norm(d)
            if zone.contains(Point(*q)):
                continue  # a concave spot of the boundary: pushed inward
            if not (0.3 < q[0] < 6.7 and 0.3 < q[1] < 4.2):
                continue  # off the floor
            cfg = Configuration.of(sc.robot, [q[0], q[1], 3.0], np.vstack([[q[0], q[1], 0.0], far]))
            hits = [x for x in world.contacts(cfg) if "base:M1" in (x.a, x.b) and f"obstacle:{o.name}" in (x.a, x.b)]
            assert not hits, (o.name, q, hits)
            checked += 1
    assert checked > 1000
