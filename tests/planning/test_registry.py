"""The planner registry: the shipped planners are entries like any other, and a user's planner
registered through an entry point of its own distribution runs through ``mcdpr plan`` and
``mcdpr bench`` without touching the package."""

from __future__ import annotations

import csv
import dataclasses
import os
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

import planner
from planner.errors import InputError
from planner.planning.registry import PlannerEntry, get_planner, planner_names, register_planner, unregister_planner
from planner.planning.result import PlanResult, Status

ROOT = Path(__file__).resolve().parents[2]

TOY_MODULE = '''
import dataclasses

from planner.planning.registry import PlannerEntry
from planner.planning.result import PlanResult


def _solve(request):
    import planner

    inner = planner.plan(request.scenario, "RRTConnect", seed=request.seed, time_limit=request.time_limit)
    return PlanResult(inner.status, dataclasses.replace(inner.path, planner="toy"), inner.reason,
                      inner.planning_time)


TOY = PlannerEntry("toy", _solve, summary="RRTConnect under another name")
'''


def test_every_shipped_planner_is_an_entry():
    names = planner_names()
    for name in ("RRTConnect", "RRTstar", "BITstar", "KPIECE1", "iterative", "transcription", "hybrid"):
        assert name in names
        assert get_planner(name).name == name
    assert not get_planner("RRTConnect").scenario_level and get_planner("hybrid").scenario_level


def _toy(name: str) -> PlannerEntry:
    def solve(request):
        inner = planner.plan(request.scenario, "RRTConnect", seed=request.seed, time_limit=request.time_limit)
        return PlanResult(inner.status, dataclasses.replace(inner.path, planner=""), inner.reason)

    return PlannerEntry(name, solve)


def test_a_planner_registered_in_the_process_plans_like_a_shipped_one():
    entry = register_planner(_toy("toy_in_process"))
    try:
        assert "toy_in_process" in planner.planners()
        sc = planner.load_scenario("planar_2base")
        res = planner.plan(sc, "toy_in_process", seed=3, time_limit=5)
        assert res.status is Status.EXACT and res.path.planner == "toy_in_process" and res.path.seed == 3
        with pytest.raises(InputError, match="takes no options"):
            planner.plan(sc, "toy_in_process", options={"x": 1})
        with pytest.raises(InputError, match="taken by another planner"):
            register_planner(_toy("toy_in_process"))
        assert register_planner(entry) is entry  # the same entry again is no change
    finally:
        unregister_planner("toy_in_process")
    assert "toy_in_process" not in planner.planners()


def test_shipped_names_and_bad_entries_are_refused():
    with pytest.raises(InputError, match="taken by another planner"):
        register_planner(_toy("RRTConnect"))
    with pytest.raises(InputError, match="shipped planner"):
        unregister_planner("iterative")
    with pytest.raises(InputError, match="letters, digits and underscores"):
        register_planner(_toy("bad name"))
    with pytest.raises(InputError, match="expected a PlannerEntry"):
        register_planner(lambda request: None)


def test_a_result_that_is_not_a_plan_result_is_named():
    register_planner(PlannerEntry("toy_wrong", lambda request: request.scenario))
    try:
        with pytest.raises(TypeError, match="toy_wrong.*returned Scenario, not a PlanResult"):
            planner.plan(planner.load_scenario("planar_2base"), "toy_wrong")
    finally:
        unregister_planner("toy_wrong")


@pytest.fixture(scope="module")
def plugin_dir(tmp_path_factory) -> Path:
    """A user's distribution, installed by being on the path: a module and its dist-info
    with an ``mcdpr.planners`` entry point."""
    d = tmp_path_factory.mktemp("plugin")
    (d / "toy_planners.py").write_text(TOY_MODULE)
    info = d / "toy_planners-0.1.dist-info"
    info.mkdir()
    (info / "METADATA").write_text("Metadata-Version: 2.1\nName: toy-planners\nVersion: 0.1\n")
    (info / "entry_points.txt").write_text("[mcdpr.planners]\ntoy = toy_planners:TOY\n")
    return d


def _env(plugin_dir: Path) -> dict:
    return {**os.environ, "PYTHONPATH": os.pathsep.join([str(plugin_dir), str(ROOT)]), "MCDPR_COMPILE_NOTICE": "0"}


def test_an_entry_point_planner_runs_through_mcdpr_bench(plugin_dir, tmp_path):
    out = tmp_path / "bench"
    r = subprocess.run([sys.executable, "-m", "planner", "bench", "planar_2base", "--planners", "toy,RRTConnect",
                        "--runs", "2", "--time", "5", "--workers", "2", "--out", str(out), "--quiet"],
                       env=_env(plugin_dir), cwd=tmp_path, capture_output=True, text=True, timeout=900)
    assert r.returncode == 0, r.stderr[-3000:]
    with open(out / "summary.csv", newline="") as f:
        rows = {row["planner"]: row for row in csv.DictReader(f)}
    assert set(rows) == {"toy", "RRTConnect"}
    # the same seeds through the same OMPL planner: the toy solves what RRTConnect solves,
    # and its runs are re-checked, timed and verified like any other
    assert rows["toy"]["successes"] == rows["RRTConnect"]["successes"] == "2", rows


def test_an_entry_point_planner_runs_through_mcdpr_plan(plugin_dir, tmp_path):
    r = subprocess.run([sys.executable, "-m", "planner", "plan", "planar_2base", "--planner", "toy", "--seed", "1",
                        "--time", "5", "--out", str(tmp_path / "plan"), "--no-figures"],
                       env=_env(plugin_dir), cwd=tmp_path, capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr[-3000:]
    assert "toy seed 1" in r.stdout and (tmp_path / "plan" / "path.json").is_file()
    bad = subprocess.run([sys.executable, "-m", "planner", "plan", "planar_2base", "--planner", "toyy"],
                         env=_env(plugin_dir), cwd=tmp_path, capture_output=True, text=True, timeout=600)
    assert bad.returncode == 2 and "unknown planner 'toyy'" in bad.stderr and "toy" in bad.stderr
    assert textwrap.dedent(bad.stderr).count("\n") == 1, bad.stderr
