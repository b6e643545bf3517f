"""What kind of failure a planner reports (:class:`Failure`), set by the planner where the
failure happens and stored in ``path.json`` as ``failure``.

:func:`legacy_failure` classifies the ``reason`` text of path files written before the
field existed; nothing else reads the text.
"""

from __future__ import annotations

import enum
import re


class Failure(str, enum.Enum):
    """The kind of a planner's failure; the values are the benchmark's failure categories."""

    TIME_LIMIT = "time limit"
    INVALID_START = "invalid start"
    NO_GOAL_LAYOUT = "no valid goal layout"
    NOT_CONVERGED = "not converged"
    PLANNER_ERROR = "planner error"
    OTHER = "other"


#: how older path files' reasons read, first match wins
_LEGACY_PATTERNS = (
    (Failure.INVALID_START, re.compile(r"start (configuration )?(is invalid|lies outside)", re.I)),
    (Failure.NO_GOAL_LAYOUT, re.compile(r"no valid (base )?layout|no valid goal|goal .*invalid|unreachable", re.I)),
    (Failure.TIME_LIMIT, re.compile(r"time limit|found no path in|timeout|User_Requested_Stop|Maximum_CpuTime|"
                                    r"Maximum_WallTime", re.I)),
    (Failure.NOT_CONVERGED, re.compile(r"IPOPT|Infeasible_Problem|Restoration_Failed|Maximum_Iterations|"
                                       r"converge|check:", re.I)),
    (Failure.PLANNER_ERROR, re.compile(r"\braised\b|Error:", re.I)),
)


def legacy_failure(reason: str) -> Failure:
    """The kind of failure the ``reason`` of a path file without a ``failure`` field
    describes (files written before planners reported it)."""
    for kind, pat in _LEGACY_PATTERNS:
        if pat.search(reason or ""):
            return kind
    return Failure.OTHER


#: IPOPT return statuses that mean the time or iteration budget ran out
IPOPT_BUDGET = ("User_Requested_Stop", "Maximum_CpuTime_Exceeded", "Maximum_WallTime_Exceeded")


def ipopt_failure(status: str) -> Failure:
    """The kind of failure of an IPOPT return status (the time budget, or no convergence)."""
    return Failure.TIME_LIMIT if status in IPOPT_BUDGET else Failure.NOT_CONVERGED
