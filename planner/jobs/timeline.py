"""A shift's timeline from its tasks' results: when each task runs, the makespan, and per
base the distance driven and the time it stands still. Pure functions over numbers.

The robot runs the tasks back to back: task k starts when the last task done before it
ended (a task not done takes no time). The makespan [s] is the sum of the done tasks'
durations. A base is idle while its floor speed is below :data:`IDLE_SPEED`; over the shift
its idle time is the makespan minus the time it drives.
"""

from __future__ import annotations

import numpy as np

#: floor speed [m/s] below which a base counts as standing still
IDLE_SPEED = 1e-3


def schedule(durations) -> tuple[np.ndarray, np.ndarray]:
    """(starts, ends) [s] of tasks run back to back; ``durations`` (K,) [s], None or nan
    for a task not done (it starts and ends when the one before it ended)."""
    d = np.array([np.nan if x is None else float(x) for x in durations], dtype=float)
    d = np.where(np.isfinite(d), d, 0.0)
    ends = np.cumsum(d)
    return ends - d, ends


def base_motion(t: np.ndarray, bases: np.ndarray, base_rate: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(distance (p,) [m] each base drives on the floor, time (p,) [s] it drives) along a
    sampled trajectory: ``t`` (K,) [s], ``bases`` (K, p, 3) poses [m, m, rad] in the world
    frame, ``base_rate`` (K, p, 3) their rates. A sample interval counts as driving when
    the floor speed at either end is at least :data:`IDLE_SPEED`."""
    t = np.asarray(t, dtype=float)
    B = np.asarray(bases, dtype=float)
    if len(t) < 2:
        return np.zeros(B.shape[1]), np.zeros(B.shape[1])
    dist = np.linalg.norm(np.diff(B[:, :, :2], axis=0), axis=2).sum(axis=0)
    speed = np.linalg.norm(np.asarray(base_rate, dtype=float)[:, :, :2], axis=2)  # (K, p)
    moving = (speed[:-1] >= IDLE_SPEED) | (speed[1:] >= IDLE_SPEED)
    driving = (np.diff(t)[:, None] * moving).sum(axis=0)
    return dist, driving


def moving_intervals(t: np.ndarray, base_rate: np.ndarray) -> list[list[tuple[float, float]]]:
    """Per base, the [start, end] intervals [s] (of the trajectory's time) it drives."""
    t = np.asarray(t, dtype=float)
    speed = np.linalg.norm(np.asarray(base_rate, dtype=float)[:, :, :2], axis=2)
    out = []
    for j in range(speed.shape[1]):
        on = speed[:, j] >= IDLE_SPEED
        spans, k = [], 0
        while k < len(t):
            if on[k]:
                s = k
                while k + 1 < len(t) and on[k + 1]:
                    k += 1
                spans.append((float(t[max(s - 1, 0)]), float(t[min(k + 1, len(t) - 1)])))
            k += 1
        out.append(spans)
    return out
