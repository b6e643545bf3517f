"""The transcribed nonlinear program (thesis 6.4.1.1, Eq. 6.17-6.28) built with CasADi, and
its cache.

Decision variables, per decided step e = 2..N (block k = e - 2):

* ``x`` (3 + 2p): platform position and base positions (Eq. 6.17 for any p; each base's
  yaw is held at its start value), ``v`` (3 + 2p) their step velocities, Euler
  ``x_e = x_{e-1} + v_e dt`` (Eq. 6.18-6.21) with ``x_1`` the start (a parameter);
* the capacity margin epigraph (:mod:`.margin`): ``mu``, the upper (and, where needed,
  lower) ends ``hi``/``lo`` (m) of the cable tension intervals and one tension per facet
  normal and non-generator cable;
* one separating direction per clearance pair and step interval (:mod:`.clearance`).

Rows: Euler equalities; cable lengths in [l_min, l_max] (Eq. 6.27a, squared); and, for
the straight motion from step e - 1 to step e (:mod:`.clearance`: every row uses the
parts at both steps, so the whole edge is covered, not only its ends), base centres at
least ``max(d_min, r_j + r_h)`` apart (Eq. 6.27b) and the clearances (Eq. 6.27c, exact);
platform and base speed norms and cable length rates bounded (Eq. 6.28b; the components
are also box-bounded); the margin epigraph. Way-points (Eq. 6.23-6.25), floor
bounds and the platform height range (Eq. 6.28a) are variable bounds. Objective (Eq. 6.22):
``-k3 sum_e mu_e + k4 sum_e sum_j |m_je - m_j(e-1)|^2``.

Why ``nlpsol`` with SX rather than ``Opti``: Opti builds an MX graph, and on this kind of
machine the same MoPICK transcription took 133 s through Opti/MX against 13 s with SX
(``/work/shared/design/libraries.md``); SX expressions give IPOPT exact, sparse first and
second derivatives evaluated by CasADi's SX virtual machine. The derivatives are not
generated from the whole program: each part (the step rows, each clearance pair's rows) is
differentiated once and its derivatives scattered to every step that uses it
(:mod:`.derivatives`; the same values, built 2.9x faster on mopick_test, by
``scripts/bench_transcription_cold.py``, and 4x on room-0014 of the robustness rooms). The built solver depends only
on the problem's structure (robot and base yaws, N, obstacles and clearance, the platform
height range that prunes clearance pairs, the number of required-wrench vertices) and is
cached on that key: start, way-points, dt, weights, margin_min, bounds and the required
wrenches are parameters or bounds given at solve time, so repeat solves (warm starts,
benchmarks) skip the build. A build may also leave out the rows of chosen clearance pairs
at chosen steps (``active``, part of the key): each distinct set of pairs gets its own step
function, and the separating directions of the pairs left out stay in the layout, fixed by
their bounds.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from planner.planning.transcription import clearance as clr
from planner.planning.transcription import margin as mg
from planner.planning.transcription.tables import TensionRows, facet_pairs, tension_rows
from planner.scenario.model import Scenario

#: row kinds (lower, upper bound looked up per solve, see :func:`row_bounds`); UNIT: the
#: separating directions' ``1 - |n|^2 >= 0`` (no safety margin: a unit direction is feasible)
EQ, LE, GE, LEN, DIST, VBASE, VPLAT, LRATE, UNIT = range(9)


@dataclass(frozen=True)
class Layout:
    """Where each variable of a step sits in its block of ``size`` entries (offsets into
    the block; the block of step e = 2..N starts at ``(e - 2) * size``)."""

    nx: int
    m: int
    p: int
    n_pairs: int
    n_other: int
    lo_var: tuple[int, ...]  # cables whose interval lower end is a variable
    aux: tuple[tuple[int, int], ...]  # (offset, size) per clearance item (size 0: none)
    size: int
    x: int
    v: int
    mu: int
    hi: int
    lo: int
    t: int

    def blocks(self, w: np.ndarray, steps: int) -> np.ndarray:
        return np.asarray(w, dtype=float).reshape(steps - 1, self.size)


@dataclass
class Built:
    """A built transcription: the IPOPT solver, the layout, per-row kinds and cable / base
    indices for the bounds, the tables and clearance items it was built with."""

    solver: object
    layout: Layout
    kinds: np.ndarray
    index: np.ndarray
    index2: np.ndarray
    rows: TensionRows
    pairs: tuple[tuple[int, int], ...]
    items: tuple[clr.Item, ...]
    steps: int
    q: int
    n_param: int
    build_time: float
    yaw: np.ndarray
    deadline: object
    active: np.ndarray | None = None  # (S, n_items) bool: pairs with rows per step (None: all)


_CACHE: dict = {}


class BuildInterrupted(RuntimeError):
    """The build passed its deadline (``seconds`` into it) and was abandoned."""

    def __init__(self, seconds: float):
        super().__init__(f"the NLP build passed its deadline after {seconds:.1f} s")
        self.seconds = seconds


def structure_key(scenario: Scenario, steps: int, z_range: tuple[float, float], q: int,
                  ipopt: tuple, active: np.ndarray | None = None) -> tuple:
    return (scenario.robot, tuple(np.round(np.asarray(scenario.start.bases)[:, 2], 12)), int(steps),
            scenario.obstacles, float(scenario.planning.clearance), tuple(map(float, z_range)), int(q), ipopt,
            None if active is None else (np.shape(active), np.packbits(active).tobytes()))


def get_built(scenario: Scenario, steps: int, z_range: tuple[float, float], q: int,
              ipopt: dict, active: np.ndarray | None = None, deadline: float | None = None) -> tuple[Built, bool]:
    """The cached build for this structure (built on first use); (built, cache hit).
    ``active`` (S, n_items) bool selects the clearance pairs that get rows at each decided
    step (None: every pair at every step). A build still running at ``deadline`` (a
    ``time.perf_counter()`` value) is abandoned with :class:`BuildInterrupted` (checked
    between its parts; CasADi's final ``nlpsol`` call, about a tenth of it, runs to its
    end)."""
    key = structure_key(scenario, steps, z_range, q, tuple(sorted(ipopt.items())), active)
    hit = _CACHE.get(key)
    if hit is not None:
        return hit, True
    built = build(scenario, steps, z_range, q, ipopt, active, deadline=deadline)
    if len(_CACHE) >= 8:
        _CACHE.pop(next(iter(_CACHE)))
    _CACHE[key] = built
    return built, False


def clear_cache() -> None:
    _CACHE.clear()


def geometry(robot, yaw: np.ndarray, x):
    """Symbolic cable geometry at state ``x`` (3 + 2p): platform p (3,), base positions
    (list of (2,)), exits a and anchors b (lists of (3,)), d = a - b, squared lengths,
    lengths and unit vectors u (lists)."""
    import casadi as ca

    ra = robot.arrays
    p = x[0:3]
    m = [x[3 + 2 * j: 5 + 2 * j] for j in range(robot.p)]
    a, b, d, L2, L, u = [], [], [], [], [], []
    for i in range(robot.m):
        j = int(ra.cable_base[i])
        c, s = np.cos(yaw[j]), np.sin(yaw[j])
        ex = ra.exit_local[i]
        off = np.array([c * ex[0] - s * ex[1], s * ex[0] + c * ex[1]])
        ai = ca.vertcat(m[j][0] + off[0], m[j][1] + off[1], ex[2])
        bi = p + ra.anchor_local[i]
        di = ai - bi
        l2 = ca.dot(di, di)
        li = ca.sqrt(l2)
        a.append(ai)
        b.append(bi)
        d.append(di)
        L2.append(l2)
        L.append(li)
        u.append(di / li)
    return p, m, a, b, d, L2, L, u


def parts_vector(p, m, a, b):
    """The robot's parts at one state as one column: platform (3), base positions (2 each),
    exits and anchors (3 each)."""
    import casadi as ca

    return ca.vertcat(p, *m, *a, *b)


def unpack_parts(pv, p: int, m: int) -> clr.Parts:
    """:class:`~planner.planning.transcription.clearance.Parts` of a :func:`parts_vector`
    with ``p`` bases and ``m`` cables."""
    o = 3 + 2 * p
    return clr.Parts(pv[0:3], [pv[3 + 2 * j:5 + 2 * j] for j in range(p)],
                     [pv[o + 3 * i:o + 3 * i + 3] for i in range(m)],
                     [pv[o + 3 * m + 3 * i:o + 3 * m + 3 * i + 3] for i in range(m)])


def build(scenario: Scenario, steps: int, z_range: tuple[float, float], q: int, ipopt: dict,
          active: np.ndarray | None = None, assembled: bool = True, deadline: float | None = None) -> Built:
    """Build the NLP and its IPOPT solver (see the module docstring); ``active`` as for
    :func:`get_built` (the separating directions of the pairs left out stay in the layout
    and are fixed by their bounds). ``assembled``: give IPOPT the derivatives assembled
    from each part's (:mod:`.derivatives`, the default) rather than let ``nlpsol``
    differentiate the whole program (the same values, several times slower to build).
    ``deadline`` as for :func:`get_built`."""
    import casadi as ca

    t0 = time.perf_counter()

    def tick() -> None:
        if deadline is not None and time.perf_counter() > deadline:
            raise BuildInterrupted(time.perf_counter() - t0)

    robot = scenario.robot
    P_, M_ = robot.p, robot.m
    nx = 3 + 2 * P_
    yaw = np.asarray(scenario.start.bases, dtype=float)[:, 2].copy()
    rows = tension_rows(robot, scenario.start.bases)
    pairs = facet_pairs(M_)
    items = clr.clearance_items(scenario, z_range)
    lo_var = tuple(i for i in range(M_) if not rows.lo_fixed[i])
    n_other = M_ - 2
    sizes = [("x", nx), ("v", nx), ("mu", 1), ("hi", M_), ("lo", len(lo_var)), ("t", 2 * len(pairs) * n_other)]
    at, off = {}, 0
    for name, n in sizes:
        at[name] = off
        off += n
    x_o, v_o, mu_o, hi_o, lo_o, t_o = (at[k] for k, _ in sizes)
    aux = []
    for it in items:
        aux.append((off, it.n_aux))
        off += it.n_aux
    layout = Layout(nx, M_, P_, len(pairs), n_other, lo_var, tuple(aux), off, x_o, v_o, mu_o, hi_o, lo_o, t_o)
    S = steps - 1
    n_param = nx + 3 + S * q * 3
    # one step's rows without the clearances as an SX function: (x_{e-1}, block_e, rws_e,
    # dt, k3, k4) -> (rows, cost); each clearance pair's rows as one (parts_{e-1}, parts_e,
    # direction) -> rows, the parts of every state computed once (:func:`parts_vector`)
    xp_s = ca.SX.sym("x_prev", nx)
    blk = ca.SX.sym("block", layout.size)
    rws_s = ca.SX.sym("rws", 3 * q)
    dt, k3, k4 = ca.SX.sym("dt"), ca.SX.sym("k3"), ca.SX.sym("k4")

    def collector():
        g, kinds, idx, idx2 = [], [], [], []

        def add(expr, kind, i=-1, i2=-1):
            n = expr.numel() if hasattr(expr, "numel") else 1
            g.append(expr)
            kinds.extend([kind] * n)
            idx.extend([i] * n)
            idx2.extend([i2] * n)

        return g, kinds, idx, idx2, add

    g, c_kinds, c_idx, c_idx2, add = collector()
    _, _, _, _, _, _, L_prev, _ = geometry(robot, yaw, xp_s)
    x = blk[x_o:x_o + nx]
    v = blk[v_o:v_o + nx]
    mu = blk[mu_o]
    hi = [blk[hi_o + i] for i in range(M_)]
    lo = [blk[lo_o + lo_var.index(i)] if i in lo_var else float(rows.t_min[i]) for i in range(M_)]
    tt = blk[t_o:t_o + 2 * len(pairs) * n_other]
    # Euler transition
    add(x - xp_s - dt * v, EQ)
    p, m, a, b, d, L2, L, u = geometry(robot, yaw, x)
    # cable lengths and length rates
    for i in range(M_):
        add(L2[i], LEN, i)
        add((L[i] - L_prev[i]) / dt, LRATE, i)
    # speeds
    add(ca.dot(v[0:3], v[0:3]), VPLAT)
    for j in range(P_):
        vj = v[3 + 2 * j:5 + 2 * j]
        add(ca.dot(vj, vj), VBASE, j)
    # capacity margin epigraph
    rws = ca.reshape(rws_s, 3, q).T  # (q, 3)
    for expr, kind in mg.margin_rows(u, mu, hi, lo, tt, rows, pairs, rws, lo_var):
        add(expr, kind)
    # objective
    f_step = -k3 * mu
    for j in range(P_):
        dm = m[j] - xp_s[3 + 2 * j:5 + 2 * j]
        f_step = f_step + k4 * ca.dot(dm, dm)
    common = ca.Function("step", [xp_s, blk, rws_s, dt, k3, k4], [ca.vertcat(*g), f_step])
    x_s = ca.SX.sym("x", nx)
    parts_fn = ca.Function("parts", [x_s], [parts_vector(*geometry(robot, yaw, x_s)[:4])])
    pv0, pv1 = ca.SX.sym("parts0", parts_fn.size1_out(0)), ca.SX.sym("parts1", parts_fn.size1_out(0))
    g0, g1 = unpack_parts(pv0, P_, M_), unpack_parts(pv1, P_, M_)
    pair_fns = []  # (function, row kinds, indices, second indices) per clearance item
    for it, (_, na) in zip(items, aux):
        tick()
        g, kinds_i, idx_i, idx2_i, add = collector()
        n_s = ca.SX.sym("n", na)
        sep, unit = clr.rows(it, g0, g1, n_s)
        for expr in sep:
            if it.kind in clr.DISTANCE_KINDS:
                add(expr, DIST, it.part, it.other)
            else:
                add(expr, GE)
        add(unit, UNIT)
        pair_fns.append((ca.Function("pair", [pv0, pv1, n_s], [ca.vertcat(*g)]), kinds_i, idx_i, idx2_i))

    masks = np.ones((S, len(items)), dtype=bool) if active is None else np.asarray(active, dtype=bool)
    if masks.shape != (S, len(items)):
        raise ValueError(f"active pairs: expected shape {(S, len(items))}, got {masks.shape}")
    kinds, idx, idx2 = [], [], []
    for k in range(S):
        kinds += c_kinds
        idx += c_idx
        idx2 += c_idx2
        for i in np.where(masks[k])[0]:
            _, kk, ii, ii2 = pair_fns[i]
            kinds += kk
            idx += ii
            idx2 += ii2
    # the whole program in SX (see the module docstring): the parts called at every step
    # with their assembled derivatives (:mod:`.derivatives`), or, with ``assembled`` False,
    # each step's expressions inlined and differentiated by nlpsol. An MX program
    # (``step.map(S)`` and nlpsol's derivatives) built in 0.3 s instead of 1.5-2 s but IPOPT
    # then needed 3 s instead of 2 s on mopick_test, its Hessian evaluations being five
    # times slower; MX with the assembled derivatives evaluated 3x slower than SX.
    w = ca.SX.sym("w", S * layout.size)
    par = ca.SX.sym("par", n_param)
    opts = dict(ipopt)
    if assembled:
        f, G, derivatives = _assembled(common, parts_fn, pair_fns, aux, masks, layout, par, w, q, tick)
        opts.update(derivatives)
    else:
        x0 = par[0:nx]
        Wm = ca.reshape(w, layout.size, S)
        Rm = ca.reshape(par[nx + 3:], 3 * q, S)
        Xp = ca.horzcat(x0, Wm[x_o:x_o + nx, 0:S - 1]) if S > 1 else x0
        gs, f = [], 0
        pv_prev = parts_fn(x0)
        for k in range(S):
            gk, fk = common(Xp[:, k], Wm[:, k], Rm[:, k], par[nx], par[nx + 1], par[nx + 2])
            pv = parts_fn(Wm[x_o:x_o + nx, k])
            gs.append(gk)
            for i in np.where(masks[k])[0]:
                ao, na = aux[i]
                gs.append(pair_fns[i][0](pv_prev, pv, Wm[ao:ao + na, k]))
            pv_prev = pv
            f = f + fk
        G = ca.vertcat(*gs)
    nlp = {"x": w, "p": par, "f": f, "g": G}
    deadline = Deadline(S * layout.size, G.shape[0], n_param)
    opts["iteration_callback"] = deadline
    solver = ca.nlpsol("transcription", "ipopt", nlp, opts)
    return Built(solver, layout, np.array(kinds, dtype=np.int64), np.array(idx, dtype=np.int64),
                 np.array(idx2, dtype=np.int64), rows, pairs, items, steps, q, n_param,
                 time.perf_counter() - t0, yaw, deadline, None if active is None else masks.copy())


def _assembled(common, parts_fn, pair_fns, aux, masks, layout: Layout, par, w, q: int, tick=None):
    """(f, g, nlpsol derivative options) of the program: per decided step k, the step's
    rows (inputs: the previous state, the step's block) and each active clearance pair's
    rows (inputs: the previous and this state, the pair's directions), each part
    differentiated once (:mod:`.derivatives`)."""
    import casadi as ca

    from planner.planning.transcription import derivatives as dv

    nx, size = layout.nx, layout.size
    u = ca.SX.sym("u", nx + size)
    qs = ca.SX.sym("q", 3 * q + 3)
    step = dv.part(ca.Function("step", [u, qs], common(u[:nx], u[nx:], qs[:3 * q], qs[3 * q], qs[3 * q + 1],
                                                      qs[3 * q + 2])))
    pairs = {}
    uses = []
    n_w = w.shape[0]
    no_q = np.zeros(0, dtype=np.int64)
    for k in range(masks.shape[0]):
        # inputs as places in [w; par]: the start x0 = par[0:nx], then step k's rws and dt, k3, k4
        prev = n_w + np.arange(nx) if k == 0 else (k - 1) * size + layout.x + np.arange(nx)
        here = k * size
        uses.append(dv.Use(step, np.r_[prev, here + np.arange(size)],
                           n_w + np.r_[nx + 3 + k * 3 * q + np.arange(3 * q), nx + np.arange(3)]))
        for i in np.where(masks[k])[0]:
            ao, na = aux[i]
            if i not in pairs:
                up = ca.SX.sym("u", 2 * nx + na)
                fn = pair_fns[i][0]
                pairs[i] = dv.part(ca.Function("pair", [up, ca.SX.sym("q", 0)],
                                               [fn(parts_fn(up[:nx]), parts_fn(up[nx:2 * nx]), up[2 * nx:]), 0]))
            uses.append(dv.Use(pairs[i], np.r_[prev, here + layout.x + np.arange(nx), here + ao + np.arange(na)], no_q))
    return dv.assemble(uses, w, par, tick)


def safety_rows(built: Built) -> np.ndarray:
    """(n_g,) bool: rows whose lower bound gets the planner's safety margin (clearances,
    cable lengths, base distances)."""
    return np.isin(built.kinds, (GE, LEN, DIST))


def safety_upper(built: Built) -> np.ndarray:
    """(n_g,) bool: rows whose upper bound gets the safety margin (cable lengths)."""
    return built.kinds == LEN


#: iterations whose longest duration the deadline callback expects of the next one
LOOKAHEAD = 3


def _deadline_class():
    import casadi as ca

    class _Deadline(ca.Callback):
        """IPOPT iteration callback: stop once ``time.perf_counter()`` passes ``deadline``
        (a mutable attribute, so one cached solver serves any time limit), or once the
        next iteration, taking as long as the longest of the last ``LOOKAHEAD`` ones, would
        end past it (an iteration of a large program takes seconds); with ``progress``
        set, call ``progress(iteration, objective, seconds)`` at most every ``every``
        seconds (``reset`` before each solve)."""

        def __init__(self, nx: int, ng: int, npar: int):
            ca.Callback.__init__(self)
            self.nx, self.ng, self.npar = nx, ng, npar
            self.deadline = np.inf
            self.reset()
            self.construct("deadline", {})

        def reset(self, progress=None, every: float = 5.0) -> None:
            self.progress, self.every = progress, float(every)
            self.iterations = 0
            self.t0 = self.last = time.perf_counter()
            self.next_report = self.t0 + self.every
            self.recent = [0.0] * LOOKAHEAD

        def get_n_in(self):
            return ca.nlpsol_n_out()

        def get_n_out(self):
            return 1

        def get_name_in(self, i):
            return ca.nlpsol_out(i)

        def get_name_out(self, i):
            return "ret"

        def get_sparsity_in(self, i):
            name = ca.nlpsol_out(i)
            if name == "f":
                return ca.Sparsity.scalar()
            if name in ("x", "lam_x"):
                return ca.Sparsity.dense(self.nx)
            if name in ("g", "lam_g"):
                return ca.Sparsity.dense(self.ng)
            if name in ("p", "lam_p"):
                return ca.Sparsity.dense(self.npar)
            return ca.Sparsity(0, 0)

        def eval(self, arg):
            now = time.perf_counter()
            self.recent[self.iterations % LOOKAHEAD] = now - self.last
            self.last = now
            self.iterations += 1
            if self.progress is not None and now >= self.next_report:
                self.next_report = now + self.every
                self.progress(self.iterations, float(arg[1]), now - self.t0)
            return [1 if now + max(self.recent) > self.deadline else 0]

    return _Deadline


def Deadline(nx: int, ng: int, npar: int):
    """A deadline callback (see :func:`_deadline_class`)."""
    return _deadline_class()(nx, ng, npar)


def row_bounds(built: Built, robot, d_min: float, base_speed, platform_speed: float,
               cable_speed) -> tuple[np.ndarray, np.ndarray]:
    """(lbg, ubg) of the built rows for these limits."""
    kinds, i1, i2 = built.kinds, built.index, built.index2
    lb = np.zeros(len(kinds))
    ub = np.zeros(len(kinds))
    lb[kinds == LE] = -np.inf
    ub[(kinds == GE) | (kinds == UNIT)] = np.inf
    lmin = np.array([c.length[0] for c in robot.cables])
    lmax = np.array([c.length[1] for c in robot.cables])
    sel = kinds == LEN
    lb[sel] = lmin[i1[sel]] ** 2
    ub[sel] = np.where(np.isfinite(lmax[i1[sel]]), lmax[i1[sel]] ** 2, np.inf)
    sel = kinds == DIST
    radii = np.array([b.radius for b in robot.bases], dtype=float)
    lb[sel] = np.maximum(d_min, radii[i1[sel]] + radii[i2[sel]])
    ub[sel] = np.inf
    sel = kinds == VBASE
    lb[sel] = -np.inf
    ub[sel] = np.asarray(base_speed, dtype=float)[i1[sel]] ** 2
    sel = kinds == VPLAT
    lb[sel] = -np.inf
    ub[sel] = platform_speed ** 2
    sel = kinds == LRATE
    cs = np.asarray(cable_speed, dtype=float)
    lb[sel] = -cs[i1[sel]]
    ub[sel] = cs[i1[sel]]
    return lb, ub
