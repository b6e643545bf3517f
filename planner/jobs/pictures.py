"""The pictures of a job's task (``OUT/task_<k>/``): the plan figure (``plan.png``), the
capacity margin over time (``margin.png``; over the path's states when the task was not
timed) and the viewer page (``viewer.html``, of the trajectory when exported, else of the
path); and the job's ``report.html`` (a table of the tasks linking to their viewers,
figures and files). All written atomically."""

from __future__ import annotations

import html
import logging
import os
from pathlib import Path

from planner.atomic import write_text_atomic

LOG = logging.getLogger("planner.jobs")


def task_pictures(scenario, path, tdir: Path, trajectory_json: str | None) -> list[str]:
    """Write plan.png, margin.png and viewer.html of one task into ``tdir``; returns their
    paths. ``scenario`` is the task's (start where it starts, its one way-point)."""
    from planner.viz.plan import plot_margin, plot_plan
    from planner.viz.scene import scene_of_file
    from planner.viz.viewer import write_viewer

    tdir = Path(tdir)
    plot_plan(scenario, path, tdir / "plan.png")
    traj = None
    if trajectory_json:
        from planner.exporters.reader import load_trajectory

        traj = load_trajectory(trajectory_json, scenario.robot)
    plot_margin(scenario, path, tdir / "margin.png", traj)
    write_viewer(scene_of_file(scenario, trajectory_json or tdir / "path.json"), tdir / "viewer.html")
    return [str(tdir / n) for n in ("plan.png", "margin.png", "viewer.html")]


def _rel(f: str, base: Path) -> str:
    try:
        return os.path.relpath(f, base)
    except ValueError:
        return f


def report_html(report, out_dir: Path) -> str:
    """The job report as a self-contained HTML page: one row per task (status, planner,
    planning time [s], duration [s], least margin [N], payload [kg]) with links, relative
    to ``out_dir``, to its viewer, figures and files, and the plan figures inline; before it the shift (:func:`_shift_html`)."""
    e = html.escape
    done = sum(t.status == "done" for t in report.tasks)
    rows = []
    figs = []
    for t in report.tasks:
        links = []
        for f in t.files:
            rel = _rel(f, out_dir)
            name = Path(f).name
            links.append(f'<a href="{e(rel)}">{e(name if name != "viewer.html" else "viewer (3-D)")}</a>')
        dur = "-" if t.duration is None else f"{t.duration:.2f}"
        mu = "-" if t.min_margin is None else f"{t.min_margin:.3f}"
        status = e(t.status) + (f"<br><small>{e(t.reason)}</small>" if t.reason else "")
        rows.append(f"<tr class='{e(t.status)}'><td>{e(t.label)}</td><td>{status}</td><td>{e(t.planner)}</td>"
                    f"<td class=n>{t.planning_time:.2f}</td><td class=n>{dur}</td><td class=n>{mu}</td>"
                    f"<td class=n>{t.payload:g}</td><td>{' · '.join(links) or '-'}</td></tr>")
        pics = [f for f in t.files if f.endswith(".png")]
        viewer = next((f for f in t.files if f.endswith("viewer.html")), None)
        if pics:
            imgs = "".join(f'<a href="{e(_rel(f, out_dir))}"><img src="{e(_rel(f, out_dir))}" alt="{e(Path(f).name)} of '
                           f'{e(t.label)}"></a>' for f in pics)
            open_viewer = f' · <a href="{e(_rel(viewer, out_dir))}">open the 3-D viewer</a>' if viewer else ""
            figs.append(f"<section><h3>{e(t.label)}{open_viewer}</h3>{imgs}</section>")
    return f"""<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>Job {e(report.job)}</title>
<style>
body {{ font: 14px/1.4 system-ui, sans-serif; margin: 1.5em; color: #222; }}
table {{ border-collapse: collapse; }} th, td {{ border: 1px solid #ccc; padding: 4px 8px; vertical-align: top; }}
th {{ background: #f2f2f2; }} td.n {{ text-align: right; font-variant-numeric: tabular-nums; }}
tr.unplanned td, tr.timing_failed td, tr.cancelled td {{ background: #fff3f3; }}
section img {{ max-width: 48%; margin: 4px; border: 1px solid #ddd; vertical-align: top; }}
</style></head><body>
<h1>Job {e(report.job)}</h1>
<p>From <code>{e(report.source)}</code>: {done} of {len(report.tasks)} tasks done in {report.wall_time:.1f} s.
Each task's viewer is a self-contained page (open it from disk, no network needed).</p>
{_shift_html(report, out_dir)}
<table><thead><tr><th>task</th><th>status</th><th>planner</th><th>planning [s]</th><th>duration [s]</th>
<th>least margin [N]</th><th>payload [kg]</th><th>viewer, figures and files</th></tr></thead>
<tbody>
{chr(10).join(rows)}
</tbody></table>
<h2>Figures</h2>
{chr(10).join(figs) or "<p>No task was planned.</p>"}
</body></html>
"""


def _shift_html(report, out_dir: Path) -> str:
    """The shift's part of the report page: makespan, the orders' sequence with its
    estimated and real duration beside the written order's estimate, the distance and idle
    time per base, and the timeline figure."""
    e = html.escape
    tl = report.timeline()
    parts = [f"<p>Makespan {tl['makespan']:.1f} s (the done tasks back to back).</p>"]
    sh = report.shift
    if sh is not None:
        parts.append(f"<p>Orders sequenced ({e(sh.status)}, {sh.solve_time:.2f} s): {e(' → '.join(sh.steps))}.</p>"
                     "<table><thead><tr><th>orders</th><th>estimated [s]</th><th>real [s]</th></tr></thead><tbody>"
                     f"<tr><td>chosen sequence</td><td class=n>{sh.estimate:.1f}</td>"
                     f"<td class=n>{tl['orders_duration']:.1f}</td></tr><tr><td>written order</td>"
                     f"<td class=n>{sh.written_estimate:.1f}</td><td class=n>-</td></tr></tbody></table>")
    rows = "".join(f"<tr><td>{e(n)}</td><td class=n>{d:.2f}</td><td class=n>{dr:.1f}</td><td class=n>{i:.1f}</td></tr>"
                   for n, d, dr, i in zip(report.base_names, tl["base_distance"], tl["base_driving"], tl["base_idle"]))
    parts.append("<table><thead><tr><th>base</th><th>driven [m]</th><th>driving [s]</th><th>idle [s]</th></tr>"
                 f"</thead><tbody>{rows}</tbody></table>")
    for f in report.figures:
        parts.append(f'<p><img style="max-width: 100%" src="{e(_rel(f, out_dir))}" alt="timeline of the shift"></p>')
    return "\n".join(parts)


def write_report_html(report, out_dir: Path) -> Path:
    """Write ``out_dir/report.html`` (:func:`report_html`)."""
    target = Path(out_dir) / "report.html"
    write_text_atomic(target, report_html(report, Path(out_dir)))
    return target


def timeline_figure(report, out_dir: Path) -> Path:
    """Write ``out_dir/timeline.png``, the shift's Gantt chart (:mod:`planner.viz.shift`)."""
    from planner.viz.shift import plot_timeline

    tl = report.timeline()
    rows = []
    for t, a, b in zip(report.tasks, tl["starts"], tl["ends"]):
        text = t.part or t.station or t.kind
        rows.append({"label": t.label, "kind": t.kind or "move", "status": t.status, "start": a, "end": b,
                     "text": text, "driving": t.base_intervals})
    title = (f"Job {report.job}: makespan {tl['makespan']:.1f} s, "
             f"{sum(t.status == 'done' for t in report.tasks)}/{len(report.tasks)} tasks done")
    return plot_timeline(title, rows, list(report.base_names), Path(out_dir) / "timeline.png")
