"""Speed of the timing layer and the figures of results/timing/.

    python scripts/bench_timing.py [--repeat N] [--out results/timing]

Measures (medians over --repeat runs, this machine):

1. toppra on a MoPICK path of 100 way-points: the transcription path of mopick_test
   (thesis 6.4; results/transcription/path_mopick_test.json) resampled to 100 states along a
   cubic spline. Its 11 path coordinates (platform x, y, z and four base x, y with the yaw
   held) drive 16 actuated joints (4 cables, 4 x base x, y, yaw), 12 of which move. Timed:
   one toppra solve of that 100-way-point path as one smooth piece (constraint setup and
   reachability analysis), the same with the dense re-check and grid refinement, and the
   whole diff-drive trajectory (headings aligned: the path splits into rest-to-rest pieces).
2. ruckig: one state-to-state segment (15 configuration coordinates, phase synchronised)
   by ``Ruckig.calculate``; one online ``Ruckig.update``.
3. export of a 60 s trajectory at 100 Hz (the RRTConnect path of mopick_test, toppra,
   slowed down to 60 s): sampling with the TDA tensions and margins at every sample, then
   the CSV, JSON and ROS YAML writers.

It also times, verifies and exports the mopick_test paths (RRTConnect seed 1 and the
transcription path) with the three methods and writes their figures and a summary.
Outputs (atomic): OUT/bench.json, OUT/bench.md, OUT/summary.json, OUT/<path>_<method>.png.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import shutil
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from planner.atomic import write_text_atomic  # noqa: E402
from planner.planning.path import Path as PlanPath, PathState, load_path  # noqa: E402
from planner.scenario import load_scenario  # noqa: E402
from planner.timing.limits import default_limits  # noqa: E402


def median_time(f, repeat: int) -> tuple[float, object]:
    ts, out = [], None
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = f()
        ts.append(time.perf_counter() - t0)
    return float(np.median(ts)), out


def hundred_waypoints(sc) -> PlanPath:
    from scipy.interpolate import CubicSpline

    src = load_path(ROOT / "results/transcription/path_mopick_test.json")
    P = np.array([s.platform for s in src.states])
    B = np.array([s.bases for s in src.states])
    u, uu = np.linspace(0, 1, len(P)), np.linspace(0, 1, 100)
    P2 = CubicSpline(u, P)(uu)
    B2 = CubicSpline(u, B.reshape(len(B), -1))(uu).reshape(100, sc.robot.p, 3)
    states = [PathState(P2[k], B2[k], 1.0, "", 0) for k in range(100)]
    return PlanPath(src.robot, src.scenario, "resampled-transcription", None, 0.0, states=states)


def bench_toppra(sc, repeat: int) -> dict:
    from planner.timing.geometric import build_geometric_path
    from planner.timing.toppra_param import grid_for, moving_joints, solve_piece, solve_refined, toppra_trajectory

    lim = default_limits(sc.robot)
    path = hundred_waypoints(sc)
    one = build_geometric_path(sc, path, validate=False, align_heading=False)
    assert len(one.pieces) == 1
    pc = one.pieces[0]
    solve_piece(sc.robot, pc, lim)  # warm up
    t_solve, tp = median_time(lambda: solve_piece(sc.robot, pc, lim), repeat)
    t_ref, tp2 = median_time(lambda: solve_refined(sc.robot, pc, lim, sc.payloads()), repeat)
    aligned = build_geometric_path(sc, path, validate=False)
    t_all, (traj, rep) = median_time(lambda: toppra_trajectory(aligned, lim, sc.payloads()), max(1, repeat // 4))
    grid = grid_for(pc)
    return {"waypoints": 100, "path_coordinates": 11, "joints": sc.robot.m + 3 * sc.robot.p,
            "moving_joints": int(moving_joints(sc.robot, pc, grid).sum()), "grid_points": len(grid),
            "solve_median_s": t_solve, "solve_duration_s": tp.duration,
            "refined_median_s": t_ref, "refined_grid_points": len(tp2.grid), "refined_duration_s": tp2.duration,
            "diff_drive_pieces": len(aligned.pieces), "diff_drive_median_s": t_all,
            "diff_drive_duration_s": traj.duration, "diff_drive_report": rep.to_dict()}


def bench_ruckig(sc, repeat: int) -> dict:
    from ruckig import InputParameter, OutputParameter, Ruckig, Synchronization, Trajectory

    from planner.planning.multi_segment import plan_scenario
    from planner.timing.joint_space import pack
    from planner.timing.ruckig_param import sigma_limits

    lim = default_limits(sc.robot)
    p = plan_scenario(sc, "RRTConnect", 10, seed=1)
    X = [pack(np.asarray(s.platform)[None], np.asarray(s.bases)[None])[0] for s in p.states]
    d = len(X[0])
    otg = Ruckig(d)
    inp = InputParameter(d)
    sl = sigma_limits(sc.robot, lim, X[1], X[2])
    D = np.abs(X[2] - X[1])
    scale = np.where(D > 1e-12, D, 1.0)
    inp.current_position, inp.target_position = X[1].tolist(), X[2].tolist()
    inp.max_velocity, inp.max_acceleration, inp.max_jerk = ((v * scale).tolist() for v in (sl.v, sl.a, sl.j))
    inp.synchronization = Synchronization.Phase
    traj = Trajectory(d)
    n = 2000 * max(1, repeat // 5)
    ts = []
    for _ in range(n):
        t0 = time.perf_counter()
        otg.calculate(inp, traj)
        ts.append(time.perf_counter() - t0)
    online = Ruckig(d, 0.01)
    out = OutputParameter(d)
    ts_u = []
    for _ in range(n):
        t0 = time.perf_counter()
        res = online.update(inp, out)
        ts_u.append(time.perf_counter() - t0)
        out.pass_to_input(inp)
        if res.name == "Finished":
            inp.current_position = X[1].tolist()
            inp.current_velocity = [0.0] * d
            inp.current_acceleration = [0.0] * d
    return {"dofs": d, "calculations": n, "calculate_median_us": 1e6 * float(np.median(ts)),
            "calculate_p99_us": 1e6 * float(np.percentile(ts, 99)), "segment_duration_s": traj.duration,
            "update_median_us": 1e6 * float(np.median(ts_u))}


def bench_export(sc, repeat: int) -> dict:
    from planner.exporters.writers import csv_text, json_text, ros_yaml_text, write_all
    from planner.planning.multi_segment import plan_scenario
    from planner.timing import time_path
    from planner.timing.samples import sample_trajectory

    p = plan_scenario(sc, "RRTConnect", 10, seed=1)
    traj, rep, _ = time_path(sc, p, "toppra", duration=60.0)
    sample_trajectory(sc, traj, 100.0)
    tmp = Path(tempfile.mkdtemp())
    try:
        def full():
            s = sample_trajectory(sc, traj, 100.0)
            write_all(sc.robot, s, {"bench": True}, tmp)
            return s

        t_full, s = median_time(full, repeat)
        t_sample, _ = median_time(lambda: sample_trajectory(sc, traj, 100.0), repeat)
        t_csv, _ = median_time(lambda: csv_text(sc.robot, s), repeat)
        t_json, _ = median_time(lambda: json_text(sc.robot, s, {}), repeat)
        t_yaml, _ = median_time(lambda: ros_yaml_text(sc.robot, s), repeat)
        sizes = {f.suffix: f.stat().st_size for f in tmp.iterdir()}
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    return {"duration_s": traj.duration, "rate_hz": 100.0, "samples": len(s), "tda_feasible": bool(s.tda_feasible.all()),
            "total_median_s": t_full, "sampling_with_tda_s": t_sample, "csv_s": t_csv, "json_s": t_json,
            "yaml_s": t_yaml, "bytes": sizes}


def examples(out: Path) -> dict:
    from planner.viz.trajectory import plot_trajectory
    from planner.planning.multi_segment import plan_scenario
    from planner.pipeline import time_and_export

    sc = load_scenario("mopick_test")
    paths = {"rrt": plan_scenario(sc, "RRTConnect", 10, seed=1),
             "transcription": load_path(ROOT / "results/transcription/path_mopick_test.json")}
    summary = {}
    tmp = Path(tempfile.mkdtemp())
    try:
        for pname, path in paths.items():
            for method in ("cubic", "toppra", "ruckig"):
                rep = time_and_export(sc, path, method, tmp / f"{pname}_{method}")
                # the export went to a temporary directory: keep its machine path out of the results
                row = {"ok": rep.ok, "message": rep.message.replace(str(tmp), "<tmp>"), "timing": rep.timing.to_dict(),
                       "verification": {"passed": rep.verification.ok, "checked": rep.verification.checked,
                                        "worst": rep.verification.worst,
                                        "violations": rep.verification.lines(10)},
                       "samples": rep.samples, "export_time_s": rep.export_time, "geometric": rep.geometric}
                if rep.ok:
                    row["figure"] = str(plot_trajectory(sc, rep.files["json"], out / f"{pname}_{method}.png").name)
                summary[f"{pname}_{method}"] = row
                print(f"  {pname:13s} {method:6s} {rep.message[:150]}", flush=True)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    return summary


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=10)
    ap.add_argument("--out", default=str(ROOT / "results" / "timing"))
    ap.add_argument("--no-examples", action="store_true", help="skip the example exports and figures")
    args = ap.parse_args(argv)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    sc = load_scenario("mopick_test")
    res = {"command": "python scripts/bench_timing.py " + " ".join(argv if argv is not None else sys.argv[1:]),
           "environment": {"python": platform.python_version(), "machine": platform.machine(),
                           "cpus": os.cpu_count(), "load_average": list(os.getloadavg())}}
    print("toppra ...", flush=True)
    res["toppra"] = bench_toppra(sc, args.repeat)
    print("ruckig ...", flush=True)
    res["ruckig"] = bench_ruckig(sc, args.repeat)
    print("export ...", flush=True)
    res["export"] = bench_export(sc, max(3, args.repeat // 3))
    write_text_atomic(out / "bench.json", json.dumps(res, indent=1))
    t, r, e = res["toppra"], res["ruckig"], res["export"]
    md = [
        "# Timing layer speed", "", f"`{res['command']}` (load average {res['environment']['load_average'][0]:.2f} "
        f"on {res['environment']['cpus']} cores)", "",
        "| measurement | target | measured |", "|---|---|---|",
        f"| toppra, MoPICK path of 100 way-points (11 path coordinates, {t['joints']} joints, {t['moving_joints']} moving; "
        f"{t['grid_points']} grid points), one solve | <= 50 ms | {1e3 * t['solve_median_s']:.1f} ms |",
        f"| same with the dense re-check and grid refinement ({t['refined_grid_points']} grid points) | - | "
        f"{1e3 * t['refined_median_s']:.1f} ms |",
        f"| same path with diff-drive headings ({t['diff_drive_pieces']} rest-to-rest pieces), whole trajectory | - | "
        f"{1e3 * t['diff_drive_median_s']:.0f} ms |",
        f"| ruckig state-to-state segment, {r['dofs']} DoFs, calculate | microseconds | {r['calculate_median_us']:.1f} us "
        f"(p99 {r['calculate_p99_us']:.1f} us) |",
        f"| ruckig online update | - | {r['update_median_us']:.2f} us |",
        f"| export of a {e['duration_s']:.0f} s trajectory at {e['rate_hz']:.0f} Hz ({e['samples']} samples), TDA "
        f"included, CSV + JSON + YAML | < 1 s | {e['total_median_s']:.3f} s |",
        f"| of which sampling with TDA and margins / CSV / JSON / YAML | - | {e['sampling_with_tda_s']:.3f} / "
        f"{e['csv_s']:.3f} / {e['json_s']:.3f} / {e['yaml_s']:.3f} s |", "",
        f"toppra trajectory durations: one smooth piece {t['solve_duration_s']:.2f} s; with diff-drive headings "
        f"{t['diff_drive_duration_s']:.2f} s.", ""]
    if not args.no_examples:
        print("examples ...", flush=True)
        summary = examples(out)
        write_text_atomic(out / "summary.json", json.dumps(summary, indent=1))
        md += ["## mopick_test paths timed, verified and exported (100 Hz)", "",
               "| path | method | duration [s] | pieces | max velocity / limit | max acceleration / limit | "
               "max jerk / limit | verified | figure |", "|---|---|---|---|---|---|---|---|---|"]
        for key, row in summary.items():
            tm = row["timing"]
            pname, method = key.rsplit("_", 1)
            jerk = f"{tm['jerk']['ratio']:.3f}" if tm["jerk"] else "-"
            md.append(f"| {pname} | {method} | {tm['duration']:.2f} | {tm['pieces']} | {tm['velocity']['ratio']:.4f} "
                      f"({tm['velocity']['joint']}) | {tm['acceleration']['ratio']:.4f} ({tm['acceleration']['joint']}) | "
                      f"{jerk} | {'yes' if row['verification']['passed'] else 'NO'} ({row['verification']['checked']} points) | "
                      f"{row.get('figure', '-')} |")
    write_text_atomic(out / "bench.md", "\n".join(md) + "\n")
    print("\n".join(md))
    return 0


if __name__ == "__main__":
    sys.exit(main())
