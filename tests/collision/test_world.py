"""Collision world: known contacts are found and named, free configurations pass, and the
compiled broad phase never changes FCL's answer."""

from __future__ import annotations

import numpy as np
import pytest

from planner.collision import CollisionWorld, Contact
from planner.model.config import Configuration
from planner.scenario import load_scenario


@pytest.fixture(scope="module")
def mopick():
    sc = load_scenario("mopick_test")
    return sc, CollisionWorld(sc.robot, sc.obstacles, sc.planning.clearance, sc.planning.d_min)


def _cfg(sc, platform, bases):
    return Configuration.of(sc.robot, platform, bases)


def test_start_is_free(mopick):
    sc, w = mopick
    assert w.check(sc.start) is None
    assert w.contacts(sc.start) == []


@pytest.mark.parametrize("platform,bases,pair", [
    # base driven into a pillar
    ([0.8, 2.0, 0.5], [[3.4, 0.9, 0], [0.0, 2.8, 0], [0.0, 1.2, 0], [1.6, 1.2, 0]], ("base:M1", "obstacle:pillar-1")),
    # platform lowered into table A
    ([0.8, 2.0, 0.3], [[1.6, 2.8, 0], [0.0, 2.8, 0], [0.0, 1.2, 0], [1.6, 1.2, 0]], ("platform", "obstacle:table-A")),
    # a cable across the top of pillar 1 (1.5 m high, cable from 1.2 m down to 0.5 m)
    ([3.4, 2.0, 0.5], [[3.4, 0.0, 0], [3.4, 4.2, 0], [2.4, 2.0, 0], [4.4, 2.0, 0]], ("cable:c1", "obstacle:pillar-1")),
    # a base under the platform
    ([0.8, 2.6, 0.5], [[0.8, 2.6, 0], [0.0, 3.4, 0], [0.0, 1.2, 0], [1.6, 1.2, 0]], ("base:M1", "platform")),
])
def test_known_contacts_are_named(mopick, platform, bases, pair):
    sc, w = mopick
    cfg = _cfg(sc, platform, bases)
    found = w.contacts(cfg)
    assert any({c.a, c.b} == set(pair) for c in found), found
    assert w.check(cfg) is not None


def test_bases_closer_than_d_min(mopick):
    sc, w = mopick
    cfg = _cfg(sc, [0.8, 2.0, 0.5], [[1.6, 2.8, 0], [1.2, 2.8, 0], [0.0, 1.2, 0], [1.6, 1.2, 0]])
    c = w.check(cfg)
    assert c == Contact("base:M1", "base:M2", "d_min")
    assert "d_min" in str(c)


def test_cable_crossing_a_cable_on_a_spatial_robot():
    sc = load_scenario("fastkit_shelf")
    w = CollisionWorld(sc.robot, sc.obstacles, sc.planning.clearance, sc.planning.d_min)
    assert w.check(sc.start) is None
    # yawing the platform by 90 degrees crosses cables of the two bases
    cfg = Configuration.of(sc.robot, [1.1, 0.0, 1.2, 0.0, 0.0, np.pi / 2], sc.start.bases)
    found = w.contacts(cfg)
    assert any(c.a.startswith("cable:") and c.b.startswith("cable:") for c in found), found


def test_cable_over_the_shelf():
    sc = load_scenario("fastkit_shelf")
    w = CollisionWorld(sc.robot, sc.obstacles, sc.planning.clearance, sc.planning.d_min)
    cfg = Configuration.of(sc.robot, [1.6, -0.9, 1.4, 0, 0, 0], sc.start.bases)  # platform inside the shelf
    found = w.contacts(cfg)
    assert any("obstacle:shelf" in (c.a, c.b) for c in found), found


@pytest.mark.parametrize("name", ["mopick_test", "warehouse", "fastkit_shelf", "planar_2base"])
def test_broad_phase_never_changes_the_answer(name):
    sc = load_scenario(name)
    w = CollisionWorld(sc.robot, sc.obstacles, sc.planning.clearance, sc.planning.d_min)
    rng = np.random.default_rng(7)
    r = sc.robot
    lo, hi = sc.floor
    n_free = n_hit = 0
    for _ in range(400):
        if r.platform.model.name == "point3":
            p = np.r_[rng.uniform(lo, hi), rng.uniform(0.2, 1.0)]
            B = np.c_[p[:2] + rng.uniform(-1.3, 1.3, (r.p, 2)), rng.uniform(-3, 3, r.p)]
        else:
            p = sc.start.platform + rng.uniform(-0.6, 0.6, len(sc.start.platform)) * (np.arange(len(sc.start.platform)) < 3)
            B = sc.start.bases.copy()
            B[-1, 0] = rng.uniform(lo[0] + 1.0, hi[0])
        cfg = Configuration.of(r, p, B)
        fast = w.check(cfg)
        full = w.contacts(cfg, first_only=True)
        assert (fast is None) == (not full), (p, B, fast, full)
        n_free += fast is None
        n_hit += fast is not None
    assert n_free > 20 and n_hit > 20  # both outcomes are exercised
