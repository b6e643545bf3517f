"""Format names and versions of the JSON files the package writes (fields of each:
docs/formats.md and docs/bench.md).

Every such file opens with ``"format": NAME, "version": N``. A writer puts
:meth:`Format.stamp` first in its document; a reader calls :meth:`Format.check`, which
refuses a file of another format or of a newer version in one line
(:class:`planner.errors.InputError`). Files that older versions of this package wrote
without these two fields are read as version 1 where the reader allows it
(``legacy=True``): their fields are the same.
"""

from __future__ import annotations

from dataclasses import dataclass

from planner.errors import InputError


@dataclass(frozen=True)
class Format:
    """``name`` (the file's ``format``), ``version`` (the one this package writes and reads)
    and ``what`` (how a message names such a file, e.g. "a path file")."""

    name: str
    version: int
    what: str

    def stamp(self) -> dict:
        """``{"format": name, "version": version}``, the first fields of a written file."""
        return {"format": self.name, "version": self.version}

    def matches(self, doc) -> bool:
        """Whether ``doc`` says it is of this format (any version)."""
        return isinstance(doc, dict) and doc.get("format") == self.name

    def check(self, doc, source: str, legacy: bool = False) -> None:
        """Raise an :class:`InputError` naming ``source`` when ``doc`` is not of this format
        or is of a version this package does not read. With ``legacy``, a document without
        a ``format`` field is accepted as version 1 (written before files carried one)."""
        if not isinstance(doc, dict):
            raise InputError(source, "", f"not {self.what} (expected a JSON object of format {self.name!r}, got "
                             f"{type(doc).__name__})")
        if "format" not in doc and legacy:
            return
        if doc.get("format") != self.name:
            found = f"format {doc['format']!r}" if "format" in doc else "no format field"
            raise InputError(source, "format", f"not {self.what} ({found}; expected format {self.name!r})")
        v = doc.get("version")
        if v == self.version:
            return
        if isinstance(v, int) and not isinstance(v, bool) and v > self.version:
            raise InputError(source, "version", f"{self.name!r} version {v} was written by a newer mcdpr; this one "
                             f"reads version {self.version} (upgrade mcdpr-planner)")
        raise InputError(source, "version", f"this reader knows version {self.version} of {self.name!r}, the file "
                         f"says {v!r}")


#: path.json (planner.planning.path)
PATH = Format("mcdpr-path", 1, "a path file")
#: trajectory.json (planner.exporters)
TRAJECTORY = Format("mcdpr-trajectory", 1, "an exported trajectory")
#: a job's report.json (planner.jobs.runner)
JOB_REPORT = Format("mcdpr-job-report", 1, "a job report")
#: manifest.json of a job's output directory (planner.jobs.manifest): what a re-run may skip
JOB_MANIFEST = Format("mcdpr-job-manifest", 1, "a job manifest")
#: summary.json of ``mcdpr run`` over several jobs (planner.jobs.batch)
JOB_SUMMARY = Format("mcdpr-job-summary", 1, "a summary of jobs")
#: the JSON beside a workspace figure (mcdpr workspace)
WORKSPACE = Format("mcdpr-workspace", 1, "a workspace map")
#: rooms.json, the index of generated rooms (planner.rooms.generate)
ROOMS = Format("mcdpr-rooms", 1, "a room index")
#: a benchmark's runs/<run id>.json (planner.bench.record)
BENCH_RUN = Format("mcdpr-bench-run", 1, "a benchmark run record")
#: a benchmark's bench.json (planner.bench.runner)
BENCH_MANIFEST = Format("mcdpr-bench", 1, "a benchmark manifest")
#: a benchmark's environment.json (planner.bench.runner)
BENCH_ENVIRONMENT = Format("mcdpr-bench-environment", 1, "a benchmark environment")
#: ``mcdpr verify --json`` (planner.verification.checker.VerificationReport.to_dict)
VERIFICATION = Format("mcdpr-verification", 1, "a verification report")
#: ``mcdpr tda --json``
TDA_RESULT = Format("mcdpr-tda", 1, "a tension distribution result")
#: ``mcdpr margin --json``
MARGIN_RESULT = Format("mcdpr-margin", 1, "a capacity margin result")
#: summary.json of ``mcdpr redundancy`` (planner.redundancy.report)
REDUNDANCY_SUMMARY = Format("mcdpr-redundancy", 1, "a redundancy study summary")
#: summary.json of ``mcdpr study tda`` (planner.studies.tda_study)
TDA_STUDY = Format("mcdpr-tda-study", 1, "a TDA study summary")
