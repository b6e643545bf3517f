"""A shift's timeline (Gantt chart): one row of task bars (coloured by kind, labelled with
the part or station; a task done in place is a tick, a task not done a red tick where it
would have run) and one row
per base with the intervals it drives; times [s] from the shift's start."""

from __future__ import annotations

from pathlib import Path

from planner.atomic import save_figure_atomic
from planner.viz import pyplot

COLOURS = {"pick": "#3b7dd8", "place": "#2ca02c", "move": "#9a9a9a"}


def plot_timeline(title: str, tasks: list[dict], base_names: list[str], out: Path) -> Path:
    """Write the timeline PNG to ``out``. ``tasks``: per task ``label``, ``kind``,
    ``status``, ``start`` and ``end`` [s], ``text`` (what the bar says) and ``driving`` (per
    base, [[t0, t1], ...] [s] from the task's start)."""
    plt = pyplot()
    rows = ["tasks", *base_names]
    fig, ax = plt.subplots(figsize=(11, 1.2 + 0.5 * len(rows)))
    end = max([t["end"] for t in tasks] + [1.0])
    for t in tasks:
        if t["status"] != "done":
            ax.plot([t["start"]] * 2, [-0.4, 0.4], color="#d62728", lw=2)
            ax.text(t["start"], 0.45, "x", color="#d62728", ha="center", va="bottom", fontsize=7)
            continue
        width = t["end"] - t["start"]
        if width <= 0:  # done in place: a tick
            ax.plot([t["start"]] * 2, [-0.35, 0.35], color=COLOURS.get(t["kind"], "#999"), lw=3)
            continue
        ax.barh(0, width, left=t["start"], height=0.7, color=COLOURS.get(t["kind"], "#999"), edgecolor="white")
        if width > 0.04 * end:
            ax.text(t["start"] + width / 2, 0, t["text"], ha="center", va="center", fontsize=7, color="white",
                    clip_on=True)
        for j, spans in enumerate(t.get("driving") or []):
            for a, b in spans:
                ax.barh(1 + j, b - a, left=t["start"] + a, height=0.5, color="#555")
    ax.set_yticks(range(len(rows)), rows)
    ax.invert_yaxis()
    ax.set_xlim(0, end * 1.01)
    ax.set_xlabel("time from the shift's start [s]")
    ax.set_title(title, fontsize=10, loc="left")
    handles = [plt.Rectangle((0, 0), 1, 1, color=c) for c in COLOURS.values()]
    ax.legend(handles + [plt.Rectangle((0, 0), 1, 1, color="#555")], [*COLOURS, "base drives"],
              loc="lower right", bbox_to_anchor=(1.0, 1.0), fontsize=7, ncol=4, frameon=False)
    ax.grid(axis="x", alpha=0.3)
    fig.tight_layout()
    try:
        return save_figure_atomic(fig, out, dpi=110)
    finally:
        plt.close(fig)
