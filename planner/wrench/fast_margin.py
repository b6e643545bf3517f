"""Fast capacity margin: the hyperplane shifting method compiled with numba, batched over
configurations (thesis Eq. 4.31; the planners' inner loop).

Same mathematics as the reference :func:`planner.wrench.capacity_margin.capacity_margin`
(``method="hsm"``, itself checked against Qhull), evaluated without Python objects:

``mu = min over candidate unit normals e and RWS vertices x of h(e) - e . x`` with the exact
support function ``h(e) = sum_j max_{v in vert(T_j)} (W_j^T e) . v`` of the AWS.

Two compiled paths, chosen once per robot:

* **zonotope** (every base that carries cables carries exactly one, e.g. MoPICK): each
  ``T_j`` is an interval ``[lo_j, hi_j]`` (the cable limits intersected with that base's
  tipping, sliding and lift-off rows, which for one cable are bounds on its tension), the
  AWS is a zonotope, the candidate normals are the unit normals of the ``C(m, n - 1)``
  subsets of wrench-matrix columns (cross products of pairs for n = 3), and
  ``h(e) = sum_j max(lo_j W_j.e, hi_j W_j.e)``. This path is allocation-free: the cable
  geometry and the base rows are evaluated from per-robot tables in each base's own frame
  (a tipping row ``u_C . ((c_k - a) x u)`` is ``u_local . (u_C x (c_k - a))_local``, a
  constant vector per edge; a friction face is ``(+-1, 0, -mu) . u_local``), because the
  general statics kernels allocate a dozen small arrays per call, which alone caps them
  below a million configurations per second on two cores. The tests check these values
  against :func:`planner.statics.snapshot.statics_kernel` to round-off.
* **general** (bases with several cables: FASTKIT, the planar and spatial 8-cable robots):
  per configuration :func:`~planner.statics.snapshot.statics_kernel` gives ``W``, ``G``,
  ``h``; the vertices of each ``T_j`` come from :func:`~planner.tensions.interval.feasible_interval`
  (one cable), :func:`~planner.tensions.polygon.clip_polygon` (two cables) or, for more cables,
  the corners of the cable-limit box when no base row reaches it and otherwise an
  enumeration of row subsets (base rows that cannot reach the box dropped first); the
  candidate normals are the null vectors of ``[W_F^T, -A_{C,F}^T]`` over the choices of
  touching base rows C and free cables F with ``|F| = n - 1 + |C|``
  (:func:`planner.wrench.aws_hrep.candidate_normals`), pruned where the choice cannot give
  a new normal: a base's rows in C must be fewer than its cables in F (with as many, its
  multipliers are fixed by e and the same normal comes from the smaller choice without
  them; with more, the system has a null vector with e = 0).

Extra candidate planes never change the margin of an inside RWS (every unit e gives a
supporting plane with the exact h(e), and the smallest ``h(e) - e.x`` over all unit e is
the distance to the boundary). Outside, ``facets_only=True`` (the default, as the
reference) reports the value over facets only: when the minimum is negative the binding
candidates are checked lazily, in increasing order, for the dimension of the face they
support (the reference's ``face_info`` rule and tolerances) until a facet is found.
Empty tension sets give ``-inf``; a flat AWS gives what the reference HSM gives (``-inf``
when no candidate supports an (n - 1)-face; Qhull's path returns ``-inf`` for every flat AWS).

Design: :class:`MarginEvaluator` holds the per-robot tables and calls one compiled function
per evaluation (``ev(pose, bases, rws)`` or ``ev.batch(poses, bases, rws)``, the batch in
parallel over configurations with ``prange``). :func:`evaluator` caches one evaluator per
robot object (keyed by ``id`` with a weak reference, so a new robot at a recycled address is
never confused with a dead one); :func:`capacity_margins` and :func:`capacity_margin_fast`
are the functional entry points on top of that cache. The batch uses numba's thread pool
(``numba.get_num_threads()``, set by ``NUMBA_NUM_THREADS`` or ``numba.set_num_threads``).
The first use on a machine compiles the kernels (about half a minute for both paths);
numba caches them on disk, later processes load them in about a second.

Rank decisions (a generator system with a one-dimensional null space) use pivots of
Gaussian elimination rather than the reference's singular values; near the threshold the
fast path may keep a plane the reference drops, which, being a supporting plane, cannot
change an inside margin.
"""

from __future__ import annotations

import itertools
import math
import weakref
from dataclasses import dataclass

import numba
import numpy as np

from planner.model.robot import Robot
from planner.wrench.hsm_general import _general_batch, _general_eval
from planner.wrench.hsm_linalg import SMALL_BATCH
from planner.wrench.hsm_zonotope import _AN, _CAB_COLS, _EX, _TMAX, _TMIN, _TOL, _zono_batch, zono_single

@dataclass(frozen=True)
class FastBinding:
    """Margins with what binds them: ``mu`` (K,), ``normal`` (K, n) the unit outward normal
    of the binding facet (NaN where mu = -inf), ``vertex`` (K,) the index of the binding
    RWS vertex, ``candidate`` (K,) the index of the binding candidate plane, -1 where
    mu = -inf. On the zonotope path ``candidate = 2 s + sign``: the facet is parallel to
    the wrench-matrix columns of the cables ``MarginEvaluator.subsets[s]`` (all other cables
    at a bound), sign 1 for the negated normal. On the general path it indexes that
    configuration's own enumeration; name the constraints with
    :func:`planner.wrench.aws_hrep.face_info` and the normal instead."""

    mu: np.ndarray
    normal: np.ndarray
    vertex: np.ndarray
    candidate: np.ndarray


_F64 = np.dtype(np.float64)


def _f64(x) -> np.ndarray:
    """A float64 ndarray (writeable: numba compiles read-only arrays, such as a
    Configuration's, as another type, so they are copied rather than compiled for)."""
    if type(x) is np.ndarray and (x.dtype is _F64 or x.dtype == _F64) and x.flags.writeable:
        return x
    x = np.asarray(x, dtype=np.float64)
    return x if x.flags.writeable else x.copy()


def _f64c(x) -> np.ndarray:
    """A C-contiguous, writeable float64 ndarray."""
    x = np.ascontiguousarray(x, dtype=np.float64)
    return x if x.flags.writeable else x.copy()


class MarginEvaluator:
    """Compiled capacity margin of one robot.

    ``ev(pose, bases, rws)`` -> float; ``ev.batch(poses, bases, rws)`` -> (K,) in parallel.
    ``pose`` (n_pose,), ``bases`` (p, 3) [x, y, yaw]; ``rws`` (q, n) vertices of the required
    wrench set in the platform model's wrench components (see
    :func:`planner.wrench.capacity_margin.required_wrench_set`). For the batch ``poses``
    (K, n_pose), ``bases`` (K, p, 3) or (p, 3) shared, ``rws`` (q, n) shared or (K, q, n).
    ``with_bases=False`` gives the classical CDPR margin (cable limits only).
    ``facets_only`` as the reference (affects outside values only).
    """

    def __init__(self, robot: Robot, with_bases: bool = True, facets_only: bool = True):
        self._robot_ref = weakref.ref(robot)
        self.name = robot.name
        self.with_bases = bool(with_bases)
        self.facets_only = bool(facets_only)
        ra = robot.arrays
        self.n = robot.n
        self.m = robot.m
        self.p = robot.p
        self.n_pose = len(robot.platform.model.pose_coords)
        counts = np.bincount(ra.cable_base, minlength=robot.p)
        #: True when every base with cables carries exactly one (the zonotope path)
        self.zonotope = bool(np.all(counts[counts > 0] == 1))
        self._ra = ra
        self.subsets = np.zeros((0, max(self.n - 1, 1)), dtype=np.int64)
        if self.zonotope:
            self._build_zonotope(robot)
        else:
            self._build_general(robot)

    @property
    def robot(self) -> Robot | None:
        """The robot (held weakly: None once it is gone)."""
        return self._robot_ref()

    # --- tables
    def _build_zonotope(self, robot: Robot) -> None:
        ra = robot.arrays
        m, n = self.m, self.n
        cab = np.zeros((m, _CAB_COLS))
        cab[:, _EX:_EX + 3] = ra.exit_local
        cab[:, _AN:_AN + 3] = ra.anchor_local
        cab[:, _TMIN] = ra.t_min
        cab[:, _TMAX] = ra.t_max
        cab[:, _TOL] = 1e-10 * np.maximum(1.0, ra.t_max)
        rows: list[list[list[float]]] = []
        g = ra.gravity
        for c in robot.cables:
            j = c.base
            base = robot.bases[j]
            out = []
            if self.with_bases:
                Wj = base.mass * g
                P = np.asarray(base.contacts, dtype=float)
                com = np.asarray(base.com, dtype=float)
                ex = np.asarray(c.exit, dtype=float)
                nc = len(P)
                for k in range(nc):
                    ck, cn = P[k], P[(k + 1) % nc]
                    edge = cn - ck
                    uc = np.array([edge[0], edge[1], 0.0]) / np.hypot(edge[0], edge[1])
                    d = np.array([ck[0] - ex[0], ck[1] - ex[1], -ex[2]])
                    # u_C . (d x u) = u . (u_C x d), all in the base frame
                    nv = np.cross(uc, d)
                    hk = Wj * (uc[0] * (com[1] - ck[1]) - uc[1] * (com[0] - ck[0]))
                    out.append([nv[0], nv[1], nv[2], hk])
                mu = base.friction
                if np.isfinite(mu):
                    for lx, ly in ((1.0, 0.0), (-1.0, 0.0), (0.0, 1.0), (0.0, -1.0)):
                        out.append([lx, ly, -mu, mu * Wj])
                out.append([0.0, 0.0, -1.0, Wj])
            rows.append(out)
        rmax = max(1, max(len(r) for r in rows))
        rowtab = np.zeros((m, rmax, 4))
        row_cnt = np.zeros(m, dtype=np.int64)
        for i, r in enumerate(rows):
            row_cnt[i] = len(r)
            if r:
                rowtab[i, :len(r)] = r
        subsets = np.array(list(itertools.combinations(range(m), max(n - 1, 0))), dtype=np.int64)
        if n == 1:
            subsets = np.zeros((1, 1), dtype=np.int64)
        self.subsets = subsets.reshape(-1, max(n - 1, 1))
        #: the zonotope kernels' robot tables, one tuple (order: :mod:`planner.wrench.hsm_zonotope`)
        self.zonotope_tables = (int(ra.model_code), np.ascontiguousarray(ra.wrench_rows, dtype=np.int64), cab,
                                np.ascontiguousarray(ra.cable_base, dtype=np.int64), rowtab, row_cnt, self.subsets)

    def _build_general(self, robot: Robot) -> None:
        ra = robot.arrays
        m, n = self.m, self.n
        bases_with = [j for j in range(robot.p) if ra.base_has_cables[j]]
        cab_start = [0]
        cab_idx: list[int] = []
        extent = []
        brow_start = [0]
        brow_idx: list[int] = []
        cbase = robot.constraint_base
        for j in bases_with:
            cables = [i for i in range(m) if ra.cable_base[i] == j]
            cab_idx += cables
            cab_start.append(len(cab_idx))
            extent.append(float(ra.t_max[cables].max()))
            brow_idx += [int(r) for r in np.where(cbase == j)[0]]
            brow_start.append(len(brow_idx))
        pb = len(bases_with)
        # free-cable subsets of the sizes n - 1 + |C| that can occur (a base's rows in C are
        # fewer than its cables), grouped by size, with their number of cables per base
        nc_max = min(m - n + 1, sum(max(0, cab_start[jj + 1] - cab_start[jj] - 1) for jj in range(pb)))
        if self.with_bases is False:
            nc_max = 0
        top = min(m, n - 1 + max(nc_max, 0))
        total = sum(math.comb(m, k) for k in range(n - 1, top + 1))
        if total > 1 << 20:
            raise ValueError(f"{robot.name}: {total} free-cable subsets, too many for the general fast path")
        subs, sizes = [], []
        for size in range(0, top + 1):
            if size < n - 1:
                continue
            for F in itertools.combinations(range(m), size):
                subs.append(F)
                sizes.append(size)
        fsub = np.zeros((len(subs), max(m, 1)), dtype=np.int64)
        fcount = np.zeros((len(subs), max(pb, 1)), dtype=np.int64)
        pos_of = {i: jj for jj in range(pb) for i in cab_idx[cab_start[jj]:cab_start[jj + 1]]}
        for f, F in enumerate(subs):
            fsub[f, :len(F)] = F
            for i in F:
                fcount[f, pos_of[i]] += 1
        fsize = np.array(sizes, dtype=np.int64)
        foff = np.searchsorted(fsize, np.arange(m + 2)).astype(np.int64)  # sizes above top: empty
        #: the general kernels' robot tables, one tuple (fields: :func:`planner.wrench.hsm_general._general_eval`)
        self.general_tables = (int(n), np.array(cab_start, dtype=np.int64), np.array(cab_idx, dtype=np.int64),
                               np.array(extent, dtype=float), np.array(brow_start, dtype=np.int64),
                               np.array(brow_idx, dtype=np.int64), fsub, fsize, fcount, foff)

    # --- evaluation
    def _check(self, pose, bases, rws):
        pose = _f64(pose)
        bases = _f64(bases)
        rws = _f64(rws)
        if rws.ndim == 1:
            rws = rws.reshape(1, -1)
        if pose.shape != (self.n_pose,) or bases.shape != (self.p, 3) or rws.ndim != 2 \
                or rws.shape[1] != self.n or rws.shape[0] == 0:
            raise ValueError(f"expected pose ({self.n_pose},), bases ({self.p}, 3), rws (q, {self.n}); "
                             f"got {pose.shape}, {bases.shape}, {rws.shape}")
        return pose, bases, rws

    def __call__(self, pose, bases, rws) -> float:
        """Capacity margin at one configuration (float; -inf for an empty tension set)."""
        pose, bases, rws = self._check(pose, bases, rws)
        e = np.empty(self.n)
        if self.zonotope:
            mu, _, _ = zono_single(self.zonotope_tables, pose, bases, rws, self.facets_only, e)
        else:
            mu, _, _ = _general_eval(self._ra, self.with_bases, self.general_tables, pose, bases, rws,
                                     self.facets_only, e)
        return mu

    def binding(self, pose, bases, rws) -> tuple[float, np.ndarray, int]:
        """(mu, unit normal (n,) of the binding facet, binding RWS vertex index); the
        constraint names follow from :func:`planner.wrench.aws_hrep.face_info` with it."""
        pose, bases, rws = self._check(pose, bases, rws)
        e = np.empty(self.n)
        if self.zonotope:
            mu, _, x = zono_single(self.zonotope_tables, pose, bases, rws, self.facets_only, e)
        else:
            mu, _, x = _general_eval(self._ra, self.with_bases, self.general_tables, pose, bases, rws,
                                     self.facets_only, e)
        return mu, e, int(x)

    def batch(self, poses, bases, rws, return_binding: bool = False):
        """Margins (K,) of K configurations (see the class doc for shapes); with
        ``return_binding`` a :class:`FastBinding`."""
        poses = _f64c(poses)
        if poses.ndim == 1:
            poses = poses.reshape(1, -1)
        K = poses.shape[0]
        bases = _f64c(bases)
        if bases.ndim == 2:
            bases = bases[None]
        rws = _f64c(rws)
        if rws.ndim == 1:
            rws = rws[None, None, :]
        elif rws.ndim == 2:
            rws = rws[None]
        if poses.shape[1] != self.n_pose or bases.shape[1:] != (self.p, 3) \
                or bases.shape[0] not in (1, K) or rws.ndim != 3 or rws.shape[2] != self.n \
                or rws.shape[0] not in (1, K) or rws.shape[1] == 0:
            raise ValueError(f"expected poses (K, {self.n_pose}), bases (K, {self.p}, 3) or ({self.p}, 3), "
                             f"rws (q, {self.n}) or (K, q, {self.n}); got {poses.shape}, {bases.shape}, {rws.shape}")
        mu = np.empty(K)
        idx = np.empty(K, dtype=np.int64)
        vert = np.empty(K, dtype=np.int64)
        e = np.empty((K, self.n))
        if K:
            # small batches (an edge's few samples) run on one thread: handing a handful of
            # configurations to the thread pool costs far more than it saves
            threads = numba.get_num_threads()
            if K < SMALL_BATCH and threads > 1:
                numba.set_num_threads(1)
            try:
                if self.zonotope:
                    nchunk = 8 * numba.get_num_threads()
                    _zono_batch(self.zonotope_tables, poses, bases, rws, self.facets_only, nchunk, mu, idx, vert, e)
                else:
                    _general_batch(self._ra, self.with_bases, self.general_tables, poses, bases, rws,
                                   self.facets_only, mu, idx, vert, e)
            finally:
                if numba.get_num_threads() != threads:
                    numba.set_num_threads(threads)
        if return_binding:
            return FastBinding(mu, e, vert, idx)
        return mu

    def warm_up(self, batch: bool = True) -> None:
        """Compile (or load from numba's cache) the kernels of this evaluator's path: the
        single-configuration one and, with ``batch``, the batched one."""
        pose = np.zeros(self.n_pose)
        pose[min(2, self.n_pose - 1)] = 0.5
        bases = np.zeros((self.p, 3))
        bases[:, 0] = np.arange(self.p)
        rws = np.zeros((1, self.n))
        self(pose, bases, rws)
        if batch:
            self.batch(pose[None], bases, rws)


_CACHE: dict[tuple[int, bool, bool], tuple[weakref.ref, MarginEvaluator]] = {}


def evaluator(robot: Robot, with_bases: bool = True, facets_only: bool = True) -> MarginEvaluator:
    """The cached :class:`MarginEvaluator` of ``robot`` (built on first use)."""
    key = (id(robot), with_bases, facets_only)
    hit = _CACHE.get(key)
    if hit is not None and hit[0]() is robot:
        return hit[1]
    ev = MarginEvaluator(robot, with_bases, facets_only)
    # the entry goes when the robot does (and the weak reference guards against id reuse)
    _CACHE[key] = (weakref.ref(robot, lambda _r, k=key: _CACHE.pop(k, None)), ev)
    return ev


def capacity_margins(robot: Robot, poses, bases, rws, with_bases: bool = True,
                     facets_only: bool = True, return_binding: bool = False):
    """Capacity margins (K,) of K configurations: ``poses`` (K, n_pose), ``bases`` (K, p, 3)
    or (p, 3) shared, ``rws`` (q, n) shared or (K, q, n) RWS vertices in the platform
    model's wrench components. Identical to
    ``capacity_margin(robot, config, rws, method="hsm").margin`` (``margin_cdpr`` with
    ``with_bases=False``) at every configuration."""
    return evaluator(robot, with_bases, facets_only).batch(poses, bases, rws, return_binding)


def capacity_margin_fast(robot: Robot, pose, bases, rws, with_bases: bool = True) -> float:
    """Capacity margin at one configuration through the cached compiled evaluator."""
    key = (id(robot), with_bases, True)
    hit = _CACHE.get(key)
    if hit is None or hit[0]() is not robot:
        return evaluator(robot, with_bases, True)(pose, bases, rws)
    return hit[1](pose, bases, rws)
