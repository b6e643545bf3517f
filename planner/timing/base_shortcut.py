"""Partial shortcuts of single bases: fewer reversals of differential-drive bases in a
planned path, every changed edge re-checked as the planners check it.

A sampling planner's path moves every base in a random direction on every edge, so a
diff-drive base often reverses (its direction of travel turns by more than 90 deg at a
state), and a reversal costs a stop of the whole robot and a turn on the spot. Where base
j reverses at state r, :func:`straighten_bases` tries to replace base j's positions at the
states strictly between i and k (i < r < k, windows growing up to ``window`` edges on each
side, never across a stop) by the straight line from its position at i to its position at
k, each state placed at its fraction of the path's largest-displacement parameter between
i and k (the other coordinates of the path, the yaws included, stay as planned). The change
is kept when every edge i..k passes
:meth:`planner.planning.validity.ValidityChecker.motion` (the planners' own edge check, as
driven, the segment's payload) and base j has fewer reversals on the window: the classic
partial shortcut (Geraerts and Overmars, "Creating high-quality paths for motion
planning", IJRR 2007) restricted to one base's x, y. Pure in its inputs: returns a new
array.
"""

from __future__ import annotations

import numpy as np

from planner.model.config import Configuration
from planner.scenario.model import Scenario

#: largest number of edges on each side of a reversal a shortcut may span
WINDOW = 3


def straighten_bases(scenario: Scenario, X: np.ndarray, seg: np.ndarray, stops: list[int], aligned: tuple[int, ...],
                     s: np.ndarray, window: int = WINDOW, reversal_angle: float = np.pi / 2) -> np.ndarray:
    """Configuration vectors (N, d) of ``X`` with reversals of the ``aligned`` bases removed
    where a valid partial shortcut exists (see the module docstring). ``seg`` (N,) the
    segment of each state, ``stops`` the state indices that must not change, ``s`` (N,)
    the path parameter [m] of each state."""
    from planner.planning.validity import ValidityChecker
    from planner.timing.headings import reversal_indices

    robot = scenario.robot
    n = len(robot.platform.model.pose_coords)
    payloads = scenario.payloads()
    checkers: dict = {}
    X = np.array(X, dtype=float)
    N = len(X)
    fixed = sorted(set(stops) | {0, N - 1})

    def config(x):
        return Configuration(x[:n], x[n:].reshape(-1, 3))

    def valid(Y, i, k):
        for e in range(i, k):
            g = int(seg[e + 1])
            ch = checkers.get(g)
            if ch is None:
                ch = checkers[g] = ValidityChecker(scenario, payloads[g])
            if not ch.motion(config(Y[e]), config(Y[e + 1])):
                return False
        return True

    for j in aligned:
        cx = n + 3 * j
        for _ in range(N):  # each kept change removes a reversal: at most N of them
            revs = reversal_indices(X[:, cx:cx + 2], reversal_angle)
            changed = False
            for r in revs:
                lo = max(f for f in fixed if f < r)
                hi = min(f for f in fixed if f > r)
                before = len(revs)
                for w in range(1, window + 1):
                    for i, k in ((r - w, r + w), (r - w, r + w - 1), (r - w + 1, r + w)):
                        if i < lo or k > hi or k - i < 2:
                            continue
                        Y = X.copy()
                        f = (s[i + 1:k] - s[i]) / max(s[k] - s[i], 1e-12)
                        Y[i + 1:k, cx:cx + 2] = X[i, cx:cx + 2] + f[:, None] * (X[k, cx:cx + 2] - X[i, cx:cx + 2])
                        if len(reversal_indices(Y[:, cx:cx + 2], reversal_angle)) >= before:
                            continue
                        if valid(Y, i, k):
                            X, changed = Y, True
                            break
                    if changed:
                        break
                if changed:
                    break
            if not changed:
                break
    return X
