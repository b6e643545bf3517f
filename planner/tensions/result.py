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


class _FromBuffer:
    """A field of a :class:`BufferedDistribution` made on first access from the kernel's
    buffer and then kept in the instance (a non-data descriptor: the instance's value, once
    there, is read directly; the dataclass' own ``__init__``, as in ``dataclasses.replace``,
    sets it like any field)."""

    def __init__(self, make):
        self.make = make
        self.name = make.__name__

    def __get__(self, obj, owner=None):
        if obj is None:
            return self
        value = self.make(obj.__dict__["_buffer"], obj.__dict__["_layout"])
        obj.__dict__[self.name] = value
        return value


def _field(make):
    return _FromBuffer(make)


class BufferedDistribution(TensionDistribution):
    """A feasible :class:`TensionDistribution` of the compiled TDA: the kernel wrote every
    array into one buffer, and each field but ``feasible`` and ``conflicts`` (the same for
    every feasible answer) is made on first access from the buffer (six array views cost
    as much as the kernel; most callers read the tensions only). ``_layout`` = (offsets of
    t, slack, lam, t_P, N, the vertices, m, r, offset of the info block, R, labels, method).
    """

    feasible = True
    conflicts = ()

    @_field
    def tensions(buf, lay):
        return buf[lay[0]:lay[0] + lay[6]]

    @_field
    def slack(buf, lay):
        return buf[lay[1]:lay[1] + lay[9]]

    @_field
    def lam(buf, lay):
        return buf[lay[2]:lay[2] + lay[7]]

    @_field
    def particular(buf, lay):
        return buf[lay[3]:lay[3] + lay[6]]

    @_field
    def nullspace(buf, lay):
        m, r = lay[6], lay[7]
        return buf[lay[4]:lay[4] + m * r].reshape(m, r)

    @_field
    def vertices(buf, lay):
        r, nv = lay[7], int(buf[lay[8]])
        return buf[lay[5]:lay[5] + nv * r].reshape(nv, r)

    @_field
    def degenerate(buf, lay):
        return bool(buf[lay[8] + 1] != 0.0)

    @_field
    def labels(buf, lay):
        return lay[10]

    @_field
    def method(buf, lay):
        return lay[11]


def distribution(feasible, tensions, slack, labels, conflicts, method, degenerate, lam, particular,
                 nullspace, vertices) -> TensionDistribution:
    """A :class:`TensionDistribution` built without the dataclass' field-by-field frozen
    ``__init__`` (a third of a compiled TDA call); the same object, for the compiled path."""
    td = object.__new__(TensionDistribution)
    td.__dict__.update(feasible=feasible, tensions=tensions, slack=slack, labels=labels, conflicts=conflicts,
                       method=method, degenerate=degenerate, lam=lam, particular=particular,
                       nullspace=nullspace, vertices=vertices)
    return td
