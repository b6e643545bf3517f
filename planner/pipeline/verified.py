"""Time, sample and verify a planned path without writing anything (what ``mcdpr bench``
counts, and the first half of :func:`planner.pipeline.time_and_export`).

:func:`verify_timed` verifies a :class:`~planner.pipeline.timed.TimedTrajectory`'s samples
with :func:`planner.verification.verify_samples`, the check ``mcdpr verify`` makes of the exported
JSON; :func:`time_and_verify` times, samples and verifies in one call.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

from planner.pipeline.timed import TimedTrajectory, time_and_sample
from planner.planning.path import Path
from planner.scenario.model import Scenario
from planner.timing.limits import JointLimits
from planner.timing.rates import DEFAULT_RATE
from planner.verification import verify_samples


@dataclass(frozen=True, eq=False)
class VerifiedTiming:
    """A timed, sampled and verified trajectory, nothing written: the ``timed`` trajectory
    (:class:`~planner.pipeline.timed.TimedTrajectory`: trajectory, timing report, geometric
    path, samples, metadata without the verification block), the ``verification`` report
    of exactly what the export would write and ``verify_time`` [s]."""

    timed: TimedTrajectory
    verification: object
    verify_time: float

    method = property(lambda self: self.timed.method)
    rate = property(lambda self: self.timed.rate)
    trajectory = property(lambda self: self.timed.trajectory)
    timing = property(lambda self: self.timed.timing)
    geo = property(lambda self: self.timed.geo)
    samples = property(lambda self: self.timed.samples)
    metadata = property(lambda self: self.timed.metadata)
    sample_time = property(lambda self: self.timed.sample_time)

    @property
    def ok(self) -> bool:
        return self.verification.ok

    @property
    def duration(self) -> float:
        """Total duration [s] of the trajectory."""
        return self.timed.duration


def verify_timed(timed: TimedTrajectory, verify_options=None) -> VerifiedTiming:
    """Verify ``timed``'s samples exactly as its export would be verified."""
    t0 = time.perf_counter()
    ver = verify_samples(timed.scenario, timed.samples, timed.metadata, verify_options)
    return VerifiedTiming(timed, ver, time.perf_counter() - t0)


def time_and_verify(scenario: Scenario, path: Path, method: str, rate: float = DEFAULT_RATE,
                    duration: float | None = None, dynamic: bool = False, *, limits: JointLimits | None = None,
                    verify_options=None, drive: str = "smooth") -> VerifiedTiming:
    """Time and sample ``path`` (:func:`~planner.pipeline.timed.time_and_sample`) and verify
    the samples (:func:`verify_timed`), without writing anything: the first half of
    :func:`~planner.pipeline.time_and_export` and what ``mcdpr bench`` counts."""
    return verify_timed(time_and_sample(scenario, path, method, rate, duration, dynamic, limits=limits, drive=drive),
                        verify_options)
