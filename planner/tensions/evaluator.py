"""The compiled TDA of one robot: one call per configuration, or a batch in parallel.

:class:`TdaEvaluator` holds the robot's tables in the form :func:`planner.tensions.fused.
tda_single` takes them (two flat arrays), so a call passes only the configuration, and
calls the compiled function's entry point directly (numba's dispatcher would type every
argument on every call: the arguments' types are fixed here). ``ev(config, payload,
external)`` returns the same :class:`~planner.tensions.result.TensionDistribution` as the
general path (:func:`planner.tensions.distribute.distribute_tensions` on the statics'
matrices): the same feasibility, conflicts and degeneracy, tensions to round-off; only
``lam``, ``nullspace`` and ``vertices`` are expressed in another (equally orthonormal)
null-space basis. A feasible answer is a :class:`~planner.tensions.result.
BufferedDistribution`, whose arrays are views of the kernel's output buffer made on first
access. Where the kernel leaves a case to the general path (an empty polygon, r >= 3) the
evaluator runs that path, so every call gets a complete answer.
"""

from __future__ import annotations

import weakref

import numba
import numpy as np

from planner.errors import InputError, RankDeficientError
from planner.model.config import Configuration
from planner.model.robot import Robot
from planner.statics.geometry import kernel_array
from planner.tensions.fused import (BAD_SHAPE, FEASIBLE, GENERAL, INFEASIBLE, RANK, layout, robot_tables, tda_batch,
                                    tda_single)
from planner.tensions.result import BufferedDistribution, TensionDistribution, distribution

_METHOD = {0: "exact", 1: "interval", 2: "polygon"}
_F64 = np.dtype(np.float64)
_new = object.__new__


def _kernel_array(a, ndim: int, what: str) -> np.ndarray:
    """``a`` as a float64 array of ``ndim`` dimensions (any strides), or InputError."""
    a = np.asarray(a, dtype=np.float64)
    if a.ndim != ndim:
        raise InputError("configuration", what, f"expected an array of {ndim} dimension(s), got shape {a.shape}")
    return a


_ENTRY: list = []  # tda_single's compiled entry point, once found
_ND = np.ndarray


def _entry_point():
    """The compiled entry point of :func:`tda_single` (compiled, or loaded from numba's
    cache), for the pose, bases and external wrench as read-only float64 arrays of any
    strides. It unboxes its arguments without typing them, so every call must pass
    arrays of these dtypes and dimensions (writeable ones are laid out the same)."""
    if not _ENTRY:
        from numba import types

        def ro(ndim):
            return types.Array(types.float64, ndim, "A", readonly=True)

        sig = (types.Array(types.float64, 1, "C"), types.Array(types.int64, 1, "C"), ro(1), ro(2), types.float64,
               ro(1), types.boolean, types.Array(types.float64, 1, "C"))
        tda_single.compile(sig)
        _ENTRY.append(tda_single.overloads[sig].entry_point)
    return _ENTRY[0]


class TdaEvaluator:
    """Compiled TDA of ``robot`` (r <= 2; for r >= 3 every call takes the general path)."""

    def __init__(self, robot: Robot):
        self.robot = robot
        self.fast = robot.r <= 2
        self.method = _METHOD.get(robot.r, "polytope")
        self.labels = robot.constraint_labels
        self.cable_labels = robot.constraint_labels[: 2 * robot.m]
        self.n_pose = len(robot.platform.model.pose_coords)
        self._rf, self._ri = robot_tables(robot)
        self._mass = float(robot.platform.mass)
        self._no_external = np.zeros(6)
        self._m, self._r = robot.m, robot.r
        self._per_rows = {}
        for with_bases, R in ((True, len(robot.constraint_labels)), (False, 2 * robot.m)):
            lay = layout(robot.m, R, robot.r)
            labels = self.labels if with_bases else self.cable_labels
            # BufferedDistribution's layout and the buffer size
            self._per_rows[with_bases] = (
                (lay["t"][0], lay["slack"][0], lay["lam"][0], lay["tP"][0], lay["N"][0], lay["V"][0], robot.m,
                 robot.r, lay["info"][0], R, labels, self.method), lay["size"][0])
        self._call = None

    def __call__(self, config: Configuration, payload: float = 0.0, external: np.ndarray | None = None,
                 base_conditions: bool = True) -> TensionDistribution:
        """The TDA at ``config`` for the weight of platform and ``payload`` [kg] plus the
        ``external`` wrench (6,) [N, N m] on the platform (world frame, moments about the
        platform origin)."""
        if not payload >= 0:
            raise InputError("payload", "", f"must be a number >= 0 kg, got {payload}")
        if not self.fast:
            return self._general(config, payload, external, base_conditions)
        pose = config.platform
        if pose.__class__ is not _ND or pose.dtype is not _F64 or pose.ndim != 1:
            pose = _kernel_array(pose, 1, "platform")
        bases = config.bases
        if bases.__class__ is not _ND or bases.dtype is not _F64 or bases.ndim != 2:
            bases = _kernel_array(bases, 2, "bases")
        if external is None:
            ext = self._no_external
        else:
            ext = _kernel_array(external, 1, "external")
        bc = base_conditions is True or bool(base_conditions)
        lay, size = self._per_rows[bc]
        out = np.empty(size)
        call = self._call
        if call is None:
            call = self._call = _entry_point()
        status = call(self._rf, self._ri, pose, bases, self._mass + payload, ext, bc, out)
        if status == FEASIBLE:
            td = _new(BufferedDistribution)
            d = td.__dict__
            d["_buffer"] = out
            d["_layout"] = lay
            return td
        if status == INFEASIBLE:
            o = lay[8]
            nc = int(out[o + 2])
            rows = (int(out[o + 3]),) if nc == 1 else (int(out[o + 3]), int(out[o + 4]))
            m, r, labels = self._m, self._r, lay[10]
            return distribution(False, None, None, labels, tuple(labels[k] for k in rows), self.method, False, None,
                                out[lay[3]:lay[3] + m].copy(), out[lay[4]:lay[4] + m * r].reshape(m, r).copy(), None)
        if status == BAD_SHAPE:
            raise InputError("configuration", "", f"expected a platform pose of {self.n_pose} numbers, "
                             f"{self.robot.p} bases [x, y, yaw] and an external wrench of 6; got shapes "
                             f"{pose.shape}, {bases.shape} and {ext.shape}")
        return self._general(config, payload, external, base_conditions)

    def _general(self, config, payload, external, base_conditions) -> TensionDistribution:
        from planner.tensions.distribute import general_tension_distribution

        return general_tension_distribution(self.robot, config, payload, external, base_conditions)

    def batch(self, poses: np.ndarray, bases: np.ndarray, wrenches: np.ndarray,
              base_conditions: bool = True) -> tuple[np.ndarray, np.ndarray]:
        """Tensions (K, m) [N] (NaN where no tensions exist or W is rank deficient) and a
        feasibility mask (K,) for ``poses`` (K, n_pose), ``bases`` (K, p, 3) or (p, 3)
        shared and required wrenches ``wrenches`` (K, n) in the platform model's components
        (they may include inertial terms), on all numba threads."""
        poses = kernel_array(poses)
        bases = kernel_array(bases)
        wrenches = kernel_array(wrenches)
        K = poses.shape[0]
        if bases.ndim == 2:
            bases = np.ascontiguousarray(np.broadcast_to(bases, (K, *bases.shape)))
        T = np.empty((K, self.robot.m))
        status = np.full(K, GENERAL, dtype=np.int64)
        if self.fast and K:
            tda_batch(self._rf, self._ri, poses, bases, wrenches, bool(base_conditions),
                      4 * max(1, numba.get_num_threads()), T, status)
        else:
            T.fill(np.nan)
        for k in np.flatnonzero(status == GENERAL):
            td = self._general_from_wrench(poses[k], bases[k], wrenches[k], base_conditions)
            if td is not None and td.feasible:
                T[k] = td.tensions
                status[k] = FEASIBLE
            else:
                T[k] = np.nan
        return T, status == FEASIBLE

    def _general_from_wrench(self, pose, bases, w, base_conditions) -> TensionDistribution | None:
        from planner.statics.snapshot import statics_at
        from planner.tensions.distribute import distribute_tensions

        s = statics_at(self.robot, Configuration(pose, bases), with_bases=base_conditions)
        ra = self.robot.arrays
        try:
            return distribute_tensions(s.W, w, s.G, s.h, ra.t_min, ra.t_max,
                                       self.labels if base_conditions else self.cable_labels)
        except RankDeficientError:
            return None


_CACHE: dict[int, tuple[weakref.ref, TdaEvaluator]] = {}


def tda_evaluator(robot: Robot) -> TdaEvaluator:
    """The cached :class:`TdaEvaluator` of ``robot`` (built on first use)."""
    hit = _CACHE.get(id(robot))
    if hit is not None and hit[0]() is robot:
        return hit[1]
    ev = TdaEvaluator(robot)
    key = id(robot)
    _CACHE[key] = (weakref.ref(robot, lambda _r, k=key, cache=_CACHE: cache.pop(k, None)), ev)
    return ev


__all__ = ["TdaEvaluator", "tda_evaluator", "RANK"]
