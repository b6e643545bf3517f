"""Solve the 6.2 study, check the Pareto schedules, and write the results (figures, JSON,
CSV, a short Markdown summary) into one directory, each file atomically."""

from __future__ import annotations

import csv
import io
import json
import time
from pathlib import Path

import numpy as np

from planner.atomic import write_text_atomic
from planner.formats import REDUNDANCY_SUMMARY
from planner.redundancy.maps import efficiency_map
from planner.redundancy.pareto import pick_spread
from planner.redundancy.schedule import H_TARGET, N_SUB_MAX
from planner.redundancy.study import REASONS, RedundancyResult, solve
from planner.redundancy.task import RedundancyTask
from planner.redundancy.verify import check_schedule

#: thesis figure numbers of the efficiency maps of the chosen points P1..P4
MAP_FIGURES = ("6_4", "6_5", "6_6", "6_7")


def _num(x) -> float | None:
    x = float(x)
    return x if np.isfinite(x) else None


def transition_curve(res: RedundancyResult) -> list[dict]:
    """Smallest feasible t_2 for each t_1 that has one."""
    out = []
    for a, t1 in enumerate(res.t1):
        ok = np.where(res.feasible[a])[0]
        if len(ok):
            out.append({"t1": float(t1), "t2_min": float(res.t2[ok[0]])})
    return out


def run_study(task: RedundancyTask, t1_values, t2_values, out: str | Path, count: int = 4,
              h_target: float = H_TARGET, n_max: int = N_SUB_MAX, map_step: float = 0.01,
              check: str = "chosen", reference: bool = False, figures: bool = True,
              scenario_name: str = "", progress=None) -> dict:
    """Solve, check and write everything into ``out``; returns the summary dict.

    ``check``: ``"all"`` computes nu (twist margin) along every Pareto schedule,
    ``"chosen"`` only along the ``count`` chosen ones (every Pareto schedule still gets
    the other checks: mu, cable rates with the actual base velocity, lengths, bounds,
    collisions); ``reference`` also recomputes mu along the chosen schedules with the
    reference HSM (slow)."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    res = solve(task, t1_values, t2_values, h_target, n_max, progress)
    front = res.front()
    chosen_idx = pick_spread([p["f1"] for p in front], [p["f2"] for p in front], count)
    chosen = [tuple(int(v) for v in res.pareto[i]) for i in chosen_idx]
    t0 = time.perf_counter()
    checks = []
    for q, p in enumerate(front):
        is_chosen = q in chosen_idx
        c = check_schedule(task, p["t1"], p["t2"], p["beta"], reference=reference and is_chosen,
                           twists=check == "all" or is_chosen, collisions=True)
        checks.append(c)
    check_s = time.perf_counter() - t0
    t0 = time.perf_counter()
    maps = [efficiency_map(task, front[i]["t1"], front[i]["t2"], map_step) for i in chosen_idx]
    map_s = time.perf_counter() - t0
    rows = []
    for q, (p, c) in enumerate(zip(front, checks)):
        label = f"P{chosen_idx.index(q) + 1}" if q in chosen_idx else ""
        rows.append({
            "label": label, "t1": p["t1"], "t2": p["t2"], "f1": p["f1"], "f2": p["f2"],
            "f2_checked": c.f2, "min_mu": _num(np.min(c.mu)),
            "min_nu": _num(np.nanmin(c.nu)) if np.any(np.isfinite(c.nu)) else None,
            "max_rho_dot": float(np.max(np.abs(c.rho_dot))), "max_cable_rate": float(np.max(c.cable_rate)),
            "rho_at_pick": float(p["beta"][task.k1 - 1]), "rho_end": float(p["beta"][-1]),
            "constraints_ok": c.ok, "violations": c.violations,
            "contact_points": sorted({k for k, _ in c.contacts}),
            "contacts": sorted({s for _, s in c.contacts}),
        })
    feas = res.feasible
    counts = {REASONS[k]: int((res.reason == k).sum()) for k in REASONS}
    fastest = rows[0] if rows else None
    best = max(rows, key=lambda r: r["f2"]) if rows else None
    lo, hi = task.rho_bounds
    summary = {
        **REDUNDANCY_SUMMARY.stamp(),
        "scenario": scenario_name or task.source,
        "robot": task.robot.name,
        "task": {
            "waypoints": task.waypoints.tolist(), "masses_kg": task.masses.tolist(),
            "k1": task.k1, "k2": task.k2, "rho_bounds_m": [float(lo), float(hi)],
            "rho_speed_m_s": task.rho_speed, "cable_speed_m_s": [c.speed for c in task.robot.cables],
            "tension_N": [list(map(float, c.tension)) for c in task.robot.cables][0],
            "t_max_s": task.t_max.tolist(),
            "rws_box": None if task.rws_box is None else task.rws_box.tolist(),
            "time_law": "quintic rest-to-rest per segment, points uniform in time",
        },
        "grid": {"t1": [float(res.t1[0]), float(res.t1[-1]), len(res.t1)],
                 "t2": [float(res.t2[0]), float(res.t2[-1]), len(res.t2)],
                 "rho_h_target_m": h_target, "n_sub_max": n_max, "map_rho_step_m": map_step},
        "pairs": int(feas.size), "feasible_pairs": int(feas.sum()), "reasons": counts,
        "min_feasible_t1": _num(res.t1[np.any(feas, axis=1)].min()) if feas.any() else None,
        "min_feasible_t2": _num(res.t2[np.any(feas, axis=0)].min()) if feas.any() else None,
        "transition_curve": transition_curve(res),
        "pareto_size": len(rows),
        "pareto_with_largest_t1": int(sum(1 for r in rows if r["t1"] == float(res.t1.max()))),
        "fastest": fastest and {k: fastest[k] for k in ("t1", "t2", "f1", "f2")},
        "best_f2": best and {k: best[k] for k in ("t1", "t2", "f1", "f2")},
        "chosen": [{"label": f"P{q + 1}", **{k: rows[i][k] for k in ("t1", "t2", "f1", "f2", "min_mu", "min_nu")}}
                   for q, i in enumerate(chosen_idx)],
        "all_pareto_constraints_ok": all(r["constraints_ok"] for r in rows),
        "pareto_with_contacts": int(sum(1 for r in rows if r["contact_points"])),
        "twist_margins_checked": check,
        "cells_evaluated": res.cells,
        "seconds": {"solve": res.seconds, "checks": check_s, "maps": map_s},
    }
    front_json = [{**r, "beta": front[q]["beta"].tolist(), "mu": [_num(v) for v in checks[q].mu],
                   "nu": [_num(v) for v in checks[q].nu]} for q, r in enumerate(rows)]
    write_text_atomic(out / "pareto_front.json", json.dumps(front_json, indent=1))
    buf = io.StringIO()
    cols = ["label", "t1", "t2", "f1", "f2", "min_mu", "min_nu", "max_rho_dot", "max_cable_rate",
            "rho_at_pick", "rho_end", "constraints_ok", "contact_points"]
    w = csv.writer(buf)
    w.writerow(cols)
    for r in rows:
        w.writerow([len(r["contact_points"]) if k == "contact_points" else r[k] for k in cols])
    write_text_atomic(out / "pareto_front.csv", buf.getvalue())
    grid_json = {"t1": res.t1.tolist(), "t2": res.t2.tolist(),
                 "f2": [[_num(v) for v in row] for row in res.f2], "reason": res.reason.tolist(),
                 "reasons": {int(k): v for k, v in REASONS.items()}}
    write_text_atomic(out / "time_sets.json", json.dumps(grid_json))
    if figures:
        from planner.viz.redundancy import plot_efficiency_map, plot_front, plot_time_sets

        plot_time_sets(res, chosen, out / "fig6_3a_time_sets.png")
        plot_front(res, chosen, out / "fig6_3b_pareto_front.png")
        for q, (m, i) in enumerate(zip(maps, chosen_idx)):
            fig = MAP_FIGURES[q] if q < len(MAP_FIGURES) else f"extra_{q + 1}"
            plot_efficiency_map(m, front[i]["beta"], task.k1, f"P{q + 1}", out / f"fig{fig}_efficiency_P{q + 1}.png")
    write_text_atomic(out / "summary.json", json.dumps(summary, indent=1))
    write_text_atomic(out / "summary.md", markdown(summary))
    return summary


def markdown(s: dict) -> str:
    """A short Markdown rendering of the summary."""
    t = s["task"]
    lines = [
        f"# One degree of kinematic redundancy (thesis 6.2): {s['robot']}, {s['scenario']}",
        "",
        f"Masses {t['masses_kg']} kg, k1 = {t['k1']}, k2 = {t['k2']}, rho_2 in {t['rho_bounds_m']} m, "
        f"|rho_2 dot| <= {t['rho_speed_m_s']} m/s, cable speeds <= {max(t['cable_speed_m_s'])} m/s, "
        f"tensions {t['tension_N']} N, RWS box {t['rws_box']}; {t['time_law']}.",
        f"Path P0 -> P1 -> P2: {t['waypoints']}.",
        "",
        f"- grid: t1 {s['grid']['t1']}, t2 {s['grid']['t2']} (first, last, count); "
        f"{s['feasible_pairs']} of {s['pairs']} pairs feasible; {s['reasons']}",
        f"- smallest feasible t1 {s['min_feasible_t1']} s, smallest feasible t2 {s['min_feasible_t2']} s",
        f"- Pareto front: {s['pareto_size']} points, {s['pareto_with_largest_t1']} of them at the largest t1; "
        f"fastest {s['fastest']}, best f2 {s['best_f2']}",
        f"- every Pareto schedule satisfies the constraints (independent check): {s['all_pareto_constraints_ok']} "
        f"(twist margins checked along: {s['twist_margins_checked']} schedules)",
        f"- Pareto schedules with cable-cable or other contacts (not a 6.2 constraint): {s['pareto_with_contacts']}",
        f"- {s['cells_evaluated']} cells evaluated; seconds {s['seconds']}",
        "",
        "| point | t1 [s] | t2 [s] | f1 [s] | f2 | min mu | min nu |",
        "|---|---:|---:|---:|---:|---:|---:|",
    ]
    for c in s["chosen"]:
        nu = "-" if c["min_nu"] is None else f"{c['min_nu']:.3f}"
        lines.append(f"| {c['label']} | {c['t1']:g} | {c['t2']:g} | {c['f1']:g} | {c['f2']:.3f} | {c['min_mu']:.3f} | {nu} |")
    return "\n".join(lines) + "\n"
