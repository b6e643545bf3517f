"""Way-points no base layout can serve are refused before any planning, naming the
way-point, the field and the obstacle (issue 13, deliverable 6)."""

from __future__ import annotations

import copy

import pytest
import tomli_w

from planner.cli.main import main
from planner.errors import InputError
from planner.model.loader import read_toml
from planner.planning.multi_segment import plan_scenario
from planner.planning.waypoint_checks import check_waypoints
from planner.scenario import load_scenario, scenario_from_dict
from planner.shipped import JOBS_DIR, SCENARIOS_DIR

RAW = read_toml(SCENARIOS_DIR / "mopick_experiment.toml")


def with_waypoint(platform, k=1):
    raw = copy.deepcopy(RAW)
    raw["waypoints"][k]["platform"] = platform
    return raw


@pytest.mark.parametrize("platform, words", [
    ([2.0, 0.0, 0.2], ["way-point 2", "inside obstacle 'crate'", "clearance, 0.05 m", "move the way-point"]),
    ([9.0, 1.0, 0.5], ["way-point 2", "unreachable", "x = 9 m", "off the floor"]),
    ([1.9, 1.4, 3.5], ["way-point 2", "above the highest cable exit (1.2 m)"]),
    ([1.9, 1.4, -0.1], ["way-point 2", "below the floor"]),
])
def test_unservable_way_points_are_refused(platform, words):
    sc = scenario_from_dict(with_waypoint(platform), "bad.toml", SCENARIOS_DIR)
    with pytest.raises(InputError) as err:
        check_waypoints(sc)
    assert err.value.field == "waypoints[1].platform"
    for w in words:
        assert w in str(err.value), str(err.value)
    for planner_name in ("RRTConnect", "iterative"):  # before any planning, whatever the planner
        with pytest.raises(InputError):
            plan_scenario(sc, planner_name, 1.0, 1)


@pytest.mark.parametrize("name", ["mopick_test", "mopick_experiment", "mopick_iterative", "warehouse",
                                  "planar_2base", "fastkit_shelf"])
def test_shipped_scenarios_pass(name):
    check_waypoints(load_scenario(name))


def test_cli_refuses_in_one_line_and_writes_nothing(capsys, tmp_path):
    f = tmp_path / "bad.toml"
    raw = with_waypoint([2.0, 0.0, 0.2])
    raw["robot"] = str(SCENARIOS_DIR / raw["robot"])
    f.write_text(tomli_w.dumps(raw))
    out = tmp_path / "out"
    rc = main(["plan", str(f), "--out", str(out)])
    cap = capsys.readouterr()
    assert rc == 2
    lines = cap.err.splitlines()
    assert len(lines) == 1 and "crate" in lines[0] and "waypoints[1].platform" in lines[0], cap.err
    assert not (out / "path.json").exists()


def test_job_with_a_station_inside_an_obstacle_is_refused_before_planning(capsys, tmp_path):
    raw = read_toml(JOBS_DIR / "warehouse_shift.toml")
    raw["scenario"] = str(SCENARIOS_DIR / "warehouse.toml")
    sc = load_scenario("warehouse")
    box = next(o for o in sc.obstacles if hasattr(o, "size"))
    raw["stations"][1]["platform"] = [float(box.center[0]), float(box.center[1]), 0.1]
    f = tmp_path / "job.toml"
    f.write_text(tomli_w.dumps(raw))
    out = tmp_path / "out"
    rc = main(["run", str(f), "--out", str(out)])
    cap = capsys.readouterr()
    assert rc == 2, cap.err
    lines = cap.err.splitlines()
    assert len(lines) == 1 and "tasks[1]" in lines[0] and f"'{box.name}'" in lines[0], cap.err
    assert not out.exists()
