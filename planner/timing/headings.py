"""Base curves a differential-drive base follows while moving: corners of a run blended into
curvature-continuous curves, and the heading (yaw) profile along them.

Pure functions over numpy arrays, used by :mod:`planner.timing.geometric` for every planner's
path (one post-processing step, written once):

* :func:`blend_corners` - a run's configuration polyline X(s) (piecewise linear in the
  largest-displacement parameter s [m]) convolved with a cubic B-spline kernel of half-width
  ``width`` [m]: straight stretches longer than the kernel stay exactly on the polyline,
  each corner becomes a C^3 curve (so curvature is continuous) that stays within ``width``
  of it, and both ends are kept exactly (odd reflection of the polyline about its end
  points). Every column is blended with the same kernel, so platform, bases and cables stay
  one consistent configuration at every s.
* :func:`heading_profile` - the yaw of a differential-drive base along such a curve: its
  direction of travel ``atan2(dy/ds, dx/ds)`` modulo pi (it may drive backwards) where it
  moves; where it stands still between two stretches of travel it turns on the spot from
  the one heading to the next (a C^2 ``smootherstep`` in s) while the rest of the robot
  moves on; before its first motion it turns from its current yaw to its first heading the
  same way. The lateral velocity ``-x' sin(yaw) + y' cos(yaw)`` is then zero wherever the
  base moves (the unicycle constraint x' = v cos(yaw), y' = v sin(yaw)).
* :func:`reversal_indices` - planned states where a base's direction of travel turns by more
  than ``angle`` (default 90 deg): a reversal, where the base must stop (the timing stops the
  robot there).
"""

from __future__ import annotations

import numpy as np

#: a base stands still where |d(x, y)/ds| is below this fraction of its largest value on a run
#: (and below STILL_ABS)
STILL_REL = 1e-3
#: ... or below this absolute value [m/m]
STILL_ABS = 1e-9
#: direction change [rad] beyond which a base reverses (the robot stops there)
REVERSAL_ANGLE = np.pi / 2


def bspline_kernel(width: float, h: float) -> np.ndarray:
    """Samples (2k + 1,) of the cubic B-spline kernel of support [-width, width] at spacing
    h [m], normalised to sum 1 (k = ceil(width / h))."""
    k = max(1, int(np.ceil(width / h)))
    t = 2.0 * np.abs(np.arange(-k, k + 1) * h) / width  # in [0, 2] on the support
    w = np.where(t < 1.0, 2.0 / 3.0 - t ** 2 + 0.5 * t ** 3, np.where(t < 2.0, (2.0 - np.minimum(t, 2.0)) ** 3 / 6.0, 0.0))
    return w / w.sum()


def blend_corners(s: np.ndarray, X: np.ndarray, width: float, h: float) -> tuple[np.ndarray, np.ndarray]:
    """Blend the corners of the polyline X(s) (knots s (k,) increasing from 0 [m], X (k, d))
    with a cubic B-spline kernel of half-width ``width`` [m] (capped at half the length),
    sampled on a uniform grid of spacing about ``h`` [m]. Returns the grid s_u (K,) from 0 to
    s[-1] and the blended configurations (K, d); X_u[0] = X[0], X_u[-1] = X[-1]."""
    s = np.asarray(s, dtype=float)
    X = np.asarray(X, dtype=float)
    L = float(s[-1])
    N = max(2, int(np.ceil(L / h)) + 1)
    su = np.linspace(0.0, L, N)
    Xu = np.stack([np.interp(su, s, X[:, c]) for c in range(X.shape[1])], axis=1)
    hu = L / (N - 1)
    width = min(float(width), 0.5 * L)
    if not width > 2.0 * hu:
        return su, Xu
    ker = bspline_kernel(width, hu)
    k = (len(ker) - 1) // 2
    k = min(k, N - 1)
    ker = ker[len(ker) // 2 - k:len(ker) // 2 + k + 1]
    ker = ker / ker.sum()
    left = 2.0 * Xu[0] - Xu[1:k + 1][::-1]
    right = 2.0 * Xu[-1] - Xu[-k - 1:-1][::-1]
    E = np.concatenate([left, Xu, right])
    out = np.stack([np.convolve(E[:, c], ker, mode="valid") for c in range(X.shape[1])], axis=1)
    out[0], out[-1] = X[0], X[-1]
    return su, out


def smootherstep(t: np.ndarray) -> np.ndarray:
    """6 t^5 - 15 t^4 + 10 t^3 on [0, 1] (zero first and second derivative at both ends)."""
    t = np.clip(t, 0.0, 1.0)
    return t ** 3 * (t * (6.0 * t - 15.0) + 10.0)


def nearest_mod_pi(theta: float, ref: float) -> float:
    """The angle theta + k pi nearest to ref [rad]."""
    return float(theta + np.pi * np.round((ref - theta) / np.pi))


def heading_profile(s: np.ndarray, dxy: np.ndarray, yaw0: float) -> tuple[np.ndarray, bool] | None:
    """Yaw samples (K,) [rad] of a differential-drive base along a curve (see the module
    docstring) at parameters s (K,) from the base's velocity dxy (K, 2) = d(x, y)/ds there,
    starting from its current yaw ``yaw0``. Returns (yaw, turned) where ``turned`` says
    whether yaw[0] != yaw0 (the base moves from s = 0 with another heading: it must turn on
    the spot before the curve); None when the base does not move."""
    s = np.asarray(s, dtype=float)
    sp = np.nan_to_num(np.hypot(dxy[:, 0], dxy[:, 1]), nan=0.0)
    top = float(sp.max(initial=0.0))
    if top <= STILL_ABS:
        return None
    moving = sp > max(STILL_REL * top, STILL_ABS)
    theta = np.arctan2(dxy[:, 1], dxy[:, 0])
    yaw = np.empty_like(s)
    idx = np.where(moving)[0]
    if len(idx) == 0:  # (only where the speed is not finite)
        return None
    # heading modulo pi, continuous along the travel, the first one nearest yaw0
    th = np.unwrap(theta[idx], period=np.pi)
    yaw[idx] = th + (nearest_mod_pi(th[0], yaw0) - th[0])
    # still stretches: before the first motion, between two motions, after the last
    first, last = int(idx[0]), int(idx[-1])
    turned = False
    if first > 0:
        a, b = s[0], s[first]
        yaw[:first] = yaw0 + (yaw[first] - yaw0) * smootherstep((s[:first] - a) / (b - a))
    else:
        turned = abs(yaw[0] - yaw0) > 1e-9
    yaw[last + 1:] = yaw[last]
    gaps = np.where(np.diff(idx) > 1)[0]
    for g in gaps:  # (yaw[j] is already the heading nearest yaw[i], the first loop's choice)
        i, j = int(idx[g]), int(idx[g + 1])
        t = (s[i + 1:j] - s[i]) / (s[j] - s[i])
        yaw[i + 1:j] = yaw[i] + (yaw[j] - yaw[i]) * smootherstep(t)
    return yaw, turned


def reversal_indices(P: np.ndarray, angle: float = REVERSAL_ANGLE) -> list[int]:
    """Indices i (0 < i < k - 1) of planned positions P (k, 2) of one base where its
    direction of travel between consecutive moving edges turns by more than ``angle``
    [rad]; standing edges in between are skipped (the index is the end of the first
    moving edge)."""
    d = np.diff(np.asarray(P, dtype=float), axis=0)
    n = np.hypot(d[:, 0], d[:, 1])
    mov = np.where(n > 1e-9)[0]
    out = []
    for a, b in zip(mov[:-1], mov[1:]):
        c = float(d[a] @ d[b]) / (n[a] * n[b])
        if np.arccos(np.clip(c, -1.0, 1.0)) > angle:
            out.append(int(a) + 1)
    return out
