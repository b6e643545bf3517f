"""The room generator: seeded, certified (checked here with the reference margin and FCL,
not the planner's checker), written as scenario files that load, and bad requests refused
in one line."""

from __future__ import annotations

import json
from pathlib import Path
import subprocess
import sys

import numpy as np
import pytest

from planner.collision.world import CollisionWorld
from planner.model.config import Configuration
from planner.rooms import GenerationError, RoomRequest, generate_rooms, perturb_rooms, write_rooms
from planner.rooms.certify import FloorConnectivity
from planner.planning.state_space import StateSpaceMap
from planner.scenario import load_scenario
from planner.wrench.capacity_margin import capacity_margin, required_wrench_set


@pytest.fixture(scope="module")
def mopick_rooms():
    return generate_rooms(RoomRequest("mopick", count=4, seed=3))


def _reference_valid(sc, cfg, payload) -> tuple[bool, float]:
    """Capacity margin by Qhull's hull (the reference) and FCL contacts with the clearance."""
    rws = required_wrench_set(sc.robot, cfg, payload, np.asarray(sc.planning.rws_box))
    mu = capacity_margin(sc.robot, cfg, rws, method="hull").margin
    world = CollisionWorld(sc.robot, sc.obstacles, sc.planning.clearance, sc.planning.d_min)
    return (mu >= sc.planning.margin_min and world.check(cfg) is None), mu


def test_same_seed_same_rooms_and_more_rooms_keep_the_first(mopick_rooms):
    again = generate_rooms(RoomRequest("mopick", count=2, seed=3))
    assert [r.data for r in again] == [r.data for r in mopick_rooms[:2]]
    other = generate_rooms(RoomRequest("mopick", count=1, seed=4))
    assert other[0].data == mopick_rooms[1].data  # room i is seed + i
    assert mopick_rooms[0].data["obstacles"] != mopick_rooms[1].data["obstacles"]


def test_certified_layouts_hold_both_payloads_by_the_reference_checks(mopick_rooms):
    for room in mopick_rooms:
        sc, cert = room.scenario, room.certificate
        ok, mu = _reference_valid(sc, sc.start, 0.0)
        assert ok, (room.name, "start", mu)
        assert mu == pytest.approx(cert.start_margin, abs=1e-3)
        carried = sc.payloads() + [sc.waypoints[-1].payload or 0.0]
        for k, (wp, layout) in enumerate(zip(sc.waypoints, cert.layouts)):
            cfg = Configuration(wp.platform, layout)
            loads = {carried[k], wp.payload if wp.payload is not None else carried[k]}
            margins = []
            for load in loads:
                ok, mu = _reference_valid(sc, cfg, load)
                assert ok, (room.name, k, load, mu)
                margins.append(mu)
            assert min(margins) == pytest.approx(cert.margins[k], abs=1e-3)
        assert room.difficulty.least_margin == pytest.approx(min(cert.margins + (cert.start_margin,)))


def test_each_room_has_one_pick_with_a_payload_in_range_and_a_place(mopick_rooms):
    for room in mopick_rooms:
        wps = room.scenario.waypoints
        assert len(wps) == 3
        assert wps[0].action == "pick" and 0.2 <= wps[0].payload <= 0.6
        assert wps[-1].action == "place" and wps[-1].payload == 0.0
        assert 3 <= room.difficulty.obstacles <= 7
        assert 0.0 < room.difficulty.free_area < 1.0


def test_connectivity_refuses_a_layout_behind_a_wall():
    """A base whose goal lies across a wall the full width of the floor is not connected."""
    sc = load_scenario("mopick_test")
    from dataclasses import replace

    from planner.scenario.model import Box

    wall = Box("wall", np.array([3.4, 2.0, 1.0]), np.array([0.2, 7.0, 2.0]))
    walled = replace(sc, obstacles=(wall,), floor=np.array([[-1.5, -1.5], [7.5, 5.5]]))
    fc = FloorConnectivity(walled, StateSpaceMap(walled))
    start = np.asarray(walled.start.bases)
    moved = start.copy()
    moved[0, 0] += 0.5
    assert fc.connected(start, moved)
    moved[0, 0] = 5.0
    assert not fc.connected(start, moved)


def test_written_rooms_load_as_the_same_scenarios_and_are_not_overwritten(tmp_path, mopick_rooms):
    files = write_rooms(mopick_rooms[:2], tmp_path, "test")
    index = json.loads((tmp_path / "rooms.json").read_text())
    assert [r["file"] for r in index["rooms"]] == [f.name for f in files[:2]]
    for room, f in zip(mopick_rooms[:2], files[:2]):
        loaded = load_scenario(f)
        assert loaded.obstacles == room.scenario.obstacles
        np.testing.assert_array_equal(loaded.start.bases, room.scenario.start.bases)
        np.testing.assert_array_equal(loaded.start.platform, room.scenario.start.platform)
        assert loaded.waypoints == room.scenario.waypoints
        assert "robot = \"mopick\"" in f.read_text()
    before = files[0].read_text()
    from planner.errors import InputError

    with pytest.raises(InputError, match="already exists"):
        write_rooms(mopick_rooms[:2], tmp_path, "test")
    assert files[0].read_text() == before


def test_planar_rooms_keep_their_bases_on_both_sides():
    rooms = generate_rooms(RoomRequest("planar_2base_4cable", count=3, seed=0))
    for room in rooms:
        sc = room.scenario
        xs = [float(o.center[0]) for o in sc.obstacles]
        b = np.asarray(sc.start.bases)
        assert b[0, 0] < min(xs) and b[1, 0] > max(xs)
        for layout in room.certificate.layouts:
            assert layout[0, 0] < min(xs) and layout[1, 0] > max(xs)


def test_perturbations_move_obstacles_and_stay_certified():
    base = load_scenario("mopick_test")
    rooms = perturb_rooms("mopick_test", 2, seed=5, jitter=0.2)
    for room in rooms:
        moved = [np.linalg.norm(np.asarray(a.center[:2]) - np.asarray(b.center[:2]))
                 for a, b in zip(room.scenario.obstacles, base.obstacles)]
        assert 0 < max(moved) < 2.0
        assert room.certificate.least_margin >= base.planning.margin_min


def test_impossible_requests_say_what_to_try():
    with pytest.raises(GenerationError, match="do not fit.*fewer obstacles"):
        generate_rooms(RoomRequest("mopick", floor=(3.0, 3.0), obstacles=(12, 12), attempts=3))
    with pytest.raises(GenerationError, match="no base layout holds .* kg.*lighter"):
        generate_rooms(RoomRequest("mopick", pick_mass=(8.0, 9.0), attempts=3))


def test_cli_bad_request_is_one_line_exit_2(tmp_path):
    r = subprocess.run([sys.executable, "-m", "planner", "scenario", "generate", "--out", str(tmp_path / "r"),
                        "--obstacles", "7-3"], capture_output=True, text=True)
    assert r.returncode == 2
    assert r.stderr.count("\n") == 1 and "obstacles" in r.stderr


def test_rooms_json_fields_are_documented(tmp_path, mopick_rooms):
    from documented import documented_fields

    write_rooms(mopick_rooms[:1], tmp_path, "test", extra={"robot": "mopick"})
    index = json.loads((tmp_path / "rooms.json").read_text())
    assert (index["format"], index["version"]) == ("mcdpr-rooms", 1)
    assert set(index) == documented_fields("Fields of `rooms.json`")
    (room,) = index["rooms"]
    assert set(room) == documented_fields("Each object in `rooms`:")
    assert room["file"] == f"{room['name']}.toml"
    docs = (Path(__file__).resolve().parents[2] / "docs" / "formats.md").read_text()
    row = next(line for line in docs.splitlines() if line.startswith("| `difficulty` | object |"))
    assert all(f"`{k}`" in row for k in room["difficulty"])
    row = next(line for line in docs.splitlines() if line.startswith("| `certified` | object |"))
    assert all(f"`{k}`" in row for k in room["certified"])
