"""The summary table of a benchmark: per scenario, time budget and planner the success
rate (runs counting as solved, :func:`planner.bench.metrics.counts_as_solved`: the planner
returned an exact path, the path's re-check passed and, with timing, the timed trajectory
passed the verifier), the planner's own solved count beside it, median and quartile planning
times of the successful runs, median path lengths, margins, validity checks and trajectory
duration, the failure categories, and the timing and verification failures by reason; as CSV
(every column) and Markdown (the readable part, with a section listing those failures)."""

from __future__ import annotations

import csv
import io
from collections import Counter
from dataclasses import dataclass

import numpy as np

from planner.bench.metrics import counts_as_solved
from planner.atomic import write_text_atomic as write_atomic

COLUMNS = ("scenario", "time_budget", "planner", "runs", "supported", "successes", "success_rate", "planner_solved",
           "unverified", "trajectory_failures", "trajectory_failure_reasons", "trajectory_example", "time_q1",
           "time_median", "time_q3", "time_median_all", "platform_length_median", "bases_length_median",
           "margin_min_median", "margin_mean_median", "validity_checks_median", "trajectory_duration_median",
           "timing_note", "failures", "note")


def _median(values) -> float | None:
    v = [float(x) for x in values if x is not None]
    return float(np.median(v)) if v else None


def _quantile(values, q: float) -> float | None:
    v = [float(x) for x in values if x is not None]
    return float(np.quantile(v, q)) if v else None


#: a run succeeds when it counts as solved (one definition for every report)
success = counts_as_solved


def _planner_solved(r: dict) -> bool:
    return bool(r.get("planner_solved", r.get("solved")))


def _trajectory_failed(r: dict) -> bool:
    """The planner's path passed its re-check but could not be timed or failed the verifier."""
    return (_planner_solved(r) and r.get("verified") is True and bool(r.get("timing_method"))
            and r.get("trajectory_verified") is not True)


def _reasons(rs: list[dict]) -> Counter:
    """Runs whose trajectory failed, by their short reason (``trajectory_failure``)."""
    return Counter(r.get("trajectory_failure") or "timing failed: no reason recorded" for r in rs
                   if _trajectory_failed(r))


def summarize(records: list[dict], scenarios: list[str], planners: list[str], times: list[float]) -> list[dict]:
    """One row per (scenario key, time budget, planner) in request order."""
    rows = []
    for sc in scenarios:
        for t in times:
            for p in planners:
                rs = [r for r in records if r["scenario"] == sc and r["planner"] == p and r["time_budget"] == t]
                ok = [r for r in rs if success(r)]
                unsupported = [r for r in rs if r.get("status") == "unsupported"]
                fails = Counter(r.get("failure", "other") for r in rs if not success(r) and r.get("status") != "unsupported")
                notes = Counter(r.get("timing_note", "") for r in ok if r.get("timing_note"))
                tfail = [r for r in rs if _trajectory_failed(r)]
                reasons = _reasons(rs)
                row = {
                    "scenario": sc, "time_budget": t, "planner": p, "runs": len(rs),
                    "supported": not (rs and len(unsupported) == len(rs)),
                    "successes": len(ok), "success_rate": (len(ok) / len(rs)) if rs and not unsupported else None,
                    "planner_solved": sum(1 for r in rs if _planner_solved(r)),
                    "unverified": sum(1 for r in rs if _planner_solved(r) and r.get("verified") is False),
                    "trajectory_failures": len(tfail),
                    "trajectory_failure_reasons": "; ".join(f"{k} x{v}" for k, v in reasons.most_common()),
                    "trajectory_example": next((r.get("trajectory_problem") or "" for r in tfail), ""),
                    "time_q1": _quantile([r["planning_time"] for r in ok], 0.25),
                    "time_median": _median([r["planning_time"] for r in ok]),
                    "time_q3": _quantile([r["planning_time"] for r in ok], 0.75),
                    "time_median_all": _median([r.get("planning_time") for r in rs]),
                    "platform_length_median": _median([r["platform_length"] for r in ok]),
                    "bases_length_median": _median([r["bases_length"] for r in ok]),
                    "margin_min_median": _median([r["margin_min"] for r in ok]),
                    "margin_mean_median": _median([r["margin_mean"] for r in ok]),
                    "validity_checks_median": _median([r.get("validity_checks") for r in rs]),
                    "trajectory_duration_median": _median([r.get("trajectory_duration") for r in ok]),
                    "timing_note": notes.most_common(1)[0][0] if notes else "",
                    "failures": "; ".join(f"{k} x{v}" for k, v in fails.most_common()),
                    "note": unsupported[0]["reason"] if unsupported else "",
                }
                rows.append(row)
    return rows


def csv_text(rows: list[dict]) -> str:
    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=list(COLUMNS), lineterminator="\n")
    w.writeheader()
    for r in rows:
        w.writerow({k: ("" if r[k] is None else (f"{r[k]:.6g}" if isinstance(r[k], float) else r[k])) for k in COLUMNS})
    return buf.getvalue()


def _f(v, fmt: str = ".3g") -> str:
    return "-" if v is None else format(v, fmt)


def markdown_text(rows: list[dict], title: str = "Benchmark", preamble: str = "") -> str:
    """The Markdown summary: the table (success = runs counting as solved of all runs; planner
    = runs the planner solved), then every row's timing and verification failures by reason
    with the first violation of one of them."""
    lines = [f"# {title}", ""]
    if preamble:
        lines += [preamble.rstrip(), ""]
    lines += ["| scenario | budget [s] | planner | success | planner solved | time [s] median (q1-q3) | platform [m] "
              "| bases [m] | min mu | mean mu | checks | trajectory [s] | failures |",
              "|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    notes = []
    for r in rows:
        if not r["supported"]:
            note = f"- {r['planner']} on {r['scenario']}: not applicable ({r['note']})"
            if note not in notes:
                notes.append(note)
            lines.append(f"| {r['scenario']} | {r['time_budget']:g} | {r['planner']} | n/a | | | | | | | | | "
                         f"unsupported |")
            continue
        rate = "-" if r["success_rate"] is None else f"{r['successes']}/{r['runs']} ({100 * r['success_rate']:.0f} %)"
        t = "-" if r["time_median"] is None else f"{_f(r['time_median'])} ({_f(r['time_q1'])}-{_f(r['time_q3'])})"
        fails = r["failures"]
        lines.append(f"| {r['scenario']} | {r['time_budget']:g} | {r['planner']} | {rate} | {r['planner_solved']} "
                     f"| {t} | {_f(r['platform_length_median'])} | {_f(r['bases_length_median'])} "
                     f"| {_f(r['margin_min_median'])} | {_f(r['margin_mean_median'])} "
                     f"| {_f(r['validity_checks_median'], '.0f')} | {_f(r['trajectory_duration_median'])} "
                     f"| {fails or '-'} |")
    if notes:
        lines += ["", *notes]
    failed = [r for r in rows if r.get("trajectory_failures")]
    lines += ["", "## Timing and verification failures", ""]
    if failed:
        lines += ["Runs whose path the planner solved and the re-check passed, but whose trajectory could not be "
                  "timed or failed the verifier (counted unsolved), by reason (the violated checks), with the first "
                  "violation of one run:", ""]
        for r in failed:
            ex = f"; e.g. `{r['trajectory_example']}`" if r["trajectory_example"] else ""
            lines.append(f"- {r['scenario']}, {r['time_budget']:g} s, {r['planner']}: {r['trajectory_failures']} of "
                         f"{r['planner_solved']} planner-solved runs: {r['trajectory_failure_reasons']}{ex}")
    else:
        lines.append("None: every run whose path passed the re-check was timed and its trajectory passed the verifier "
                     "(or the benchmark did not time the paths).")
    timing = {r["timing_note"] for r in rows if r["timing_note"]}
    if timing:
        lines += ["", "Timing notes: " + "; ".join(sorted(timing))]
    return "\n".join(lines) + "\n"


@dataclass
class SummaryFiles:
    csv: object
    markdown: object


def write_summary(out, rows: list[dict], title: str, preamble: str = "") -> SummaryFiles:
    from pathlib import Path

    out = Path(out)
    return SummaryFiles(write_atomic(out / "summary.csv", csv_text(rows)),
                        write_atomic(out / "summary.md", markdown_text(rows, title, preamble)))
