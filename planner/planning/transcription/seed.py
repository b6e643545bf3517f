"""Fitting the transcription to a seed path, so that the NLP starts feasible (issue 13,
deliverable 5).

A valid path (an OMPL or iterative planner's) resampled to the transcription's steps keeps
its states valid, but the steps it lands on may move faster than the speed limits allow,
and its platform may leave the default height range. :func:`fit_to_seed` therefore

* places the way-point steps (unless the scenario or the caller fixes them) in proportion
  to the least durations of the seed's edges at the speed limits
  (:func:`seed_waypoint_steps`), keeping the number of steps N (and so the cached build);
* resamples the seed so that, where a segment has enough steps, every seed state is a step
  and every step lies on a seed edge (:func:`resample`): the straight motion between two
  steps is then part of a valid seed edge;
* raises ``dt`` (never lowers it) until the resampled seed meets the platform, base and
  cable speed limits (:func:`speed_ratio`);
* widens the platform height range (unless fixed) to the seed's heights, rounded outward
  to :data:`Z_ROUND`.

The margin epigraph and the separating planes are then set from the exact values at the
resampled states (:func:`planner.planning.transcription.initial.decision_vector`).
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from planner.planning.path import Path
from planner.planning.transcription.initial import state_of
from planner.planning.transcription.settings import Settings, split_steps
from planner.scenario.model import Scenario
from planner.statics.geometry import cable_geometry

#: dt is raised to this multiple of the least dt the resampled seed needs
DT_SLACK = 1.01
#: [m] a widened platform height range is rounded outward to multiples of this
Z_ROUND = 0.05


def cable_lengths(scenario: Scenario, X: np.ndarray) -> np.ndarray:
    """(N, m) cable lengths [m] of transcription states X (N, 3 + 2p) (yaws: the start's)."""
    ra = scenario.robot.arrays
    yaw = np.asarray(scenario.start.bases, dtype=float)[:, 2]
    out = np.empty((len(X), scenario.robot.m))
    for e, x in enumerate(np.asarray(X, dtype=float)):
        bases = np.ascontiguousarray(np.c_[x[3:].reshape(-1, 2), yaw])
        out[e] = cable_geometry(ra, np.ascontiguousarray(x[:3]), bases)[2]
    return out


def step_durations(scenario: Scenario, st: Settings, X: np.ndarray) -> np.ndarray:
    """(N - 1,) least duration [s] of each straight step between the states X (N, 3 + 2p)
    at the speed limits: the largest of the platform's, each moving base's and each
    cable's displacement over its speed limit."""
    X = np.asarray(X, dtype=float)
    d = np.diff(X, axis=0)
    t = np.linalg.norm(d[:, :3], axis=1) / st.platform_speed
    for j, vmax in enumerate(st.base_speed):
        if vmax > 0:
            t = np.maximum(t, np.linalg.norm(d[:, 3 + 2 * j:5 + 2 * j], axis=1) / vmax)
    dL = np.abs(np.diff(cable_lengths(scenario, X), axis=0))
    return np.maximum(t, (dL / np.asarray(st.cable_speed)).max(axis=1))


def speed_ratio(scenario: Scenario, st: Settings, X: np.ndarray, dt: float | None = None) -> float:
    """Largest ratio of a speed (platform, base, cable length rate) to its limit over the
    steps of X (N, 3 + 2p) taken ``dt`` [s] each (default ``st.dt``)."""
    return float(step_durations(scenario, st, X).max() / (st.dt if dt is None else dt))


def segment_durations(scenario: Scenario, st: Settings, path: Path) -> np.ndarray:
    """(K,) least duration [s] of each segment of ``path`` at the speed limits (the sum of
    :func:`step_durations` over its states, from the previous segment's last state)."""
    Y, seg = seed_states(path)
    t = step_durations(scenario, st, Y)
    return np.array([float(t[seg[1:] == k].sum()) for k in range(len(scenario.waypoints))])


def seed_states(path: Path) -> tuple[np.ndarray, np.ndarray]:
    """The path's transcription states (M, 3 + 2p) and segments (M,), repeated states
    (zero-length edges) dropped (a way-point's last state is kept)."""
    Y = np.array([state_of(s.platform, s.bases) for s in path.states])
    seg = np.array([s.segment for s in path.states])
    keep = np.r_[True, np.any(np.diff(Y, axis=0) != 0, axis=1)]
    keep[:-1] |= seg[:-1] != seg[1:]
    return Y[keep], seg[keep]


def resample(Y: np.ndarray, seg: np.ndarray, tau: np.ndarray, ws) -> np.ndarray:
    """(N, 3 + 2p) states on the seed polyline Y (M, 3 + 2p) with segments ``seg`` (M,),
    way-point k's state at step ``ws[k]``. A segment with at least as many steps as seed
    edges keeps every seed state as a step and splits each edge into a number of equal
    steps proportional to its duration ``tau`` (M - 1,) (so every step lies on a seed edge
    and the straight motion between steps is part of it); a segment with fewer steps is
    resampled uniformly in duration (its steps may cut the seed's corners)."""
    ws = [int(s) for s in ws]
    X = np.empty((ws[-1], Y.shape[1]))
    X[0] = Y[0]
    prev_i, prev_step = 0, 1
    for k, s in enumerate(ws):
        end = int(np.where(seg == k)[0][-1])
        part, t = Y[prev_i:end + 1], tau[prev_i:end]
        n = s - prev_step
        if len(t) == 0:
            X[prev_step:s] = part[-1]
        elif n >= len(t):
            counts = split_steps(np.maximum(t, 1e-12), n)
            rows = [part[i] + (part[i + 1] - part[i]) * (np.arange(1, c + 1) / c)[:, None] for i, c in enumerate(counts)]
            X[prev_step:s] = np.vstack(rows)
        else:
            cum = np.r_[0.0, np.cumsum(t)]
            target = np.linspace(0.0, cum[-1], n + 1)[1:]
            X[prev_step:s] = np.column_stack([np.interp(target, cum, part[:, c]) for c in range(part.shape[1])])
        X[s - 1] = part[-1]
        prev_i, prev_step = end, s
    return X


def seed_waypoint_steps(seg: np.ndarray, tau: np.ndarray, steps: int) -> tuple[int, ...]:
    """Way-point steps for the seed edges' durations ``tau`` (M - 1,): where N - 1 covers
    every edge, every edge gets steps in proportion to its duration (at least one) and a
    segment the sum of its edges'; otherwise the segments get steps in proportion to their
    durations."""
    K = int(seg.max()) + 1
    edge_seg = seg[1:]
    if len(tau) <= steps - 1:
        per_edge = split_steps(np.maximum(tau, 1e-12), steps - 1)
        per = np.array([int(per_edge[edge_seg == k].sum()) for k in range(K)])
    else:
        per = split_steps(np.array([max(float(tau[edge_seg == k].sum()), 1e-12) for k in range(K)]), steps - 1)
    return tuple(int(v) for v in 1 + np.cumsum(per))


def fit_to_seed(scenario: Scenario, st: Settings, path: Path, fixed: set[str]) -> tuple[Settings, np.ndarray, dict]:
    """(settings, states X (N, 3 + 2p), record) for starting from ``path`` (see the module
    docstring); ``fixed`` names the settings the scenario or caller set
    (``waypoint_steps``, ``dt``, ``platform_z``, ``profile_time``): way-point steps and
    the height range in it are kept, a fixed ``dt`` is still raised where the seed needs
    it (the record says so)."""
    info: dict = {}
    Y, seg = seed_states(path)
    Y[0] = state_of(scenario.start.platform, scenario.start.bases)
    tau = step_durations(scenario, st, Y)
    ws = st.waypoint_steps
    if "waypoint_steps" not in fixed and len(ws) > 1:
        ws = seed_waypoint_steps(seg, tau, st.steps)
    X = resample(Y, seg, tau, ws)
    info["seed_edges"] = int(len(tau))
    info["vertices_kept"] = bool(all(
        ws[k] - (ws[k - 1] if k else 1) >= int(np.sum(seg[1:] == k)) for k in range(len(ws))))
    need = float(step_durations(scenario, st, X).max())
    dt = st.dt
    if need > st.dt:
        dt = need * DT_SLACK
        info["dt_raised"] = {"from": st.dt, "to": dt, "dt_fixed": "dt" in fixed}
    z = st.platform_z
    if "platform_z" not in fixed:
        lo, hi = float(X[:, 2].min()), float(X[:, 2].max())
        if lo < z[0] or hi > z[1]:
            z = (min(z[0], math.floor(lo / Z_ROUND) * Z_ROUND), max(z[1], math.ceil(hi / Z_ROUND) * Z_ROUND))
            info["platform_z_widened"] = {"from": list(st.platform_z), "to": list(z)}
    profile = st.profile_time if "profile_time" in fixed else (st.steps - 1) * dt
    out = dataclasses.replace(st, waypoint_steps=ws, dt=dt, platform_z=z, profile_time=profile)
    info.update(waypoint_steps=list(ws), dt=dt, speed_ratio=need / dt)
    return out, X, info
