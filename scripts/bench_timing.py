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
   the CSV, JSON and ROS YAML writers and the rosbag2 bag (``write_all``, the default export).
4. the same export at 100 Hz and at 1 kHz (60,001 samples; issue 18: at most 1 s) for this
   checkout and for a baseline revision (``--baseline REF``, default 849b4f2, the export
   before issue 18; ``none`` to skip), each in its own process running the same code
   (:data:`EXPORT_RUN`: warm-up, then ``--export-repeat`` timed runs), alternating between
   the two so that both see the same machine load. The baseline runs from ``git archive REF``
   extracted into a temporary directory, with its own numba cache.

It also times, verifies and exports the mopick_test paths (RRTConnect seed 1 and the
transcription path) with the three methods and writes their figures and a summary.
Outputs (atomic): OUT/bench.json, OUT/bench.md, OUT/summary.json, OUT/<path>_<method>.png.

    python scripts/bench_timing.py --only-export [--baseline REF] [--export-repeat N]

runs item 4 alone and writes OUT/export.json and OUT/export.md.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import shutil
import subprocess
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


#: the export measurement, run in a fresh process by :func:`export_in_process` (the same
#: text for this checkout and the baseline): argv rate, repeats, output JSON path
EXPORT_RUN = r"""
import json, os, shutil, sys, tempfile, time
from pathlib import Path
from planner.scenario import load_scenario
from planner.planning.multi_segment import plan_scenario
from planner.timing import time_path
from planner.timing.samples import sample_trajectory
from planner.exporters.writers import write_all
rate, repeat, out = float(sys.argv[1]), int(sys.argv[2]), sys.argv[3]
sc = load_scenario("mopick_test")
path = plan_scenario(sc, "RRTConnect", 10, seed=1)
traj, rep, _ = time_path(sc, path, "toppra", duration=60.0)
tmp = Path(tempfile.mkdtemp())
s = sample_trajectory(sc, traj, rate)  # warm-up: compiles or loads the kernels
write_all(sc.robot, s, {"bench": True}, tmp)
rows = []
for _ in range(repeat):
    t0 = time.perf_counter()
    s = sample_trajectory(sc, traj, rate)
    t1 = time.perf_counter()
    files = write_all(sc.robot, s, {"bench": True}, tmp)
    t2 = time.perf_counter()
    rows.append({"sampling_s": t1 - t0, "writing_s": t2 - t1, "total_s": t2 - t0})
size = sum(f.stat().st_size for f in tmp.rglob("*") if f.is_file())
shutil.rmtree(tmp, ignore_errors=True)
json.dump({"samples": len(s.t), "duration_s": float(traj.duration), "files": sorted(files), "bytes": size,
           "tda_feasible": bool(s.tda_feasible.all()), "runs": rows, "load_average": list(os.getloadavg())},
          open(out, "w"))
"""


def baseline_tree(ref: str, tmp: Path) -> Path:
    """The files of revision ``ref`` (``git archive``) in a directory under ``tmp``."""
    dest = tmp / f"baseline-{ref}"
    dest.mkdir(parents=True)
    archive = subprocess.run(["git", "-C", str(ROOT), "archive", ref], check=True, capture_output=True).stdout
    subprocess.run(["tar", "-x", "-C", str(dest)], input=archive, check=True)
    return dest


def export_in_process(tree: Path, rate: float, repeat: int, tmp: Path, label: str) -> dict:
    """:data:`EXPORT_RUN` of the package in ``tree`` in a new process (a baseline with its
    own numba cache under ``tmp``)."""
    out = tmp / f"export-{label}-{rate:g}.json"
    env = {**os.environ, "PYTHONPATH": str(tree), "MCDPR_COMPILE_NOTICE": "0"}
    if tree != ROOT:  # the baseline's kernels in a cache of their own
        env["NUMBA_CACHE_DIR"] = str(tmp / f"numba-{label}")
    subprocess.run([sys.executable, "-c", EXPORT_RUN, str(rate), str(repeat), str(out)], cwd=tree, env=env,
                   check=True)
    res = json.loads(out.read_text())
    for key in ("sampling_s", "writing_s", "total_s"):
        res[f"median_{key}"] = float(np.median([r[key] for r in res["runs"]]))
    return res


def bench_export_rates(baseline: str, repeat: int, rates=(100.0, 1000.0), baseline_repeat: int | None = None) -> dict:
    """Item 4: the export at each rate for this checkout and ``baseline``, alternating."""
    tmp = Path(tempfile.mkdtemp())
    try:
        trees = {"this": ROOT}
        if baseline != "none":
            trees[baseline] = baseline_tree(baseline, tmp)
        out = {"baseline": baseline, "rates": {}}
        for rate in rates:
            row = {}
            for label, tree in trees.items():
                n = repeat if label == "this" or baseline_repeat is None else baseline_repeat
                print(f"  export at {rate:g} Hz, {label} ({n} runs) ...", flush=True)
                row[label] = export_in_process(tree, rate, n, tmp, label.replace("/", "_"))
            if baseline != "none":
                row["ratio_total"] = row["this"]["median_total_s"] / row[baseline]["median_total_s"]
            out["rates"][f"{rate:g}"] = row
        return out
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


def export_rate_lines(res: dict, command: str) -> list[str]:
    base = res["baseline"]
    lines = ["# Export at controller rate (issue 18)", "",
             f"`{command}`", "",
             "60 s toppra trajectory of the mopick_test RRTConnect path (seed 1); sampling with the TDA tensions "
             "and capacity margins at every sample, then `write_all`: CSV, JSON, ROS YAML and the rosbag2 bag "
             "(the default export). Medians of the timed runs of one process each (after a warm-up run), this "
             "checkout and the baseline alternating.", "",
             "| rate | samples | files [MB] | this: sampling / writing / total [s] | "
             + (f"{base}: total [s] | this / {base} |" if base != "none" else "") + " load (1 min) |",
             "|---|---|---|---|" + ("---|---|" if base != "none" else "") + "---|"]
    for rate, row in res["rates"].items():
        t = row["this"]
        cells = [f"{rate} Hz", f"{t['samples']:,}", f"{t['bytes'] / 1e6:.0f}",
                 f"{t['median_sampling_s']:.3f} / {t['median_writing_s']:.3f} / **{t['median_total_s']:.3f}**"]
        if base != "none":
            b = row[base]
            cells += [f"{b['median_total_s']:.2f} ({len(b['runs'])} runs)", f"{row['ratio_total']:.3f}"]
        cells.append(f"{t['load_average'][0]:.1f}")
        lines.append("| " + " | ".join(cells) + " |")
    return lines + [""]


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
    ap.add_argument("--baseline", default="849b4f2", help="revision the export is compared with (item 4), or 'none'")
    ap.add_argument("--export-repeat", type=int, default=3, help="timed runs per process in item 4")
    ap.add_argument("--baseline-repeat", type=int, default=None,
                    help="timed runs of the baseline in item 4 (default: --export-repeat)")
    ap.add_argument("--only-export", action="store_true", help="item 4 only: OUT/export.json and OUT/export.md")
    args = ap.parse_args(argv)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    command = "python scripts/bench_timing.py " + " ".join(argv if argv is not None else sys.argv[1:])
    if args.only_export:
        rates = bench_export_rates(args.baseline, args.export_repeat, baseline_repeat=args.baseline_repeat)
        rates["command"] = command
        rates["environment"] = {"python": platform.python_version(), "machine": platform.machine(),
                                "cpus": os.cpu_count(), "load_average": list(os.getloadavg())}
        write_text_atomic(out / "export.json", json.dumps(rates, indent=1))
        md = export_rate_lines(rates, command)
        write_text_atomic(out / "export.md", "\n".join(md))
        print("\n".join(md))
        return 0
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
    print("export at 100 Hz and 1 kHz against the baseline ...", flush=True)
    res["export_rates"] = bench_export_rates(args.baseline, args.export_repeat, baseline_repeat=args.baseline_repeat)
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
        f"included, CSV + JSON + YAML + bag | - | {e['total_median_s']:.3f} s |",
        f"| of which sampling with TDA and margins / CSV / JSON / YAML | - | {e['sampling_with_tda_s']:.3f} / "
        f"{e['csv_s']:.3f} / {e['json_s']:.3f} / {e['yaml_s']:.3f} s |", "",
        f"toppra trajectory durations: one smooth piece {t['solve_duration_s']:.2f} s; with diff-drive headings "
        f"{t['diff_drive_duration_s']:.2f} s.", ""]
    md += ["#" + line if line.startswith("# ") else line for line in export_rate_lines(res["export_rates"], command)]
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
