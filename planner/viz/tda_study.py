"""Figure of one case of the TDA study (:mod:`planner.studies.tda_study`): tensions and the
bases' normalised ZMP over time, for the classical CDPR and for the MCDPR."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

from planner.atomic import save_figure_atomic
from planner.viz import pyplot

if TYPE_CHECKING:
    from planner.studies.tda_study import CaseResult


def plot_case(res: CaseResult, path: Path) -> None:
    plt = pyplot()

    r = res.case.robot
    fig, axes = plt.subplots(2, 2, figsize=(12, 7), sharex=True)
    titles = {"cdpr": "cable limits only (classical CDPR)", "mcdpr": "MCDPR: limits + tipping + sliding"}
    for col, kind in enumerate(("cdpr", "mcdpr")):
        ax = axes[0, col]
        for i, c in enumerate(r.cables):
            ax.plot(res.time, res.tensions[kind][:, i], label=c.name, lw=1.2)
        lo, hi = r.cables[0].tension
        ax.axhline(lo, color="k", ls=":", lw=0.8)
        ax.axhline(hi, color="k", ls=":", lw=0.8)
        ax.set_title(f"tensions, {titles[kind]}", fontsize=10)
        ax.set_ylabel("tension [N]")
        ax.legend(fontsize=7, ncol=4, loc="best")
        ax = axes[1, col]
        ax.axhspan(0, 1, color="tab:green", alpha=0.08)
        for j, b in enumerate(r.bases):
            for a, (axis, ls) in enumerate((("x", "-"), ("y", "--"))):
                ax.plot(res.time, res.zmp[kind][:, j, a], ls=ls, lw=1.1, label=f"{b.name} {axis}",
                        color=f"C{j}")
        ax.axhline(0, color="k", lw=0.8)
        ax.axhline(1, color="k", lw=0.8)
        ax.set_ylabel("normalised ZMP")
        ax.set_xlabel("time [s]")
        ax.set_title(f"normalised ZMP (tips outside [0, 1]), {titles[kind]}", fontsize=10)
        ax.legend(fontsize=7, ncol=4, loc="best")
        for e in res.case.events:
            for row in (0, 1):
                axes[row, col].axvline(e, color="grey", lw=0.8, ls="-.")
    fig.suptitle(res.case.title)
    fig.tight_layout()
    save_figure_atomic(fig, Path(path), dpi=110)
    plt.close(fig)
