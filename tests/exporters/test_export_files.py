"""Exported files: CSV header and values, JSON with metadata and accelerations, ROS
JointTrajectory YAML readable without ROS, atomic writes, and the reader's errors."""

from __future__ import annotations

import csv
import json
import sys
from pathlib import Path

import numpy as np
import pytest
import yaml

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "timing"))
from timing_cases import exported, rrt_path, scenario, tmp_root  # noqa: E402

from planner.errors import InputError  # noqa: E402
from planner.exporters import load_trajectory  # noqa: E402
from planner.exporters.table import columns  # noqa: E402
from planner.exporters.ros import ros_joint_names  # noqa: E402
from planner.exporters.writers import ros_yaml_text, write_all  # noqa: E402
from planner.timing import time_path  # noqa: E402
from planner.timing.samples import sample_trajectory  # noqa: E402


#: libyaml's loader when PyYAML has it (the pure-Python one takes seconds on 3000 points)
LOADER = getattr(yaml, "CSafeLoader", yaml.SafeLoader)


@pytest.fixture(scope="module")
def files():
    rep = exported("toppra")
    assert rep.ok, rep.message
    return {k: Path(v) for k, v in rep.files.items()}


def test_csv_header_and_rows(files):
    r = scenario().robot
    with files["csv"].open() as fh:
        rows = list(csv.reader(fh))
    header = rows[0]
    assert header == columns(r)
    assert header[:4] == ["t", "platform.x", "platform.y", "platform.z"]
    for needed in ("base.M1.x", "base.M1.y", "base.M1.yaw", "base.M1.vx", "base.M1.vy", "base.M1.yaw_rate",
                   "cable.c1.length", "cable.c1.speed", "cable.c1.tension", "margin"):
        assert needed in header
    M = np.array(rows[1:], dtype=float)
    t = M[:, 0]
    np.testing.assert_allclose(np.diff(t)[:-1], 0.01, atol=1e-12)  # 100 Hz (the last step ends the trajectory)
    assert t[0] == 0.0 and t[-1] == pytest.approx(exported("toppra").timing.duration)
    # tensions within the cable limits, margins >= margin_min
    T = M[:, [header.index(f"cable.c{i}.tension") for i in range(1, 5)]]
    assert np.all((T >= 0.0) & (T <= 15.0))
    assert M[:, header.index("margin")].min() >= scenario().planning.margin_min


def test_json_matches_csv_and_has_metadata(files):
    doc = json.loads(files["json"].read_text())
    with files["csv"].open() as fh:
        rows = list(csv.reader(fh))
    M = np.array(rows[1:], dtype=float)
    for k, c in enumerate(rows[0]):
        np.testing.assert_array_equal(np.array(doc["data"][c], dtype=float), M[:, k])  # exact round trip
    meta = doc["metadata"]
    assert meta["robot"]["name"] == "MoPICK" and meta["scenario"]["name"] == scenario().name
    assert meta["planner"]["name"] == "RRTConnect" and meta["seed"] == rrt_path().seed
    assert meta["parametrization"]["method"] == "toppra" and meta["parametrization"]["rate"] == 100.0
    assert meta["limits"]["cable_accel"] == [1.0] * 4
    assert set(meta["versions"]) >= {"python", "numpy", "scipy", "toppra", "ruckig"}
    assert meta["verification"]["passed"] is True
    assert set(doc["accelerations"]) >= {"platform.x", "base.M1.yaw", "cable.c1.length"}
    assert set(doc["wheels"]) == {f"base.M{j}.wheel_{s}" for j in range(1, 5) for s in ("left", "right")}
    np.testing.assert_allclose(doc["winch"]["cable.c1.winch"], np.array(doc["data"]["cable.c1.length"]) / 0.1)


def test_ros_yaml_is_a_joint_trajectory(files):
    r = scenario().robot
    msg = yaml.load(files["yaml"].read_text(), Loader=LOADER)
    assert set(msg) == {"header", "joint_names", "points"}
    assert msg["joint_names"] == ros_joint_names(r) and len(msg["joint_names"]) == 16
    doc = json.loads(files["json"].read_text())
    K = len(doc["data"]["t"])
    assert len(msg["points"]) == K
    for k in (0, K // 2, K - 1):
        pt = msg["points"][k]
        assert {len(pt[f]) for f in ("positions", "velocities", "accelerations")} == {16}
        assert pt["effort"] == []  # what a stock joint_trajectory_controller accepts
        t = pt["time_from_start"]["sec"] + 1e-9 * pt["time_from_start"]["nanosec"]
        assert t == pytest.approx(doc["data"]["t"][k], abs=1e-9)
        assert pt["positions"][0] == doc["data"]["cable.c1.length"][k]
        assert pt["positions"][4] == doc["data"]["base.M1.x"][k]
        assert pt["velocities"][6] == doc["data"]["base.M1.yaw_rate"][k]


def test_effort_tensions_keeps_the_tensions():
    """``--effort tensions``: effort = cable tensions [N], 0 for the base joints."""
    sc = scenario()
    traj, _, _ = time_path(sc, rrt_path(), "ruckig")
    s = sample_trajectory(sc, traj, 10.0)
    msg = yaml.load(ros_yaml_text(sc.robot, s, effort="tensions"), Loader=LOADER)
    for k, pt in enumerate(msg["points"]):
        assert pt["effort"] == s.tension[k].tolist() + [0.0] * 12
    with pytest.raises(ValueError, match="effort"):
        ros_yaml_text(sc.robot, s, effort="forces")


def test_writes_are_atomic_and_replace(tmp_path):
    sc = scenario()
    traj, _, _ = time_path(sc, rrt_path(), "ruckig")
    s = sample_trajectory(sc, traj, 10.0)
    first = write_all(sc.robot, s, {"note": 1}, tmp_path)
    again = write_all(sc.robot, s, {"note": 2}, tmp_path)
    assert first == again
    assert sorted(p.name for p in tmp_path.iterdir()) == ["trajectory.csv", "trajectory.json", "trajectory.yaml",
                                                          "trajectory_bag"]
    assert json.loads(Path(again["json"]).read_text())["metadata"] == {"note": 2}


def test_nan_tensions_are_written_as_null_and_nan(tmp_path):
    sc = scenario()
    traj, _, _ = time_path(sc, rrt_path(), "ruckig")
    s = sample_trajectory(sc, traj, 5.0)
    s.tension[3, 1] = np.nan
    f = write_all(sc.robot, s, {}, tmp_path, effort="tensions")
    assert json.loads(Path(f["json"]).read_text())["data"]["cable.c2.tension"][3] is None
    assert ",nan," in Path(f["csv"]).read_text().splitlines()[4]
    assert np.isnan(yaml.safe_load(Path(f["yaml"]).read_text())["points"][3]["effort"][1])
    back = load_trajectory(f["json"], sc.robot)
    assert np.isnan(back.tension[3, 1]) and np.isfinite(back.tension[2, 1])


def test_reader_names_the_problem(files, tmp_path):
    r = scenario().robot
    doc = json.loads(files["json"].read_text())
    del doc["data"]["cable.c3.speed"]
    bad = tmp_path / "missing.json"
    bad.write_text(json.dumps(doc))
    with pytest.raises(InputError, match=r"missing.json: data.cable.c3.speed: missing column"):
        load_trajectory(bad, r)
    doc = json.loads(files["json"].read_text())
    doc["data"]["t"][5] = doc["data"]["t"][4]
    bad.write_text(json.dumps(doc))
    with pytest.raises(InputError, match="strictly increasing"):
        load_trajectory(bad, r)
    doc = json.loads(files["json"].read_text())
    doc["metadata"]["robot"]["name"] = "FASTKIT"
    bad.write_text(json.dumps(doc))
    with pytest.raises(InputError, match="robot 'FASTKIT'"):
        load_trajectory(bad, r)
    lines = files["csv"].read_text().splitlines()
    lines[3] = lines[3].replace(",", ",x", 1)
    badcsv = tmp_path / "bad.csv"
    badcsv.write_text("\n".join(lines))
    with pytest.raises(InputError, match="row 4"):
        load_trajectory(badcsv, r)
    with pytest.raises(InputError, match="yaml holds joints only"):
        load_trajectory(files["yaml"], r)
    assert tmp_root().exists()
