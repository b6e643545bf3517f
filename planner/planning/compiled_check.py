"""The validity check of one OMPL state vector in a single compiled call.

A full check composed in Python (vector -> Configuration -> bounds -> lengths -> margin ->
broad phase) costs about 13 microseconds of glue on MoPICK: each compiled helper unboxes
its arguments again and the state passes through several Python objects.
:func:`classify_vector` maps the flat coordinate vector to the base layout, checks the
bounds and then runs :func:`planner.planning.validity.classify_config` in the same call;
only FCL's narrow phase (when the compiled broad phase cannot decide) and, for robots off
the evaluator's zonotope path, the margin are left to Python. The answer equals
``smap.in_bounds(v) and checker(smap.vector_to_config(v))`` (tests compare both).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from planner.model.config import Configuration
from planner.planning.state_space import StateSpaceMap, bases_of_vector, in_bounds_kernel
from planner.planning.validity import DEFINITE_FAILURES, OUT_OF_BOUNDS, VALID, ValidityChecker, classify_config


@njit(cache=True)
def classify_vector(v, low, high, floor, relative, ix, iy, kinds, offs, yaws, origins, dirs, fixed_bases,
                    n_pose, bases, model_code, cable_base, exit_local, anchor_local, lmin, lmax,
                    zono, wrench_rows, cab, rowtab, row_cnt, subsets, rws, facets_only, margin_min,
                    base_reach, base_height, base_exact, platform_reach, platform_exact, cable_r,
                    exit_trim, anchor_trim, crossable, obstacles, shapes, grid, d_min) -> int:
    """Code of the state vector ``v`` (dim,) (codes of :mod:`planner.planning.validity`,
    plus OUT_OF_BOUNDS); ``bases`` (p, 3) receives its layout. The arguments are
    :meth:`StateSpaceMap.kernel_args`, ``bases``, then :attr:`ValidityChecker.kernel_args`."""
    bases_of_vector(v, relative, ix, iy, kinds, offs, yaws, origins, dirs, fixed_bases, bases)
    if relative:
        if not in_bounds_kernel(v, low, high, bases, floor):
            return OUT_OF_BOUNDS
    elif not in_bounds_kernel(v, low, high, bases[:0], floor):
        return OUT_OF_BOUNDS
    return classify_config(v[:n_pose], bases, model_code, cable_base, exit_local, anchor_local, lmin, lmax,
                           zono, wrench_rows, cab, rowtab, row_cnt, subsets, rws, facets_only, margin_min,
                           base_reach, base_height, base_exact, platform_reach, platform_exact, cable_r,
                           exit_trim, anchor_trim, crossable, obstacles, shapes, grid, d_min)[0]


class CompiledCheck:
    """``check(state)`` / ``check.vector(v)`` -> bool for states of ``smap``. Counts full
    checks (states within the bounds) in ``checker.checks`` as the checker does."""

    def __init__(self, smap: StateSpaceMap, checker: ValidityChecker):
        self.smap, self.checker = smap, checker
        self._bases = np.empty((checker.robot.p, 3))
        self._args = (*smap.kernel_args(), self._bases, *checker.kernel_args)

    def vector(self, v: np.ndarray) -> bool:
        """Validity of the flat coordinate vector ``v`` (dim,)."""
        code = classify_vector(v, *self._args)
        if code == OUT_OF_BOUNDS:
            return False
        self.checker.checks += 1
        if code == VALID:
            return True
        if code in DEFINITE_FAILURES:
            return False
        return self.checker.resolve(code, Configuration(v[: self.smap.n_pose].copy(), self._bases.copy()))

    def __call__(self, state) -> bool:
        return self.vector(self.smap.vector(state))
