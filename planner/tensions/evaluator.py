"""The compiled TDA of one robot: one call per configuration, or a batch in parallel.

:class:`TdaEvaluator` holds the robot's arrays in the form :func:`planner.tensions.fused.
tda_kernel` takes them, so a call passes only the configuration. ``ev(config, payload,
external)`` returns the same :class:`~planner.tensions.result.TensionDistribution` as the general
path (:func:`planner.tensions.distribute.distribute_tensions` on the statics' matrices): the
same feasibility, conflicts and degeneracy, tensions to round-off; only ``lam``,
``nullspace`` and ``vertices`` are expressed in another (equally orthonormal) null-space
basis. Where the kernel leaves a case to the general path (an empty polygon, r >= 3) the
evaluator runs that path, so every call gets a complete answer.
"""

from __future__ import annotations

import os
import weakref

import numpy as np

from planner.errors import InputError, RankDeficientError
from planner.model.config import Configuration
from planner.model.robot import Robot
from planner.statics.geometry import kernel_array
from planner.tensions.fused import FEASIBLE, GENERAL, INFEASIBLE, RANK, layout, tda_batch_kernel, tda_kernel
from planner.tensions.result import TensionDistribution, distribution

_METHOD = {0: "exact", 1: "interval", 2: "polygon"}


class TdaEvaluator:
    """Compiled TDA of ``robot`` (r <= 2; for r >= 3 every call takes the general path)."""

    def __init__(self, robot: Robot):
        ra = robot.arrays
        self.robot = robot
        self.fast = robot.r <= 2
        self.method = _METHOD.get(robot.r, "polytope")
        self.labels = robot.constraint_labels
        self.cable_labels = robot.constraint_labels[: 2 * robot.m]
        self.n_pose = len(robot.platform.model.pose_coords)
        self._robot_args = (ra.model_code, ra.wrench_rows, ra.cable_base, ra.exit_local, ra.anchor_local,
                            ra.t_min, ra.t_max, ra.base_mass, ra.base_com, ra.friction, ra.contacts,
                            ra.n_contacts, ra.base_has_cables, float(ra.gravity))
        self._com = np.ascontiguousarray(robot.platform.com, dtype=np.float64)
        self._mass = float(robot.platform.mass)
        self._no_external = np.zeros(6)
        self._m, self._r = robot.m, robot.r
        self._offsets = {}
        for with_bases, R in ((True, len(robot.constraint_labels)), (False, 2 * robot.m)):
            lay = layout(robot.m, R, robot.r)
            self._offsets[with_bases] = (lay["t"][0], lay["slack"][0], R, lay["lam"][0], lay["tP"][0],
                                         lay["N"][0], lay["V"][0], lay["size"][0])

    def __call__(self, config: Configuration, payload: float = 0.0, external: np.ndarray | None = None,
                 base_conditions: bool = True) -> TensionDistribution:
        """The TDA at ``config`` for the weight of platform and ``payload`` [kg] plus the
        ``external`` wrench (6,) [N, N m] on the platform (world frame, moments about the
        platform origin)."""
        if not payload >= 0:
            raise InputError("payload", "", f"must be a number >= 0 kg, got {payload}")
        if not self.fast:
            return self._general(config, payload, external, base_conditions)
        ext = self._no_external if external is None else kernel_array(external)
        o_t, o_s, R, o_l, o_tP, o_N, o_v, size = self._offsets[base_conditions]
        out = np.empty(size)
        # a Configuration's arrays go in as they are (read-only, which the kernel is
        # compiled for: a copy would cost more than the arithmetic)
        status, degenerate, nv, nc, c0, c1 = tda_kernel(
            *self._robot_args, self._com, self._mass + payload, ext, _as_given(config.platform),
            _as_given(config.bases), base_conditions, out)
        labels = self.labels if base_conditions else self.cable_labels
        m, r = self._m, self._r
        tP = out[o_tP:o_tP + m]
        N = out[o_N:o_N + m * r].reshape(m, r)
        if status == FEASIBLE:
            return distribution(True, out[o_t:o_t + m], out[o_s:o_s + R], labels, (), self.method,
                                bool(degenerate), out[o_l:o_l + r], tP, N, out[o_v:o_v + nv * r].reshape(nv, r))
        if status == INFEASIBLE:
            rows = (c0,) if nc == 1 else (c0, c1)
            return distribution(False, None, None, labels, tuple(labels[k] for k in rows),
                                self.method, False, None, tP, N, None)
        return self._general(config, payload, external, base_conditions)

    def _general(self, config, payload, external, base_conditions) -> TensionDistribution:
        from planner.tensions.distribute import general_tension_distribution

        return general_tension_distribution(self.robot, config, payload, external, base_conditions)

    def batch(self, poses: np.ndarray, bases: np.ndarray, wrenches: np.ndarray,
              base_conditions: bool = True) -> tuple[np.ndarray, np.ndarray]:
        """Tensions (K, m) [N] (NaN where no tensions exist or W is rank deficient) and a
        feasibility mask (K,) for ``poses`` (K, n_pose), ``bases`` (K, p, 3) and required
        wrenches ``wrenches`` (K, n) in the platform model's components (they may include
        inertial terms), on all numba threads."""
        poses = kernel_array(poses)
        bases = kernel_array(bases)
        wrenches = kernel_array(wrenches)
        K = poses.shape[0]
        if bases.ndim == 2:
            bases = np.ascontiguousarray(np.broadcast_to(bases, (K, *bases.shape)))
        T = np.full((K, self.robot.m), np.nan)
        status = np.full(K, GENERAL, dtype=np.int64)
        if self.fast and K:
            tda_batch_kernel(*self._robot_args, poses, bases, wrenches, base_conditions,
                             4 * max(1, os.cpu_count() or 1), T, status)
        for k in np.flatnonzero(status == GENERAL):
            td = self._general_from_wrench(poses[k], bases[k], wrenches[k], base_conditions)
            if td is not None and td.feasible:
                T[k] = td.tensions
                status[k] = FEASIBLE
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


def _as_given(a) -> np.ndarray:
    """``a`` itself when it is a C-contiguous float64 array (read-only or not), else a copy."""
    if type(a) is np.ndarray and a.dtype == np.float64 and a.flags.c_contiguous:
        return a
    return np.array(a, dtype=np.float64)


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
