"""Refining a shift with real durations (planner/jobs/refine.py, sequencing.solve's rest of a
shift under way): the rest is a brute-force optimum from any state (parts on board, orders
done, time spent against the deadlines); measured legs replace their estimates and calibrate
the others; real durations that make the initial order worse make the refiner re-solve and
pick the rest's brute-force optimum of the updated matrix; a job run reports the initial and
the executed sequences, the re-solves and the estimates."""

from __future__ import annotations

import json
from types import SimpleNamespace

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from conftest import examples
from planner.jobs.model import Order, SequencingSettings
from planner.jobs.refine import LegCosts, Refiner, differs
from planner.jobs.sequencing import NoSequence, remaining_cost, solve
from shift_brute import brute_rest


@st.composite
def rests(draw):
    n = draw(st.integers(1, 5), label="orders")
    max_parts = draw(st.sampled_from([1, 2]), label="max_parts")
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1), label="seed"))
    N = 2 * n + 2
    cost = rng.integers(1, 40, size=(N, N)).astype(float)
    cost[:, -1] *= draw(st.sampled_from([0.0, 1.0]), label="end_costs")
    np.fill_diagonal(cost, 0.0)
    masses = np.round(rng.uniform(0.1, 0.5, n), 2)
    state = rng.integers(0, 3, size=n)  # 0 to do, 1 on board, 2 done
    on = [i for i in range(n) if state[i] == 1][:max_parts]
    done = [i for i in range(n) if state[i] == 2 or (state[i] == 1 and i not in on)]
    elapsed = float(rng.integers(0, 50))
    deadlines = np.full(n, np.inf)
    if draw(st.booleans(), label="deadlines"):
        deadlines[rng.integers(0, n)] = elapsed + float(rng.integers(10, 120))
    priority = np.zeros(n)
    if draw(st.booleans(), label="priority"):
        priority[rng.integers(0, n)] = float(rng.integers(1, 3))
    return cost, masses, max_parts, deadlines, priority, done, on, elapsed


@examples(40)
@given(rests())
def test_the_rest_of_a_shift_is_a_brute_force_optimum(case):
    cost, masses, max_parts, deadlines, priority, done, on, elapsed = case
    best, optima, count = brute_rest(cost, masses, max_parts, np.inf, deadlines, priority, done, on, elapsed)
    kw = dict(budget=20.0, done=done, carried=on, elapsed=elapsed)
    if count == 0:
        with pytest.raises(NoSequence):
            solve(cost, masses, max_parts, np.inf, deadlines, priority, **kw)
        return
    seq = solve(cost, masses, max_parts, np.inf, deadlines, priority, **kw)
    _, objective = remaining_cost(cost, seq.nodes, priority, elapsed)
    assert seq.status == "optimal" and objective == pytest.approx(best, abs=1e-6)
    assert seq.nodes in optima


def _job(x, orders, max_parts=1, tolerance=0.25):
    """A job-like record for the refiner: stations on a line at ``x`` (name to position),
    the start at 0, ``orders`` (pick, place) pairs, the estimate the distance [s]."""
    os_ = tuple(Order(k, f"p{k}", 0.1 + 0.1 * k, a, b) for k, (a, b) in enumerate(orders))
    pos = [0.0, *(x[o.pick] for o in os_), *(x[o.place] for o in os_), 0.0]
    cost = np.abs(np.subtract.outer(pos, pos))
    cost[:, -1] = 0.0  # no end: the shift ends at its last place
    q = SequencingSettings(True, max_parts, 1.0 if max_parts > 1 else None, 5.0, True, tolerance, 5.0)
    masses = [o.mass for o in os_]
    nodes = solve(cost, masses, max_parts, q.max_payload or max(masses), budget=5.0).nodes
    shift = SimpleNamespace(cost=tuple(map(tuple, cost)), nodes=nodes, status="optimal")
    stations = {s: np.array([v, 0.0, 0.5]) for s, v in x.items()}
    return SimpleNamespace(shift=shift, orders=os_, tasks=(), stations=stations, sequencing=q), cost


def test_measured_legs_replace_their_estimates_and_calibrate_the_others():
    est = np.array([[0, 4, 6, 0], [4, 0, 2, 0], [6, 2, 0, 0], [0, 0, 0, 0]], dtype=float)
    legs = LegCosts(est, ["start", "A", "B", None], [0.3])
    assert legs.ratio() == 1.0 and np.array_equal(legs.matrix(), est)
    legs.record("start", "A", 0.0, 12.0)  # 3x its estimate
    m = legs.matrix()
    assert legs.ratio() == 1.0  # one leg does not calibrate the others yet
    assert m[0, 1] == 12.0 and m[1, 2] == 2.0 and m[0, 2] == 6.0
    legs.record("A", "B", 0.3, 4.0)  # twice its estimate, with the part on board
    legs.record("B", "A", 0.0, 10.0)  # 5x
    m = legs.matrix()
    assert legs.ratio() == pytest.approx(3.0)  # the median of 3, 2 and 5
    assert m[0, 1] == 12.0 and m[1, 2] == 4.0 and m[0, 2] == pytest.approx(18.0)
    assert m[1, 3] == 0.0  # no end
    # A -> B empty was not measured: the same stations with the part on board stand in
    assert legs.leg("A", "B", 0.0) == 4.0 and legs.leg("B", "A", 0.3) == 10.0
    legs.record("A", "B", 0.0, 6.0)
    assert legs.leg("A", "B", 0.0) == 6.0 and legs.leg("A", "B", 0.3) == 4.0 and legs.leg("A", "B", 0.1) == 5.0
    legs.record("B", "start", 0.0, 600.0)  # one leg far slower than estimated does not slow every other
    assert legs.ratio() == pytest.approx(3.0)  # the median of 3, 2, 5, 3 and 100
    assert differs(est, legs.matrix(), [1, 2], 0.25) and not differs(est, est * 1.2, [1, 2], 0.25)


@pytest.mark.parametrize("max_parts", [1, 2])
def test_real_durations_that_change_the_best_order_make_the_refiner_pick_it(max_parts):
    x = {"A": 2.0, "B": 4.0, "C": 10.0, "D": 12.0}
    job, cost = _job(x, [("A", "D"), ("C", "B"), ("B", "A")], max_parts)
    ref = Refiner(job)
    n = 3
    first = list(ref.nodes)
    assert ref.active and ref.resolves == 0
    from planner.jobs.shift import order_tasks

    tasks = order_tasks(job.orders, first, job.stations)
    # the tasks up to the first place run as estimated: no re-solve
    k = next(j for j, t in enumerate(tasks) if t.kind == "place")
    path = [0, *first]
    on, load = set(), 0.0
    for j in range(k + 1):
        t = tasks[j]
        ref.observe(t, "done", cost[path[j], path[j + 1]], load, True)
        on = on | {t.order} if t.kind == "pick" else on - {t.order}
        load = float(sum(job.orders[i].mass for i in on))
        if j < k:
            assert ref.resequence(j, tasks, ["done"] * (j + 1), load) is None
    assert ref.resolves == 0
    here, nxt = tasks[k].station, tasks[k + 1]
    for payload in {0.0, load}:  # the initial next stop turns out slow to reach from here
        ref.legs.record(here, nxt.station, payload, 200.0)
    changed = ref.resequence(k, tasks, ["done"] * (k + 1), load)
    assert ref.resolves == 1 and changed is not None and ref.resequenced == 1
    assert changed[:k + 1] == tasks[:k + 1] and [t.index for t in changed] == list(range(2 * n))
    assert changed[k + 1].station != nxt.station
    rest = ref.nodes[k + 1:]
    assert rest != first[k + 1:]
    upd = ref.legs.from_here(here, load)
    done = [i for i in range(n) if n + 1 + i in first[:k + 1]]
    best, optima, _ = brute_rest(upd, ref.masses, max_parts, 1.0 if max_parts > 1 else max(ref.masses),
                                 np.full(n, np.inf), np.zeros(n), done, sorted(on), ref.elapsed)
    assert remaining_cost(upd, rest)[1] == pytest.approx(best, abs=1e-6) and tuple(rest) in optima
    # deterministic: the same measurements give the same re-solve
    again = Refiner(job)
    again.at, again.elapsed = ref.at, ref.elapsed
    again.legs.measured = {key: list(v) for key, v in ref.legs.measured.items()}
    again.resequence(k, tasks, ["done"] * (k + 1), load)
    assert again.nodes == ref.nodes
    from planner.jobs.shift import ShiftPlan

    plan = ShiftPlan((), tuple(first), 0.0, 0.0, (), "optimal", 0.0, 1.0, initial_nodes=tuple(first))
    final = ref.final(plan, changed)
    assert final.initial_nodes == tuple(first) and final.nodes == tuple(ref.nodes) and final.resolves == 1
    assert final.steps[1] == changed[1].label.split(": ", 1)[1]


def test_a_job_reports_the_initial_and_executed_sequences(tmp_path, monkeypatch):
    """A real job (planned and timed) whose first measured legs are injected far slower
    than estimated: the refiner re-solves; report.json holds both sequences and estimates."""
    import planner.jobs.runner as runner
    from documented import documented_fields
    from planner.jobs.loader import job_from_dict
    from test_shift import _job as shift_job

    real = runner.time_and_export
    slow = {"C"}

    def timed(scenario, path, *a, **kw):
        out = real(scenario, path, *a, **kw)
        target = np.asarray(scenario.waypoints[0].platform)
        if np.allclose(target, [1.0, -0.2, 0.5]) and "C" in slow:  # every leg to C is slow
            out = {**out, "duration": out["duration"] + 60.0}
        return out

    monkeypatch.setattr(runner, "time_and_export", timed)
    raw = shift_job(orders=[{"part": "p1", "mass": 0.2, "pick": "A", "place": "B"},
                            {"part": "p2", "mass": 0.1, "pick": "B", "place": "C"},
                            {"part": "p3", "mass": 0.1, "pick": "C", "place": "A"}],
                    sequencing={"refine_tolerance": 0.1, "refine_budget": 2.0})
    rep = runner.run_job(job_from_dict(raw, source="job.toml"), tmp_path, progress=lambda m: None, figures=False)
    doc = json.loads((tmp_path / "report.json").read_text())
    sh = doc["shift"]
    assert set(sh) == documented_fields("`shift` of a job with orders:")
    assert sh["resolves"] >= 1 and len(sh["initial_nodes"]) == len(sh["nodes"]) == 6
    assert sorted(sh["nodes"]) == list(range(1, 7))
    assert [t["label"].split(": ", 1)[1] for t in doc["tasks"]] == sh["steps"]
    assert sh["measured_legs"] >= 1 and sh["ratio"] > 0
    assert sh["final_estimate"] == pytest.approx(sum(t["duration"] for t in doc["tasks"]), rel=0.5)
    assert all(t.status == "done" for t in rep.tasks)
    md = (tmp_path / "report.md").read_text()
    assert "| executed sequence |" in md and "Re-solved" in md
    # a re-run resumes every task: the same measured durations give the same re-solves and sequence
    lines = []
    again = runner.run_job(job_from_dict(raw, source="job.toml"), tmp_path, progress=lines.append, figures=False)
    assert sum("done in an earlier run (skipped)" in m for m in lines) == 6
    assert again.shift.nodes == tuple(sh["nodes"]) and again.shift.resolves == sh["resolves"]


def test_a_failed_pick_leaves_its_place_next_to_be_cancelled_and_the_rest_re_solved():
    x = {"A": 2.0, "B": 4.0, "C": 10.0, "D": 12.0}
    job, cost = _job(x, [("A", "D"), ("C", "B"), ("B", "A")], 1, tolerance=0.0)
    from planner.jobs.shift import order_tasks

    ref = Refiner(job)
    first = list(ref.nodes)
    tasks = order_tasks(job.orders, first, job.stations)
    # the first pick is not planned: the robot stays at the start, nothing on board
    ref.observe(tasks[0], "unplanned", None, 0.0, False)
    ref.legs.record("start", tasks[2].station, 0.0, 500.0)  # and the next pick is far slower than estimated
    changed = ref.resequence(0, tasks, ["unplanned"], 0.0)
    assert ref.resolves == 1 and changed is not None
    assert changed[1].kind == "place" and changed[1].order == tasks[0].order  # cancelled when reached
    assert sorted(ref.nodes) == sorted(first) and [t.index for t in changed] == list(range(len(first)))
    assert ref.at == "start" and ref.elapsed == 0.0
