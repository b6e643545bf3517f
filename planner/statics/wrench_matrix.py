"""Wrench matrix W (n, m) mapping cable tensions to the wrench on the platform (Eq. 3.3-3.8)."""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True)
def wrench_matrix_full(b: np.ndarray, u: np.ndarray, pos: np.ndarray) -> np.ndarray:
    """(6, m): column i is [u_i; (b_i - pos) x u_i], moments about the platform origin ``pos``."""
    m = u.shape[0]
    W = np.empty((6, m))
    for i in range(m):
        rx, ry, rz = b[i, 0] - pos[0], b[i, 1] - pos[1], b[i, 2] - pos[2]
        ux, uy, uz = u[i, 0], u[i, 1], u[i, 2]
        W[0, i] = ux
        W[1, i] = uy
        W[2, i] = uz
        W[3, i] = ry * uz - rz * uy
        W[4, i] = rz * ux - rx * uz
        W[5, i] = rx * uy - ry * ux
    return W


@njit(cache=True)
def select_rows(W6: np.ndarray, rows: np.ndarray) -> np.ndarray:
    """Keep the platform model's wrench rows: (len(rows), m)."""
    out = np.empty((rows.shape[0], W6.shape[1]))
    for k in range(rows.shape[0]):
        for i in range(W6.shape[1]):  # not ``out[k] = W6[rows[k]]``: see cable_geometry_of
            out[k, i] = W6[rows[k], i]
    return out
