"""The iterative planner's compiled collision pre-filter (``_HitFilter.count``) counts the
same (part, obstacle or base) pairs as the pairwise hit tests, part by part."""

from __future__ import annotations

import numpy as np
from hypothesis import given
from hypothesis import strategies as st

from conftest import examples
from planner.collision.segment_shapes import segments_hit_cylinder, segments_may_hit_box
from planner.planning.iterative import _HitFilter, _anchors, _anchors_origin, _exits
from planner.scenario import load_scenario

SCENARIOS = {name: load_scenario(name) for name in ("mopick_test", "warehouse")}
FILTERS = {name: _HitFilter(sc) for name, sc in SCENARIOS.items()}


def reference_count(f: _HitFilter, poses, bases, platform_obstacles=True):
    """The count pair by pair with the array hit tests."""
    ra = f.ra
    a, b, pos = _exits(ra, bases), _anchors(ra, poses), _anchors_origin(ra, poses)
    out = np.zeros(len(poses), dtype=np.int64)
    for q in range(len(poses)):
        n = 0
        for cx, cy, cz, hx, hy, hz, co, si in f.box_rows:
            n += int(segments_may_hit_box(b[q], a[q], f.cable_r, (cx, cy, cz), (hx, hy, hz), co, si).sum())
            loc = np.array([co * (pos[q, 0] - cx) + si * (pos[q, 1] - cy), -si * (pos[q, 0] - cx) + co * (pos[q, 1] - cy),
                            pos[q, 2] - cz])
            gap = np.maximum(np.abs(loc) - [hx, hy, hz], 0.0)
            n += int(platform_obstacles and gap @ gap <= f.platform_r ** 2)
        columns = [(cx, cy, zlo, zhi, rad, None) for cx, cy, zlo, zhi, rad in f.cyl_rows]
        columns += [(bases[q, k, 0], bases[q, k, 1], 0.0, f.base_h[k], f.base_r[k], k) for k in range(bases.shape[1])]
        for cx, cy, zlo, zhi, rad, k in columns:
            cables = np.ones(len(f.cable_r), bool) if k is None else ra.cable_base != k
            n += int(segments_hit_cylinder(b[q][cables], a[q][cables], f.cable_r[cables], cx, cy, zlo, zhi, rad).sum())
            ez = max(pos[q, 2] - zhi, zlo - pos[q, 2], 0.0)
            er = max(np.hypot(pos[q, 0] - cx, pos[q, 1] - cy) - rad, 0.0)
            n += int((platform_obstacles or k is not None) and er * er + ez * ez <= f.platform_r ** 2)
        out[q] = n
    return out


@examples(25)
@given(name=st.sampled_from(sorted(SCENARIOS)), seed=st.integers(0, 2**32 - 1), platform=st.booleans())
def test_compiled_count_equals_the_pairwise_tests(name, seed, platform):
    sc, f = SCENARIOS[name], FILTERS[name]
    rng = np.random.default_rng(seed)
    (x0, y0), (x1, y1) = sc.floor
    K = 40
    poses = np.c_[rng.uniform(x0, x1, K), rng.uniform(y0, y1, K), rng.uniform(0.0, 2.0, K)]
    bases = np.repeat(np.asarray(sc.start.bases, dtype=float)[None], K, axis=0)
    bases[:, :, :2] += rng.uniform(-3.0, 3.0, bases[:, :, :2].shape)
    got = f.count(poses, bases, platform)
    assert np.array_equal(got, reference_count(f, poses, bases, platform))
    assert got.sum() > 0  # the sample is not trivially free
