"""Export rates and durations a timed trajectory may be sampled at (one definition for the
pipeline, the job files and the CLI)."""

from __future__ import annotations

import math

from planner.errors import InputError

#: export rate [Hz] when none is given (what ``mcdpr bench`` verifies at; ``mcdpr plan
#: --timing`` and ``mcdpr time`` default to the same 100 Hz)
DEFAULT_RATE = 100.0
#: export rates [Hz] accepted (controllers run at 1 Hz to 10 kHz; below 1 Hz the samples
#: no longer describe the motion between rest-to-rest pieces)
MIN_RATE, MAX_RATE = 1.0, 10_000.0
#: most samples one export holds (about 1 GB of JSON)
MAX_SAMPLES = 2_000_000
#: longest total duration [s] a trajectory may be given
MAX_DURATION = 1e6


def check_rate(rate: float) -> float:
    """``rate`` [Hz] if it is an export rate the pipeline takes, else :class:`InputError`."""
    if not (isinstance(rate, (int, float)) and math.isfinite(rate) and MIN_RATE <= rate <= MAX_RATE):
        raise InputError("rate", "", f"must be a number from {MIN_RATE:g} to {MAX_RATE:g} Hz, got {rate}")
    return float(rate)


def check_duration(duration: float) -> float:
    """``duration`` [s] if it is a total duration a trajectory may be given, else :class:`InputError`."""
    if not (isinstance(duration, (int, float)) and math.isfinite(duration) and 0 < duration <= MAX_DURATION):
        raise InputError("duration", "", f"must be a number in (0, {MAX_DURATION:g}] s, got {duration}")
    return float(duration)


def check_samples(duration: float, rate: float) -> int:
    """The number of samples of ``duration`` [s] at ``rate`` [Hz], if at most
    :data:`MAX_SAMPLES`, else :class:`InputError`."""
    n = duration * rate + 1
    if n > MAX_SAMPLES:
        raise InputError("rate", "", f"{duration:.6g} s at {rate:g} Hz is {n:.3g} samples, more than "
                         f"{MAX_SAMPLES:g}: lower the rate")
    return int(n)
