"""A shift's cost matrix refined by the real durations of the legs planned so far
(issue 19 D1: the sequence is chosen on cheap estimates, then refined by real planning and
timing).

A leg is going from one station to another carrying a payload, and doing the task there;
its key is (from-station, to-station, payload carried on the way [g]). Entry ``(i, j)`` of
the sequencing matrix (:mod:`planner.jobs.sequencing`) is the leg from node ``i``'s station
to node ``j``'s carrying what one-part-at-a-time leaves on board after node ``i`` (its
order's part after a pick, nothing after a place or at the start): exact for
``max_parts = 1``, the smallest load otherwise.

:class:`LegCosts` holds the estimated matrix and every real (planned, timed, verified) leg
duration measured so far. Its :meth:`LegCosts.matrix` is the real duration (the mean of its
measurements; a leg not measured with its payload, the mean of the same stations' legs
measured with other payloads: the path and the layouts depend on the stations far more than
on a part's mass) of each measured leg, and every other leg's estimate times the calibration
ratio: the median over the measured legs of real over estimated duration (a median, so one
leg far slower than its estimate does not make every other leg slow; legs estimated at
zero, a station to itself, left out; 1 until :data:`MIN_LEGS` legs are measured).
"""

from __future__ import annotations

import dataclasses
import time
from dataclasses import dataclass, field

import numpy as np

#: legs whose estimate is below this [s] do not count in the calibration ratio
MIN_ESTIMATE = 1e-3
#: measurements the calibration ratio needs (1 before: one leg says little about the others)
MIN_LEGS = 3


def grams(mass: float) -> int:
    return int(np.rint(float(mass) * 1000))


@dataclass
class LegCosts:
    """``estimate`` (2n+2, 2n+2) [s] the estimated sequencing matrix; ``stations`` the
    station of each node (``"start"``, the orders' pick stations, their place stations, the
    end's name or None when the shift ends at its last place: that column stays 0);
    ``masses`` (n,) [kg] the orders' parts; ``measured`` leg key to its real durations [s]."""

    estimate: np.ndarray
    stations: list
    masses: np.ndarray
    measured: dict = field(default_factory=dict)

    def __post_init__(self) -> None:
        self.estimate = np.asarray(self.estimate, dtype=float)
        self.masses = np.asarray(self.masses, dtype=float)
        N = len(self.estimate)
        if len(self.stations) != N or N != 2 * len(self.masses) + 2:
            raise ValueError("stations must name the 2n+2 nodes of the (2n+2, 2n+2) matrix")
        # the estimate of a station pair, from any entry that joins them
        self._pair: dict[tuple, float] = {}
        for i in range(N):
            for j in range(N):
                if i != j and self.stations[i] is not None and self.stations[j] is not None:
                    self._pair.setdefault((self.stations[i], self.stations[j]), float(self.estimate[i, j]))

    @property
    def n(self) -> int:
        return len(self.masses)

    def carried_after(self, node: int) -> float:
        """The load [kg] one part at a time leaves on board after ``node``."""
        return float(self.masses[node - 1]) if 1 <= node <= self.n else 0.0

    def key(self, a: str, b: str, payload: float) -> tuple:
        return (str(a), str(b), grams(payload))

    def record(self, a: str, b: str, payload: float, real: float) -> None:
        """A real leg: from station ``a`` to ``b`` carrying ``payload`` [kg], ``real`` [s]."""
        self.measured.setdefault(self.key(a, b, payload), []).append(float(real))

    def estimated(self, a: str, b: str) -> float:
        """The initial estimate [s] of going from station ``a`` to ``b``."""
        return 0.0 if a == b else self._pair.get((a, b), 0.0)

    def ratio(self) -> float:
        """The calibration ratio (see the module docstring)."""
        ratios = [v / e for (a, b, _g), values in self.measured.items()
                  if (e := self.estimated(a, b)) >= MIN_ESTIMATE for v in values]
        return float(np.median(ratios)) if len(ratios) >= MIN_LEGS else 1.0

    def leg(self, a: str | None, b: str | None, payload: float, ratio: float | None = None) -> float:
        """The refined duration [s] of a leg (see the module docstring); 0 to no end."""
        if b is None:
            return 0.0
        values = self.measured.get(self.key(a, b, payload))
        if not values:  # the same stations measured with another payload
            values = [v for (a2, b2, _g), vs in self.measured.items() if (a2, b2) == (a, b) for v in vs]
        if values:
            return float(np.mean(values))
        return self.estimated(a, b) * (self.ratio() if ratio is None else ratio)

    def matrix(self) -> np.ndarray:
        """The refined (2n+2, 2n+2) matrix [s] (see the module docstring)."""
        N = len(self.estimate)
        r = self.ratio()
        out = np.zeros((N, N))
        for i in range(N):
            load = self.carried_after(i)
            for j in range(N):
                if i != j:
                    out[i, j] = self.leg(self.stations[i], self.stations[j], load, r)
        return out

    def from_here(self, station: str, payload: float) -> np.ndarray:
        """The refined matrix with row 0 the legs from ``station`` carrying ``payload`` [kg]
        (where the robot stands, for the rest of a shift under way)."""
        out = self.matrix()
        r = self.ratio()
        out[0] = [self.leg(station, self.stations[j], payload, r) if j else 0.0 for j in range(len(out))]
        return out


def differs(old: np.ndarray, new: np.ndarray, nodes, tolerance: float) -> bool:
    """Whether a leg among node 0 and ``nodes`` (the rest of the shift) and the end changed
    by more than ``tolerance`` (relative, of at least 1 s) between ``old`` and ``new``."""
    idx = [0, *nodes, len(old) - 1]
    a, b = old[np.ix_(idx, idx)], new[np.ix_(idx, idx)]
    return bool(np.any(np.abs(a - b) > tolerance * np.maximum(np.abs(a), 1.0)))


class Refiner:
    """The refinement of a running shift (see the module docstring): the runner calls
    :meth:`observe` after each order task and then :meth:`resequence`, which solves the rest
    of the shift again (:func:`planner.jobs.sequencing.solve` from the robot's station, with
    the parts on board, the time spent and the same capacity, deadlines and priorities)
    when a leg of the rest changed materially since the last solve, and returns the new
    task list when the solver found a better rest. Deterministic: the same measured
    durations give the same re-solves."""

    def __init__(self, job) -> None:
        from planner.jobs.shift import node_stations

        sh = job.shift
        self.job = job
        self.masses = np.array([o.mass for o in job.orders])
        self.legs = LegCosts(np.array(sh.cost, dtype=float), node_stations(job), self.masses)
        self.nodes = list(sh.nodes)
        self.used = self.legs.matrix()
        self.at = "start"
        self.elapsed = 0.0
        self.resolves = 0
        self.resequenced = 0
        self.resolve_time = 0.0
        q = job.sequencing
        self.active = bool(q.refine) and sh.status != "written" and len(sh.cost) > 0
        self.events: list[str] = []

    def observe(self, task, status: str, duration: float | None, carried_in: float, moved: bool) -> None:
        """Task ``task`` ran: ``status``, its real ``duration`` [s], the load carried on the
        way [kg]; ``moved`` whether the robot went to its station (planned)."""
        if status == "done" and duration is not None:
            if task.order is not None:
                self.legs.record(self.at, task.station, carried_in, duration)
            self.elapsed += float(duration)
        if moved and task.station:
            self.at = task.station

    def resequence(self, k: int, tasks: list, statuses: list[str], payload: float) -> list | None:
        """After order task ``k`` (0-based position in ``tasks``; ``statuses`` of tasks
        0..k), the task list with the rest of the orders re-sequenced, or None (unchanged)."""
        from planner.jobs import sequencing as seqmod
        from planner.jobs.shift import order_tasks

        n = len(self.masses)
        rest = self.nodes[k + 1:]
        if not self.active or not rest:
            return None
        ran = {node: st for node, st in zip(self.nodes[:k + 1], statuses)}
        failed = {i for i in range(n) if ran.get(1 + i) in ("unplanned", "cancelled")}
        done = {i for i in range(n) if n + 1 + i in ran} | failed
        carried = {i for i in range(n) if 1 + i in ran and i not in done}
        dropped = [x for x in rest if x > n and x - n - 1 in failed]  # cancelled when reached
        free = [x for x in rest if x not in dropped]
        new = self.legs.matrix()
        if not free or not differs(self.used, new, [self.nodes[k], *free], self.job.sequencing.refine_tolerance):
            return None
        self.used = new
        cost = self.legs.from_here(self.at, payload)
        q = self.job.sequencing
        deadlines = np.array([np.inf if o.deadline is None else o.deadline for o in self.job.orders])
        priority = np.array([o.priority for o in self.job.orders])
        max_mass = q.max_payload if q.max_payload is not None else float(self.masses.max())
        _, current = seqmod.remaining_cost(cost, free, priority)
        self.resolves += 1
        t0 = time.perf_counter()
        try:
            sol = seqmod.solve(cost, self.masses, q.max_parts, max_mass, deadlines, priority,
                               budget=q.refine_budget, hint=free, done=sorted(done), carried=sorted(carried),
                               elapsed=self.elapsed)
        except seqmod.NoSequence as exc:
            self.resolve_time += time.perf_counter() - t0
            self.events.append(f"after task {k + 1}: kept the sequence ({exc})")
            return None
        self.resolve_time += time.perf_counter() - t0
        if sol.objective >= current - 1e-6 or list(sol.nodes) == free:
            self.events.append(f"after task {k + 1}: re-solved, the sequence stays ({current:.1f} s)")
            return None
        self.resequenced += 1
        self.events.append(f"after task {k + 1}: re-sequenced, the rest {current:.1f} s -> {sol.objective:.1f} s")
        self.nodes = self.nodes[:k + 1] + dropped + list(sol.nodes)
        head = list(tasks[:k + 1])
        order = order_tasks(self.job.orders, self.nodes[k + 1:], self.job.stations)
        order = [dataclasses.replace(t, index=k + 1 + j) for j, t in enumerate(order)]
        return head + order + list(tasks[k + 1 + len(rest):])

    def task_estimates(self) -> list[float]:
        """The initial estimate [s] of each order task's leg in the current sequence."""
        path = [0, *self.nodes]
        return [float(self.legs.estimate[a, b]) for a, b in zip(path[:-1], path[1:])]

    def final(self, shift, tasks):
        """``shift`` with the executed sequence and the refinement's record (see
        :class:`planner.jobs.shift.ShiftPlan`)."""
        from planner.jobs import sequencing as seqmod
        from planner.jobs.shift import step_names

        order = [t for t in tasks if t.order is not None]
        m = self.legs.matrix()
        final = float(seqmod.completion_times(m, self.nodes)[-2]) if self.nodes else 0.0
        executed = float(seqmod.completion_times(self.legs.estimate, self.nodes)[-2]) if self.nodes else 0.0
        return dataclasses.replace(
            shift, steps=tuple(step_names(order)), nodes=tuple(int(x) for x in self.nodes),
            task_estimates=tuple(self.task_estimates()),
            deadlines=tuple(self.job.orders[t.order].deadline if t.kind == "place" else None for t in order),
            resolves=self.resolves, resequenced=self.resequenced, resolve_time=self.resolve_time, final_estimate=final, executed_estimate=executed,
            ratio=float(self.legs.ratio()), measured_legs=len(self.legs.measured))
