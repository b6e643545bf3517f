"""floor_route: a short path within a shapely free region, or None."""

from __future__ import annotations

import numpy as np
import shapely
from shapely.geometry import box

from planner.collision.floor_plan import floor_route


def test_straight_when_free_round_a_wall_otherwise_and_none_when_cut():
    room = box(0, 0, 6, 4)
    assert len(floor_route(room, [1, 1], [5, 3])) == 2
    walled = room.difference(box(2.9, 0, 3.1, 3.0))  # a wall with a 1 m gap at the top
    r = floor_route(walled, [1, 1], [5, 1])
    assert r is not None and len(r) >= 3
    assert bool(shapely.covers(walled, shapely.linestrings(r)))
    np.testing.assert_allclose(r[0], [1, 1])
    np.testing.assert_allclose(r[-1], [5, 1])
    length = float(np.sum(np.linalg.norm(np.diff(r, axis=0), axis=1)))
    shortest = np.hypot(2.0, 2.0) * 2  # over the wall's end at (3, 3)
    assert shortest - 1e-9 <= length <= shortest + 0.3
    cut = room.difference(box(2.9, 0, 3.1, 4.0))
    assert floor_route(cut, [1, 1], [5, 1]) is None
    assert floor_route(walled, [3.0, 1.0], [5, 1]) is None  # start inside the wall
