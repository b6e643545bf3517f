"""A job's orders as a shift: refused before planning when they cannot be served, then
sequenced on estimated durations and expanded into pick and place tasks.

:func:`check_orders` refuses (one :class:`InputError` naming the job file and
``orders[k]``) an order heavier than any layout can carry (the weight of platform and part
above the sum of the cables' largest tensions), or whose pick or place station no base
layout serves with the part (the planners' own layout search, through
:func:`planner.rooms.certify.certify` on the orders' stations in written order).

:func:`plan_shift` estimates the durations between the start, the stations and the end of
the orders (the first written task's pose, when there is one; :mod:`planner.jobs.estimate`),
solves the sequence (:mod:`planner.jobs.sequencing`; the written order when
``sequencing.optimize`` is false) and returns the job with its tasks: the orders' picks and
places in sequence, then the written tasks in written order.
"""

from __future__ import annotations

import dataclasses
import time
from dataclasses import dataclass

import numpy as np

from planner.errors import InputError
from planner.jobs.model import Job, Order, Task
from planner.scenario.model import Waypoint


@dataclass(frozen=True)
class ShiftPlan:
    """The sequencing record of a job with orders: ``steps`` the orders' tasks in the chosen
    sequence (``"pick gear-1 at A"``, ...); ``nodes`` the solver's visiting order
    (:mod:`planner.jobs.sequencing`); ``estimate`` [s] its estimated duration from the start to
    its last place and ``written_estimate`` [s] the written order's (the sequencing's
    objective also counts the leg on to the first written task); ``task_estimates``
    [s] per order task, in sequence; ``status`` ``optimal``, ``feasible`` or ``written``
    (not optimised); ``solve_time`` [s] of estimating and solving; ``speed`` [m/s] the
    estimate's driving speed; ``unrouted`` station pairs the estimate joined by a straight
    line; ``deadlines`` [s] per order task (its order's, on places; None elsewhere).

    After the job has run (:func:`planner.jobs.runner.run_job`, with ``sequencing.refine``:
    :mod:`planner.jobs.refine`), ``steps``, ``nodes``, ``task_estimates`` and ``deadlines``
    are those of the sequence executed; ``initial_steps`` and ``initial_nodes`` the sequence
    first chosen, ``estimate`` its estimated duration; ``resolves`` how many times the rest of
    the shift was solved again on refined durations and ``resequenced`` how many of those
    changed the sequence, ``resolve_time`` [s] their wall time; ``final_estimate`` [s] the executed sequence's duration on the
    final refined matrix (real durations of the legs measured, the others' estimates times
    ``ratio``, the calibration of real over estimated durations of the measured legs) and
    ``executed_estimate`` [s] on the initial estimate; ``measured_legs`` the distinct legs
    measured. ``max_parts``, ``max_payload`` [kg] what the sequence may carry at once and
    ``capacity`` why (the robot file, lowered by the job or the stations' margins). ``cost``
    the estimated matrix (not in :meth:`to_dict`)."""

    steps: tuple[str, ...]
    nodes: tuple[int, ...]
    estimate: float
    written_estimate: float
    task_estimates: tuple[float, ...]
    status: str
    solve_time: float
    speed: float
    unrouted: int = 0
    #: per order task in sequence, its order's deadline [s] on its place (None elsewhere)
    deadlines: tuple[float | None, ...] = ()
    initial_steps: tuple[str, ...] = ()
    initial_nodes: tuple[int, ...] = ()
    resolves: int = 0
    resequenced: int = 0
    resolve_time: float = 0.0
    final_estimate: float | None = None
    executed_estimate: float | None = None
    ratio: float = 1.0
    measured_legs: int = 0
    #: what the sequence may carry at once and where that comes from (the robot file, the
    #: job, the stations' margins)
    max_parts: int = 1
    max_payload: float | None = None
    capacity: str = ""
    cost: tuple = dataclasses.field(default=(), repr=False, compare=False)

    def to_dict(self) -> dict:
        d = dataclasses.asdict(self)
        d.pop("cost")
        return d


def _order_scenario(job: Job, payload_out):
    """The job's scenario visiting every order's pick then place in written order, each
    pick setting ``payload_out(order)`` and each place 0."""
    wps = []
    for o in job.orders:
        wps.append(Waypoint(job.stations[o.pick], payload_out(o), "pick"))
        wps.append(Waypoint(job.stations[o.place], 0.0, "place"))
    return dataclasses.replace(job.scenario, waypoints=tuple(wps), transcription=None, initial_payload=0.0)


def check_orders(job: Job) -> Job:
    """Refuse a job with an order no layout can serve (see the module docstring); return
    ``job`` with its capacity checked against the stations' margins: carrying more than one
    part at once (``sequencing.max_parts`` > 1, from the robot file) needs a base layout that
    holds the combined ``sequencing.max_payload`` at every station the orders use (the same
    certification); when one has none, the job carries one part at a time, and
    ``sequencing.capacity`` says why."""
    if not job.orders:
        return job
    from planner.planning.waypoint_checks import check_waypoints
    from planner.rooms.certify import NotCertified, certify

    robot = job.scenario.robot
    lift = float(np.sum(robot.arrays.t_max))
    for o in job.orders:
        weight = (robot.platform.mass + o.mass) * robot.gravity
        if weight > lift:
            raise InputError(job.source, f"orders[{o.index}].mass", f"order of {o.part!r}: {o.mass:g} kg is heavier "
                             f"than any layout can carry (platform and part weigh {weight:.1f} N, the cables pull at "
                             f"most {lift:.1f} N together)")
    sc = _order_scenario(job, lambda o: o.mass)

    def where(k: int) -> tuple[str, str]:
        o = job.orders[k // 2]
        fld = "pick" if k % 2 == 0 else "place"
        return f"orders[{o.index}].{fld}", f"order of {o.part!r}: {fld} station {getattr(o, fld)!r}"

    try:
        check_waypoints(sc)
    except InputError as exc:
        k = int(exc.field.split("[")[1].split("]")[0])
        fld, what = where(k)
        raise InputError(job.source, fld, f"{what}: {exc.problem.replace(f'way-point {k + 1}', 'the station', 1)}") \
            from None

    def failed_at(exc: NotCertified) -> int | None:
        msg = str(exc)
        return None if msg.startswith("start") else int(msg.split("way-point ", 1)[1].split()[0].rstrip(":,")) - 1

    try:
        certify(sc, seed=job.planner.seed)
    except NotCertified as exc:
        k = failed_at(exc)
        if k is None:
            raise InputError(job.source, "scenario", f"the start: {exc}") from None
        fld, what = where(k)
        raise InputError(job.source, fld, f"{what} has no base layout that holds {job.orders[k // 2].mass:g} kg: "
                         f"{exc}") from None
    q = job.sequencing
    if q.max_parts <= 1 or q.margins_checked:
        return dataclasses.replace(job, sequencing=dataclasses.replace(q, margins_checked=True))
    carry = float(q.max_payload)
    try:
        certify(_order_scenario(job, lambda o: carry), seed=job.planner.seed)
    except NotCertified as exc:
        k = failed_at(exc)
        at = "the start" if k is None else f"station {getattr(job.orders[k // 2], 'pick' if k % 2 == 0 else 'place')!r}"
        note = (f"one part at a time: {q.capacity or f'{q.max_parts} parts, {carry:g} kg'}, but {at} has no base "
                f"layout that holds {carry:g} kg")
        q = dataclasses.replace(q, max_parts=1, capacity=note, margins_checked=True)
    else:
        q = dataclasses.replace(q, capacity=f"{q.capacity or f'{q.max_parts} parts, {carry:g} kg'}; every station "
                                f"holds {carry:g} kg", margins_checked=True)
    return dataclasses.replace(job, sequencing=q)


def order_nodes(job: Job) -> tuple[np.ndarray, list[str]]:
    """(poses (K, n_pose), names) of the sequencing's places: the start, every station the
    orders use, and the end (the first written task's pose) when there is a written task."""
    names = ["start"] + sorted({s for o in job.orders for s in (o.pick, o.place)})
    poses = [np.asarray(job.scenario.start.platform, dtype=float)] + [job.stations[s] for s in names[1:]]
    if job.tasks:
        names.append("end")
        poses.append(np.asarray(job.tasks[0].platform, dtype=float))
    return np.array(poses), names


def cost_matrix(job: Job) -> tuple[np.ndarray, float, int]:
    """(cost (2n+2, 2n+2) [s] of :mod:`planner.jobs.sequencing`, driving speed [m/s], number
    of unrouted station pairs) of the job's orders, from :func:`planner.jobs.estimate.travel_times`."""
    from planner.jobs.estimate import travel_times

    poses, names = order_nodes(job)
    tt = travel_times(job.scenario, poses)
    at = {nm: k for k, nm in enumerate(names)}
    n = len(job.orders)
    point = [0] + [at[o.pick] for o in job.orders] + [at[o.place] for o in job.orders]
    point.append(at["end"] if "end" in at else -1)
    P = np.array(point)
    cost = tt.seconds[np.ix_(np.maximum(P, 0), np.maximum(P, 0))].copy()
    if point[-1] < 0:
        cost[:, -1] = 0.0  # no end: the shift ends at its last place
    np.fill_diagonal(cost, 0.0)
    unrouted = int(np.count_nonzero(np.triu(~tt.routed, 1)))
    assert cost.shape == (2 * n + 2, 2 * n + 2)
    return cost, tt.speed, unrouted


def order_tasks(orders: tuple[Order, ...], nodes, stations: dict) -> list[Task]:
    """The pick and place tasks of ``orders`` in the visiting order ``nodes``."""
    n = len(orders)
    out = []
    for k, node in enumerate(nodes):
        o = orders[(node - 1) % n]
        kind, st = ("pick", o.pick) if node <= n else ("place", o.place)
        out.append(Task(k, kind, stations[st], st, o.mass if kind == "pick" else 0.0, o.index, o.part))
    return out


def step_names(tasks) -> list[str]:
    """The sequence's steps of order tasks: their labels without ``task k: ``."""
    return [t.label.split(": ", 1)[1] for t in tasks]


def node_stations(job: Job) -> list:
    """The station of each sequencing node: ``"start"``, the orders' pick stations, their
    place stations, ``"end"`` (None when no written task follows: the shift ends at its
    last place)."""
    end = "end" if any(t.order is None for t in job.tasks) else None
    return ["start", *(o.pick for o in job.orders), *(o.place for o in job.orders), end]


def plan_shift(job: Job, optimize: bool | None = None) -> Job:
    """``job`` with its orders sequenced and expanded into tasks (see the module
    docstring) and its ``shift`` record; ``optimize`` overrides ``sequencing.optimize``.
    A job without orders is returned unchanged. Raises :class:`InputError` (naming
    ``orders``) when no sequence meets the deadlines and the capacity."""
    from planner.jobs import sequencing as seqmod

    if not job.orders or job.shift is not None:
        return job
    t0 = time.perf_counter()
    if job.sequencing.max_parts > 1 and not job.sequencing.margins_checked:
        job = check_orders(job)  # the stations' margins may lower the capacity
    q = job.sequencing
    optimize = q.optimize if optimize is None else optimize
    cost, speed, unrouted = cost_matrix(job)
    n = len(job.orders)
    masses = np.array([o.mass for o in job.orders])
    deadlines = np.array([np.inf if o.deadline is None else o.deadline for o in job.orders])
    priority = np.array([o.priority for o in job.orders])
    written = seqmod.written_sequence(n)
    # durations to the last place (the leg to the end counts in the objective only)
    written_estimate = float(seqmod.completion_times(cost, written)[-2])
    if optimize:
        max_mass = q.max_payload if q.max_payload is not None else float(masses.max())
        try:
            sol = seqmod.solve(cost, masses, q.max_parts, max_mass, deadlines, priority, budget=q.budget)
        except seqmod.NoSequence as exc:
            raise InputError(job.source, "orders", f"{exc} (estimated durations; see the deadlines)") from None
        nodes, status = sol.nodes, sol.status
    else:
        nodes, status = written, "written"
    estimate = float(seqmod.completion_times(cost, nodes)[-2])
    tasks = order_tasks(job.orders, nodes, job.stations)
    path = [0, *nodes]
    per_task = tuple(float(cost[a, b]) for a, b in zip(path[:-1], path[1:]))
    tasks += [dataclasses.replace(t, index=len(tasks) + k) for k, t in enumerate(job.tasks)]
    steps = tuple(step_names(tasks[:len(nodes)]))
    plan = ShiftPlan(steps, tuple(int(x) for x in nodes),
                     float(estimate), float(written_estimate), per_task, status, time.perf_counter() - t0, speed,
                     unrouted, tuple(job.orders[t.order].deadline if t.kind == "place" else None
                                     for t in tasks[:len(nodes)]),
                     initial_steps=steps, initial_nodes=tuple(int(x) for x in nodes),
                     final_estimate=float(estimate), executed_estimate=float(estimate),
                     max_parts=int(q.max_parts), max_payload=None if q.max_payload is None else float(q.max_payload),
                     capacity=q.capacity, cost=tuple(map(tuple, cost.tolist())))
    return dataclasses.replace(job, tasks=tuple(tasks), shift=plan)
