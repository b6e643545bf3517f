"""The one re-check of a planned path, for every consumer: the OMPL planner's final check of a
segment, the hybrid planner's check of its seed, the benchmark's verdict and dense margins.

Which payload each state must hold is decided here once (:func:`state_payloads`): a state
holds the payload carried on its segment; the last state of segment k stands at way-point k
while the load changes, so it holds both of :meth:`Scenario.waypoint_payloads` (the payload
carried in and, at a pick or a place, the one carried out). An edge is checked with the
payload of the segment it belongs to (its end state's), by
:meth:`~planner.planning.validity.ValidityChecker.motion` (samples no robot point apart by
more than twice the clearance).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np

from planner.model.config import Configuration
from planner.planning.path import Path
from planner.planning.validity import ValidityChecker, interpolate
from planner.scenario.model import Scenario


def state_payloads(scenario: Scenario, segments: Sequence[int]) -> list[tuple[float, ...]]:
    """Per state (given each state's segment, in path order), the payloads [kg] it must
    hold: its segment's, and at a segment's last state (its way-point) both of
    :meth:`Scenario.waypoint_payloads`."""
    carried = scenario.payloads()
    at_wp = scenario.waypoint_payloads()
    out = []
    for i, seg in enumerate(segments):
        last = i + 1 == len(segments) or segments[i + 1] != seg
        out.append(at_wp[seg] if last else (carried[seg],))
    return out


class PathChecker:
    """Re-checks paths of ``scenario`` with one :class:`ValidityChecker` per payload (built
    on demand, with ``margin_min``, default the scenario's; ``checkers`` supplies ready
    ones by payload)."""

    def __init__(self, scenario: Scenario, margin_min: float | None = None,
                 checkers: Mapping[float, ValidityChecker] | None = None):
        self.scenario = scenario
        self.margin_min = scenario.planning.margin_min if margin_min is None else float(margin_min)
        self.payloads = scenario.payloads()
        self._checkers: dict[float, ValidityChecker] = dict(checkers or {})

    def checker(self, payload: float) -> ValidityChecker:
        """The checker of ``payload`` [kg]."""
        kg = float(payload)
        if kg not in self._checkers:
            self._checkers[kg] = ValidityChecker(self.scenario, kg, margin_min=self.margin_min)
        return self._checkers[kg]

    def segment(self, segment: int) -> ValidityChecker:
        """The checker of the payload carried on ``segment`` (clamped to the scenario's)."""
        return self.checker(self.payloads[min(max(int(segment), 0), len(self.payloads) - 1)])

    def state_failure(self, config: Configuration, payloads: Sequence[float]) -> str:
        """'' when ``config`` is valid with each of ``payloads``, else why (naming the
        payload when there are two)."""
        for kg in payloads:
            v = self.checker(kg).explain(config)
            if not v.valid:
                load = f" with {kg:g} kg" if len(payloads) > 1 else ""
                return f"invalid{load}: {v.reason} {v.detail}".strip()
        return ""

    def first_failure(self, path: Path) -> str:
        """'' when ``path`` is valid, else what failed first: it must start at the
        scenario's start pose, every state hold its payloads (:func:`state_payloads`),
        every edge pass, and each segment end at its way-point's platform pose."""
        if not path.states:
            return "path has no states"
        start = np.asarray(self.scenario.start.platform, dtype=float)
        if not np.allclose(path.states[0].platform, start, atol=1e-6):
            return "path does not start at the scenario's start pose"
        segs = [s.segment for s in path.states]
        for j, wp in enumerate(self.scenario.waypoints):
            last = [s for s in path.states if s.segment == j]
            if not last:
                return f"no state reaches way-point {j + 1}"
            if not np.allclose(last[-1].platform, wp.platform, atol=1e-3):
                return (f"segment {j + 1} ends at {np.round(last[-1].platform, 4).tolist()}, not at way-point "
                        f"{j + 1} {np.round(np.asarray(wp.platform), 4).tolist()}")
        for i, (s, loads) in enumerate(zip(path.states, state_payloads(self.scenario, segs))):
            why = self.state_failure(s.config, loads)
            if why:
                return f"state {i} (segment {s.segment + 1}) {why}"
        for k in range(1, len(path.states)):
            s0, s1 = path.states[k - 1], path.states[k]
            if not self.segment(s1.segment).motion(s0.config, s1.config):
                return f"edge {k - 1}-{k} (segment {s1.segment + 1}) invalid"
        return ""

    def dense_margins(self, path: Path) -> np.ndarray:
        """Capacity margin (K,) at every state and at the samples along every edge that
        :meth:`ValidityChecker.motion` checks, each with its segment's payload."""
        if not path.states:
            return np.zeros(0)
        first = path.states[0]
        out = [self.segment(first.segment).margin(first.config)]
        for k in range(1, len(path.states)):
            s0, s1 = path.states[k - 1], path.states[k]
            chk = self.segment(s1.segment)
            n = chk.samples(s0.config, s1.config)
            poses, bases = interpolate(s0.config, s1.config, np.linspace(0.0, 1.0, n + 1)[1:])
            out.extend(chk.margin(Configuration(poses[q], bases[q])) for q in range(n))
        return np.asarray(out, dtype=float)


def segment_failure(checker: ValidityChecker, configs: Sequence[Configuration],
                    after: ValidityChecker | None = None) -> str:
    """'' when every configuration of one segment and every edge between them passes
    ``checker`` (the payload carried on the segment) and the last one also ``after`` (the
    payload carried out of its way-point, when it differs), else what failed."""
    for i, c in enumerate(configs):
        if not checker(c):
            return f"state {i} invalid ({checker.explain(c).reason})"
    if after is not None and configs and not after(configs[-1]):
        return f"state {len(configs) - 1} invalid with the load carried out ({after.explain(configs[-1]).reason})"
    for i in range(len(configs) - 1):
        if not checker.motion(configs[i], configs[i + 1]):
            return f"edge {i}-{i + 1} invalid"
    return ""
