"""Violations found by the verifier, grouped into time intervals."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Violation:
    """``kind`` (velocity, acceleration, cable_length, tension, equilibrium, zmp, sliding,
    lift_off, wrench, margin, collision, nonholonomic, x_only, consistency), ``item`` (joint, base,
    cable or contact pair), the interval ``t_start``..``t_end`` [s] where it holds, the
    worst ``value`` against ``limit`` at ``t_worst``, and a ``detail``."""

    kind: str
    item: str
    t_start: float
    t_end: float
    t_worst: float
    value: float
    limit: float
    detail: str = ""

    def __str__(self) -> str:
        span = f"t = {self.t_start:.3f} s" if self.t_end - self.t_start < 1e-9 else \
            f"t = {self.t_start:.3f}-{self.t_end:.3f} s"
        if not np.isfinite(self.limit):  # a yes/no check (collisions): no value to compare
            vl = ""
        else:
            vl = f": {self.value:.6g} (limit {self.limit:.6g}, worst at {self.t_worst:.3f} s)"
        return f"{span} {self.kind} {self.item}{vl}{(' - ' + self.detail) if self.detail else ''}"

    def to_dict(self) -> dict:
        def f(x):
            return float(x) if np.isfinite(x) else None
        return {"kind": self.kind, "item": self.item, "t_start": self.t_start, "t_end": self.t_end,
                "t_worst": self.t_worst, "value": f(self.value), "limit": f(self.limit), "detail": self.detail}


def group(kind: str, items: list[str], t: np.ndarray, bad: np.ndarray, value: np.ndarray, limit,
          detail: str = "", worst: str = "max") -> list[Violation]:
    """Violations from a (K, J) mask ``bad`` over times t (K,) and items: one per run of
    consecutive bad samples of an item, with the worst (largest, or smallest with
    ``worst="min"``) value of the run; ``limit`` scalar, (J,) or (K, J)."""
    bad = np.asarray(bad, dtype=bool)
    value = np.asarray(value, dtype=float)
    lim = np.asarray(limit, dtype=float)
    if bad.ndim == 1:  # one item: (K,) arrays
        bad, value = bad[:, None], value.reshape(-1, 1)
        lim = lim.reshape(-1, 1) if lim.ndim == 1 else lim
    elif lim.ndim == 1:
        lim = lim[None, :]
    value = value.reshape(bad.shape)
    lim = np.broadcast_to(lim, bad.shape)
    out = []
    for j in range(bad.shape[1]):
        idx = np.where(bad[:, j])[0]
        if len(idx) == 0:
            continue
        breaks = np.where(np.diff(idx) > 1)[0]
        starts = np.r_[idx[0], idx[breaks + 1]]
        ends = np.r_[idx[breaks], idx[-1]]
        for a, b in zip(starts, ends):
            seg = value[a:b + 1, j]
            k = a + int(np.nanargmax(seg) if worst == "max" else np.nanargmin(seg)) if np.any(np.isfinite(seg)) else a
            out.append(Violation(kind, items[j], float(t[a]), float(t[b]), float(t[k]), float(value[k, j]),
                                 float(lim[k, j]), detail))
    return out
