"""The direct transcription against the iterative planner on the thesis' experiment
scenario (thesis Fig. 6.15): at the iterative path's own least margin the transcription's
base paths are shorter; with length-dominated weights the margin can dip below its floor
between steps, which the planner repairs by raising the steps' floors (or, with repairs
off, reports as a failed edge). Edges are re-checked here densely with the fast margin
evaluator, not with the planner's check."""

from __future__ import annotations

import numpy as np
import pytest

from planner.model.config import Configuration
from planner.planning.multi_segment import plan_scenario
from planner.planning.path import path_lengths
from planner.planning.transcription import plan_transcription
from planner.planning.validity import interpolate
from planner.scenario import load_scenario
from planner.wrench.capacity_margin import required_wrench_set
from planner.wrench.fast_margin import evaluator

#: samples per edge of the dense re-check
DENSE = 60
#: margin floor [N] at which the pure base-length transcription of mopick_experiment dips
#: below the floor between steps (near the iterative path's least margin there, 2.13 N;
#: from the exact separating directions of the initial guess, floors of 2.0, 2.3 and 2.5 N
#: dip by about 0.15 N, 2.1257 N reaches an optimum without a dip)
DIP_FLOOR = 2.0


@pytest.fixture(scope="module")
def experiment():
    sc = load_scenario("mopick_experiment")
    it = plan_scenario(sc, "iterative", None, 1)
    assert it.ok, it.reason
    return sc, it, float(it.margins.min())


def _least_edge_margins(sc, path) -> np.ndarray:
    """(N - 1,) least margin over DENSE samples of each edge, with the payload of the
    segment the edge ends in."""
    robot = sc.robot
    ev = evaluator(robot)
    payloads = sc.payloads()
    start = Configuration(np.asarray(sc.start.platform), np.asarray(sc.start.bases))
    rws = {}
    out = []
    s = np.linspace(0.0, 1.0, DENSE + 1)
    for a, b in zip(path.states, path.states[1:]):
        pay = payloads[b.segment]
        if pay not in rws:
            rws[pay] = required_wrench_set(robot, start, pay, np.asarray(sc.planning.rws_box, dtype=float))
        P, B = interpolate(Configuration(a.platform, a.bases), Configuration(b.platform, b.bases), s)
        out.append(ev.batch(P, B, np.repeat(rws[pay][None], len(s), axis=0)).min())
    return np.array(out)


def test_transcription_bases_shorter_than_iterative_at_equal_margin(experiment):
    sc, it, mu_it = experiment
    tr = plan_scenario(sc, "transcription", None, 1, k4=60.0, margin_min=mu_it)
    assert tr.ok, tr.reason
    coords = sc.robot.platform.model.pose_coords
    L_it, L_tr = path_lengths(it, coords), path_lengths(tr, coords)
    assert tr.margins.min() >= mu_it - 1e-6
    assert L_tr.bases < 0.8 * L_it.bases, (L_tr.bases, L_it.bases)
    assert _least_edge_margins(sc, tr).min() >= mu_it - 1e-6


def test_margin_dip_between_steps_repaired_or_reported():
    sc = load_scenario("mopick_experiment")
    mu_it = DIP_FLOOR
    # pure base-length objective with the margin floor near the iterative path's least margin:
    # the floor binds, and the straight motion between two binding steps dips below it
    # (from the thesis' straight-line guess: the case was found there)
    bare = plan_transcription(sc, k3=0.0, k4=1.0, margin_min=mu_it, margin_repairs=0, guess="straight")
    assert not bare.ok
    assert "edge from step" in bare.reason and "capacity margin" in bare.reason, bare.reason
    assert _least_edge_margins(sc, bare).min() < mu_it - 1e-3
    fixed = plan_transcription(sc, k3=0.0, k4=1.0, margin_min=mu_it, guess="straight")
    assert fixed.ok, fixed.reason
    rounds = fixed.extra["margin_repairs"]
    assert 1 <= len(rounds) <= 3 and all(r["max_deficit"] > 0 for r in rounds)
    assert fixed.extra["edges_invalid"] == 0
    assert _least_edge_margins(sc, fixed).min() >= mu_it - 1e-6


def test_hybrid_retries_from_straight_lines_when_ipopt_fails_from_its_seed(monkeypatch):
    import planner.planning.transcription.planner as tp
    from planner.planning.hybrid import plan_hybrid

    real = tp.plan_transcription
    calls = []

    def first_from_seed_fails(scenario, initial=None, **kw):
        # a real IPOPT failure from the seed path: one iteration only
        calls.append(initial is not None)
        return real(scenario, initial=initial, **({**kw, "max_iter": 1, "accept_iterate": False}
                                                  if initial is not None else kw))

    monkeypatch.setattr(tp, "plan_transcription", first_from_seed_fails)
    p = plan_hybrid(load_scenario("mopick_experiment"), seed=1)
    seed = p.extra["seed_path"]
    assert calls == [True, False]
    assert seed["status"] == "exact" and seed["speed_ratio"] > 0
    assert "Maximum_Iterations_Exceeded" in seed["retry"], seed.get("retry")
    assert p.ok and p.planner == "hybrid", p.reason
    # the retry starts from the transcription's own guess (mopick_experiment: the thesis' straight lines)
    assert p.extra["initial"] == "straight lines" and p.extra["edges_invalid"] == 0


def test_hybrid_keeps_a_seed_ipopt_accepts(monkeypatch):
    import planner.planning.transcription.planner as tp
    from planner.planning.hybrid import plan_hybrid

    real = tp.plan_transcription
    calls = []
    monkeypatch.setattr(tp, "plan_transcription", lambda sc, initial=None, **kw: calls.append(initial is not None)
                        or real(sc, initial=initial, **kw))
    p = plan_hybrid(load_scenario("mopick_experiment"), seed=1)
    assert calls == [True] and p.ok and "retry" not in p.extra["seed_path"]
    assert p.extra["initial"] == "path from RRTConnect"


def test_raise_margin_floors_raises_both_ends_of_each_dipping_edge_only():
    from types import SimpleNamespace

    from planner.planning.transcription.check import CheckReport
    from planner.planning.transcription.planner import REPAIR_GAIN, _raise_margin_floors

    S, size, col = 6, 5, 2  # 6 decided steps (states 1..6; state 0 is the start), mu at column 2
    lay = SimpleNamespace(size=size, mu=col)
    lbx = np.zeros(S * size)
    lbx[col::size] = 1.0  # margin floors
    rep = CheckReport(edge_reasons={0: "margin", 3: "margin", 4: "margin"},
                      edge_margins={0: 0.9, 3: 0.8, 4: 0.95})
    out = _raise_margin_floors(lbx, lay, SimpleNamespace(margin_min=1.0), rep)
    floors = lbx[col::size]
    # edge 0 (start -> state 1): only state 1 (block 0); edges 3 and 4 share state 4 (block 3),
    # which takes the larger raise
    expect = np.ones(S)
    expect[0] += REPAIR_GAIN * 0.1 + 1e-4
    expect[2] += REPAIR_GAIN * 0.2 + 1e-4  # state 3
    expect[3] += REPAIR_GAIN * 0.2 + 1e-4  # state 4 (edges 3 and 4)
    expect[4] += REPAIR_GAIN * 0.05 + 1e-4  # state 5
    assert np.allclose(floors, expect)
    others = np.delete(lbx, np.arange(col, S * size, size))
    assert np.all(others == 0.0)  # nothing but the margin floors moves
    assert out["edges"] == [2, 5, 6] and np.isclose(out["max_deficit"], 0.2)


def test_progress_reports_every_ipopt_iteration_when_asked():
    sc = load_scenario("mopick_experiment")
    calls = []
    p = plan_transcription(sc, progress=lambda it, f, t: calls.append((it, f, t)), progress_every=0.0)
    assert p.ok, p.reason
    its = [c[0] for c in calls]
    # IPOPT calls back at every iteration including its initial point (iteration 0)
    assert its == list(range(1, len(its) + 1)) and len(its) == p.extra["iterations"] + 1
    assert calls[-1][1] == pytest.approx(p.extra["objective"], rel=1e-9)
    assert all(b[2] >= a[2] for a, b in zip(calls, calls[1:]))
    quiet = plan_transcription(sc)  # the cached solver no longer reports
    assert quiet.ok and len(calls) == len(its)
