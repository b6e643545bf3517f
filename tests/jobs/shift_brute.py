"""The brute-force optimum of a shift's orders, independent of planner/jobs/sequencing.py:
the reference the sequencing and refinement tests compare CP-SAT with."""

from __future__ import annotations

import numpy as np


def brute_rest(cost, masses, max_parts, max_mass, deadlines, priority, done, carried, elapsed):
    """Best objective of the rest of a shift from node 0 with ``carried`` on board and
    ``done`` finished, by depth-first search (independent of the module): (objective, the
    visiting orders reaching it, how many feasible)."""
    n = len(masses)
    end = 2 * n + 1
    best, count = [np.inf, []], [0]

    def go(node, t, on, left, seq, extra):
        if not left and not on:
            total = t + cost[node, end] + extra
            count[0] += 1
            if total < best[0] - 1e-9:
                best[0], best[1] = total, [tuple(seq)]
            elif abs(total - best[0]) <= 1e-9:
                best[1].append(tuple(seq))
            return
        for i in sorted(on):
            t2 = t + cost[node, n + 1 + i]
            if elapsed + t2 <= deadlines[i] + 1e-9:
                go(n + 1 + i, t2, on - {i}, left, seq + [n + 1 + i], extra + priority[i] * (elapsed + t2))
        for i in sorted(left):
            if len(on) < max_parts and sum(masses[j] for j in on) + masses[i] <= max_mass + 1e-9:
                go(1 + i, t + cost[node, 1 + i], on | {i}, left - {i}, seq + [1 + i], extra)

    left = frozenset(range(n)) - set(done) - set(carried)
    go(0, 0.0, frozenset(carried), left, [], 0.0)
    return best[0], best[1], count[0]
