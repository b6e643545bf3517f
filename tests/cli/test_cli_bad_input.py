"""Input a user may type that used to end in a traceback, an out-of-memory kill or a wrong
answer: each now gets one line on stderr naming the option or file, the field and the
problem, exit status 2, and nothing is written."""

from __future__ import annotations

import json
import shutil

import pytest

from planner.cli.main import main
from planner.scenario.loader import SCENARIOS_DIR

BASES = "1.5,1.5,0;-1.5,1.5,0;-1.5,-1.5,0;1.5,-1.5,0"
CONF = ["--platform", "0.4,0.4,0.4", "--bases", BASES]


def one_line(capsys, argv, command, *words):
    rc = main(argv)
    out, err = capsys.readouterr()
    assert rc == 2, (rc, out, err)
    lines = err.splitlines()
    assert len(lines) == 1 and lines[0].startswith(f"mcdpr {command}: error: "), err
    for w in words:
        assert w in lines[0], (w, lines[0])


@pytest.mark.parametrize("extra, words", [
    (["--wrench", "0,0,nan,0,0,0"], ["--wrench", "finite"]),
    (["--payload", "inf"], ["--payload", "finite"]),
])
def test_tda_non_finite_values(capsys, extra, words):
    one_line(capsys, ["tda", "mopick", *CONF, *extra], "tda", *words)


@pytest.mark.parametrize("extra, words", [
    (["--rws-box", "nan,1,1,0,0,0"], ["--rws-box", "finite"]),
    (["--rws-box", "-1,1,1,0,0,0"], ["--rws-box", ">= 0"]),
    (["--twist", "0.1,0,0", "--twist-box", "inf,0,0"], ["--twist-box", "finite"]),
    (["--twist", "nan,0,0"], ["--twist", "finite"]),
])
def test_margin_non_finite_or_negative_boxes(capsys, extra, words):
    one_line(capsys, ["margin", "mopick", *CONF, *extra], "margin", *words)


def test_empty_coordinate_and_non_utf8_file(capsys, tmp_path):
    one_line(capsys, ["margin", "mopick", "--platform", "0.4,,0.4", "--bases", BASES], "margin", "--platform", "empty")
    bad = tmp_path / "robot.toml"
    bad.write_bytes(b"\xff\xfe\x00 not text")
    one_line(capsys, ["tda", str(bad), *CONF], "tda", "robot.toml", "not UTF-8")
    cfg = tmp_path / "cfg.json"
    cfg.write_text(json.dumps({"platform": [0.4, 0.4, 0.4], "bases": [[1.5, 1.5, 0]] * 4, "payload": True}))
    one_line(capsys, ["tda", "mopick", "--config", str(cfg)], "tda", "payload")


def test_workspace_grid_too_large(capsys, tmp_path):
    one_line(capsys, ["workspace", "mopick", "--bases", BASES, "--platform", "0,0,0.4", "--grid",
                      "x=-1:1:100000000,y=-1:1:100000000", "--out", str(tmp_path / "ws.png")], "workspace", "--grid",
             "points")
    assert not any(tmp_path.iterdir())


@pytest.mark.parametrize("extra, words", [
    (["--time", "inf"], ["--time", "finite"]),
    (["--seed", str(2 ** 64)], ["--seed", "9223372036854775807"]),
    (["--dynamic"], ["--dynamic", "needs --timing"]),
    (["--rate", "50"], ["--rate", "needs --timing"]),
    (["--timing", "toppra", "--rate", "1e7"], ["--rate", "10000"]),
    (["--timing", "toppra", "--rate", "0.01"], ["--rate", "from 1"]),
    (["--out", ""], ["--out", "must not be empty"]),
])
def test_plan_bad_values(capsys, tmp_path, extra, words):
    argv = ["plan", "mopick_experiment", "--seed", "1", "--time", "2", "--no-figures", "--out", str(tmp_path / "p")]
    one_line(capsys, argv + extra, "plan", *words)


def test_output_path_the_system_refuses(capsys, tmp_path):
    f = tmp_path / "a_file"
    f.write_text("mine")
    one_line(capsys, ["plan", "mopick_experiment", "--seed", "1", "--no-figures", "--out", str(f / "x")], "plan",
             "a_file", "Not a directory")
    assert f.read_text() == "mine"


@pytest.fixture(scope="module")
def planned(tmp_path_factory):
    """A scenario file of the user's (a copy of a shipped one) and a path planned on it."""
    d = tmp_path_factory.mktemp("planned")
    sc = d / "my_scenario.toml"
    text = (SCENARIOS_DIR / "mopick_experiment.toml").read_text()
    sc.write_text(text.replace('robot = "../robots/', f'robot = "{SCENARIOS_DIR.parent / "robots"}/'))
    assert main(["plan", str(sc), "--seed", "1", "--time", "5", "--margin-min", "1.0", "--no-figures",
                 "--out", str(d / "plan")]) == 0
    return d, sc, d / "plan" / "path.json"


def test_time_uses_the_recorded_scenario_file_and_margin(capsys, planned):
    d, sc, path = planned
    doc = json.loads(path.read_text())
    assert doc["extra"]["scenario_file"] == str(sc.resolve()) and doc["extra"]["margin_min"] == 1.0
    capsys.readouterr()
    assert main(["time", str(path), "--method", "ruckig", "--out", str(d / "t")]) == 0
    meta = json.loads((d / "t" / "trajectory.json").read_text())["metadata"]
    assert meta["scenario"]["source"] == str(sc.resolve())
    moved = d / "moved.toml"
    shutil.copy(sc, moved)
    sc.rename(d / "elsewhere.toml")
    try:
        one_line(capsys, ["time", str(path), "--method", "ruckig", "--out", str(d / "t2")], "time",
                 "scenario_file", "is not here", "--scenario")
    finally:
        (d / "elsewhere.toml").rename(sc)


def test_time_refuses_a_base_off_the_floor(capsys, planned, tmp_path):
    _, _, path = planned
    doc = json.loads(path.read_text())
    doc["states"][1]["bases"][0][0] = 1e6  # would densify a 1,000 km edge
    bad = tmp_path / "far.json"
    bad.write_text(json.dumps(doc))
    one_line(capsys, ["time", str(bad), "--method", "toppra", "--out", str(tmp_path / "t")], "time",
             "states[1].bases[0]", "outside the floor bounds")
    assert not (tmp_path / "t").exists()


def test_verify_bad_csv(capsys, tmp_path):
    header = "t,segment,platform.x\n"
    f = tmp_path / "only_header.csv"
    f.write_text(header)
    rc = main(["verify", str(f), "--scenario", "mopick_test"])
    out, err = capsys.readouterr()
    assert rc == 2 and len(err.splitlines()) == 1
    d = tmp_path / "adir"
    d.mkdir()
    one_line(capsys, ["verify", str(d), "--scenario", "mopick_test"], "verify", "is a directory")
    one_line(capsys, ["verify", str(f), "--scenario", "mopick_test", "--substeps", "1000000"], "verify", "--substeps")


def test_jobs_with_the_same_name_or_a_path_as_name(capsys, tmp_path):
    src = (SCENARIOS_DIR.parent / "jobs" / "warehouse_shift.toml").read_text()
    jobs = tmp_path / "jobs"
    jobs.mkdir()
    scen = SCENARIOS_DIR / "warehouse.toml"
    for k in ("a", "b"):
        (jobs / f"{k}.toml").write_text(src.replace('scenario = "../scenarios/warehouse.toml"', f'scenario = "{scen}"')
                                        .replace('name = "warehouse-shift"', 'name = "same"', 1))
    one_line(capsys, ["run", str(jobs), "--out", str(tmp_path / "o")], "run", "b.toml", "'same'", "would write into")
    (jobs / "b.toml").unlink()
    text = (jobs / "a.toml").read_text().replace('name = "same"', 'name = "../../escape"', 1)
    (jobs / "a.toml").write_text(text)
    one_line(capsys, ["run", str(jobs / "a.toml"), "--out", str(tmp_path / "o")], "run", "name", "output directory")
    assert not (tmp_path / "o").exists()


def test_workspace_keeps_a_user_json_next_to_the_figure(capsys, tmp_path):
    mine = tmp_path / "map.json"
    mine.write_text('{"my": "notes"}')
    argv = ["workspace", "mopick", "--bases", BASES, "--platform", "0,0,0.4", "--grid", "x=-1:1:5,y=-1:1:5",
            "--out", str(tmp_path / "map.png")]
    one_line(capsys, argv, "workspace", "map.json", "not a workspace map")
    assert mine.read_text() == '{"my": "notes"}' and not (tmp_path / "map.png").exists()
    mine.unlink()
    assert main(argv) == 0 and main(argv) == 0  # its own map it replaces
    doc = json.loads(mine.read_text())
    assert (doc["format"], doc["version"]) == ("mcdpr-workspace", 1)
    mine.write_text('{"kind": "mcdpr workspace map"}')  # as older versions marked their maps
    assert main(argv) == 0


def test_time_refuses_a_platform_off_the_floor(capsys, planned, tmp_path):
    _, _, path = planned
    doc = json.loads(path.read_text())
    doc["states"][1]["platform"][0] = 1e6
    bad = tmp_path / "far.json"
    bad.write_text(json.dumps(doc))
    one_line(capsys, ["time", str(bad), "--method", "toppra", "--out", str(tmp_path / "t")], "time",
             "states[1].platform", "outside the floor bounds")


def test_a_copied_path_of_a_shipped_scenario_uses_the_shipped_file(capsys, tmp_path):
    assert main(["plan", "mopick_experiment", "--seed", "1", "--time", "5", "--no-figures",
                 "--out", str(tmp_path / "p")]) == 0
    doc = json.loads((tmp_path / "p" / "path.json").read_text())
    doc["extra"]["scenario_file"] = "/elsewhere/environments/scenarios/mopick_experiment.toml"
    (tmp_path / "copied.json").write_text(json.dumps(doc))
    capsys.readouterr()
    assert main(["time", str(tmp_path / "copied.json"), "--method", "ruckig", "--out", str(tmp_path / "t")]) == 0
    doc["extra"]["scenario_file"] = "/elsewhere/my_scenario.toml"
    (tmp_path / "copied.json").write_text(json.dumps(doc))
    one_line(capsys, ["time", str(tmp_path / "copied.json"), "--method", "ruckig", "--out", str(tmp_path / "t2")],
             "time", "my_scenario.toml", "--scenario")


def test_timing_limits_are_checked_before_planning(capsys, tmp_path):
    one_line(capsys, ["plan", "mopick_experiment", "--timing", "cubic", "--duration", "1e7", "--no-figures",
                      "--out", str(tmp_path / "p")], "plan", "--duration")
    assert not (tmp_path / "p").exists()


def test_too_many_samples_and_a_future_file_version(capsys, planned, tmp_path):
    from planner.planning.path import load_path
    from planner.scenario import load_scenario
    from planner.errors import InputError
    from planner.pipeline import time_and_export

    d, sc_file, path = planned
    p = load_path(path)
    sc = load_scenario(sc_file)
    with pytest.raises(InputError, match="samples"):
        time_and_export(sc, p, "cubic", tmp_path / "x", rate=10_000.0, duration=500.0)
    assert not (tmp_path / "x").exists()
    rep = time_and_export(sc, p, "ruckig", tmp_path / "ok")
    assert rep.ok
    doc = json.loads((tmp_path / "ok" / "trajectory.json").read_text())
    doc["version"] = 99
    (tmp_path / "v99.json").write_text(json.dumps(doc))
    one_line(capsys, ["verify", str(tmp_path / "v99.json"), "--scenario", str(sc_file)], "verify", "version", "99")


def test_negative_margin_min_is_refused(capsys, tmp_path):
    text = (SCENARIOS_DIR / "mopick_experiment.toml").read_text().replace("margin_min = 0.5", "margin_min = -5.0")
    text = text.replace('robot = "../robots/', f'robot = "{SCENARIOS_DIR.parent / "robots"}/')
    f = tmp_path / "neg.toml"
    f.write_text(text)
    one_line(capsys, ["plan", str(f), "--no-figures", "--out", str(tmp_path / "p")], "plan", "neg.toml",
             "planning.margin_min", "greater than or equal to 0")
    one_line(capsys, ["plan", "mopick_experiment", "--margin-min", "-1", "--no-figures", "--out", str(tmp_path / "p")],
             "plan", "--margin-min")
    from planner.errors import InputError
    from planner.planning.transcription import plan_transcription
    from planner.scenario import load_scenario

    with pytest.raises(InputError, match="margin_min"):
        plan_transcription(load_scenario("mopick_experiment"), margin_min=-1.0)


def test_bench_time_and_seed_bounds(capsys, tmp_path):
    base = ["bench", "mopick_experiment", "--planners", "RRTConnect", "--runs", "1", "--out", str(tmp_path / "b")]
    one_line(capsys, base + ["--time", "inf"], "bench", "--time", "finite")
    one_line(capsys, base + ["--time", "1", "--seed", str(2 ** 63)], "bench", "--seed")
    assert not (tmp_path / "b").exists()


def test_robot_masses_are_bounded(capsys, tmp_path):
    import re

    from planner.model.loader import ROBOTS_DIR

    text = (ROBOTS_DIR / "mopick.toml").read_text()
    head, rest = text.split("[platform]", 1)
    f = tmp_path / "heavy.toml"
    f.write_text(head + "[platform]" + re.sub(r"mass = [0-9.]+", "mass = 1e308", rest, count=1))
    one_line(capsys, ["tda", str(f), *CONF], "tda", "heavy.toml", "platform.mass", "1000000000000")
