"""B-spline smoothing of the iterative planner's base paths (thesis 6.3.2.1), kept valid.

The iterative planner's first phase gives, per segment, a sequence of ``k`` base layouts
(the greedy iterations, ``points`` (k, d): all bases' floor coordinates of one iteration
in one row, d = 2 p). The thesis smooths each base's polyline with a B-spline and samples
it ten times as densely. Here:

* **one parametric curve for all bases** (``scipy.interpolate.make_splprep`` on the d
  coordinates), parametrised by the iteration index (u = i / (k - 1)), so that the bases
  stay synchronised as in the greedy search (a base that waited while others moved still
  waits, softly) and share one knot vector;
* **smoothing level** = the root-mean-square distance [m] allowed between the curve and the
  greedy layouts, per base (FITPACK's condition ``sum |g(u_i) - x_i|^2 <= s`` with
  ``s = k p level^2``); level 0 is the interpolating spline; ``None`` is the raw polyline
  (piecewise linear, no smoothing);
* **exact ends**: the first and last layouts are weighted heavily and the small residual end
  error is then removed by a linear blend (``g(u) + (1 - u) e_0 + u e_1``), so the
  smoothed path starts at the segment's start and ends at the greedy search's final layout;
* **samples**: ``oversample (k - 1) + 1`` values of u, evenly spaced, so that every
  ``oversample``-th sample of the raw polyline is a greedy layout.

Validity is not a property of a curve alone (the platform's path is planned over it), so
:func:`smooth_until_valid` takes an ``accept`` callable: it tries the levels from the
smoothest to the raw polyline and keeps the first whose sampled path the caller accepts,
recording every rejected level and why.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Callable, Sequence

import numpy as np
from scipy.interpolate import make_splprep

#: smoothing levels tried by default, RMS deviation per base [m]; None = the raw polyline
DEFAULT_LEVELS: tuple[float | None, ...] = (0.05, 0.02, 0.005, None)
#: weight of the first and last layout in the least-squares fit (relative to 1)
END_WEIGHT = 100.0


def sample_count(k: int, oversample: int) -> int:
    """Samples of a k-point path oversampled ``oversample`` times: ``oversample (k - 1) + 1``
    (at least 1)."""
    return max(1, int(oversample) * (int(k) - 1) + 1)


def polyline(points: np.ndarray, samples: int) -> np.ndarray:
    """The raw polyline through ``points`` (k, d) at ``samples`` evenly spaced values of the
    iteration parameter u in [0, 1]: (samples, d)."""
    points = np.asarray(points, dtype=float)
    k = len(points)
    if k == 1:
        return np.repeat(points, samples, axis=0)
    u = np.linspace(0.0, 1.0, samples)
    ui = np.linspace(0.0, 1.0, k)
    return np.stack([np.interp(u, ui, points[:, c]) for c in range(points.shape[1])], axis=1)


def bspline_smooth(points: np.ndarray, samples: int, level: float | None, p: int = 1) -> np.ndarray:
    """Smoothed path (samples, d) through ``points`` (k, d) (see the module docstring).

    ``level`` RMS deviation per base [m] (``p`` bases share the d coordinates), 0 for the
    interpolating spline, None for the raw polyline. The degree is min(3, k - 1); with
    k <= 2, or when all points coincide, the result is the polyline."""
    points = np.asarray(points, dtype=float)
    k, d = points.shape
    if level is None or k <= 2 or np.allclose(points, points[0], atol=1e-12, rtol=0.0):
        return polyline(points, samples)
    deg = min(3, k - 1)
    u = np.linspace(0.0, 1.0, k)
    w = np.ones(k)
    w[0] = w[-1] = END_WEIGHT
    s = float(k * max(p, 1) * float(level) ** 2)
    if s > 0:
        spl, _ = make_splprep([points[:, c] for c in range(d)], u=u, w=w, k=deg, s=s)
    else:  # the interpolating spline (FITPACK takes no weights for it)
        spl, _ = make_splprep([points[:, c] for c in range(d)], u=u, k=deg, s=0)
    uq = np.linspace(0.0, 1.0, samples)
    g = np.asarray(spl(uq), dtype=float)
    if g.shape != (samples, d):  # make_splprep curves evaluate to (samples, d)
        g = g.reshape(d, samples).T
    e0 = points[0] - g[0]
    e1 = points[-1] - g[-1]
    g = g + (1.0 - uq)[:, None] * e0[None] + uq[:, None] * e1[None]
    g[0], g[-1] = points[0], points[-1]
    return g


@dataclass
class SmoothResult:
    """The accepted path ``path`` (samples, d) or None; ``level`` it was made with (None:
    the raw polyline); ``value`` what ``accept`` returned for it; ``rejected`` a list of
    ``(level, reason)`` for the levels tried before (or all of them when none passed)."""

    path: np.ndarray | None
    level: float | None
    value: Any
    rejected: list[tuple[float | None, str]] = field(default_factory=list)

    @property
    def ok(self) -> bool:
        return self.path is not None

    @property
    def raw(self) -> bool:
        """Whether the accepted path is the unsmoothed polyline."""
        return self.ok and self.level is None


def smooth_until_valid(points: np.ndarray, samples: int,
                       accept: Callable[[np.ndarray], tuple[bool, Any]],
                       levels: Sequence[float | None] = DEFAULT_LEVELS, p: int = 1) -> SmoothResult:
    """Try ``levels`` in order (smoothest first) and return the first smoothed path that
    ``accept(path) -> (ok, value_or_reason)`` accepts. The raw polyline (level None) is
    tried last even when ``levels`` omits it. When nothing passes, ``path`` is None and
    ``rejected`` holds every level's reason."""
    tried: list[float | None] = list(levels)
    if None not in tried:
        tried.append(None)
    rejected: list[tuple[float | None, str]] = []
    seen: list[np.ndarray] = []
    for level in tried:
        path = bspline_smooth(points, samples, level, p)
        if any(q.shape == path.shape and np.array_equal(q, path) for q in seen):
            continue  # e.g. k <= 2: every level gives the polyline
        seen.append(path)
        ok, value = accept(path)
        if ok:
            return SmoothResult(path, level, value, rejected)
        rejected.append((level, str(value)))
    return SmoothResult(None, None, None, rejected)
