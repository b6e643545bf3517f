"""Timing, verification and export in one call (``mcdpr time`` and ``mcdpr plan --timing``).

:func:`time_path` builds the geometric path (smooth validated pieces for ``cubic`` and
``toppra``, the planned straight edges for ``ruckig``: :mod:`planner.timing.geometric`) and
times it. :func:`time_and_verify` then samples it at the export rate (tensions from the TDA,
margins) and verifies the samples with :func:`planner.verify.verify_samples`, the check
``mcdpr verify`` makes of the exported JSON, without writing a file (``mcdpr bench`` stops
here). :func:`time_and_export` writes ``trajectory.csv``, ``.json`` and ``.yaml`` of those
samples into a temporary directory and moves them into place only when the verification
passed (or with ``force``, marked unverified in the JSON's metadata): every trajectory the
project exports passes the verifier.
"""

from __future__ import annotations

import math
import os
import platform as _platform
import shutil
import time
from dataclasses import dataclass, field
from pathlib import Path as FsPath

from planner.errors import InputError
from planner.planning.path import Path
from planner.scenario.model import Scenario
from planner.timing.geometric import GeometricPath, build_geometric_path, polyline_path
from planner.timing.limits import JointLimits, default_limits
from planner.timing.report import TimingReport
from planner.timing.trajectory import Trajectory

METHODS = ("cubic", "toppra", "ruckig")
#: export rate [Hz] of time_and_verify / time_and_export when none is given (what ``mcdpr bench``
#: verifies at; ``mcdpr plan --timing`` and ``mcdpr time`` default to the same 100 Hz)
DEFAULT_RATE = 100.0
#: export rates [Hz] accepted (controllers run at 1 Hz to 10 kHz; below 1 Hz the samples
#: no longer describe the motion between rest-to-rest pieces)
MIN_RATE, MAX_RATE = 1.0, 10_000.0
#: most samples one export holds (about 1 GB of JSON)
MAX_SAMPLES = 2_000_000
#: longest total duration [s] a trajectory may be given
MAX_DURATION = 1e6


def check_rate(rate: float) -> float:
    """``rate`` [Hz] if it is an export rate this module takes, else :class:`InputError`."""
    if not (isinstance(rate, (int, float)) and math.isfinite(rate) and MIN_RATE <= rate <= MAX_RATE):
        raise InputError("--rate", "", f"must be a number from {MIN_RATE:g} to {MAX_RATE:g} Hz, got {rate}")
    return float(rate)


def check_duration(duration: float) -> float:
    """``duration`` [s] if it is a total duration this module takes, else :class:`InputError`."""
    if not (isinstance(duration, (int, float)) and math.isfinite(duration) and 0 < duration <= MAX_DURATION):
        raise InputError("--duration", "", f"must be a number in (0, {MAX_DURATION:g}] s, got {duration}")
    return float(duration)


def check_method(method: str) -> str:
    if method not in METHODS:
        raise InputError("--method", "", f"unknown parametrization {method!r} (one of {', '.join(METHODS)})")
    return method


def time_path(scenario: Scenario, path: Path, method: str, duration: float | None = None, dynamic: bool = False,
              limits: JointLimits | None = None, dynamic_margin: float | None = None,
              source: str = "path") -> tuple[Trajectory, TimingReport, GeometricPath]:
    """Time ``path`` with ``method`` (cubic | toppra | ruckig). ``duration`` [s]: the total
    time (cubic) or a slower-than-optimal total time (toppra, ruckig); ``dynamic`` adds the
    wrench constraint (toppra only), kept ``dynamic_margin`` inside the available wrench set
    (default a tenth of the scenario's margin_min)."""
    check_method(method)
    if dynamic and method != "toppra":
        raise InputError("--dynamic", "", f"the dynamic constraint is a toppra option, not {method}")
    if duration is not None:
        check_duration(duration)
    limits = default_limits(scenario.robot) if limits is None else limits
    payloads = scenario.payloads()
    if method == "ruckig":
        from planner.timing.ruckig_param import ruckig_trajectory

        geo = polyline_path(scenario, path, source=source)
        traj, rep = ruckig_trajectory(geo, limits, payloads, duration)
    else:
        geo = build_geometric_path(scenario, path, source=source)
        if method == "cubic":
            from planner.timing.cubic import cubic_trajectory

            traj, rep = cubic_trajectory(geo, limits, payloads, duration)
        else:
            from planner.timing.toppra_param import toppra_trajectory

            margin = 0.1 * scenario.planning.margin_min if dynamic_margin is None else float(dynamic_margin)
            traj, rep = toppra_trajectory(geo, limits, payloads, dynamic, margin, duration)
    if geo.failures:
        rep.notes.append("geometric path: " + "; ".join(geo.failures))
    return traj, rep, geo


def versions() -> dict:
    from importlib.metadata import PackageNotFoundError, version

    out = {"python": _platform.python_version()}
    for pkg in ("mcdpr-planner", "numpy", "scipy", "toppra", "ruckig", "numba"):
        try:
            out[pkg] = version(pkg)
        except PackageNotFoundError:
            out[pkg] = None
    return out


@dataclass
class ExportReport:
    """``ok``: verified and written; ``timing`` and ``verification`` reports; ``files`` the
    paths written (empty when nothing was); ``export_time`` [s] of sampling (TDA included)
    and writing; ``verify_time`` [s]; ``samples``; ``message`` one line."""

    ok: bool
    method: str
    timing: TimingReport
    verification: object
    files: dict
    export_time: float
    verify_time: float
    samples: int
    message: str
    geometric: dict = field(default_factory=dict)

    def to_dict(self) -> dict:
        return {"ok": self.ok, "method": self.method, "timing": self.timing.to_dict(),
                "verification": self.verification.to_dict(), "files": self.files, "export_time": self.export_time,
                "verify_time": self.verify_time, "samples": self.samples, "message": self.message,
                "geometric": self.geometric}


def _scenario_file(source: str) -> str:
    """The scenario file as ``mcdpr verify`` finds it again (a shipped file by its
    ``environments/...`` name, valid on every machine)."""
    from planner.shipped import display_path

    return display_path(source) if FsPath(source).is_file() else str(source)


def metadata(scenario: Scenario, path: Path, method: str, rate: float, duration, dynamic: bool,
             limits: JointLimits, rep: TimingReport, geo: GeometricPath, traj: Trajectory) -> dict:
    return {
        "robot": {"name": scenario.robot.name, "source": scenario.robot.source},
        "scenario": {"name": scenario.name, "source": scenario.source, "file": _scenario_file(scenario.source),
                     "margin_min": float(scenario.planning.margin_min)},
        "planner": {"name": path.planner, "seed": path.seed, "status": path.status, "objective": path.objective,
                    "states": len(path.states)},
        "seed": path.seed,
        "parametrization": {"method": method, "rate": rate, "requested_duration": duration, "dynamic": dynamic,
                            "dynamic_margin": traj.info.get("dynamic_margin"), "pieces": len(geo.pieces),
                            "stops_at_planned_states": list(map(int, geo.splits)),
                            "aligned_heading_bases": [scenario.robot.bases[j].name for j in geo.aligned]},
        "limits": limits.to_dict(),
        "duration": traj.duration,
        "timing": rep.to_dict(),
        "versions": versions(),
        "created": time.strftime("%Y-%m-%dT%H:%M:%S%z"),
    }


@dataclass
class VerifiedTiming:
    """A timed, sampled and verified trajectory, nothing written: ``trajectory``, its
    ``timing`` report and ``geo`` path (:func:`time_path`), ``samples`` at ``rate`` [Hz],
    the export ``metadata`` (without the verification block), the ``verification`` report
    of exactly what the export would write, ``sample_time`` [s] (sampling, TDA included)
    and ``verify_time`` [s]."""

    method: str
    rate: float
    trajectory: Trajectory
    timing: TimingReport
    geo: GeometricPath
    samples: object
    metadata: dict
    verification: object
    sample_time: float
    verify_time: float

    @property
    def ok(self) -> bool:
        return self.verification.ok

    @property
    def duration(self) -> float:
        """Total duration [s] of the trajectory."""
        return float(self.trajectory.duration)


def time_and_verify(scenario: Scenario, path: Path, method: str, rate: float = DEFAULT_RATE,
                    duration: float | None = None, dynamic: bool = False, *, limits: JointLimits | None = None,
                    verify_options=None) -> VerifiedTiming:
    """Time ``path`` (:func:`time_path`), sample it every ``1 / rate`` s and verify the
    samples with :func:`planner.verify.verify_samples` (the check ``mcdpr verify`` makes of
    the exported JSON), without writing anything: the first half of :func:`time_and_export`
    and what ``mcdpr bench`` counts."""
    from planner.timing.samples import sample_trajectory
    from planner.verify import verify_samples

    check_rate(rate)
    limits = default_limits(scenario.robot) if limits is None else limits
    traj, rep, geo = time_path(scenario, path, method, duration, dynamic, limits)
    n = traj.duration * rate + 1
    if n > MAX_SAMPLES:
        raise InputError("--rate", "", f"{traj.duration:.6g} s at {rate:g} Hz is {n:.3g} samples, more than "
                         f"{MAX_SAMPLES:g}: lower the rate")
    t0 = time.perf_counter()
    samples = sample_trajectory(scenario, traj, rate)
    meta = metadata(scenario, path, method, rate, duration, dynamic, limits, rep, geo, traj)
    t1 = time.perf_counter()
    ver = verify_samples(scenario, samples, meta, verify_options)
    return VerifiedTiming(method, float(rate), traj, rep, geo, samples, meta, ver, t1 - t0, time.perf_counter() - t1)


def time_and_export(scenario: Scenario, path: Path, method: str, out_dir, rate: float = DEFAULT_RATE,
                    duration: float | None = None, dynamic: bool = False, *, limits: JointLimits | None = None,
                    force: bool = False, figures: bool = False, verify_options=None,
                    effort: str = "none") -> ExportReport:
    """Time, sample and verify ``path`` (:func:`time_and_verify`), then write
    ``trajectory.csv``, ``trajectory.json``, ``trajectory.yaml`` and the bag
    ``trajectory_bag/`` (JointTrajectory effort: ``effort``, "none" or "tensions") into ``out_dir`` when
    the verification passed (or with ``force``; see the module docstring). With ``figures``
    also ``trajectory.png`` (joint positions, velocities against limits, tensions and
    normalised ZMP)."""
    from planner.export.writers import write_all

    tv = time_and_verify(scenario, path, method, rate, duration, dynamic, limits=limits,
                         verify_options=verify_options)
    rep, geo, ver, meta, samples = tv.timing, tv.geo, tv.verification, tv.metadata, tv.samples
    out = FsPath(out_dir)
    existed = out.exists()
    tmp = out / f".trajectory.tmp{os.getpid()}"
    written: dict = {}
    geo_info = {"pieces": len(geo.pieces), "failures": list(geo.failures or []), "stops": list(map(int, geo.splits))}
    t0 = time.perf_counter()
    try:
        if ver.ok or force:
            meta["verification"] = {"passed": ver.ok, "violations": len(ver.violations),
                                    "first": ver.lines(10), "checked_points": ver.checked, "worst": ver.worst}
            files = write_all(scenario.robot, samples, meta, tmp, effort=effort)
            out.mkdir(parents=True, exist_ok=True)
            for kind, f in files.items():
                dst = out / FsPath(f).name
                if dst.is_dir():  # the bag of an earlier export: moved aside, then removed
                    old = out / f".{dst.name}.old{os.getpid()}"
                    os.replace(dst, old)
                    os.replace(f, dst)
                    shutil.rmtree(old, ignore_errors=True)
                else:
                    os.replace(f, dst)
                written[kind] = str(dst)
            if figures:
                from planner.export.figures import plot_trajectory

                written["png"] = str(plot_trajectory(scenario, written["json"], out / "trajectory.png"))
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
        if not written and not existed and out.exists() and not any(out.iterdir()):
            out.rmdir()  # nothing exported: leave no empty directory behind
    export_time = tv.sample_time + time.perf_counter() - t0
    if ver.ok:
        msg = f"{rep.summary()}; verified ({ver.checked} points); wrote {out}/trajectory.csv|json|yaml|_bag"
    elif force:
        msg = f"{rep.summary()}; VERIFICATION FAILED ({len(ver.violations)} violations), written anyway (--force)"
    else:
        msg = f"{rep.summary()}; VERIFICATION FAILED ({len(ver.violations)} violations): nothing written"
    return ExportReport(ver.ok, method, rep, ver, written, export_time, tv.verify_time, len(samples), msg, geo_info)
