"""The IPOPT deadline callback foresees its next iteration, and a run with a deadline
reserves time for the checks after IPOPT from the timed check of its start point."""

from __future__ import annotations

import numpy as np

from planner.planning.transcription import problem as pb


class _Clock:
    def __init__(self):
        self.t = 0.0

    def __call__(self) -> float:
        return self.t


def test_the_callback_stops_before_an_iteration_that_would_end_past_the_deadline(monkeypatch):
    clock = _Clock()
    monkeypatch.setattr(pb.time, "perf_counter", clock)
    cb = pb.Deadline(2, 1, 0)
    cb.reset()
    cb.deadline = 1.4
    answers = []
    for t in (0.5, 1.0, 1.3):  # iterations of 0.5 s: at 1.0 the next would end at 1.5 > 1.4
        clock.t = t
        answers.append(int(cb.eval([np.zeros(2), 0.0, np.zeros(1), np.zeros(2), np.zeros(1), np.zeros(0)])[0]))
    assert answers[:2] == [0, 1], answers
    # without a deadline it never stops
    cb.reset()
    cb.deadline = np.inf
    clock.t = 100.0
    assert int(cb.eval([np.zeros(2), 0.0, np.zeros(1), np.zeros(2), np.zeros(1), np.zeros(0)])[0]) == 0


def test_a_deadline_run_records_its_start_check():
    import time

    from planner.planning.transcription.planner import plan_transcription
    from planner.scenario import load_scenario

    sc = load_scenario("mopick_experiment")
    t0 = time.perf_counter()
    p = plan_transcription(sc, time_limit=None, deadline=t0 + 30.0)
    sc_check = p.extra["start_check"]
    assert sc_check is not None and sc_check["seconds"] > 0 and sc_check["violations"] >= 0
    # without a deadline there is no start check
    q = plan_transcription(sc, time_limit=20)
    assert q.extra["start_check"] is None
