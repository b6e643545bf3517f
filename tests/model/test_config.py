"""Configurations: validation against the robot, command-line parsing, configuration files."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from hypothesis import given

import planner
from planner.errors import InputError
from planner.model.config import Configuration, parse_bases, parse_numbers, read_config_file

from conftest import MODELS, examples, make_case, robot_cases

POSE_LEN = {"point2": 2, "planar3": 3, "point3": 3, "spatial6": 6}


@examples(30)
@given(case=robot_cases())
def test_random_configurations_are_read_only_copies(case):
    cfg = Configuration.of(case.robot, list(case.platform), case.bases.tolist())
    assert cfg.platform.shape == (POSE_LEN[case.model],)
    assert cfg.bases.shape == (case.robot.p, 3)
    np.testing.assert_array_equal(cfg.platform, case.platform)
    with pytest.raises(ValueError):
        cfg.platform[0] = 1.0
    with pytest.raises(ValueError):
        cfg.bases[0, 0] = 1.0
    # a copy: changing the input afterwards does not move the configuration
    src = case.bases.copy()
    cfg = Configuration.of(case.robot, case.platform, src)
    src[0, 0] += 1.0
    assert cfg.bases[0, 0] == case.bases[0, 0]


@pytest.mark.parametrize("model", MODELS)
def test_wrong_platform_length(model):
    case = make_case(model, 1, 0)
    n = POSE_LEN[model]
    with pytest.raises(InputError) as exc:
        Configuration.of(case.robot, np.zeros(n + 1), case.bases)
    msg = str(exc.value)
    assert msg.startswith("configuration: platform: ")
    assert model in msg and f"{n} numbers" in msg and f"got {n + 1}" in msg
    for coord in planner.PLATFORM_MODELS[model].pose_coords:
        assert coord in msg


def test_wrong_number_of_bases():
    robot = planner.load_robot("mopick")
    with pytest.raises(InputError) as exc:
        Configuration.of(robot, [1, 1, 1], [[0, 0, 0]] * 3, source="--bases")
    msg = str(exc.value)
    assert msg.startswith("--bases: bases: ") and "4 bases" in msg and "got 3" in msg
    assert "M1" in msg


@pytest.mark.parametrize("bases", [[[0, 0]] * 4, [0, 0, 0, 0], [[0, 0, 0, 0]] * 4, [[[0, 0, 0]]] * 4])
def test_base_poses_need_three_numbers(bases):
    robot = planner.load_robot("mopick")
    with pytest.raises(InputError, match=r"bases: expected one \[x, y, yaw\] per base"):
        Configuration.of(robot, [1, 1, 1], bases)


@pytest.mark.parametrize("platform,bases", [
    ([1, math.nan, 1], [[0, 0, 0]] * 4),
    ([1, 1, 1], [[0, 0, 0]] * 3 + [[0, math.inf, 0]]),
])
def test_non_finite_coordinates(platform, bases):
    robot = planner.load_robot("mopick")
    with pytest.raises(InputError, match="finite"):
        Configuration.of(robot, platform, bases)


@pytest.mark.parametrize("platform,bases,field", [
    (["a", 1, 1], [[0, 0, 0]] * 4, "platform"),
    ([1, 1, 1], [[0, 0, "x"]] * 4, "bases"),
    ([1, [1, 2], 1], [[0, 0, 0]] * 4, "platform"),
    ([1, 1, 1], [[0, 0, 0], [0, 0]], "bases"),  # ragged
])
def test_non_numeric_coordinates(platform, bases, field):
    robot = planner.load_robot("mopick")
    with pytest.raises(InputError) as exc:
        Configuration.of(robot, platform, bases)
    assert type(exc.value) is InputError and exc.value.field == field


def test_parse_numbers():
    assert parse_numbers("1.5,-2, 0", "--platform") == [1.5, -2.0, 0.0]
    assert parse_numbers(" 1 2  3 ", "--platform", 3) == [1.0, 2.0, 3.0]
    with pytest.raises(InputError, match=r"^--platform: 'x' is not a number$"):
        parse_numbers("1,x,3", "--platform")
    with pytest.raises(InputError, match=r"^--platform: expected 3 numbers, got 2$"):
        parse_numbers("1,2", "--platform", 3)


def test_parse_bases():
    assert parse_bases("0,0,0; 6,0,3.14") == [[0.0, 0.0, 0.0], [6.0, 0.0, 3.14]]
    assert parse_bases("0 0 0;") == [[0.0, 0.0, 0.0]]
    with pytest.raises(InputError, match=r"^--bases \(base 2\): expected 3 numbers, got 2$"):
        parse_bases("0,0,0;1,2")
    with pytest.raises(InputError, match="--bases"):
        parse_bases(" ; ")


def test_read_config_file_toml_and_json(tmp_path):
    t = tmp_path / "c.toml"
    t.write_text("platform = [1.0, 1.0, 0.8]\nbases = [[0, 0, 0], [2, 0, 0], [2, 2, 0], [0, 2, 0]]\npayload = 0.5\n")
    d = read_config_file(t)
    assert d["platform"] == [1.0, 1.0, 0.8] and d["payload"] == 0.5
    j = tmp_path / "c.json"
    j.write_text(json.dumps({"platform": [3, 1.5], "bases": [[0, 0, 0], [6, 0, 3.14159]],
                             "wrench": [0, 0, 0, 0, 0, 0]}))
    d = read_config_file(j)
    robot = planner.load_robot("planar_2base_4cable")
    cfg = Configuration.of(robot, d["platform"], d["bases"], source=str(j))
    assert cfg.bases.shape == (2, 3)


@pytest.mark.parametrize("name,text,words", [
    ("unknown.toml", "platform = [1, 1, 1]\nbases = []\nspeed = 3\n", ["speed", "unknown field"]),
    ("missing.toml", "platform = [1, 1, 1]\n", ["bases", "missing"]),
    ("bad.json", "{\"platform\": [1, 1, 1], ", ["invalid JSON"]),
    ("list.json", "[1, 2, 3]", ["expected an object"]),
    ("syntax.toml", "platform = [1, 1\n", ["invalid TOML"]),
])
def test_bad_config_files(tmp_path, name, text, words):
    f = tmp_path / name
    f.write_text(text)
    with pytest.raises(InputError) as exc:
        read_config_file(f)
    msg = str(exc.value)
    assert msg.startswith(str(f)) and "\n" not in msg
    for w in words:
        assert w in msg


@pytest.mark.parametrize("name", ["none.toml", "none.json"])
def test_missing_config_file(tmp_path, name):
    with pytest.raises(InputError, match="file not found"):
        read_config_file(tmp_path / name)
