"""Jobs with orders (planner/jobs/shift.py, runner.py): bad orders refused before planning in
one line naming file and field; the sequence is the solver's optimum of the job's own cost
matrix and expands into picks before places, then the written tasks; a planner chain tries
its fallbacks and the report names the one that planned; a failed pick cancels its place;
report.json's shift and timeline fields are the documented ones."""

from __future__ import annotations

import dataclasses
import itertools
import json

import numpy as np
import pytest

from documented import documented_fields
from planner.errors import InputError
from planner.jobs.loader import job_from_dict
from planner.jobs.runner import dependencies, run_job
from planner.jobs.sequencing import completion_times, feasible
from planner.jobs.shift import check_orders, cost_matrix, plan_shift
from planner.planning.path import Path as PlanPath
from planner.planning.registry import PlannerEntry, register_planner, unregister_planner
from planner.planning.result import PlanResult, Status
from planner.scenario.loader import SCENARIOS_DIR

SCEN = str(SCENARIOS_DIR / "mopick_experiment.toml")
STATIONS = [{"name": "A", "platform": [1.6, 0.2, 0.5]}, {"name": "B", "platform": [0.4, -0.3, 0.5]},
            {"name": "C", "platform": [1.0, -0.2, 0.5]},
            # just below the 1.2 m cable exits: on the floor and in reach, but no layout has margin there
            {"name": "HIGH", "platform": [1.0, 2.0, 1.19]}]


def _job(**over):
    raw = {"name": "orders", "scenario": SCEN, "stations": STATIONS,
           "orders": [{"part": "p1", "mass": 0.2, "pick": "A", "place": "B"},
                      {"part": "p2", "mass": 0.1, "pick": "C", "place": "A"}],
           "planner": {"name": "RRTConnect", "time": 5.0, "seed": 3}, "timing": {"method": "toppra"}}
    raw.update(over)
    return raw


@pytest.mark.parametrize("orders,field,words", [
    ([{"part": "p", "mass": 0.2, "pick": "Z", "place": "B"}], "orders[0].pick", "unknown station 'Z'"),
    ([{"part": "p", "mass": 0.2, "pick": "A", "place": "A"}], "orders[0].place", "picked and placed at 'A'"),
    ([{"part": "p", "mass": 0.2, "pick": "A", "place": "B"}, {"part": "p", "mass": 0.1, "pick": "B", "place": "A"}],
     "orders[1].part", "already moved by orders[0]"),
    ([{"part": "p", "mass": -1, "pick": "A", "place": "B"}], "orders[0].mass", ""),
    ([{"part": "p", "mass": 0.2, "pick": "A"}], "orders[0].place", ""),
])
def test_bad_orders_are_refused_on_loading(orders, field, words):
    with pytest.raises(InputError) as err:
        job_from_dict(_job(orders=orders), source="job.toml")
    assert (err.value.source, err.value.field) == ("job.toml", field) and words in err.value.problem


def test_a_job_needs_a_task_or_an_order():
    with pytest.raises(InputError) as err:
        job_from_dict(_job(orders=[]), source="job.toml")
    assert err.value.field == "tasks" and "at least one task" in err.value.problem


@pytest.mark.parametrize("order,field,words", [
    ({"part": "anvil", "mass": 500.0, "pick": "A", "place": "B"}, "orders[0].mass", "heavier than any layout"),
    ({"part": "p", "mass": 0.2, "pick": "HIGH", "place": "B"}, "orders[0].pick", "no base layout that holds 0.2 kg"),
    ({"part": "p", "mass": 0.2, "pick": "A", "place": "HIGH"}, "orders[0].place", "no base layout that holds 0.2 kg"),
])
def test_orders_no_layout_serves_are_refused_before_planning(tmp_path, order, field, words):
    job = job_from_dict(_job(orders=[{"part": "ok", "mass": 0.1, "pick": "B", "place": "A"}, order]), source="job.toml")
    field = field.replace("[0]", "[1]")
    with pytest.raises(InputError) as err:
        run_job(job, tmp_path / "out", progress=lambda msg: None)
    assert (err.value.source, err.value.field) == ("job.toml", field) and words in err.value.problem
    assert "\n" not in str(err.value) and not (tmp_path / "out").exists()


def test_a_job_cannot_carry_more_parts_than_its_robot():
    # the capacity comes from the robot file (tests/jobs/test_capacity.py); mopick carries one part at a time
    with pytest.raises(InputError) as err:
        job_from_dict(_job(sequencing={"max_parts": 2, "max_payload": 0.5}), source="job.toml")
    assert err.value.field == "sequencing.max_parts" and "only lower" in err.value.problem


def test_the_sequence_is_the_optimum_of_the_jobs_cost_matrix():
    orders = [{"part": f"p{k}", "mass": 0.1, "pick": a, "place": b}
              for k, (a, b) in enumerate([("A", "B"), ("B", "C"), ("C", "A"), ("A", "C")])]
    job = job_from_dict(_job(orders=orders, tasks=[{"kind": "move", "platform": [1.0, 0.0, 0.5]}]), source="job.toml")
    check_orders(job)
    shift = plan_shift(job)
    cost, _, _ = cost_matrix(job)
    n = len(orders)
    best = min(completion_times(cost, [x for i in perm for x in (1 + i, n + 1 + i)])[-1]
               for perm in itertools.permutations(range(n)))  # one part at a time: orders one after another
    got = completion_times(cost, shift.shift.nodes)[-1]
    assert shift.shift.status == "optimal" and got == pytest.approx(best, abs=1e-2)
    assert feasible(cost, shift.shift.nodes, [0.1] * n) == ""
    assert shift.shift.estimate <= shift.shift.written_estimate + 1e-9
    kinds = [(t.kind, t.part) for t in shift.tasks]
    for k in range(n):
        assert kinds.index(("pick", f"p{k}")) + 1 == kinds.index(("place", f"p{k}"))
    assert shift.tasks[-1].kind == "move" and shift.tasks[-1].index == 2 * n  # the written task, after the orders
    assert [t.index for t in shift.tasks] == list(range(2 * n + 1))
    written = plan_shift(job, optimize=False)
    assert [t.part for t in written.tasks[:-1:2]] == ["p0", "p1", "p2", "p3"]
    assert written.shift.estimate == pytest.approx(shift.shift.written_estimate)


def test_dependencies_of_orders_and_written_tasks():
    job = plan_shift(job_from_dict(_job(tasks=[{"kind": "pick", "station": "A", "payload": 0.2},
                                               {"kind": "move", "station": "C"}, {"kind": "place", "station": "B"},
                                               {"kind": "place", "station": "A"}]), source="job.toml"))
    deps = dependencies(job.tasks)
    picks = {t.part: t.index for t in job.tasks if t.kind == "pick" and t.part}
    places = {t.part: t.index for t in job.tasks if t.kind == "place" and t.part}
    assert {deps[places[p]] for p in places} == {picks[p] for p in places} and all(deps[places[p]] == picks[p]
                                                                                    for p in places)
    assert deps[6] == 4 and 7 not in deps  # the second written place follows no pick


def _failing(name, when):
    def solve(request):
        if when(request.scenario):
            sc = request.scenario
            path = PlanPath(sc.robot.name, sc.name, name, request.seed, 0.01, status="failed",
                            reason=f"{name} refuses this task")
            return PlanResult(Status.FAILED, path, path.reason, 0.01)
        import planner

        inner = planner.plan(request.scenario, "RRTConnect", seed=request.seed, time_limit=request.time_limit)
        return PlanResult(inner.status, dataclasses.replace(inner.path, planner=name), inner.reason,
                          inner.planning_time)

    return PlannerEntry(name, solve)


@pytest.fixture
def planners():
    register_planner(_failing("toy_never", lambda sc: True))
    register_planner(_failing("toy_no_heavy_picks", lambda sc: sc.waypoints[0].action == "pick"
                              and sc.waypoints[0].payload == pytest.approx(0.2)))
    yield
    unregister_planner("toy_never")
    unregister_planner("toy_no_heavy_picks")


def test_fallbacks_and_a_failed_pick_cancels_its_place(tmp_path, planners):
    # no pick where a place ended (that pick would be done in place, without a planner)
    raw = _job(orders=[{"part": "p1", "mass": 0.2, "pick": "A", "place": "B"},
                       {"part": "p2", "mass": 0.1, "pick": "C", "place": "B"}],
               planner={"name": "toy_never", "time": 5.0, "seed": 3,
                        "fallbacks": [{"name": "toy_no_heavy_picks"}, {"name": "RRTConnect", "time": 4.0}]})
    rep = run_job(job_from_dict(raw, source="job.toml"), tmp_path, progress=lambda msg: None, figures=False)
    by = {(t.kind, t.part): t for t in rep.tasks}
    pick1, place1 = by["pick", "p1"], by["place", "p1"]
    # p1's pick (0.2 kg): the first two planners refuse it, the last of the chain plans it
    assert pick1.status == "done" and pick1.planner == "RRTConnect"
    assert [a["planner"] for a in pick1.attempts] == ["toy_never", "toy_no_heavy_picks", "RRTConnect"]
    assert [a["ok"] for a in pick1.attempts] == [False, False, True] and pick1.attempts[2]["time"] == 4.0
    assert "toy_never refuses" in pick1.attempts[0]["reason"]
    assert place1.status == "done" and place1.planner == "toy_no_heavy_picks" and len(place1.attempts) == 2
    rep2 = run_job(job_from_dict({**raw, "planner": {"name": "toy_no_heavy_picks", "time": 5.0, "seed": 3}},
                                 source="job.toml"), tmp_path / "b", progress=lambda msg: None, figures=False)
    by = {(t.kind, t.part): t for t in rep2.tasks}
    assert by["pick", "p1"].status == "unplanned" and "refuses" in by["pick", "p1"].reason
    assert by["place", "p1"].status == "cancelled"
    assert by["place", "p1"].reason == f"its pick (task {by['pick', 'p1'].index + 1}) was not planned"
    assert by["pick", "p2"].status == "done" and by["place", "p2"].status == "done"
    assert by["place", "p2"].payload == pytest.approx(0.1)  # p1 was never picked: only p2 on board
    doc = json.loads((tmp_path / "b" / "report.json").read_text())
    assert set(doc) == documented_fields("Fields of `report.json` (format")
    assert set(doc["shift"]) == documented_fields("`shift` of a job with orders:")
    assert set(doc["timeline"]) == documented_fields("`timeline` (the robot runs the tasks back to back")
    assert set(doc["tasks"][0]) == documented_fields("Each object in `tasks`:")
    tl = doc["timeline"]
    done = [t for t in doc["tasks"] if t["status"] == "done"]
    assert tl["makespan"] == pytest.approx(sum(t["duration"] for t in done))
    assert np.allclose(tl["base_distance"], np.sum([t["base_distance"] for t in done if t["base_distance"]], axis=0))
    assert all(0 <= i <= tl["makespan"] for i in tl["base_idle"])
    md = (tmp_path / "b" / "report.md").read_text()
    assert "cancelled: its pick" in md and "| chosen sequence |" in md


def test_cli_refuses_a_bad_order_in_one_line(tmp_path, capsys):
    import tomli_w

    from planner.cli.main import main

    good = tmp_path / "good.toml"
    good.write_text(tomli_w.dumps({**_job(name="good"), "orders": [{"part": "p", "mass": 0.2, "pick": "A",
                                                                     "place": "B"}]}))
    bad = tmp_path / "bad.toml"
    bad.write_text(tomli_w.dumps({**_job(name="bad"), "orders": [{"part": "p", "mass": 0.2, "pick": "A",
                                                                   "place": "B"},
                                                                  {"part": "q", "mass": 0.2, "pick": "A",
                                                                   "place": "NOWHERE"}]}))
    assert main(["run", str(good), str(bad), "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "bad.toml" in err[0] and "orders[1].place" in err[0] and "'NOWHERE'" in err[0], err
    assert not (tmp_path / "out").exists()  # the good job did not start either


def test_shipped_orders_job_is_served_and_sequenced():
    from planner.jobs.loader import load_job

    job = load_job("warehouse_orders")
    check_orders(job)
    planned = plan_shift(job)
    assert planned.shift.status == "optimal"
    assert planned.shift.estimate <= planned.shift.written_estimate
    assert len(planned.tasks) == 2 * len(job.orders) + 1 and planned.tasks[-1].kind == "move"
    assert planned.shift.unrouted == 0  # every station pair joined by a floor route round the shelves


def test_a_deadline_met_on_the_estimate_but_not_in_reality_is_reported(tmp_path):
    raw = _job(orders=[{"part": "p1", "mass": 0.2, "pick": "A", "place": "B"}])
    est = plan_shift(job_from_dict(raw, source="job.toml")).shift.estimate
    raw["orders"][0]["deadline"] = est + 0.5  # the sequencing meets it on the estimate
    job = job_from_dict(raw, source="job.toml")
    assert plan_shift(job).shift.deadlines == (None, est + 0.5)
    rep = run_job(job, tmp_path, progress=lambda msg: None, figures=False)
    assert [t.status for t in rep.tasks] == ["done", "done"]
    tl = rep.timeline()
    assert tl["ends"][1] > est + 0.5, "the real durations are expected to exceed the cheap estimate here"
    assert tl["late"] == ["p1"]
    assert "Deadlines missed: p1." in (tmp_path / "report.md").read_text()
    raw["orders"][0]["deadline"] = tl["ends"][1] + 1.0
    later = run_job(job_from_dict(raw, source="job.toml"), tmp_path / "b", progress=lambda msg: None, figures=False)
    assert later.timeline()["late"] == []
