"""Which constraints conflict when the feasible set is empty.

By Farkas' lemma ``A lam <= b`` is empty exactly when some ``y >= 0`` has ``A^T y = 0`` and
``b^T y < 0``. A vertex of ``{y >= 0, A^T y = 0, b^T y = -1}`` has at most r + 1 non-zero
entries, and its support is an irreducible infeasible subsystem (Gleeson and Ryan, 1990):
the constraints named in the report.
"""

from __future__ import annotations

import numpy as np
from scipy.optimize import linprog


def conflicting_rows(A: np.ndarray, b: np.ndarray) -> list[int]:
    """Row indices of an irreducible infeasible subset of ``A lam <= b`` (empty if feasible).

    A (R, r), b (R,). Rows with a zero left-hand side and a negative right-hand side are
    infeasible alone and returned first.
    """
    R, r = A.shape
    scale = np.maximum(np.linalg.norm(A, axis=1), 1e-300)
    alone = np.where((np.linalg.norm(A, axis=1) == 0) & (b < 0))[0]
    if len(alone):
        return [int(alone[0])]
    An = A / scale[:, None]
    bn = b / scale
    A_eq = np.vstack([An.T, bn[None, :]])
    b_eq = np.zeros(r + 1)
    b_eq[-1] = -1.0
    res = linprog(np.ones(R), A_eq=A_eq, b_eq=b_eq, bounds=[(0, None)] * R, method="highs-ds")
    if res.status != 0:
        return []
    y = res.x
    return [int(k) for k in np.argsort(-y) if y[k] > 1e-9 * max(1.0, y.max())]
