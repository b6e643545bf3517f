"""Benchmark figures (PNG, written atomically): box plots of planning time, path lengths
and capacity margin per planner, one panel per scenario (and time budget); the success
rate against the time budget; and the fraction of runs solved within a given planning
time (the empirical distribution of the successful runs' times at the largest budget)."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import numpy as np

from planner.atomic import save_figure_atomic
from planner.viz import pyplot


def _save(fig, path):
    return save_figure_atomic(fig, path, dpi=100)


def _grid(n_rows: int, n_cols: int, extra_height: float = 0.0):
    """Panels in constrained layout (no label overlaps; the figure legend below them)."""
    plt = pyplot()
    fig, axes = plt.subplots(n_rows, n_cols, figsize=(3.6 * n_cols + 0.6, 3.2 * n_rows + extra_height), squeeze=False,
                             layout="constrained")
    return plt, fig, axes


def box_plot(success: Callable[[dict], bool], records, scenarios, planners, times, field: str, label: str, target: Path,
             log: bool = False) -> Path:
    """Box plot of ``field`` over the successful runs, per planner; panels: rows time
    budgets, columns scenarios."""
    plt, fig, axes = _grid(len(times), len(scenarios), extra_height=0.6)
    for i, t in enumerate(times):
        for j, sc in enumerate(scenarios):
            ax = axes[i][j]
            data, names = [], []
            for p in planners:
                v = [r[field] for r in records if r["scenario"] == sc and r["planner"] == p
                     and r["time_budget"] == t and success(r) and r.get(field) is not None]
                data.append(v if v else [np.nan])
                names.append(f"{p}\n({len(v)})")
            bp = ax.boxplot(data, showfliers=True, patch_artist=True)
            for patch, p in zip(bp["boxes"], planners):
                patch.set_facecolor(_color(planners, p))
                patch.set_alpha(0.5)
            ax.set_xticks(range(1, len(names) + 1), names, rotation=45, ha="right", fontsize=7)
            ax.set_title(f"{sc}, {t:g} s", fontsize=9)
            if log and any(np.isfinite(np.asarray(d, dtype=float)).any() for d in data):
                ax.set_yscale("log")
            if j == 0:
                ax.set_ylabel(label)
    fig.suptitle(f"{label} per planner (successful runs; their count under each name), panels: scenario, "
                 "time budget", fontsize=10)
    _legend(fig, planners, boxes=True)
    out = _save(fig, target)
    plt.close(fig)
    return out


def _color(planners, p):
    return f"C{planners.index(p) % 10}"


def _legend(fig, planners, boxes: bool = False, extra=()) -> None:
    """The planners' colours (and what a box plot's marks mean, and ``extra`` handles)
    in one legend below the panels."""
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    handles = [Patch(color=_color(planners, p), label=p) for p in planners]
    if boxes:
        handles += [Patch(facecolor="0.85", edgecolor="k", label="box: quartiles"),
                    Line2D([], [], color="C1", label="median"),
                    Line2D([], [], color="k", label="whiskers: 1.5 x IQR"),
                    Line2D([], [], color="k", marker="o", mfc="none", ls="", label="outlier")]
    handles += list(extra)
    fig.legend(handles=handles, loc="outside lower center", ncol=min(len(handles), 8), fontsize=8, frameon=False)


def success_vs_budget(success: Callable[[dict], bool], records, scenarios, planners, times, target: Path) -> Path:
    """Success rate at each time budget run: grouped bars (one per planner) per budget,
    one panel per scenario; planners that cannot run on a scenario have no bar."""
    plt, fig, axes = _grid(1, len(scenarios), extra_height=0.5)
    ts = sorted(times)
    width = 0.8 / max(1, len(planners))
    for j, sc in enumerate(scenarios):
        ax = axes[0][j]
        for i, p in enumerate(planners):
            for k, t in enumerate(ts):
                rs = [r for r in records if r["scenario"] == sc and r["planner"] == p and r["time_budget"] == t
                      and r.get("status") != "unsupported"]
                if not rs:
                    continue
                rate = 100.0 * sum(success(r) for r in rs) / len(rs)
                x = k - 0.4 + width * (i + 0.5)
                ax.bar(x, max(rate, 0.8), width * 0.9, color=_color(planners, p))
        ax.set_xticks(range(len(ts)), [f"{t:g} s" for t in ts])
        ax.set_ylim(0, 105)
        ax.set_xlabel("time budget [s]", fontsize=8)
        ax.set_title(sc, fontsize=9)
        if j == 0:
            ax.set_ylabel("success rate [%]")
    fig.suptitle("Success rate against the time budget (per segment for OMPL planners, per run for the "
                 "scenario-level planners; a thin bar is 0 %, no bar: the planner cannot run there)", fontsize=10)
    _legend(fig, planners)
    out = _save(fig, target)
    plt.close(fig)
    return out


def solved_within(success: Callable[[dict], bool], records, scenarios, planners, times, target: Path) -> Path:
    """Fraction of runs (at the largest budget) solved within planning time t. For planners
    that stop at their first solution this is the success rate a total time limit of t
    would give (up to the way the budget splits over segments); optimizing planners use
    their whole budget, so their curve rises only at its end."""
    plt, fig, axes = _grid(1, len(scenarios), extra_height=0.5)
    t_max = max(times)
    for j, sc in enumerate(scenarios):
        ax = axes[0][j]
        lo = []
        for p in planners:
            rs = [r for r in records if r["scenario"] == sc and r["planner"] == p and r["time_budget"] == t_max
                  and r.get("status") != "unsupported"]
            if not rs:
                continue
            ok = np.sort([r["planning_time"] for r in rs if success(r)])
            end = max([r.get("planning_time") or 0.0 for r in rs] + [float(ok[-1]) if len(ok) else 0.0])
            if len(ok):
                lo.append(ok[0])
                x = np.r_[ok, end]
                y = 100.0 * np.r_[np.arange(1, len(ok) + 1), len(ok)] / len(rs)
                ax.step(x, y, where="post", color=_color(planners, p), lw=1.5)
            else:
                ax.plot([end], [0.0], "x", color=_color(planners, p))
        ax.set_xscale("log")
        ax.set_ylim(-3, 103)
        ax.set_xlabel("planning time t [s] (log)", fontsize=8)
        ax.set_title(f"{sc} (budget {t_max:g} s)", fontsize=9)
        ax.grid(alpha=0.3)
        if j == 0:
            ax.set_ylabel("runs solved within t [%]")
    from matplotlib.lines import Line2D

    fig.suptitle(f"Runs solved within a planning time t, at the largest budget ({t_max:g} s)", fontsize=10)
    _legend(fig, planners, extra=[Line2D([], [], color="0.3", marker="x", ls="",
                                         label="no run solved (at its longest planning time)")])
    out = _save(fig, target)
    plt.close(fig)
    return out


def write_figures(out, records, scenarios, planners, times, success: Callable[[dict], bool]) -> list[Path]:
    """The benchmark figures under ``out/figures``; ``success(record)`` says whether a run
    counts as solved (:func:`planner.bench.metrics.counts_as_solved`)."""
    d = Path(out) / "figures"
    return [
        box_plot(success, records, scenarios, planners, times, "planning_time", "planning time [s]", d / "time.png", log=True),
        box_plot(success, records, scenarios, planners, times, "platform_length", "platform path length [m]", d / "length_platform.png"),
        box_plot(success, records, scenarios, planners, times, "bases_length", "bases' path length [m]", d / "length_bases.png"),
        box_plot(success, records, scenarios, planners, times, "margin_min", "least capacity margin along the path [N]", d / "margin.png"),
        success_vs_budget(success, records, scenarios, planners, times, d / "success_vs_budget.png"),
        solved_within(success, records, scenarios, planners, times, d / "solved_within.png"),
    ]
