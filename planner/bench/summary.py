"""The summary table of a benchmark: per scenario, time budget and planner the success
rate (solved and passing the independent re-check), median and quartile planning times of
the successful runs, median path lengths, margins, validity checks and toppra duration,
and the failure reasons; as CSV (every column) and Markdown (the readable part)."""

from __future__ import annotations

import csv
import io
from collections import Counter
from dataclasses import dataclass

import numpy as np

from planner.bench.record import write_atomic

COLUMNS = ("scenario", "time_budget", "planner", "runs", "supported", "successes", "success_rate", "unverified",
           "time_q1", "time_median", "time_q3", "time_median_all", "platform_length_median",
           "bases_length_median", "margin_min_median", "margin_mean_median", "validity_checks_median",
           "toppra_duration_median", "toppra_note", "failures", "note")


def _median(values) -> float | None:
    v = [float(x) for x in values if x is not None]
    return float(np.median(v)) if v else None


def _quantile(values, q: float) -> float | None:
    v = [float(x) for x in values if x is not None]
    return float(np.quantile(v, q)) if v else None


def success(r: dict) -> bool:
    """A run succeeds when the planner returned an exact path and the re-check passed."""
    return bool(r.get("solved")) and r.get("verified") is True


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
                notes = Counter(r.get("toppra_note", "") for r in ok if r.get("toppra_duration") is None)
                row = {
                    "scenario": sc, "time_budget": t, "planner": p, "runs": len(rs),
                    "supported": not (rs and len(unsupported) == len(rs)),
                    "successes": len(ok), "success_rate": (len(ok) / len(rs)) if rs and not unsupported else None,
                    "unverified": sum(1 for r in rs if r.get("solved") and r.get("verified") is False),
                    "time_q1": _quantile([r["planning_time"] for r in ok], 0.25),
                    "time_median": _median([r["planning_time"] for r in ok]),
                    "time_q3": _quantile([r["planning_time"] for r in ok], 0.75),
                    "time_median_all": _median([r.get("planning_time") for r in rs]),
                    "platform_length_median": _median([r["platform_length"] for r in ok]),
                    "bases_length_median": _median([r["bases_length"] for r in ok]),
                    "margin_min_median": _median([r["margin_min"] for r in ok]),
                    "margin_mean_median": _median([r["margin_mean"] for r in ok]),
                    "validity_checks_median": _median([r.get("validity_checks") for r in rs]),
                    "toppra_duration_median": _median([r.get("toppra_duration") for r in ok]),
                    "toppra_note": notes.most_common(1)[0][0] if notes else "",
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
    lines = [f"# {title}", ""]
    if preamble:
        lines += [preamble.rstrip(), ""]
    lines += ["| scenario | budget [s] | planner | success | time [s] median (q1-q3) | platform [m] | bases [m] "
              "| min mu | mean mu | checks | toppra [s] | failures |",
              "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    notes = []
    for r in rows:
        if not r["supported"]:
            note = f"- {r['planner']} on {r['scenario']}: not applicable ({r['note']})"
            if note not in notes:
                notes.append(note)
            lines.append(f"| {r['scenario']} | {r['time_budget']:g} | {r['planner']} | n/a | | | | | | | | unsupported |")
            continue
        rate = "-" if r["success_rate"] is None else f"{r['successes']}/{r['runs']} ({100 * r['success_rate']:.0f} %)"
        t = "-" if r["time_median"] is None else f"{_f(r['time_median'])} ({_f(r['time_q1'])}-{_f(r['time_q3'])})"
        fails = r["failures"]
        lines.append(f"| {r['scenario']} | {r['time_budget']:g} | {r['planner']} | {rate} | {t} "
                     f"| {_f(r['platform_length_median'])} | {_f(r['bases_length_median'])} "
                     f"| {_f(r['margin_min_median'])} | {_f(r['margin_mean_median'])} "
                     f"| {_f(r['validity_checks_median'], '.0f')} | {_f(r['toppra_duration_median'])} | {fails or '-'} |")
    if notes:
        lines += ["", *notes]
    toppra = {r["toppra_note"] for r in rows if r["toppra_note"]}
    if toppra:
        lines += ["", "toppra duration not available: " + "; ".join(sorted(toppra))]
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
