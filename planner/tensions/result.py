"""The outcome of a tension distribution: feasible tensions or the constraints in conflict."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class TensionDistribution:
    """Result of the TDA at one configuration.

    Attributes
    ----------
    feasible: whether some tensions satisfy W t = w and every constraint.
    tensions: (m,) tensions [N] in cable file order, or None when infeasible.
    slack: (R,) h - G t per constraint (>= 0 where it holds), or None.
    labels: (R,) constraint names, see ``Robot.constraint_labels``.
    conflicts: names of a smallest set of constraints that cannot hold together (an
        irreducible infeasible subsystem), empty when feasible.
    method: ``interval`` (r = 1), ``polygon`` (r = 2), ``polytope`` (r >= 3) or ``exact``
        (r = 0, the unique solution W^-1 w).
    degenerate: the feasible set has no interior in lambda-space (a point or a lower
        dimensional face); its centroid is then the vertex average and need not be
        continuous along a trajectory.
    lam: (r,) lambda coordinates of the solution; ``particular`` (m,) the minimum-norm
        solution W^+ w; ``nullspace`` (m, r) orthonormal basis N, so t = particular + N lam.
    vertices: (k, r) vertices of the feasible set in lambda-space (CCW for r = 2).
    """

    feasible: bool
    tensions: np.ndarray | None
    slack: np.ndarray | None
    labels: tuple[str, ...]
    conflicts: tuple[str, ...]
    method: str
    degenerate: bool
    lam: np.ndarray | None
    particular: np.ndarray
    nullspace: np.ndarray
    vertices: np.ndarray | None

    def slack_by_name(self) -> dict[str, float]:
        if self.slack is None:
            return {}
        return {k: float(v) for k, v in zip(self.labels, self.slack)}


def distribution(feasible, tensions, slack, labels, conflicts, method, degenerate, lam, particular,
                 nullspace, vertices) -> TensionDistribution:
    """A :class:`TensionDistribution` built without the dataclass' field-by-field frozen
    ``__init__`` (a third of a compiled TDA call); the same object, for the compiled path."""
    td = object.__new__(TensionDistribution)
    td.__dict__.update(feasible=feasible, tensions=tensions, slack=slack, labels=labels, conflicts=conflicts,
                       method=method, degenerate=degenerate, lam=lam, particular=particular,
                       nullspace=nullspace, vertices=vertices)
    return td
