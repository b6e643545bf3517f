"""The public API (docs/api.md): its examples run exactly as written, and each function
agrees with the layer it wraps."""

from __future__ import annotations

import dataclasses
import re
from pathlib import Path

import numpy as np
import pytest

import planner
from planner.errors import InputError

DOC = Path(__file__).resolve().parents[1] / "docs" / "api.md"


def doc_blocks() -> list[str]:
    return re.findall(r"```python\n(.*?)```", DOC.read_text(), re.S)


@pytest.fixture(scope="module")
def example(tmp_path_factory):
    """The first example of docs/api.md, run in an empty directory; its namespace."""
    import os

    cwd = tmp_path_factory.mktemp("api")
    old = os.getcwd()
    os.chdir(cwd)
    try:
        ns: dict = {}
        exec(compile(doc_blocks()[0], str(DOC), "exec"), ns)
    finally:
        os.chdir(old)
    return ns, cwd


def test_the_documented_example_runs_as_written(example):
    ns, cwd = example
    assert ns["result"].ok and ns["result"].status is planner.Status.EXACT
    assert ns["report"].ok, ns["report"].lines(5)
    for name in ("trajectory.csv", "trajectory.json", "trajectory.yaml"):
        assert (cwd / "out" / name).is_file(), name
    # the exported file passes the same check read back from disk
    assert planner.verify(cwd / "out" / "trajectory.json", ns["scenario"]).ok


def test_the_mechanics_example_runs_as_written(capsys):
    exec(compile(doc_blocks()[1], str(DOC), "exec"), {})
    assert capsys.readouterr().out.count("\n") == 2


def test_export_refuses_a_trajectory_that_fails_verification(example, tmp_path):
    from planner.scenario.loader import with_overrides

    ns, _ = example
    traj = ns["traj"]
    strict = with_overrides(traj.scenario, "test", planning={"margin_min": 1e4})
    bad = dataclasses.replace(traj, scenario=strict)
    assert not planner.verify(bad).ok
    with pytest.raises(planner.ExportRefused, match="fails verification"):
        planner.export(bad, tmp_path / "x")
    assert not (tmp_path / "x").exists()
    rep = planner.export(bad, tmp_path / "forced", force=True)
    assert not rep.ok and (tmp_path / "forced" / "trajectory.json").is_file()


def test_margin_batch_single_and_reference_agree():
    from planner.wrench.capacity_margin import capacity_margin, required_wrench_set

    robot = planner.load_robot("mopick")
    bases = np.array([[1.5, 1.5, 0], [-1.5, 1.5, 0], [-1.5, -1.5, 0], [1.5, -1.5, 0]], dtype=float)
    poses = np.column_stack([np.linspace(-0.6, 0.6, 7), np.linspace(0.3, -0.3, 7), np.full(7, 0.5)])
    configs = [planner.Configuration.of(robot, p, bases) for p in poses]
    batch = planner.margin(robot, (poses, bases), payload=0.5)
    listed = planner.margin(robot, configs, payload=0.5)
    single = [planner.margin(robot, c, payload=0.5) for c in configs]
    ref = [capacity_margin(robot, c, required_wrench_set(robot, c, 0.5)).margin for c in configs]
    assert batch.shape == (7,)
    np.testing.assert_allclose(batch, listed, rtol=0, atol=1e-12)
    np.testing.assert_allclose(batch, single, rtol=0, atol=1e-12)
    np.testing.assert_allclose(batch, ref, rtol=1e-9, atol=1e-9)
    with pytest.raises(InputError, match=r"bases: expected shape \(7, 4, 3\)"):
        planner.margin(robot, (poses, bases[:3]))


def test_tda_is_the_tension_distribution():
    from planner.tensions import tension_distribution

    robot = planner.load_robot("mopick")
    bases = [[1.5, 1.5, 0], [-1.5, 1.5, 0], [-1.5, -1.5, 0], [1.5, -1.5, 0]]
    cfg = planner.Configuration.of(robot, [0.4, 0.4, 0.4], bases)
    got = planner.tda(robot, ([0.4, 0.4, 0.4], bases))
    want = tension_distribution(robot, cfg, 0.0)
    assert got.feasible and want.feasible
    np.testing.assert_allclose(got.tensions, want.tensions, rtol=0, atol=1e-9)
    heavy = planner.tda(robot, cfg, payload=1.0)  # MoPICK's bases tip under 1 kg here
    assert not heavy.feasible and heavy.conflicts == tension_distribution(robot, cfg, 1.0).conflicts


def test_plan_refuses_bad_options_and_names_before_planning():
    sc = planner.load_scenario("mopick_test")
    with pytest.raises(InputError) as exc:
        planner.plan(sc, "transcription", options={"k4": -1})
    assert exc.value.source == "options" and exc.value.field == "transcription.k4"
    with pytest.raises(InputError) as exc:
        planner.plan(sc, "iterative", options={"no_such_option": 1})
    assert exc.value.field == "no_such_option" and "choose from" in exc.value.problem
    with pytest.raises(InputError, match="did you mean RRTConnect"):
        planner.plan(sc, "rrtconnect")
    with pytest.raises(InputError, match="takes no options"):
        planner.plan(sc, "RRTConnect", options={"range": 1.0})
    with pytest.raises(InputError, match="time_limit"):
        planner.plan(sc, "RRTConnect", time_limit=-1)


def test_a_failed_plan_is_a_typed_result_with_its_reason():
    sc = planner.load_scenario("mopick_experiment")
    res = planner.plan(sc, "RRTstar", seed=1, time_limit=0.05)
    # RRTstar runs until its time limit: at 50 ms per segment it either finds nothing (timeout)
    # or an exact path; either way the status and the path's record agree
    assert res.status in (planner.Status.EXACT, planner.Status.TIMEOUT, planner.Status.APPROXIMATE)
    assert res.ok == res.path.ok
    if not res.ok:
        assert res.reason and res.path.reason == res.reason
    assert [s.segment for s in res.segments] == list(range(len(res.segments)))


def test_time_path_refuses_what_cannot_be_timed():
    from planner.planning.path import Path as PlannedPath

    sc = planner.load_scenario("mopick_test")
    failed = PlannedPath(robot="mopick", scenario=sc.name, planner="RRTConnect", seed=1, planning_time=0.0,
                         status="failed", reason="time limit")
    with pytest.raises(InputError, match="cannot be timed"):
        planner.time_path(failed, sc)
    with pytest.raises(InputError, match="expected a planned Path"):
        planner.time_path("path.json", sc)


def test_import_planner_stays_light():
    import subprocess
    import sys

    code = "import sys, planner; print(any(m in sys.modules for m in ('ompl', 'casadi', 'toppra', 'planner.api')))"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "False"
