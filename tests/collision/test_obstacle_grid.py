"""The broad phase's obstacle grid changes nothing: on random worlds (boxes, yawed boxes,
cylinders, some covering many cells) and random robot configurations, the kernel with the
grid answers exactly what the scan of every obstacle answers (status and both indices,
so the same obstacle is named), whatever the cell size."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import examples
from hypothesis import given
from hypothesis import strategies as st

from planner.collision import CollisionWorld
from planner.collision.broad_phase import INDEX_MIN_OBSTACLES, may_collide, obstacle_grid
from planner.scenario import load_scenario
from planner.scenario.model import Box, Cylinder

NO_GRID = (np.zeros(5), np.zeros(1, dtype=np.int64))


@pytest.fixture(scope="module")
def robots():
    return {name: load_scenario(name) for name in ("mopick_test", "fastkit_shelf")}


def _obstacles(rng, n, spread, huge):
    out = []
    for k in range(n):
        c = rng.uniform(-spread, spread, 2)
        if k < huge:  # covers many cells (or the whole grid)
            size = rng.uniform(0.5, 2.5) * spread
            out.append(Box(f"huge-{k}", np.array([c[0], c[1], 0.5]), np.array([size, rng.uniform(0.2, 2) * spread, 1.0]),
                           float(rng.uniform(-np.pi, np.pi))))
        elif rng.random() < 0.6:
            yaw = 0.0 if rng.random() < 0.4 else float(rng.uniform(-np.pi, np.pi))
            out.append(Box(f"box-{k}", np.array([c[0], c[1], rng.uniform(0.0, 1.5)]), rng.uniform(0.05, 1.5, 3), yaw))
        else:
            out.append(Cylinder(f"cyl-{k}", c, float(rng.uniform(0.03, 0.6)), float(rng.uniform(0.1, 2.0))))
    return tuple(out)


def _configs(rng, sc, k, spread):
    r = sc.robot
    for _ in range(k):
        centre = rng.uniform(-spread, spread, 2)
        if r.platform.model.name == "point3":
            pose = np.r_[centre + rng.uniform(-0.5, 0.5, 2), rng.uniform(0.1, 1.6)]
        else:
            pose = np.r_[centre, rng.uniform(0.3, 1.8), rng.uniform(-0.4, 0.4, 3)]
        ang = rng.uniform(0, 2 * np.pi) + 2 * np.pi * np.arange(r.p) / r.p
        rad = rng.uniform(0.8, 2.5, r.p)
        bases = np.c_[centre[0] + rad * np.cos(ang), centre[1] + rad * np.sin(ang), rng.uniform(-np.pi, np.pi, r.p)]
        yield np.ascontiguousarray(pose, dtype=float), np.ascontiguousarray(bases, dtype=float)


def _answer(w, pose, bases, grid):
    st_, j, k = may_collide(w.robot.arrays, pose, bases, (*w.tables[:11], grid, w.tables[12]))
    return int(st_), int(j), int(k)


def _compare(sc, obstacles, rng, cell, k=40, spread=4.0):
    w = CollisionWorld(sc.robot, obstacles, sc.planning.clearance, sc.planning.d_min)
    grid = obstacle_grid(w.box_table, min_count=0, cell=cell)
    if obstacles:
        assert grid[0][3] >= 1 and grid[0][4] >= 1
    seen = set()
    for pose, bases in _configs(rng, sc, k, spread):
        want = _answer(w, pose, bases, NO_GRID)
        got = _answer(w, pose, bases, grid)
        assert got == want, (pose, bases, got, want, grid)
        seen.add(want[0])
    return seen


@examples(100)
@given(st.sampled_from(["mopick_test", "fastkit_shelf"]), st.integers(0, 80), st.integers(0, 3),
       st.sampled_from([None, 0.05, 0.3, 1.0, 3.0, 50.0]), st.integers(0, 2**32 - 1))
def test_grid_gives_the_full_scans_answer(robots, name, n, huge, cell, seed):
    rng = np.random.default_rng(seed)
    sc = robots[name]
    _compare(sc, _obstacles(rng, n, 4.0, min(huge, n)), rng, cell)


def test_both_verdicts_and_named_obstacles_are_exercised(robots):
    """Dense worlds: free configurations, obstacle contacts (status 3, indices named) and
    FCL referrals all occur, and the grid agrees on each."""
    rng = np.random.default_rng(3)
    seen = set()
    for name in ("mopick_test", "fastkit_shelf"):
        for cell in (None, 0.2, 1.5):
            for n in (40, 150):
                seen |= _compare(robots[name], _obstacles(rng, n, 6.0, 2), rng, cell, k=150, spread=6.0)
    assert {0, 2, 3} <= seen, seen


def test_obstacles_straddling_cells_and_huge_obstacles(robots):
    """Obstacles laid on cell borders (exactly on them and across them) and obstacles
    covering every cell: each is found from every cell it touches, and named as the scan
    names it."""
    sc = robots["mopick_test"]
    obstacles = []
    # the slab below spans [-6.5, 6.5]^2: with 1 m cells the grid's lines lie at -6.5 + k
    for i in range(-4, 5):
        for j in range(-4, 5):
            if (i + j) % 2:  # centred on a corner of four cells
                obstacles.append(Box(f"corner-{i}-{j}", np.array([i - 0.5, j - 0.5, 0.5]), np.array([0.3, 0.3, 1.0])))
            else:  # a cell's size, its sides on the grid's lines
                obstacles.append(Box(f"cell-{i}-{j}", np.array([i, j, 0.5]), np.array([1.0, 1.0, 0.6])))
    obstacles.append(Box("floor-slab", np.array([0.0, 0.0, 1.9]), np.array([13.0, 13.0, 0.1])))
    obstacles.append(Cylinder("silo", np.array([0.0, 0.0]), 6.0, 0.05))
    rng = np.random.default_rng(5)
    w = CollisionWorld(sc.robot, tuple(obstacles), 0.0, sc.planning.d_min)
    for cell in (0.3, 1.0, 1.0 - 1e-12, 4.5, 20.0):
        grid = obstacle_grid(w.box_table, min_count=0, cell=cell)
        params, cells = grid
        nx, ny = int(params[3]), int(params[4])
        slab, silo = len(obstacles) - 2, len(obstacles) - 1
        with_silo = 0
        for kk in range(nx * ny):
            members = cells[cells[kk]:cells[kk + 1]]
            assert slab in members  # in every cell
            with_silo += silo in members
            assert np.all(np.diff(members) > 0)  # increasing: the kernel's early stop relies on it
        assert with_silo >= 0.5 * nx * ny
        names = set()
        for pose, bases in _configs(rng, sc, 300, 4.5):
            want = _answer(w, pose, bases, NO_GRID)
            assert _answer(w, pose, bases, grid) == want
            if want[0] == 3:
                names.add(want[2])
        assert len(names) > 3, names


def test_empty_and_small_worlds_scan_every_obstacle(robots):
    sc = robots["mopick_test"]
    w = CollisionWorld(sc.robot, (), 0.0, sc.planning.d_min)
    assert w.box_table.shape == (0, 6)
    assert w.grid[0][3] == 0 and w.grid[0][4] == 0  # no grid: the kernel scans (none)
    assert obstacle_grid(w.box_table, min_count=0)[0][3] == 0
    assert _answer(w, np.asarray(sc.start.platform, dtype=float), np.asarray(sc.start.bases, dtype=float),
                   w.grid) == (0, -1, -1)
    assert w.check(sc.start) is None
    few = CollisionWorld(sc.robot, sc.obstacles, sc.planning.clearance, sc.planning.d_min)
    assert len(sc.obstacles) < INDEX_MIN_OBSTACLES and few.grid[0][3] == 0
    many = _obstacles(np.random.default_rng(1), INDEX_MIN_OBSTACLES, 4.0, 0)
    assert CollisionWorld(sc.robot, many, 0.0, sc.planning.d_min).grid[0][3] >= 1


def test_non_finite_boxes_fall_back_to_the_scan():
    boxes = np.array([[0, 0, 0, 1, 1, 1], [0, 0, 0, np.inf, 1, 1]], dtype=float)
    params, cells = obstacle_grid(boxes, min_count=0)
    assert params[3] == 0 and cells.shape == (1,)
