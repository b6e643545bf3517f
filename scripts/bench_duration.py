"""Duration benchmark (issue 17): how long the exported trajectory of one plan lasts when the
diff-drive bases are driven along smooth curves, when they stop and turn at every corner
(the method before issue 17), and when the same robot's bases are holonomic.

Cases: the MoPICK scenarios ``mopick_test`` and ``mopick_experiment`` (transcription),
``mopick_iterative`` (iterative planner), the ``warehouse_shift`` job (RRTConnect, every
task planned from where the last ended, as ``mcdpr job`` does; durations and pieces summed
over the tasks) and ``--rooms`` generated rooms (``planner.rooms``, seeds ``--seed``..,
RRTConnect ``--ompl-time`` s per segment). Per case:

* ``diff-drive``: the shipped robot's plan, toppra timing with ``drive="smooth"``;
* ``today``: the same plan, ``drive="stop"`` (stop and turn beyond 15 deg);
* ``holonomic``: the scenario with the robot's diff-drive bases made holonomic
  (:func:`planner.model.variants.mobility_variant`), planned again with the same planner and
  seed, toppra timing (identical for both drives: nothing to align);
* ``same-path``: the diff-drive plan timed for the holonomic robot (what the timing loses
  to the wheels alone, without the planners' different paths).

Every timing is sampled at 100 Hz and verified with the check ``mcdpr verify`` makes of the
exported JSON (:func:`planner.pipeline.time_and_verify`); ``pieces`` counts the
rest-to-rest motions. Target: diff-drive at most 1.2x holonomic on every case, no verified
trajectory lost against today.

Usage: python scripts/bench_duration.py [--rooms 20] [--workers 2] [--out results/duration]
       [--cases mopick_test,mopick_experiment,mopick_iterative,warehouse_shift,rooms]
Writes OUT/runs.csv (one row per case and variant), OUT/summary.md, OUT/summary.json,
OUT/duration.png and OUT/rooms/ (the generated rooms).
"""

from __future__ import annotations

import argparse
import csv
import dataclasses
import json
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

VARIANTS = ("diff-drive", "today", "holonomic", "same-path")
SCENARIOS = {"mopick_test": "transcription", "mopick_experiment": "transcription", "mopick_iterative": "iterative"}
TARGET = 1.2


ROOT = Path(__file__).resolve().parents[1]


def _clean(text: str) -> str:
    """A reason without this checkout's location (results name no machine's paths)."""
    return text.replace(str(ROOT) + "/", "").replace(str(ROOT), ".")


def _timings(sc, path, drives) -> list[dict]:
    """time_and_verify of ``path`` with each drive: duration, pieces, verified."""
    from planner.pipeline import time_and_verify

    out = []
    for drive in drives:
        t0 = time.perf_counter()
        try:
            v = time_and_verify(sc, path, "toppra", drive=drive)
            out.append({"duration": v.duration, "pieces": v.timing.pieces, "verified": bool(v.ok),
                        "violations": len(v.verification.violations), "time_s": time.perf_counter() - t0,
                        "reason": "" if v.ok else _clean("; ".join(v.verification.lines(3)))})
        except Exception as exc:  # noqa: BLE001 - reported per case, the others go on
            out.append({"duration": None, "pieces": None, "verified": False, "violations": None,
                        "time_s": time.perf_counter() - t0, "reason": _clean(f"{type(exc).__name__}: {exc}")[:300]})
    return out


def _plan(sc, planner: str, budget, seed: int):
    from planner.planning.multi_segment import plan_scenario

    t0 = time.perf_counter()
    p = plan_scenario(sc, planner, budget, seed=seed)
    return p, time.perf_counter() - t0


def _holonomic(sc):
    from planner.model.variants import mobility_variant

    return dataclasses.replace(sc, robot=mobility_variant(sc.robot, "holonomic"))


def _rows(case: str, planner: str, plans: dict, timings: dict) -> list[dict]:
    rows = []
    for var in VARIANTS:
        src = "holonomic" if var == "holonomic" else "diff-drive"  # (same-path: the diff-drive plan)
        ok, plan_time = plans[src]
        base = {"case": case, "variant": var, "planner": planner, "planned": ok, "plan_time_s": plan_time}
        rows.append({**base, **(timings.get(var) or {"duration": None, "pieces": None, "verified": False,
                                                      "violations": None, "time_s": 0.0, "reason": "not planned"})})
    return rows


def run_scenario(case: str, scenario, planner: str, budget, seed: int) -> list[dict]:
    """Rows of one scenario: plan (shipped and holonomic robot), time each variant."""
    from planner.scenario import load_scenario

    sc = load_scenario(scenario) if isinstance(scenario, (str, Path)) else scenario
    timings, plans = {}, {}
    p, pt = _plan(sc, planner, budget, seed)
    plans["diff-drive"] = (bool(p.ok), pt)
    sh = _holonomic(sc)
    if p.ok:
        timings["diff-drive"], timings["today"] = _timings(sc, p, ("smooth", "stop"))
        timings["same-path"] = _timings(sh, p, ("smooth",))[0]
    ph, pt = _plan(sh, planner, budget, seed)
    plans["holonomic"] = (bool(ph.ok), pt)
    if ph.ok:
        timings["holonomic"] = _timings(sh, ph, ("smooth",))[0]
    return _rows(case, planner, plans, timings)


def run_job(case: str, name: str) -> list[dict]:
    """Rows of a job: each task planned from where the last (same variant) ended, as
    :func:`planner.jobs.runner.run_job` does; durations, pieces and plan times summed."""
    from planner.jobs.loader import load_job
    from planner.jobs.runner import task_scenario

    job = load_job(name)
    tot = {v: {"duration": 0.0, "pieces": 0, "verified": True, "violations": 0, "time_s": 0.0, "reason": ""}
           for v in VARIANTS}
    plans = {"diff-drive": [True, 0.0], "holonomic": [True, 0.0]}
    for src, scen in (("diff-drive", job.scenario), ("holonomic", _holonomic(job.scenario))):
        current, carried = scen.start, 0.0
        for task in job.tasks:
            sub = task_scenario(scen, task, current, carried)
            p, pt = _plan(sub, job.planner.name, job.planner.time, job.planner.seed + task.index)
            plans[src][1] += pt
            if not p.ok:
                plans[src][0] = False
                for v in (("diff-drive", "today", "same-path") if src == "diff-drive" else ("holonomic",)):
                    tot[v]["verified"] = False
                    tot[v]["reason"] += f"task {task.index + 1} not planned; "
                continue
            runs = _timings(sub, p, ("smooth", "stop")) if src == "diff-drive" else _timings(sub, p, ("smooth",))
            names = ("diff-drive", "today") if src == "diff-drive" else ("holonomic",)
            if src == "diff-drive":
                runs.append(_timings(dataclasses.replace(sub, robot=_holonomic(sub).robot), p, ("smooth",))[0])
                names += ("same-path",)
            for v, r in zip(names, runs):
                t = tot[v]
                t["time_s"] += r["time_s"]
                if r["duration"] is None:
                    t["verified"], t["duration"] = False, None
                    t["reason"] += r["reason"] + "; "
                    continue
                if t["duration"] is not None:
                    t["duration"] += r["duration"]
                t["pieces"] += r["pieces"]
                t["violations"] += r["violations"]
                t["verified"] = t["verified"] and r["verified"]
                if r["reason"]:
                    t["reason"] += f"task {task.index + 1}: {r['reason']}; "
            current = p.states[-1].config
            carried = task.payload if task.kind == "pick" else (0.0 if task.kind == "place" else carried)
    return _rows(case, job.planner.name, {k: tuple(v) for k, v in plans.items()}, tot)


def _unit(args) -> list[dict]:
    kind = args[0]
    if kind == "job":
        return run_job(args[1], args[2])
    return run_scenario(*args[1:])


def _ratio(a, b):
    return None if a is None or b is None or b <= 0 else a / b


def summarise(rows: list[dict]) -> list[dict]:
    by = {}
    for r in rows:
        by.setdefault(r["case"], {})[r["variant"]] = r
    out = []
    for case, v in by.items():
        d, t, h, sp = (v.get(k, {}) for k in VARIANTS)
        out.append({"case": case, "planner": d.get("planner"),
                    **{f"{k}_duration": v.get(k, {}).get("duration") for k in VARIANTS},
                    **{f"{k}_pieces": v.get(k, {}).get("pieces") for k in VARIANTS},
                    **{f"{k}_verified": v.get(k, {}).get("verified") for k in VARIANTS},
                    "ratio_diff_drive_holonomic": _ratio(d.get("duration"), h.get("duration")),
                    "ratio_today_holonomic": _ratio(t.get("duration"), h.get("duration")),
                    "ratio_diff_drive_today": _ratio(d.get("duration"), t.get("duration")),
                    "ratio_diff_drive_same_path": _ratio(d.get("duration"), sp.get("duration"))})
    return out


def _f(x, fmt=".1f"):
    return "-" if x is None else format(x, fmt)


def write_outputs(out: Path, rows: list[dict], summary: list[dict], command: str, wall: float) -> None:
    from planner.atomic import save_figure_atomic, write_text_atomic

    buf: list[str] = []
    keys = ["case", "variant", "planner", "planned", "plan_time_s", "duration", "pieces", "verified", "violations",
            "time_s", "reason"]
    import io

    s = io.StringIO()
    w = csv.DictWriter(s, fieldnames=keys, extrasaction="ignore")
    w.writeheader()
    for r in rows:
        w.writerow(r)
    write_text_atomic(out / "runs.csv", s.getvalue())
    ok_ratios = [x["ratio_diff_drive_holonomic"] for x in summary if x["ratio_diff_drive_holonomic"] is not None]
    met = [x for x in summary if x["ratio_diff_drive_holonomic"] is not None and x["ratio_diff_drive_holonomic"] <= TARGET]
    lost = [x["case"] for x in summary if x["today_verified"] and not x["diff-drive_verified"]]
    buf += [f"# Duration: diff-drive bases driven smoothly vs stop-and-turn vs holonomic ({len(summary)} cases)", "",
            f"Command: `{command}` ({wall / 60:.1f} min wall time). toppra timing, 100 Hz samples, each verified "
            "with the check `mcdpr verify` makes of the exported JSON. `diff-drive`: the shipped robot's plan with "
            "smooth base curves (`drive=\"smooth\"`); `today`: the same plan, stop and turn beyond 15 deg "
            "(`drive=\"stop\"`); `holonomic`: the robot with holonomic bases, planned again (same planner and "
            "seed); `same path`: the diff-drive plan timed for the holonomic robot. Durations in s, pieces = "
            "rest-to-rest motions, ✓ = verified.", "",
            "| case | planner | diff-drive | today | holonomic | same path, holonomic | diff-drive / holonomic | "
            "today / holonomic | diff-drive / same path |",
            "|---|---|---|---|---|---|---|---|---|"]
    def cell(x, k):
        pieces = "-" if x[f"{k}_pieces"] is None else x[f"{k}_pieces"]
        return f"{_f(x[f'{k}_duration'])} s, {pieces} {'✓' if x[f'{k}_verified'] else '✗'}"

    for x in summary:
        buf.append(f"| {x['case']} | {x['planner']} | {cell(x, 'diff-drive')} | {cell(x, 'today')} | {cell(x, 'holonomic')} | "
                   f"{cell(x, 'same-path')} | {_f(x['ratio_diff_drive_holonomic'], '.3f')} | "
                   f"{_f(x['ratio_today_holonomic'], '.3f')} | {_f(x['ratio_diff_drive_same_path'], '.3f')} |")
    sp = [x["ratio_diff_drive_same_path"] for x in summary if x["ratio_diff_drive_same_path"] is not None]
    sp_met = [r for r in sp if r <= TARGET]
    buf += ["", f"Target diff-drive / holonomic <= {TARGET}: met on **{len(met)} of {len(ok_ratios)}** cases with both "
            f"timings (largest ratio {_f(max(ok_ratios, default=None), '.3f')}); against the same path timed for "
            f"holonomic bases on {len(sp_met)} of {len(sp)} (largest {_f(max(sp, default=None), '.3f')}). Verified "
            f"trajectories lost against today: {', '.join(lost) if lost else 'none'}.", ""]
    fails = [r for r in rows if r.get("reason")]
    if fails:
        buf += ["Not verified or not timed:", ""] + [f"- {r['case']} {r['variant']}: {r['reason'][:300]}" for r in fails]
    write_text_atomic(out / "summary.md", "\n".join(buf) + "\n")
    write_text_atomic(out / "summary.json", json.dumps({"command": command, "wall_time_s": wall, "target": TARGET,
                                                         "cases": summary, "runs": rows}, indent=1))
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    cases = [x["case"] for x in summary]
    fig, ax = plt.subplots(figsize=(max(6.0, 0.45 * len(cases) + 2), 4.2))
    xs = np.arange(len(cases))
    for k, (key, lab) in enumerate((("ratio_today_holonomic", "today (stop and turn) / holonomic"),
                                     ("ratio_diff_drive_holonomic", "diff-drive, smooth / holonomic"),
                                     ("ratio_diff_drive_same_path", "diff-drive, smooth / same path holonomic"))):
        vals = [np.nan if x[key] is None else x[key] for x in summary]
        ax.bar(xs + (k - 1) * 0.28, vals, 0.28, label=lab)
    ax.axhline(TARGET, color="k", ls="--", lw=1, label=f"target {TARGET}x")
    ax.axhline(1.0, color="0.5", lw=0.8)
    ax.set_xticks(xs, cases, rotation=60, ha="right", fontsize=8)
    ax.set_ylabel("duration ratio")
    ax.set_title("Exported trajectory duration against the same robot with holonomic bases")
    ax.legend(fontsize=8)
    fig.tight_layout()
    save_figure_atomic(fig, out / "duration.png", dpi=130)
    plt.close(fig)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--rooms", type=int, default=20)
    ap.add_argument("--seed", type=int, default=1, help="seed of the first room")
    ap.add_argument("--robot", default="mopick", help="robot of the generated rooms")
    ap.add_argument("--ompl-time", type=float, default=10.0, help="RRTConnect s per segment (rooms)")
    ap.add_argument("--cases", default="mopick_test,mopick_experiment,mopick_iterative,warehouse_shift,rooms")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--out", default="results/duration")
    args = ap.parse_args(argv)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    cases = [c for c in args.cases.split(",") if c]
    units = []
    for c in cases:
        if c in SCENARIOS:
            units.append(("scenario", c, c, SCENARIOS[c], None, 1))
        elif c == "warehouse_shift":
            units.append(("job", c, c))
        elif c == "rooms" and args.rooms > 0:
            from planner.rooms import RoomRequest, generate_rooms, write_rooms

            rooms = generate_rooms(RoomRequest(args.robot, count=args.rooms, seed=args.seed))
            files = write_rooms(rooms, out / "rooms", f"scripts/bench_duration.py --robot {args.robot} "
                                f"--seed {args.seed}", overwrite=True,
                                extra={"robot": args.robot, "count": args.rooms, "seed": args.seed})[:-1]
            units += [("scenario", f.stem, str(f), "RRTConnect", args.ompl_time, 1) for f in files]
        else:
            ap.error(f"unknown case {c!r}")
    t0 = time.perf_counter()
    rows = []
    # the long cases first, so that the two workers finish together
    order = sorted(units, key=lambda u: {"mopick_iterative": 0, "warehouse_shift": 1}.get(u[1], 2))
    with ProcessPoolExecutor(max_workers=args.workers) as ex:
        for res in ex.map(_unit, order):
            rows += res
            r = res[0]
            print(f"{r['case']}: " + ", ".join(f"{x['variant']} {_f(x['duration'])} s/{x['pieces']} "
                                               f"{'ok' if x['verified'] else 'NOT VERIFIED'}" for x in res),
                  file=sys.stderr, flush=True)
    index = {u[1]: k for k, u in enumerate(units)}
    rows.sort(key=lambda r: (index[r["case"]], VARIANTS.index(r["variant"])))
    summary = summarise(rows)
    command = "python scripts/bench_duration.py " + " ".join(argv if argv is not None else sys.argv[1:])
    write_outputs(out, rows, summary, command.strip(), time.perf_counter() - t0)
    print((out / "summary.md").read_text())
    return 0


if __name__ == "__main__":
    sys.exit(main())
