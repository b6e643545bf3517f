"""Base stability (thesis 3.1.2) as linear inequalities ``G t <= h`` in the cable tensions.

For base j with weight ``w_g = [0, 0, -m_j g]`` at its centre of mass ``g_j``, wheel contacts
``c_k`` (counter-clockwise) and cables i pulling its exit points ``a_i`` towards the platform
with force ``-u_i t_i``:

* tipping about edge k (Eq. 3.13-3.14), ``u_Ck`` the unit vector from c_k to c_{k+1}:
  ``sum_i u_Ck . ((c_k - a_i) x u_i) t_i <= m_j g cross2(u_Ck, g_j - c_k)``;
* sliding (Eq. 3.16-3.22): the contact resultant ``f = [0, 0, m_j g] + sum_i u_i t_i``,
  rotated into the base frame, lies in the pyramid ``[+-1, 0, -mu] f <= 0``,
  ``[0, +-1, -mu] f <= 0`` (omitted when the friction coefficient is infinite);
* no lift-off: ``f_z >= 0``.

Rows follow :attr:`planner.model.robot.Robot.constraint_labels`: the cable limits first
(``-t_i <= -t_min``, then ``t_i <= t_max``), then per base carrying cables its tipping,
sliding and lift-off rows. Each base row involves that base's cables only.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from planner.statics.frames import base_point


@njit(cache=True)
def constraint_count(ra) -> int:
    """Number of rows R of the full tension constraint system."""
    return constraint_count_of(ra.cable_base, ra.friction, ra.n_contacts, ra.base_has_cables)


@njit(cache=True)
def constraint_count_of(cable_base, friction, n_contacts, base_has_cables) -> int:
    """:func:`constraint_count` from the arrays it reads."""
    m = cable_base.shape[0]
    R = 2 * m
    for j in range(friction.shape[0]):
        if base_has_cables[j]:
            R += n_contacts[j] + 1
            if np.isfinite(friction[j]):
                R += 4
    return R


@njit(cache=True)
def tension_constraints(ra, bases: np.ndarray, a: np.ndarray, u: np.ndarray, with_bases: bool = True):
    """The system ``G t <= h``: G (R, m), h (R,).

    With ``with_bases=False`` only the 2m cable-limit rows are returned (classical CDPR).
    ``a`` (m, 3) exit points and ``u`` (m, 3) unit vectors from :func:`cable_geometry`.
    """
    return tension_constraints_of(ra.cable_base, ra.t_min, ra.t_max, ra.base_mass, ra.base_com, ra.friction,
                                  ra.contacts, ra.n_contacts, ra.base_has_cables, ra.gravity, bases, a, u,
                                  with_bases)


#: kinds of the constraint rows (:func:`row_kinds_of`)
CABLE_MIN, CABLE_MAX, TIPPING, SLIDING, LIFT_OFF = 0, 1, 2, 3, 4


@njit(cache=True)
def row_kinds_of(m, friction, n_contacts, base_has_cables):
    """Kind (R,) int64 of every constraint row, in the order of
    :attr:`planner.model.robot.Robot.constraint_labels`; it depends on the robot only."""
    R = constraint_count_of(np.zeros(m, dtype=np.int64), friction, n_contacts, base_has_cables)
    kinds = np.empty(R, dtype=np.int64)
    kinds[:m] = CABLE_MIN
    kinds[m:2 * m] = CABLE_MAX
    row = 2 * m
    for j in range(n_contacts.shape[0]):
        if not base_has_cables[j]:
            continue
        kinds[row:row + n_contacts[j]] = TIPPING
        row += n_contacts[j]
        if np.isfinite(friction[j]):
            kinds[row:row + 4] = SLIDING
            row += 4
        kinds[row] = LIFT_OFF
        row += 1
    return kinds


@njit(cache=True)
def layout_rows_of(t_min, t_max, base_mass, base_com, friction, contacts, n_contacts, base_has_cables,
                   gravity, bases, rows, h) -> None:
    """The part of the constraint rows that depends on the base layout alone, into ``rows``
    (R, 4) and ``h`` (R,): h of every row; for a tipping row the contact point c_k and the
    unit edge u_Ck in the world frame ``[ckx, cky, ex, ey]``; for a sliding row the face
    normal's horizontal part in the world frame and mu ``[wx, wy, mu, 0]``; zeros for the
    cable limits and the lift-off row. :func:`row_coefficient` completes a row for a cable."""
    m = t_min.shape[0]
    for i in range(m):
        rows[i, :] = 0.0
        rows[m + i, :] = 0.0
        h[i] = -t_min[i]
        h[m + i] = t_max[i]
    row = 2 * m
    g = gravity
    for j in range(base_mass.shape[0]):
        if not base_has_cables[j]:
            continue
        # base frame to world by scalars (no (3,) temporaries: this runs per base and edge
        # in every TDA call whose layout changed)
        x0, y0 = bases[j, 0], bases[j, 1]
        c, s = np.cos(bases[j, 2]), np.sin(bases[j, 2])
        W = base_mass[j] * g
        gx = x0 + c * base_com[j, 0] - s * base_com[j, 1]
        gy = y0 + s * base_com[j, 0] + c * base_com[j, 1]
        nc = n_contacts[j]
        # tipping about each footprint edge (contact points on the ground, z = 0)
        for k in range(nc):
            k1 = (k + 1) % nc
            ckx = x0 + c * contacts[j, k, 0] - s * contacts[j, k, 1]
            cky = y0 + s * contacts[j, k, 0] + c * contacts[j, k, 1]
            cnx = x0 + c * contacts[j, k1, 0] - s * contacts[j, k1, 1]
            cny = y0 + s * contacts[j, k1, 0] + c * contacts[j, k1, 1]
            ex, ey = cnx - ckx, cny - cky
            nrm = np.sqrt(ex * ex + ey * ey)
            ex /= nrm
            ey /= nrm
            rows[row, 0], rows[row, 1], rows[row, 2], rows[row, 3] = ckx, cky, ex, ey
            h[row] = W * (ex * (gy - cky) - ey * (gx - ckx))
            row += 1
        # sliding: friction pyramid faces (+-1, 0, -mu), (0, +-1, -mu) in the base frame,
        # their horizontal part rotated to the world frame
        mu = friction[j]
        if np.isfinite(mu):
            for face in range(4):
                lx = 1.0 if face == 0 else (-1.0 if face == 1 else 0.0)
                ly = 1.0 if face == 2 else (-1.0 if face == 3 else 0.0)
                rows[row, 0], rows[row, 1], rows[row, 2], rows[row, 3] = c * lx - s * ly, s * lx + c * ly, mu, 0.0
                h[row] = mu * W
                row += 1
        # no lift-off: -f_z <= 0
        rows[row, :] = 0.0
        h[row] = W
        row += 1


@njit(cache=True, inline="always")
def row_coefficient(kind, r0, r1, r2, r3, ax, ay, az, ux, uy, uz):
    """G entry of a base row (``kind``, its :func:`layout_rows_of` part ``r0..r3``) for a
    cable of that base with exit point ``a`` and unit vector ``u`` (towards its base):
    tipping ``u_Ck . ((c_k - a) x u)``, sliding ``[wx, wy, -mu] . u``, lift-off ``-u_z``."""
    if kind == TIPPING:
        dx, dy, dz = r0 - ax, r1 - ay, -az
        return r2 * (dy * uz - dz * uy) + r3 * (dz * ux - dx * uz)
    if kind == SLIDING:
        return r0 * ux + r1 * uy - r2 * uz
    return -uz


@njit(cache=True)
def tension_constraints_of(cable_base, t_min, t_max, base_mass, base_com, friction, contacts, n_contacts,
                           base_has_cables, gravity, bases, a, u, with_bases):
    """:func:`tension_constraints` from the arrays of :class:`planner.model.robot.RobotArrays`
    it reads (compiled callers pass them instead of the whole record)."""
    m = cable_base.shape[0]
    R = constraint_count_of(cable_base, friction, n_contacts, base_has_cables) if with_bases else 2 * m
    G = np.zeros((R, m))
    h = np.zeros(R)
    for i in range(m):
        G[i, i] = -1.0
        h[i] = -t_min[i]
        G[m + i, i] = 1.0
        h[m + i] = t_max[i]
    if not with_bases:
        return G, h
    rows = np.empty((R, 4))
    layout_rows_of(t_min, t_max, base_mass, base_com, friction, contacts, n_contacts, base_has_cables, gravity,
                   bases, rows, h)
    kinds = row_kinds_of(m, friction, n_contacts, base_has_cables)
    row = 2 * m
    for j in range(base_mass.shape[0]):
        if not base_has_cables[j]:
            continue
        rows_j = n_contacts[j] + (4 if np.isfinite(friction[j]) else 0) + 1
        for q in range(row, row + rows_j):
            for i in range(m):
                if cable_base[i] == j:
                    G[q, i] = row_coefficient(kinds[q], rows[q, 0], rows[q, 1], rows[q, 2], rows[q, 3],
                                              a[i, 0], a[i, 1], a[i, 2], u[i, 0], u[i, 1], u[i, 2])
        row += rows_j
    return G, h


@njit(cache=True)
def contact_resultants(ra, bases: np.ndarray, a: np.ndarray, u: np.ndarray, t: np.ndarray):
    """Ground contact resultant force F (p, 3) and moment M (p, 3) about the world origin
    (thesis Eq. 3.11, 3.21), for tensions ``t`` (m,)."""
    p = ra.base_mass.shape[0]
    F = np.zeros((p, 3))
    M = np.zeros((p, 3))
    for j in range(p):
        W = ra.base_mass[j] * ra.gravity
        gj = base_point(bases[j], ra.base_com[j])
        F[j, 2] = W
        # -g x w_g with w_g = (0, 0, -W)
        M[j, 0] = gj[1] * W
        M[j, 1] = -gj[0] * W
    for i in range(ra.cable_base.shape[0]):
        j = ra.cable_base[i]
        F[j] += u[i] * t[i]
        M[j, 0] += (a[i, 1] * u[i, 2] - a[i, 2] * u[i, 1]) * t[i]
        M[j, 1] += (a[i, 2] * u[i, 0] - a[i, 0] * u[i, 2]) * t[i]
        M[j, 2] += (a[i, 0] * u[i, 1] - a[i, 1] * u[i, 0]) * t[i]
    return F, M


def zmp_from_resultants(F: np.ndarray, M: np.ndarray) -> np.ndarray:
    """ZMP (p, 2) on the floor (Eq. 3.12) from contact resultants; NaN where F_z <= 0."""
    F = np.asarray(F)
    M = np.asarray(M)
    out = np.full((F.shape[0], 2), np.nan)
    ok = F[:, 2] > 1e-12
    out[ok, 0] = -M[ok, 1] / F[ok, 2]
    out[ok, 1] = M[ok, 0] / F[ok, 2]
    return out


def normalized_zmp(contacts: np.ndarray, zmp_local: np.ndarray) -> np.ndarray:
    """Normalised ZMP (2,) of a point in a convex CCW footprint (base frame).

    ``xi`` places the point along the footprint's chord parallel to the base x axis at the
    point's y (0 at one end, 1 at the other); ``eta`` along the chord parallel to y at the
    point's x. Beyond the footprint's extent the chord at the nearest extreme is used. Both
    are in [0, 1] exactly when the point lies in the footprint; for a rectangle they are the
    usual per-axis normalisation. NaN in (no contact force), NaN out.
    """
    q = np.asarray(zmp_local, dtype=float)
    if not np.all(np.isfinite(q)):
        return np.full(2, np.nan)
    P = np.asarray(contacts, dtype=float)
    out = np.empty(2)
    for axis in (0, 1):
        other = 1 - axis
        level = min(max(q[other], P[:, other].min()), P[:, other].max())
        lo, hi = _chord(P, other, level, axis)
        extent = P[:, axis].max() - P[:, axis].min()
        if hi - lo > 1e-9 * extent:
            out[axis] = (q[axis] - lo) / (hi - lo)
        else:  # the chord is a single vertex: inside only at that vertex
            d = q[axis] - lo
            out[axis] = 0.5 if d == 0 else (d / extent if d < 0 else 1.0 + d / extent)
    return out


def _chord(P: np.ndarray, level_axis: int, level: float, along: int) -> tuple[float, float]:
    """Extent along ``along`` of the convex polygon P cut at ``P[:, level_axis] == level``."""
    vals = []
    n = len(P)
    for k in range(n):
        p0, p1 = P[k], P[(k + 1) % n]
        d0, d1 = p0[level_axis] - level, p1[level_axis] - level
        if d0 == 0.0:
            vals.append(p0[along])
        if d0 * d1 < 0:
            s = d0 / (d0 - d1)
            vals.append(p0[along] + s * (p1[along] - p0[along]))
    return min(vals), max(vals)
