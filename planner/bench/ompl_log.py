"""Benchmark logs in OMPL's format (``ompl::tools::Benchmark::saveResultsToStream``, the
grammar in OMPL's "benchmark logfile format" documentation), written here for every
planner (OMPL's and the project's own), so that OMPL's ``ompl_benchmark_statistics``
turns them into the SQLite database Planner Arena reads.

One log per experiment = one scenario at one time budget. OMPL planners are named as OMPL
names them (``geometric_RRTConnect``), the scenario-level planners by their own name. Run
properties (sorted, like OMPL's) are OMPL's standard ones where they apply (``time``,
``solved``, ``correct solution``, ``status``, ``solution length``, ``solution
segments``) plus this project's measurements; see :data:`RUN_PROPERTIES`. ``solved`` (what
Planner Arena's success counts) is the run counting as solved
(:func:`planner.bench.metrics.counts_as_solved`: with timing, only a trajectory that passed
verification), ``planner solved`` the planner's own verdict. Runs of a
planner that cannot run on the scenario (status ``unsupported``) are left out. A value
that is not available is written empty (NULL in the database).
"""

from __future__ import annotations

import datetime as _dt
import math
from collections.abc import Callable
from dataclasses import dataclass, field

from planner.bench.metrics import FAILURES, counts_as_solved, ompl_status
from planner.bench.spec import is_ompl


def _planner_solved(r: dict):
    return r.get("planner_solved", r.get("solved"))


def _solution_segments(r: dict):
    return r["n_states"] - 1 if _planner_solved(r) and r.get("n_states") else None


def _solution_length(r: dict):
    """Platform length [m] of the path as the planner found it (before simplification)."""
    raw = r.get("raw_platform_length")
    return raw if raw is not None else r.get("platform_length")


def _simplified_length(r: dict):
    return r.get("platform_length") if r.get("raw_platform_length") is not None else None


#: progress properties of the anytime planners' runs: t [s] on the run's planning clock,
#: the best exact solution's cost of the segment being planned, that segment (0-based)
PROGRESS_PROPERTIES = ("time REAL", "best cost REAL", "segment INTEGER")

#: columns OMPL's ``experiments`` table always has (experiment properties join them)
EXPERIMENT_COLUMNS = ("id", "name", "totaltime", "timelimit", "memorylimit", "runcount", "version", "hostname",
                      "cpuinfo", "date", "seed", "setup")


def column_name(prop: str) -> str:
    """The database column of an OMPL property name ("margin min REAL" -> margin_min) in
    the form both Planner Arena readers compare (spaces and underscores alike)."""
    words = prop.split()
    if len(words) > 1 and words[-1].isupper():
        words = words[:-1]
    return "_".join("_".join(words).split("_")).lower()


def property_collisions(experiment_properties, run_properties=None) -> list[str]:
    """Names of experiment properties whose column equals a run or progress property's,
    or one of OMPL's experiment columns (Planner Arena joins them by name: a collision
    hides every run)."""
    runs = {column_name(n) for n, _ in (RUN_PROPERTIES if run_properties is None else run_properties)}
    taken = runs | {column_name(n) for n in PROGRESS_PROPERTIES} | set(EXPERIMENT_COLUMNS)
    return [k for k in experiment_properties if column_name(k) in taken]


#: (OMPL property "name TYPE", value of a record); the database column is the name with
#: spaces turned into underscores
RUN_PROPERTIES: tuple[tuple[str, Callable[[dict], object]], ...] = (
    ("approximate solution BOOLEAN", lambda r: r.get("approximate_solution")),  # OMPL planners
    ("bases length REAL", lambda r: r.get("bases_length")),                  # [m], all bases' x-y paths
    ("best cost REAL", lambda r: r.get("best_cost")),                       # under the objective (OMPL planners)
    ("correct solution BOOLEAN", lambda r: r.get("verified")),             # independent re-check passed
    ("failure_reason ENUM", lambda r: FAILURES.index(r.get("failure", "other"))),
    ("graph motions INTEGER", lambda r: r.get("graph_motions")),            # edges of the planner data
    ("graph states INTEGER", lambda r: r.get("graph_states")),              # vertices of the planner data
    ("margin mean REAL", lambda r: r.get("margin_mean")),                   # mu, mean along the path
    ("margin min REAL", lambda r: r.get("margin_min")),                     # mu, least along the path
    ("margin min states REAL", lambda r: r.get("margin_min_states")),       # mu, least at the path's states
    ("memory REAL", lambda r: r.get("memory")),                             # [MB], resident memory growth
    ("planner solved BOOLEAN", _planner_solved),                            # the planner returned an exact path
    ("platform length REAL", lambda r: r.get("platform_length")),           # [m]
    ("platform rotation REAL", lambda r: r.get("platform_rotation")),       # [rad]
    ("seed INTEGER", lambda r: r.get("seed")),
    ("segments solved INTEGER", lambda r: r.get("segments_solved")),
    ("simplification time REAL", lambda r: r.get("simplification_time")),  # [s], OMPL planners
    ("simplified solution length REAL", _simplified_length),                # [m], platform, after simplification
    ("solution length REAL", _solution_length),                             # [m], platform, before simplification
    ("solution segments INTEGER", _solution_segments),
    ("solved BOOLEAN", counts_as_solved),                                   # what users get (see above)
    ("state checks INTEGER", lambda r: r.get("state_checks")),
    ("status ENUM", lambda r: ompl_status(r.get("failure", "other"))),
    ("time REAL", lambda r: r.get("planning_time")),                        # [s], the planner's clock
    ("trajectory duration REAL", lambda r: r.get("trajectory_duration")),   # [s], timed by timing_method
    ("trajectory verified BOOLEAN", lambda r: r.get("trajectory_verified")), # passed mcdpr verify's checks
    ("validity checks INTEGER", lambda r: r.get("validity_checks")),
    ("wall time REAL", lambda r: r.get("wall_time")),                       # [s], run and measurements
)


def status_names() -> list[str]:
    """OMPL's PlannerStatus names, value by value, as OMPL writes its ``status`` enum."""
    try:
        from ompl import base as ob

        n = int(ob.PlannerStatus.TYPE_COUNT.value)
        return [ob.PlannerStatus(ob.PlannerStatus.StatusType(i)).asString() for i in range(n)]
    except Exception:  # noqa: BLE001 - the names as OMPL 2.0.1 writes them
        return ["Unknown status", "Invalid start", "Invalid goal", "Unrecognized goal type", "Timeout",
                "Approximate solution", "Exact solution", "Crash", "Abort", "Infeasible"]


def fmt_value(v) -> str:
    if v is None:
        return ""
    if isinstance(v, bool):
        return "1" if v else "0"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        if math.isnan(v):
            return "nan"
        if math.isinf(v):
            return "inf"
        return f"{v:.17g}"
    raise TypeError(f"not a log value: {v!r}")


def _token(text: str) -> str:
    """A log token (experiment name, host): no whitespace."""
    return "_".join(str(text).split()) or "UNKNOWN"


def ompl_name(planner: str) -> str:
    return f"geometric_{planner}" if is_ompl(planner) else planner


@dataclass
class Experiment:
    """One log: ``name`` (no spaces), ``records`` per planner (in order), ``common`` planner
    settings per planner, ``setup`` and ``cpuinfo`` texts, ``seed`` (first seed),
    ``time_limit`` [s], ``runs`` per planner requested, ``properties`` experiment-level
    numbers {name: (TYPE, value)}."""

    name: str
    host: str
    planners: dict[str, list[dict]]
    common: dict[str, dict[str, str]] = field(default_factory=dict)
    setup: str = ""
    cpuinfo: str = ""
    seed: int = 0
    time_limit: float = 0.0
    memory_limit: float = 0.0
    runs: int = 0
    properties: dict[str, tuple[str, object]] = field(default_factory=dict)
    start: _dt.datetime | None = None
    version: str = ""


def _block(text: str) -> str:
    text = text if text.endswith("\n") or not text else text + "\n"
    return f"<<<|\n{text}|>>>\n"


def log_text(exp: Experiment) -> str:
    """The log of one experiment, in OMPL's format."""
    props = sorted(RUN_PROPERTIES, key=lambda p: p[0])
    clash = property_collisions(exp.properties)
    if clash:
        raise ValueError(f"experiment propert{'ies' if len(clash) > 1 else 'y'} {', '.join(clash)} would share a "
                         "database column with a run property or an OMPL column; rename it")
    start = exp.start or _dt.datetime.now()
    total = sum(float(r.get("wall_time") or 0.0) for rs in exp.planners.values() for r in rs)
    out = []
    if exp.version:
        out.append(f"OMPL version {_token(exp.version)}\n")
    out.append(f"Experiment {_token(exp.name)}\n")
    if exp.properties:
        out.append(f"{len(exp.properties)} experiment properties\n")
        for k in sorted(exp.properties):
            typ, val = exp.properties[k]
            out.append(f"{_token(k)} {typ} = {fmt_value(val)}\n")
    out.append(f"Running on {_token(exp.host)}\n")
    out.append(f"Starting at {start.replace(tzinfo=None).isoformat(timespec='microseconds')}\n")
    out.append(_block(exp.setup))
    out.append(_block(exp.cpuinfo))
    out.append(f"{int(exp.seed)} is the random seed\n")
    out.append(f"{fmt_value(float(exp.time_limit))} seconds per run\n")
    out.append(f"{fmt_value(float(exp.memory_limit))} MB per run\n")
    out.append(f"{int(exp.runs)} runs per planner\n")
    out.append(f"{fmt_value(total)} seconds spent to collect the data\n")
    out.append("2 enum types\n")
    out.append("status|" + "|".join(status_names()) + "\n")
    out.append("failure_reason|" + "|".join(FAILURES) + "\n")
    planners = [(p, rs) for p, rs in exp.planners.items() if rs]
    out.append(f"{len(planners)} planners\n")
    for planner, records in planners:
        out.append(ompl_name(planner) + "\n")
        common = exp.common.get(planner, {})
        out.append(f"{len(common)} common properties\n")
        for k in sorted(common):
            out.append(f"{k} = {common[k]}\n")
        out.append(f"{len(props)} properties for each run\n")
        for name, _ in props:
            out.append(name + "\n")
        out.append(f"{len(records)} runs\n")
        for r in records:
            out.append("".join(fmt_value(_as_log(fn(r))) + "; " for _, fn in props) + "\n")
        if any(r.get("progress") is not None for r in records):
            out.append(progress_text(records))
        out.append(".\n")
    return "".join(out)


def _as_log(v):
    if isinstance(v, (bool, int, float)) or v is None:
        return v
    try:
        import numpy as np

        if isinstance(v, np.generic):
            return v.item()
    except ImportError:
        pass
    raise TypeError(f"not a log value: {v!r}")


def progress_text(records: list[dict]) -> str:
    """The progress block of one planner (OMPL's format): the properties, then one line
    per run (in run order; empty for a run without progress) of "v,v,v,;" samples."""
    out = [f"{len(PROGRESS_PROPERTIES)} progress properties for each run\n"]
    out += [n + "\n" for n in PROGRESS_PROPERTIES]
    out.append(f"{len(records)} runs\n")
    for r in records:
        out.append("".join("".join(fmt_value(_as_log(v)) + "," for v in sample) + ";"
                           for sample in (r.get("progress") or [])) + "\n")
    return "".join(out)
