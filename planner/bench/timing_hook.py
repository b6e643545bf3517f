"""Trajectory duration after toppra, from :mod:`planner.timing` (written separately).

:func:`duration_after_toppra` is the one place the benchmark touches the timing package:
it imports it lazily, so benchmarks run (recording ``None`` and the reason) while the
package is missing or its interface differs from what this hook expects.

Interface used (adapt :func:`_call_timing` if it changes):
``planner.timing.time_path(scenario, path, "toppra")`` -> (trajectory, report, geometric
path), the duration being ``trajectory.duration`` [s] (toppra under the robot file's joint
velocity limits and the default acceleration limits, no dynamic constraint); a note is kept
when the geometric path had pieces that failed validation.
"""

from __future__ import annotations

import importlib
import warnings
from dataclasses import dataclass


@dataclass(frozen=True)
class TimingResult:
    """``duration`` [s] of the time-optimal trajectory along the path, or None; ``note``
    says why it is None (empty when a duration was computed)."""

    duration: float | None
    note: str = ""


def _call_timing(timing, scenario, path) -> tuple[float, str]:
    fn = getattr(timing, "time_path", None)
    if fn is None:
        raise AttributeError("planner.timing has no time_path(scenario, path, method)")
    traj, _report, geo = fn(scenario, path, "toppra")
    failures = list(getattr(geo, "failures", None) or [])
    return float(traj.duration), ("geometric path: " + "; ".join(failures)) if failures else ""


def toppra_duration(scenario, path) -> TimingResult:
    """The duration [s] of ``path`` (a solved :class:`~planner.planning.path.Path` of
    ``scenario``) time-parametrized by toppra, or None with the reason."""
    if not getattr(path, "ok", False) or len(path.states) < 2:
        return TimingResult(None, "no solved path")
    try:
        timing = importlib.import_module("planner.timing")
    except ImportError as exc:
        return TimingResult(None, f"planner.timing not available yet ({exc})")
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", RuntimeWarning)
            d, note = _call_timing(timing, scenario, path)
    except (AttributeError, TypeError) as exc:
        return TimingResult(None, f"planner.timing interface not as this hook expects "
                                  f"(planner/bench/timing_hook.py): {type(exc).__name__}: {exc}")
    except Exception as exc:  # noqa: BLE001 - a timing failure must not lose the run
        return TimingResult(None, f"toppra failed: {type(exc).__name__}: {exc}")
    if not d == d or d < 0:
        return TimingResult(None, f"toppra returned an invalid duration {d!r}")
    return TimingResult(d, note)


def duration_after_toppra(scenario, path) -> float | None:
    """Duration [s] of the path after toppra, None where it cannot be computed (see
    :func:`toppra_duration` for the reason)."""
    return toppra_duration(scenario, path).duration
