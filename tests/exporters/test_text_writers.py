"""The CSV, JSON and YAML writers (orjson's shortest round-trip decimals, a matrix at a
time) on random samples with NaN and infinite values: every number reads back exactly,
non-finite ones as each format writes them (CSV nan/inf/-inf, JSON null, YAML .nan/.inf/
-.inf), the segment as an integer, and the text as the writers wrote it before issue 18
apart from how a number is spelled (1e-05 is now 0.00001, 2.5e-07 2.5e-7)."""

from __future__ import annotations

import csv
import io
import json
import math
from types import SimpleNamespace

import numpy as np
import pytest
import yaml

from planner.exporters.ros import joint_arrays
from planner.exporters.table import columns, table
from planner.exporters.writers import csv_text, json_text, ros_yaml_text
from planner.model.loader import load_robot

LOADER = getattr(yaml, "CSafeLoader", yaml.SafeLoader)


def _samples(robot, K, rng):
    m, p, n_pose = robot.m, robot.p, len(robot.platform.model.pose_coords)
    scale = 10.0 ** rng.integers(-9, 9, size=K)[:, None]  # every magnitude
    s = SimpleNamespace(
        t=np.arange(K) * 0.001, platform=rng.normal(size=(K, n_pose)) * scale,
        platform_rate=rng.normal(size=(K, n_pose)), platform_accel=rng.normal(size=(K, n_pose)),
        bases=rng.normal(size=(K, p, 3)), base_rate=rng.normal(size=(K, p, 3)),
        base_accel=rng.normal(size=(K, p, 3)), cable_length=rng.uniform(0, 5, (K, m)) * scale,
        cable_speed=rng.normal(size=(K, m)), cable_accel=rng.normal(size=(K, m)),
        tension=rng.uniform(0, 100, (K, m)), wheels=rng.normal(size=(K, p, 2)), winch=rng.normal(size=(K, m)),
        margin=rng.normal(size=K), segment=rng.integers(0, 9, K), payload=rng.uniform(0, 5, K),
        tda_feasible=rng.random(K) < 0.9)
    s.tension[rng.random((K, m)) < 0.05] = np.nan
    s.margin[rng.random(K) < 0.05] = -np.inf
    s.cable_speed[rng.random((K, m)) < 0.02] = np.inf
    s.tension[3:5], s.margin[3:5], s.cable_speed[3:5] = 1.0, 0.0, 0.0  # (finite rows: written in one call)
    s.cable_length[3, 0] = 1e-05
    s.cable_length[4, 0] = 2.5e-07
    return s


def _number(text: str) -> float:
    return float(text)


@pytest.mark.parametrize("robot_name", ["mopick", "fastkit"])
def test_every_number_reads_back_exactly(robot_name):
    robot = load_robot(robot_name)
    rng = np.random.default_rng(5)
    K = 400
    s = _samples(robot, K, rng)
    tab = table(robot, s)
    cols = columns(robot)

    text = csv_text(robot, s)
    rows = list(csv.reader(io.StringIO(text)))
    assert rows[0] == cols and len(rows) == K + 1
    for k, c in enumerate(cols):
        got = [r[k] for r in rows[1:]]
        if c == "segment":
            assert got == [str(int(g)) for g in tab[c]]
        else:
            np.testing.assert_array_equal(np.array(got, dtype=float), tab[c])
    assert ",nan," in text and ",-inf," in text and ",inf," in text
    assert text.splitlines()[4].startswith("0.003,") and ",1e-05," not in text and ",0.00001," in text

    doc = json.loads(json_text(robot, s, {"note": "ü", "n": 1}))
    assert doc["metadata"] == {"note": "ü", "n": 1} and doc["columns"] == cols
    for c in cols:
        want = [None if isinstance(v, float) and not math.isfinite(v) else v for v in np.asarray(tab[c]).tolist()]
        assert doc["data"][c] == want
    assert doc["tda_feasible"] == s.tda_feasible.tolist() and doc["payload"] == s.payload.tolist()
    assert set(doc["accelerations"]) and set(doc["wheels"]) and set(doc["winch"])

    for effort in ("none", "tensions"):
        msg = yaml.load(ros_yaml_text(robot, s, effort=effort), Loader=LOADER)
        P, V, A, E = joint_arrays(robot, s, effort)
        assert len(msg["points"]) == K
        for k, pt in enumerate(msg["points"]):
            for field, X in (("positions", P), ("velocities", V), ("accelerations", A)):
                # (PyYAML reads YAML 1.1: an exponent without a dot is a string there)
                np.testing.assert_array_equal([_number(str(v)) for v in pt[field]], X[k])
            if E is None:
                assert pt["effort"] == []
            else:
                np.testing.assert_array_equal([_number(str(v)) for v in pt["effort"]], E[k])
            sec, ns = divmod(int(round(s.t[k] * 1e9)), 10**9)
            assert pt["time_from_start"] == {"sec": sec, "nanosec": ns}


def test_empty_samples():
    robot = load_robot("mopick")
    s = _samples(robot, 6, np.random.default_rng(1))
    for name in vars(s):
        setattr(s, name, getattr(s, name)[:0])
    assert csv_text(robot, s) == ",".join(columns(robot)) + "\n"
    assert json.loads(json_text(robot, s, {}))["data"]["t"] == []


@pytest.mark.parametrize("effort", ["none", "tensions"])
def test_one_call_paths_equal_the_row_by_row_ones(effort):
    """Finite samples take one orjson call per file (markers and row ends replaced); the
    same samples with one NaN added (row by row) differ in that row only."""
    robot = load_robot("fastkit")
    rng = np.random.default_rng(11)
    s = _samples(robot, 300, rng)
    s.tension[:], s.margin[:], s.cable_speed[:] = rng.uniform(0, 50, s.tension.shape), 1.0, 0.5
    s.segment[-1] = 123456
    fast_csv, fast_yaml = csv_text(robot, s), ros_yaml_text(robot, s, effort=effort)
    s.tension[7, 0] = np.nan
    s.cable_length[7, 0] = np.nan
    slow_csv, slow_yaml = csv_text(robot, s), ros_yaml_text(robot, s, effort=effort)
    a, b = fast_csv.splitlines(), slow_csv.splitlines()
    assert len(a) == len(b) == 301 and [k for k in range(301) if a[k] != b[k]] == [8]
    assert a[-1].endswith(",123456") and fast_csv.endswith("\n")
    a, b = fast_yaml.splitlines(), slow_yaml.splitlines()
    header = next(k for k, line in enumerate(a) if line == "points:") + 1
    differ = sorted({(k - header) // 5 for k in range(len(a)) if a[k] != b[k]})
    assert len(a) == len(b) == header + 5 * 300 and differ == [7]
    assert a[header].startswith("- positions: [") and a[header + 4] == "  time_from_start: {sec: 0, nanosec: 0}"


def test_blocks_do_not_change_the_text():
    from planner.exporters.writers import _texts

    robot = load_robot("mopick")
    rng = np.random.default_rng(2)
    s = _samples(robot, 500, rng)
    s.tension[:250], s.margin[:250], s.cable_speed[:250] = 1.0, 2.0, 0.25  # finite blocks and mixed ones
    whole = {k: b"".join(v) for k, v in _texts(robot, s, metadata={"a": 1}, effort="tensions").items()}
    for block in (1, 64):
        again = _texts(robot, s, metadata={"a": 1}, effort="tensions", block=block)
        assert {k: b"".join(v) for k, v in again.items()} == whole


@pytest.mark.parametrize("robot_name", ["mopick", "fastkit"])
def test_spliced_json_is_orjsons_whole_document(robot_name):
    """trajectory.json is spliced from the numbers formatted once; byte for byte what
    orjson writes for the whole document (and a metadata string that looks like a
    placeholder does not confuse it)."""
    from planner.exporters.writers import json_bytes, json_bytes_plain

    robot = load_robot(robot_name)
    s = _samples(robot, 700, np.random.default_rng(4))
    meta = {"note": "ü", "n": 1, "x": [1.5, 2e-7]}
    assert json_bytes(robot, s, meta) == json_bytes_plain(robot, s, meta)
    odd = {"a": "@@mcdpr-column-0@@"}
    assert json_bytes(robot, s, odd) == json_bytes_plain(robot, s, odd)
