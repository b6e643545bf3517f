"""The order of a shift's pick and place stops: a one-vehicle pickup-and-delivery problem
solved exactly (for small shifts; best found within a deterministic budget otherwise) with
OR-Tools' CP-SAT solver on a matrix of estimated durations.

Nodes: ``0`` the robot's start, ``1..n`` the picks of orders ``0..n-1``, ``n+1..2n`` their
places, ``2n+1`` the end of the shift (the first written task after the orders, or nowhere:
then its column is zero). ``cost[i, j]`` [s] is the estimated duration of going from node
``i``'s pose to node ``j``'s and doing ``j``'s task there. A sequence visits every node once,
from 0 to 2n+1, each pick before its place, never carrying more than ``max_parts`` parts or
``max_mass`` kg, each place reached by its order's deadline [s from the shift's start]. It
minimises the shift's duration plus ``sum(priority[i] * completion[i])`` (``priority`` a
weight [s/s] >= 0 on order i's completion time: 0 ignores it).

Durations are rounded to milliseconds for the solver; the objective is reported from the
float matrix. The solver runs on one worker with a deterministic time budget (CP-SAT's
``max_deterministic_time``), so the same problem always gives the same sequence, on any
machine or load.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

#: solver ticks per second (durations are rounded to milliseconds)
TICKS = 1000


@dataclass(frozen=True)
class Sequence:
    """A solved sequence: ``nodes`` the visiting order of nodes 1..2n (start and end
    left out); ``duration`` [s] the shift's estimated duration (start to end) and
    ``objective`` [s] duration plus the priority terms, both from the float matrix;
    ``status`` ``optimal`` (proved) or ``feasible`` (the best the budget found)."""

    nodes: tuple[int, ...]
    duration: float
    objective: float
    status: str


class NoSequence(ValueError):
    """No sequence meets the constraints (deadlines, capacity); the message says which."""


def completion_times(cost: np.ndarray, nodes) -> np.ndarray:
    """Arrival time [s] at every node of ``nodes`` (visiting order of nodes 1..2n, from
    node 0 at time 0) and, last, at the end node ``len(cost) - 1``."""
    cost = np.asarray(cost, dtype=float)
    path = [0, *nodes, len(cost) - 1]
    return np.cumsum([cost[a, b] for a, b in zip(path[:-1], path[1:])])


def evaluate(cost: np.ndarray, nodes, priority=None) -> tuple[float, float]:
    """(duration [s], objective [s]) of the visiting order ``nodes`` (see the module
    docstring); feasibility is not checked (:func:`feasible`)."""
    t = completion_times(cost, nodes)
    n = (len(cost) - 2) // 2
    duration = float(t[-1])
    if priority is None or n == 0:
        return duration, duration
    at = {node: t[k] for k, node in enumerate(nodes)}
    return duration, duration + float(sum(float(priority[i]) * at[n + 1 + i] for i in range(n)))


def feasible(cost: np.ndarray, nodes, masses, max_parts: int = 1, max_mass: float = np.inf,
             deadlines=None) -> str:
    """'' when ``nodes`` is a valid visiting order, else why not (one phrase)."""
    n = (len(cost) - 2) // 2
    if sorted(nodes) != list(range(1, 2 * n + 1)):
        return "not every pick and place once"
    carried: set[int] = set()
    done: set[int] = set()
    t = completion_times(cost, nodes)
    for k, node in enumerate(nodes):
        i = (node - 1) % n
        if node <= n:
            carried.add(i)
            if len(carried) > max_parts:
                return f"carries {len(carried)} parts (max {max_parts})"
            if sum(masses[j] for j in carried) > max_mass + 1e-9:
                return f"carries more than {max_mass:g} kg"
        else:
            if i not in carried:
                return f"places order {i + 1} before picking it"
            carried.discard(i)
            done.add(i)
            if deadlines is not None and t[k] > deadlines[i] + 1e-9:
                return f"order {i + 1} completes at {t[k]:.1f} s, after its deadline {deadlines[i]:g} s"
    return ""


def written_sequence(n: int) -> tuple[int, ...]:
    """The written order: each order's pick then its place, in file order."""
    return tuple(x for i in range(n) for x in (1 + i, n + 1 + i))


def solve(cost: np.ndarray, masses, max_parts: int = 1, max_mass: float = np.inf, deadlines=None, priority=None,
          budget: float = 5.0, hint=None, done=(), carried=(), elapsed: float = 0.0) -> Sequence:
    """The best visiting order (see the module docstring) of the ``(2n+2, 2n+2)`` matrix
    ``cost`` [s]; ``masses`` (n,) [kg]; ``deadlines`` (n,) [s] (inf: none); ``priority`` (n,)
    weights >= 0; ``budget`` CP-SAT's deterministic time limit (about seconds of one core);
    ``hint`` a visiting order to start from (default the written one). Raises
    :class:`NoSequence` when the solver proves no order meets the constraints or finds none
    within the budget.

    The rest of a shift under way: ``done`` the orders (0-based) already picked and placed,
    ``carried`` those picked and not yet placed (their parts are on the platform at the
    start, and count against the capacity), ``elapsed`` [s] the time already spent (the
    deadlines count from the shift's start); row 0 of ``cost`` is then the legs from where
    the robot stands. The sequence visits only the other nodes; its ``duration`` and
    ``objective`` count from node 0 (see :func:`remaining_cost`)."""
    from ortools.sat.python import cp_model

    cost = np.asarray(cost, dtype=float)
    N = len(cost)
    n = (N - 2) // 2
    if cost.shape != (N, N) or N != 2 * n + 2:
        raise ValueError(f"cost must be (2n+2, 2n+2), got {cost.shape}")
    if not np.all(np.isfinite(cost)) or np.any(cost < 0):
        raise ValueError("cost must be finite and >= 0")
    masses = np.asarray(masses, dtype=float)
    deadlines = np.full(n, np.inf) if deadlines is None else np.asarray(deadlines, dtype=float)
    priority = np.zeros(n) if priority is None else np.asarray(priority, dtype=float)
    done, carried = {int(i) for i in done}, {int(i) for i in carried}
    if done & carried or not done | carried <= set(range(n)):
        raise ValueError("done and carried must be disjoint sets of orders 0..n-1")
    skipped = {1 + i for i in done | carried} | {n + 1 + i for i in done}
    if n == 0 or len(done) == n:
        d = float(cost[0, -1])
        return Sequence((), d, d, "optimal")
    C = np.rint(cost * TICKS).astype(np.int64)
    horizon = int(C.max(axis=1).sum()) + 1
    end = N - 1
    m = cp_model.CpModel()
    arcs, x = [], {}
    for i in range(N):
        for j in range(N):
            if i == j or j == 0 and i != end or i == end and j != 0 or i == 0 and j == end:
                continue
            if j > n and j != end and i == 0 and j - n - 1 not in carried:
                continue  # a place cannot come first
            if i in skipped or j in skipped:
                continue
            lit = m.NewBoolVar(f"x{i}_{j}")
            x[i, j] = lit
            arcs.append((i, j, lit))
    for k in sorted(skipped):
        arcs.append((k, k, m.NewConstant(1)))  # off the circuit
    m.Add(x[end, 0] == 1)
    m.AddCircuit(arcs)
    t = [m.NewIntVar(0, horizon, f"t{i}") for i in range(N)]
    pos = [m.NewIntVar(0, N - 1, f"p{i}") for i in range(N)]
    parts = [m.NewIntVar(0, max_parts, f"q{i}") for i in range(N)]
    grams = np.rint(masses * 1000).astype(np.int64)
    cap = int(np.floor(max_mass * 1000 + 1e-6)) if np.isfinite(max_mass) else int(grams.sum())
    load = [m.NewIntVar(0, max(cap, 0), f"g{i}") for i in range(N)]
    for v in (t[0], pos[0]):
        m.Add(v == 0)
    on_board = sorted(carried)
    m.Add(parts[0] == len(on_board))
    m.Add(load[0] == int(sum(int(np.rint(masses[i] * 1000)) for i in on_board)))
    delta = np.zeros(N, dtype=np.int64)
    dmass = np.zeros(N, dtype=np.int64)
    delta[1:n + 1], delta[n + 1:2 * n + 1] = 1, -1
    dmass[1:n + 1], dmass[n + 1:2 * n + 1] = grams, -grams
    for (i, j), lit in x.items():
        if j == 0:
            continue
        m.Add(t[j] == t[i] + int(C[i, j])).OnlyEnforceIf(lit)
        m.Add(pos[j] == pos[i] + 1).OnlyEnforceIf(lit)
        m.Add(parts[j] == parts[i] + int(delta[j])).OnlyEnforceIf(lit)
        m.Add(load[j] == load[i] + int(dmass[j])).OnlyEnforceIf(lit)
    for i in range(n):
        if i in done:
            continue
        if i not in carried:
            m.Add(pos[1 + i] < pos[n + 1 + i])
        if np.isfinite(deadlines[i]):
            m.Add(t[n + 1 + i] <= int(np.floor((deadlines[i] - elapsed) * TICKS + 1e-6)))
    # priorities scaled to integers: 1/1000 of a weight unit is the resolution
    w = np.rint(priority * 1000).astype(np.int64)
    m.Minimize(1000 * t[end] + sum(int(w[i]) * t[n + 1 + i] for i in range(n) if i not in done))
    rest = sorted(set(range(1, 2 * n + 1)) - skipped)
    start = tuple(hint) if hint is not None else tuple(k for k in written_sequence(n) if k not in skipped)
    path = [0, *start, end]
    if sorted(start) == rest:
        on = set(zip(path[:-1], path[1:]))
        for (i, j), lit in x.items():
            if j != 0:
                m.AddHint(lit, (i, j) in on)
    solver = cp_model.CpSolver()
    solver.parameters.num_workers = 1
    solver.parameters.random_seed = 0
    solver.parameters.max_deterministic_time = float(budget)
    status = solver.Solve(m)
    if status not in (cp_model.OPTIMAL, cp_model.FEASIBLE):
        why = "proved infeasible" if status == cp_model.INFEASIBLE else f"none found within the budget {budget:g}"
        raise NoSequence(f"no order of the picks and places meets the deadlines and the capacity ({why})")
    nxt = {i: j for (i, j), lit in x.items() if solver.Value(lit)}
    nodes, k = [], nxt[0]
    while k != end:
        nodes.append(k)
        k = nxt[k]
    duration, objective = remaining_cost(cost, nodes, priority)
    return Sequence(tuple(nodes), duration, objective, "optimal" if status == cp_model.OPTIMAL else "feasible")


def remaining_cost(cost: np.ndarray, nodes, priority=None, elapsed: float = 0.0) -> tuple[float, float]:
    """(duration [s], objective [s]) of visiting ``nodes`` (any subset of 1..2n, in order)
    from node 0 to the end node: the duration from node 0, and it plus
    ``sum(priority[i] * completion[i])`` over the places visited, completion counted from
    the shift's start (``elapsed`` [s] before node 0). With every node, :func:`evaluate`."""
    t = completion_times(cost, nodes)
    n = (len(cost) - 2) // 2
    duration = float(t[-1])
    if priority is None or n == 0:
        return duration, duration
    extra = sum(float(priority[node - n - 1]) * (elapsed + float(tk)) for node, tk in zip(nodes, t) if node > n)
    return duration, duration + float(extra)
