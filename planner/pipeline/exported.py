"""Time, verify and export a planned path (``mcdpr time``, ``mcdpr plan --timing``, jobs).

:func:`time_and_export` writes ``trajectory.csv``, ``.json``, ``.yaml`` and the bag of the
samples :func:`planner.pipeline.time_and_verify` verified into a temporary directory and
moves them into place only when the verification passed (or with ``force``, marked
unverified in the JSON's metadata): every trajectory the project exports passes the
verifier.
"""

from __future__ import annotations

import os
import shutil
import time
from dataclasses import dataclass, field
from pathlib import Path as FsPath

from planner.exporters.writers import write_all
from planner.pipeline.verified import VerifiedTiming, time_and_verify
from planner.planning.path import Path
from planner.scenario.model import Scenario
from planner.timing.limits import JointLimits
from planner.timing.rates import DEFAULT_RATE
from planner.timing.report import TimingReport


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


def time_and_export(scenario: Scenario, path: Path, method: str, out_dir, rate: float = DEFAULT_RATE,
                    duration: float | None = None, dynamic: bool = False, *, limits: JointLimits | None = None,
                    force: bool = False, figures: bool = False, verify_options=None,
                    effort: str = "none", drive: str = "smooth") -> ExportReport:
    """Time, sample and verify ``path`` (:func:`time_and_verify`), then write
    ``trajectory.csv``, ``trajectory.json``, ``trajectory.yaml`` and the bag
    ``trajectory_bag/`` (JointTrajectory effort: ``effort``, "none" or "tensions") into ``out_dir`` when
    the verification passed (or with ``force``; see the module docstring). With ``figures``
    also ``trajectory.png`` (joint positions, velocities against limits, tensions and
    normalised ZMP). ``drive``: how diff-drive bases are driven
    (:data:`planner.timing.geometric.DRIVES`)."""
    tv = time_and_verify(scenario, path, method, rate, duration, dynamic, limits=limits,
                         verify_options=verify_options, drive=drive)
    return write_verified(scenario, tv, out_dir, force=force, figures=figures, effort=effort)


def write_verified(scenario: Scenario, tv: VerifiedTiming, out_dir, *, force: bool = False, figures: bool = False,
                   effort: str = "none") -> ExportReport:
    """Write the files of a verified timing (:func:`~planner.pipeline.time_and_verify`) into
    ``out_dir`` as :func:`time_and_export` does: only when it passed, or with ``force``."""
    method = tv.method
    rep, geo, ver, meta, samples = tv.timing, tv.geo, tv.verification, dict(tv.metadata), tv.samples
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
                from planner.viz.trajectory import plot_trajectory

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
