"""The benchmark's timing stage: the trajectory a user of ``mcdpr plan --timing METHOD`` gets.

:func:`timed_trajectory` is the one place the benchmark touches the timing package. It
calls :func:`planner.pipeline.time_and_verify`, the first half of what ``mcdpr plan
--timing`` runs (:func:`~planner.pipeline.time_and_export`): time the path with the
method (robot file's velocity limits, default acceleration limits, no dynamic constraint),
sample it at the default export rate and check the samples with the independent verifier
(:func:`planner.verification.verify_samples`, the check of ``mcdpr verify``). No file is written.
A run whose trajectory cannot be timed or fails verification is not a solution a user can
execute, so the benchmark does not count it as solved
(:func:`planner.bench.metrics.counts_as_solved`).
"""

from __future__ import annotations

import time
import warnings
from dataclasses import dataclass

#: longest failure text kept in a record (characters)
MAX_TEXT = 240


@dataclass(frozen=True)
class TimingResult:
    """``method`` (cubic, toppra, ruckig); ``duration`` [s] of the trajectory (None when it
    could not be timed); ``verified``: the verifier passed (None without a trajectory);
    ``failure``: '' or a short label to count runs by (``timing failed: <error>``, or
    ``verification: <kinds>``, the violated checks' kinds joined by '+'); ``problem``: the
    error text or the first violation (earliest in time), one line; ``violations`` how many
    (None without a trajectory); ``note`` the geometric path's notes; ``time`` [s] spent
    timing, sampling and verifying."""

    method: str
    duration: float | None
    verified: bool | None
    failure: str = ""
    problem: str = ""
    violations: int | None = None
    note: str = ""
    time: float = 0.0

    @property
    def ok(self) -> bool:
        return self.verified is True


def _short(text: str) -> str:
    text = " ".join(str(text).split())
    return text if len(text) <= MAX_TEXT else text[:MAX_TEXT - 3] + "..."


def timed_trajectory(scenario, path, method: str = "toppra") -> TimingResult:
    """Time ``path`` (a solved :class:`~planner.planning.path.Path` of ``scenario``) with
    ``method`` and verify the trajectory as ``mcdpr plan --timing`` does (see the module
    docstring). Never raises for a timing failure: it is the result's ``failure``."""
    from planner.pipeline import time_and_verify
    from planner.timing.parametrize import check_method

    check_method(method)
    if not getattr(path, "ok", False) or len(path.states) < 2:
        return TimingResult(method, None, None, "timing failed: no solved path", "no solved path")
    t0 = time.perf_counter()
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", RuntimeWarning)
            tv = time_and_verify(scenario, path, method)
    except Exception as exc:  # noqa: BLE001 - a timing failure is the run's result, not a crash
        text = _short(f"{type(exc).__name__}: {exc}")
        return TimingResult(method, None, None, f"timing failed: {text}", text, time=time.perf_counter() - t0)
    ver = tv.verification
    geo_failures = list(getattr(tv.geo, "failures", None) or [])
    note = _short("geometric path: " + "; ".join(geo_failures)) if geo_failures else ""
    failure = problem = ""
    if not ver.ok:
        failure = "verification: " + "+".join(sorted({v.kind for v in ver.violations}))
        problem = _short(ver.lines(1)[0])
    return TimingResult(method, tv.duration, bool(ver.ok), failure, problem, len(ver.violations), note,
                        time.perf_counter() - t0)


def duration_after_toppra(scenario, path) -> float | None:
    """Duration [s] of the path timed by toppra, None where it cannot be timed (see
    :func:`timed_trajectory` for the reason; the duration is given whether or not the
    trajectory passes verification)."""
    return timed_trajectory(scenario, path, "toppra").duration
