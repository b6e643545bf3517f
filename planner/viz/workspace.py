"""Figure of a wrench-feasible workspace map (thesis 4.2,
:class:`planner.wrench.workspace.WorkspaceMap`)."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from planner.atomic import save_figure_atomic
from planner.viz import pyplot

if TYPE_CHECKING:
    from planner.wrench.workspace import WorkspaceMap


def plot_workspace(ws: WorkspaceMap, path: str | Path, title: str | None = None) -> None:
    """Colour map of mu where the MCDPR is wrench-feasible, grey where only the classical
    CDPR is (lost to tipping or sliding), white where neither; bases drawn when the axes are
    floor coordinates."""
    plt = pyplot()
    from matplotlib.colors import ListedColormap

    v0, v1 = ws.values
    fig, ax = plt.subplots(figsize=(7, 6.2), layout="constrained")
    lost = np.where(ws.lost_to_bases, 1.0, np.nan)
    ax.pcolormesh(v0, v1, lost, cmap=ListedColormap(["0.7"]), shading="auto")
    feas = np.where(ws.feasible, ws.margin, np.nan)
    pc = ax.pcolormesh(v0, v1, feas, cmap="viridis", shading="auto")
    fig.colorbar(pc, ax=ax, label="capacity margin mu [N] (MCDPR: cables and bases)")
    from matplotlib.patches import Patch

    handles = [Patch(facecolor="0.7", label="lost to base tipping / sliding (CDPR feasible)"),
               Patch(facecolor="white", edgecolor="0.5", label="infeasible for both")]
    if set(ws.axes) <= {"x", "y"} and ws.axes[0] == "x":
        handles.append(ax.plot(ws.bases[:, 0], ws.bases[:, 1], "rs", ms=8, label="bases")[0])
    fig.legend(handles=handles, loc="outside lower center", ncol=len(handles), fontsize=7, frameon=False)

    def unit(c: str) -> str:
        return f"{c} [m]" if c in ("x", "y", "z") else f"{c} [rad]"
    ax.set_xlabel(unit(ws.axes[0]))
    ax.set_ylabel(unit(ws.axes[1]))
    n_f, n_l = int(ws.feasible.sum()), int(ws.lost_to_bases.sum())
    ax.set_title(title or f"{ws.robot.name}: wrench-feasible workspace\n"
                 f"coloured: MCDPR feasible ({n_f} points); grey: lost to tipping/sliding ({n_l} points)",
                 fontsize=10)
    ax.set_aspect("equal", adjustable="box")
    save_figure_atomic(fig, Path(path), dpi=110)
    plt.close(fig)
