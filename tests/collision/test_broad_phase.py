"""The bounding-shape layer of the compiled broad phase is conservative: whenever FCL sees
a base column, a platform ball or a cable capsule touch an (inflated) box or cylinder,
the layer says "may collide"; and where it claims an exact answer (columns, balls) it
agrees with FCL."""

from __future__ import annotations

import fcl
import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from planner.collision.broad_phase import column_hits, obstacle_shapes, segment_hits, sphere_hits
from planner.collision.world import _quat_yaw, _quat_z_to
from planner.scenario.model import Box, Cylinder

coord = st.floats(-1.5, 1.5)
size = st.floats(0.05, 1.2)


@st.composite
def obstacles(draw):
    clearance = draw(st.floats(0.0, 0.1))
    if draw(st.booleans()):
        o = Box("b", np.array([draw(coord), draw(coord), draw(st.floats(0.0, 1.0))]),
                np.array([draw(size), draw(size), draw(size)]), draw(st.floats(-np.pi, np.pi)))
        g = fcl.Box(*[float(v) + 2 * clearance for v in o.size])
        tf = fcl.Transform(_quat_yaw(o.yaw), np.asarray(o.center, dtype=float))
    else:
        o = Cylinder("c", np.array([draw(coord), draw(coord)]), draw(size), draw(size))
        g = fcl.Cylinder(o.radius + clearance, o.height + clearance)
        tf = fcl.Transform(np.array([o.center[0], o.center[1], 0.5 * (o.height + clearance)]))
    return obstacle_shapes((o,), clearance)[0], fcl.CollisionObject(g, tf)


def _fcl_hit(a, b) -> bool:
    return fcl.collide(a, b, fcl.CollisionRequest(), fcl.CollisionResult()) > 0


@settings(max_examples=400, deadline=None)
@given(obstacles(), coord, coord, st.floats(0.05, 0.6), st.floats(0.05, 1.5))
def test_column(obs, x, y, r, h):
    sh, ob = obs
    col = fcl.CollisionObject(fcl.Cylinder(r, h), fcl.Transform(np.array([x, y, 0.5 * h])))
    hit = _fcl_hit(col, ob)
    ours = column_hits(sh, x, y, r, h)
    if hit:
        assert ours
    # exact shapes: disagreement only within FCL's own tolerance of touching
    if ours and not hit:
        grown = fcl.CollisionObject(fcl.Cylinder(r + 1e-4, h + 1e-4), fcl.Transform(np.array([x, y, 0.5 * h])))
        assert _fcl_hit(grown, ob)


@settings(max_examples=400, deadline=None)
@given(obstacles(), coord, coord, st.floats(-0.2, 1.6), st.floats(0.01, 0.5))
def test_ball(obs, x, y, z, r):
    sh, ob = obs
    c = np.array([x, y, z])
    hit = _fcl_hit(fcl.CollisionObject(fcl.Sphere(r), fcl.Transform(c)), ob)
    ours = sphere_hits(sh, c, r)
    if hit:
        assert ours
    if ours and not hit:
        assert _fcl_hit(fcl.CollisionObject(fcl.Sphere(r + 1e-4), fcl.Transform(c)), ob)


@settings(max_examples=600, deadline=None)
@given(obstacles(), st.tuples(coord, coord, st.floats(-0.2, 1.6)), st.tuples(coord, coord, st.floats(-0.2, 1.6)),
       st.floats(0.001, 0.05))
def test_capsule(obs, p0, p1, r):
    sh, ob = obs
    p0, p1 = np.array(p0), np.array(p1)
    d = p1 - p0
    L = float(np.linalg.norm(d))
    if L < 1e-6:
        return
    cap = fcl.CollisionObject(fcl.Capsule(r, L), fcl.Transform(_quat_z_to(d / L), 0.5 * (p0 + p1)))
    if _fcl_hit(cap, ob):
        assert segment_hits(sh, p0, p1, r)


def test_segment_misses_are_found():
    """The layer is not a pass-through: a cable clearly beside an obstacle is cleared."""
    sh = obstacle_shapes((Box("b", np.array([0.0, 0.0, 0.5]), np.array([1.0, 1.0, 1.0]), 0.7),), 0.0)[0]
    # the diagonal segment's bounding box overlaps the box's, the segment does not
    assert not segment_hits(sh, np.array([0.2, 1.2, 0.0]), np.array([1.2, 0.2, 1.0]), 0.003)
    cyl = obstacle_shapes((Cylinder("c", np.array([0.0, 0.0]), 0.3, 1.0),), 0.0)[0]
    assert not segment_hits(cyl, np.array([-0.5, 0.5, 0.2]), np.array([0.5, 0.5, 0.8]), 0.01)
    assert segment_hits(cyl, np.array([-0.5, 0.1, 0.2]), np.array([0.5, 0.1, 0.8]), 0.01)
