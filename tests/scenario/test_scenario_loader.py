"""Scenario files: every shipped scenario loads; bad files are rejected with an error that
names the file, the field and the problem."""

from __future__ import annotations

import copy
from pathlib import Path

import numpy as np
import pytest

from planner.errors import InputError
from planner.scenario import Box, Cylinder, load_scenario, scenario_from_dict
from planner.scenario.loader import SCENARIOS_DIR

ROBOTS = Path(__file__).resolve().parents[2] / "environments" / "robots"

BASE = {
    "name": "t",
    "robot": str(ROBOTS / "mopick.toml"),
    "floor": {"bounds": [[-2.0, -2.0], [4.0, 4.0]]},
    "obstacles": [
        {"shape": "box", "name": "table", "center": [2.0, 2.0, 0.2], "size": [0.5, 0.5, 0.4]},
        {"shape": "cylinder", "center": [-1.0, 2.0], "radius": 0.3, "height": 1.0},
    ],
    "start": {"platform": [0.0, 0.0, 0.5], "bases": [[0.8, 0.8, 0], [-0.8, 0.8, 0], [-0.8, -0.8, 0], [0.8, -0.8, 0]]},
    "waypoints": [{"platform": [1.0, 1.0, 0.5], "payload": 0.5, "action": "pick"},
                  {"platform": [2.0, 2.0, 0.6]},
                  {"platform": [0.0, 1.0, 0.5], "payload": 0.0, "action": "place"}],
    "planning": {"margin_min": 0.5, "rws_box": [1, 1, 1, 0, 0, 0], "d_min": 0.6},
}


@pytest.mark.parametrize("path", sorted(SCENARIOS_DIR.glob("*.toml")), ids=lambda p: p.stem)
def test_shipped_scenarios_load(path):
    sc = load_scenario(path)
    assert sc.waypoints and sc.robot.m >= sc.robot.n
    assert np.all(sc.floor[1] > sc.floor[0])


def test_warehouse_is_large():
    sc = load_scenario("warehouse")
    assert len(sc.obstacles) >= 20
    assert sum(wp.action in ("pick", "place") for wp in sc.waypoints) >= 4


def test_payload_per_segment():
    sc = scenario_from_dict(copy.deepcopy(BASE), "t.toml")
    # segment k leads to way-point k; a way-point's payload is carried from it on
    assert sc.payloads() == [0.0, 0.5, 0.5]
    assert isinstance(sc.obstacles[0], Box) and isinstance(sc.obstacles[1], Cylinder)
    assert sc.obstacles[1].name == "cylinder2"
    assert sc.waypoints[1].bases is None
    np.testing.assert_allclose(sc.planning.rws_box, [1, 1, 1, 0, 0, 0])


def _bad(mutate, field: str, words: str):
    raw = copy.deepcopy(BASE)
    mutate(raw)
    with pytest.raises(InputError) as exc:
        scenario_from_dict(raw, "bad.toml")
    msg = str(exc.value)
    assert msg.startswith("bad.toml: "), msg
    assert field in msg, msg
    for w in words.split("|"):
        assert w in msg, msg
    assert "\n" not in msg


@pytest.mark.parametrize("mutate,field,words", [
    (lambda r: r.pop("floor"), "floor", "missing"),
    (lambda r: r.update(robots="x"), "robots", "unknown field"),
    (lambda r: r["floor"].update(bounds=[[1, 1], [0, 2]]), "floor", "xmax > xmin"),
    (lambda r: r["obstacles"][0].update(radius=0.3), "obstacles[0]", "no radius"),
    (lambda r: r["obstacles"][0].pop("size"), "obstacles[0]", "size"),
    (lambda r: r["obstacles"][1].update(center=[0, 0, 0]), "obstacles[1]", "[x, y]"),
    (lambda r: r["obstacles"][1].update(radius=-1.0), "obstacles[1].radius", "greater than 0"),
    (lambda r: r["obstacles"][0].update(shape="sphere"), "obstacles[0] ('table').shape", "sphere"),
    (lambda r: r["obstacles"][1].update(name="table"), "obstacles[1].name", "duplicate"),
    (lambda r: r["start"].update(platform=[0, 0]), "start.platform", "3 numbers"),
    (lambda r: r["start"]["bases"].pop(), "start.bases", "4 bases"),
    (lambda r: r["start"]["bases"][0].__setitem__(0, 9.0), "start.bases[0]", "outside the floor"),
    (lambda r: r["waypoints"][1].update(payload=-1.0), "waypoints[1].payload", "greater than or equal to 0"),
    (lambda r: r["waypoints"][2].update(platform=[1, 2, 3, 4]), "waypoints[2].platform", "3 numbers"),
    (lambda r: r.update(waypoints=[]), "waypoints", "at least 1"),
    (lambda r: r["planning"].update(d_min=-0.1), "planning.d_min", "greater than or equal to 0"),
    (lambda r: r["planning"].update(rws_box=[1, 1]), "planning.rws_box", ""),
    (lambda r: r["planning"].update(margin_min=True), "planning.margin_min", "valid number"),
    (lambda r: r.update(robot="nosuch_robot"), "nosuch_robot", "not found"),
])
def test_bad_scenarios_are_rejected(mutate, field, words):
    _bad(mutate, field, words)


def test_robot_path_is_relative_to_the_scenario(tmp_path):
    (tmp_path / "r").mkdir()
    (tmp_path / "r" / "bot.toml").write_text((ROBOTS / "mopick.toml").read_text())
    raw = copy.deepcopy(BASE)
    raw["robot"] = "r/bot.toml"
    import tomli_w
    text = tomli_w.dumps(raw)
    (tmp_path / "s.toml").write_text(text)
    sc = load_scenario(tmp_path / "s.toml")
    assert sc.robot.name == "MoPICK"
    raw["robot"] = "r/missing.toml"
    (tmp_path / "s2.toml").write_text(tomli_w.dumps(raw))
    with pytest.raises(InputError, match="s2.toml: robot: robot file 'r/missing.toml' not found"):
        load_scenario(tmp_path / "s2.toml")


def test_missing_scenario_names_the_shipped_ones():
    with pytest.raises(InputError, match="shipped scenarios: .*warehouse"):
        load_scenario("no_such_scenario")
