"""Shipped files are found from the package and named the same on every machine."""

from __future__ import annotations


from planner.scenario import load_scenario
from planner.shipped import ENVIRONMENTS_DIR, ROBOTS_DIR, SCENARIOS_DIR, display_path, shipped_path


def test_display_path_of_shipped_and_other_files(tmp_path):
    f = SCENARIOS_DIR / "mopick_test.toml"
    assert display_path(f) == "environments/scenarios/mopick_test.toml"
    assert display_path(SCENARIOS_DIR / ".." / "robots" / "mopick.toml") == "environments/robots/mopick.toml"
    mine = tmp_path / "room.toml"
    assert display_path(mine) == str(mine) and display_path("room.toml") == "room.toml"


def test_shipped_path_inverts_display_path():
    for f in sorted(ENVIRONMENTS_DIR.glob("*/*.toml")):
        assert shipped_path(display_path(f)) == f
    assert shipped_path("environments/robots/nothing.toml") is None
    assert shipped_path("/elsewhere/environments/robots/mopick.toml") is None


def test_loaded_scenario_names_its_robot_without_machine_paths():
    sc = load_scenario("mopick_test")
    assert sc.source == "environments/scenarios/mopick_test.toml"
    assert sc.robot.source == "environments/robots/mopick.toml"
    assert (ROBOTS_DIR / "mopick.toml").is_file()
