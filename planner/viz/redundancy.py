"""Figures of thesis 6.2: the feasible and unfeasible time sets (Fig. 6.3a), the Pareto
front in the objective space (Fig. 6.3b) and efficiency maps (Figs. 6.4-6.7). Each figure
is written atomically (a temporary file beside it, then ``os.replace``)."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from planner.atomic import save_figure_atomic
from planner.viz import pyplot

if TYPE_CHECKING:
    from planner.redundancy.maps import EfficiencyMap
    from planner.redundancy.study import RedundancyResult


def save_figure(fig, path):
    return save_figure_atomic(fig, path, format="png", dpi=130, bbox_inches="tight")


def _edges(v: np.ndarray) -> np.ndarray:
    step = float(np.min(np.diff(v))) if len(v) > 1 else 1.0
    return np.concatenate([v - step / 2, [v[-1] + step / 2]])


def plot_time_sets(res: RedundancyResult, chosen: list[tuple[int, int]], path: Path) -> None:
    """Fig. 6.3a: feasible (green) and unfeasible (grey) pairs (t_1, t_2), the transition
    curve (smallest feasible t_2 for each t_1), the Pareto set (blue) and the chosen points
    (red, labelled P1, P2, ...)."""
    plt = pyplot()
    from matplotlib.colors import ListedColormap

    fig, ax = plt.subplots(figsize=(6.4, 5.2))
    ax.pcolormesh(_edges(res.t1), _edges(res.t2), res.feasible.T.astype(float),
                  cmap=ListedColormap(["#d9d9d9", "#b7e4b0"]), vmin=0, vmax=1, shading="flat")
    tc_t1, tc_t2 = [], []
    for a in range(len(res.t1)):
        ok = np.where(res.feasible[a])[0]
        if len(ok):
            tc_t1.append(res.t1[a])
            tc_t2.append(res.t2[ok[0]])
    if tc_t1:
        ax.step(tc_t1, tc_t2, where="mid", color="k", lw=1.2, label="transition curve")
    if len(res.pareto):
        ax.plot(res.t1[res.pareto[:, 0]], res.t2[res.pareto[:, 1]], "o", color="tab:blue", ms=4,
                label=f"Pareto set ({len(res.pareto)})")
    for q, (a, b) in enumerate(chosen):
        ax.plot(res.t1[a], res.t2[b], "o", color="red", ms=7, label="chosen time sets (P1, P2, ...)" if q == 0 else None)
        ax.annotate(f"P{q + 1}", (res.t1[a], res.t2[b]), textcoords="offset points", xytext=(-20, -4), color="red")
    ax.set_xlabel("$t_1$ [s]")
    ax.set_ylabel("$t_2$ [s]")
    ax.set_title("feasible (green) and unfeasible (grey) time sets")
    from matplotlib.patches import Patch

    handles, _ = ax.get_legend_handles_labels()
    handles = [Patch(facecolor="#b7e4b0", label="feasible time set"),
               Patch(facecolor="#d9d9d9", label="unfeasible time set")] + handles
    ax.legend(handles=handles, loc="upper left", fontsize=8)
    save_figure(fig, path)
    plt.close(fig)


def plot_front(res: RedundancyResult, chosen: list[tuple[int, int]], path: Path) -> None:
    """Fig. 6.3b: every feasible pair in the objective space (green), the Pareto front
    (blue) and the chosen points (red)."""
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(6.4, 4.8))
    f1 = res.f1()
    feas = res.feasible
    ax.plot(f1[feas], res.f2[feas], ".", color="tab:green", ms=3, label=f"feasible ({int(feas.sum())})")
    if len(res.pareto):
        a, b = res.pareto[:, 0], res.pareto[:, 1]
        ax.plot(f1[a, b], res.f2[a, b], "o-", color="tab:blue", ms=4, lw=1, label=f"Pareto front ({len(a)})")
    for q, (a, b) in enumerate(chosen):
        ax.plot(f1[a, b], res.f2[a, b], "o", color="red", ms=7)
        ax.annotate(f"P{q + 1}", (f1[a, b], res.f2[a, b]), textcoords="offset points", xytext=(4, -12), color="red")
    ax.set_xlabel("$f_1 = t_1 + t_2$ [s]")
    ax.set_ylabel("$f_2$ (Eq. 6.2) [kg N]")
    ax.set_title("objective space")
    if ax.get_legend_handles_labels()[0]:
        ax.legend(loc="lower right", fontsize=8)
    save_figure(fig, path)
    plt.close(fig)


def plot_efficiency_map(m: EfficiencyMap, beta: np.ndarray, k1: int, label: str, path: Path) -> None:
    """Figs. 6.4-6.7: mu over path point number and rho_2 (white where a constraint fails),
    the schedule beta in red."""
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(7.0, 4.6))
    k2 = m.mu.shape[0]
    vals = np.where(m.feasible, m.mu, np.nan)
    pts = np.arange(1, k2 + 1, dtype=float)
    pc = ax.pcolormesh(_edges(pts), _edges(m.rho), vals.T, cmap="viridis", shading="flat")
    fig.colorbar(pc, ax=ax, label=r"$\mu$ [N, N m]")
    ax.plot(pts, beta, color="red", lw=2, label=r"schedule $\beta$")
    ax.axvline(k1 + 0.5, color="k", ls="--", lw=0.8)
    ax.set_xlabel("path point number $k_0$")
    ax.set_ylabel(r"$\rho_2$ [m]")
    ax.set_title(f"{label}: $t_1$ = {m.t1:g} s, $t_2$ = {m.t2:g} s")
    ax.set_xlim(0.5, k2 + 0.5)
    ax.legend(loc="lower right", fontsize=8)
    save_figure(fig, path)
    plt.close(fig)
