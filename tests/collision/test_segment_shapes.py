"""Segments against boxes and cylinders (planner.collision.segment_shapes): the exact
distances against dense sampling along the segment, and the hit tests against the exact
distances (the box test never misses a contact; the cylinder test is exact)."""

from __future__ import annotations

import numpy as np
from hypothesis import given
from hypothesis import strategies as st

from conftest import examples
from planner.collision.segment_shapes import (point_box_distance, point_cylinder_distance, segment_box_distance,
                                              segments_hit_cylinder, segments_may_hit_box)

coord = st.floats(-2.0, 2.0, allow_nan=False)
point = st.tuples(coord, coord, st.floats(-0.5, 2.5, allow_nan=False)).map(np.array)
box = st.tuples(st.tuples(coord, coord, st.floats(0.0, 1.5)), st.tuples(*[st.floats(0.05, 1.5)] * 3),
                st.floats(-np.pi, np.pi))


def _sampled(x0, x1, f, n=4001):
    s = np.linspace(0.0, 1.0, n)
    return min(f(x0 + t * (x1 - x0)) for t in s)


@examples(60)
@given(point, point, box, st.floats(0.0, 0.2))
def test_segment_box_distance_is_the_least_point_distance(x0, x1, bx, inflate):
    center, size, yaw = bx
    d = segment_box_distance(x0[None], x1[None], center, size, yaw, inflate)[0]
    sampled = _sampled(x0, x1, lambda q: point_box_distance(q, center, size, yaw, inflate))
    step = np.linalg.norm(x1 - x0) / 4000
    assert d <= sampled + 1e-9
    assert d >= sampled - step - 1e-9  # the sampled minimum is within one sample step


@examples(60)
@given(point, point, box, st.floats(0.0, 0.1))
def test_box_hit_test_never_misses_a_contact(x0, x1, bx, r):
    center, size, yaw = bx
    d = segment_box_distance(x0[None], x1[None], center, size, yaw)[0]
    hit = segments_may_hit_box(x0[None], x1[None], r, center, 0.5 * np.asarray(size), np.cos(yaw), np.sin(yaw))[0]
    if d <= r:
        assert hit
    if hit:  # the slab test inflates the box by r along each axis: within r * sqrt(3) of it
        assert d <= r * np.sqrt(3) + 1e-9


@examples(60)
@given(point, point, st.tuples(coord, coord), st.floats(0.05, 1.0), st.floats(0.1, 2.0), st.floats(0.0, 0.1))
def test_cylinder_hit_test_matches_the_distance(x0, x1, ctr, radius, height, r):
    hit = segments_hit_cylinder(x0[None], x1[None], r, ctr[0], ctr[1], 0.0, height, radius)[0]
    # the test clips the segment to heights [-r, height + r] and then asks for the planar
    # distance to the axis: compare with the same measure by sampling
    s = np.linspace(0.0, 1.0, 20001)
    q = x0[None] + s[:, None] * (x1 - x0)[None]
    inside_z = (q[:, 2] >= -r) & (q[:, 2] <= height + r)
    planar = np.hypot(q[:, 0] - ctr[0], q[:, 1] - ctr[1])
    near = inside_z & (planar <= radius + r)
    step = np.linalg.norm(x1 - x0) / 20000
    if near.any():
        assert hit
    elif hit:
        assert np.min(np.where(inside_z, planar, np.inf), initial=np.inf) <= radius + r + step + 1e-9 or \
            point_cylinder_distance(x0, ctr, radius, height) <= r + step
