"""Accepting the last iterate when IPOPT stops without converging (a departure from a
plain transcription, on by default: ``plan_transcription(..., accept_iterate=False)`` or
``mcdpr plan --set accept_iterate=0`` turns it off).

When IPOPT stops at the time limit (or any other non-success status), its last iterate is
often a path that is already valid except for the speed rows: the steps are where the
robot may be, but some move a little faster than the limits allow at the NLP's ``dt``
(on the generated rooms of ``scripts/bench_robustness.py``: base speed 0.3001-0.306 m/s
against 0.3 m/s). The speeds are the step displacements over ``dt``, and ``dt`` is not a
property of the path's geometry (the timing re-parametrizes the path anyway), so
:func:`refit_iterate` raises ``dt`` (never lowers it) until the steps meet the platform,
base and cable speed limits, as :func:`planner.planning.transcription.seed.fit_to_seed`
does for a seed path, and checks the states again with
:func:`planner.planning.transcription.check.check_states` at that ``dt``: every other
limit (way-points, floor, heights, cable lengths, clearances of every part from every
obstacle, base distances, the exact capacity margin with both payloads at a way-point,
the validity checker on every state and every edge) at the same tolerance. The NLP's
epigraph variable mu is not compared with the exact margin here: the returned margins are
the exact ones, and an unconverged mu says nothing about the path. Only a path that
passes is accepted; it keeps IPOPT's status, and ``extra["accepted_iterate"]`` says so.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from planner.planning.transcription.check import CheckReport, check_states
from planner.planning.transcription.initial import state_of
from planner.planning.transcription.seed import DT_SLACK, step_durations
from planner.planning.transcription.settings import Settings
from planner.scenario.model import Scenario


def refit_iterate(scenario: Scenario, st: Settings, P: np.ndarray, B: np.ndarray, rws: np.ndarray,
                  profile_fixed: bool) -> tuple[Settings, CheckReport, dict]:
    """(settings with ``dt`` raised to meet the speed limits, the check of the states
    ``P`` (N, 3), ``B`` (N, p, 3) at that ``dt``, record). ``profile_fixed``: the motion
    profile's duration was set by the scenario or caller (else it follows ``dt``)."""
    X = np.array([state_of(p, b) for p, b in zip(P, B)])
    need = float(step_durations(scenario, st, X).max())
    dt = st.dt if need <= st.dt else need * DT_SLACK
    profile = st.profile_time if profile_fixed else (st.steps - 1) * dt
    out = dataclasses.replace(st, dt=dt, profile_time=profile)
    report = check_states(scenario, out, P, B, rws, tol=st.tol)
    return out, report, {"dt_from": st.dt, "dt_to": dt, "speed_ratio": need / st.dt}
