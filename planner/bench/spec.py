"""What a benchmark runs: the request (scenarios x planners x time budgets x seeds) and the
single run.

A run is identified by :attr:`RunSpec.run_id` (scenario key, planner, time budget,
objective, seed); a finished run's record is stored under that id, so a benchmark that is
started again in the same output directory skips the runs it already has. Seeds are
``seed, seed + 1, ..., seed + runs - 1``, the same for every planner and scenario (common
random numbers: planners are compared on the same draws).

Time budget ``time`` [s]: the OMPL planners' time limit per segment (as ``mcdpr plan
--time``); the scenario-level planners (iterative, transcription, hybrid) take it as their
time limit (see :func:`planner.planning.multi_segment.plan_scenario`).

Timing ``timing``: the parametrization (cubic, toppra, ruckig; default toppra) every solved
path is timed with and whose trajectory is verified, as ``mcdpr plan --timing METHOD`` does
(:mod:`planner.bench.timing_hook`); None: paths are not timed. A run counts as solved only
when its trajectory passes (:func:`planner.bench.metrics.counts_as_solved`).
"""

from __future__ import annotations

import math

import hashlib
import re
from dataclasses import InitVar, asdict, dataclass, field
from pathlib import Path

from planner.errors import InputError

_SAFE = re.compile(r"[^A-Za-z0-9_.-]+")


def known_planners() -> tuple[str, ...]:
    """Every planner name ``plan_scenario`` accepts."""
    from planner.planning.multi_segment import planner_names

    return planner_names()


def is_ompl(planner: str) -> bool:
    """Whether ``planner`` is one of OMPL's (planned segment by segment, logged as
    ``geometric_NAME``); the scenario-level and user planners are not."""
    from planner.planning.ompl_planner import PLANNERS

    return planner in PLANNERS


def check_planner(name: str, source: str = "planners") -> str:
    from planner.planning.multi_segment import check_planner_name

    try:
        check_planner_name(name)
    except InputError as exc:
        raise InputError(source, "", exc.problem) from None
    return name


def resolve_scenario_file(ref: str) -> Path:
    """The file a scenario reference names (a path, or a shipped scenario's name), as
    :func:`planner.scenario.load_scenario` resolves it."""
    from planner.model.loader import shipped_file
    from planner.scenario.loader import SCENARIOS_DIR

    return shipped_file(ref, SCENARIOS_DIR, "scenarios").resolve()


def file_sha256(path: Path) -> str:
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


def portable_ref(ref: str) -> str:
    """A shipped scenario's name stays a name (every worker with the package finds it);
    any other reference becomes an absolute path (workers must see the same file)."""
    from planner.scenario.loader import SCENARIOS_DIR

    p = resolve_scenario_file(ref)
    if p.parent == SCENARIOS_DIR.resolve():
        return p.stem
    return str(p)


def fmt_time(t: float) -> str:
    return f"{float(t):g}"


@dataclass(frozen=True)
class RunSpec:
    """One planner run. ``scenario`` a shipped name or an absolute path; ``key`` the short
    name results use (the file stem); ``time`` [s] the budget (see the module docstring);
    ``scenario_sha256`` the scenario file's hash at the driver (the worker checks it);
    ``timing`` the parametrization method or None (see the module docstring)."""

    scenario: str
    key: str
    planner: str
    seed: int
    time: float
    objective: str = "length"
    scenario_sha256: str = ""
    timing: str | None = "toppra"
    save_path: bool = False

    @property
    def run_id(self) -> str:
        return _SAFE.sub("_", f"{self.key}__{self.planner}__t{fmt_time(self.time)}__{self.objective}__s{self.seed}")


@dataclass
class BenchRequest:
    """A benchmark: every planner on every scenario, for every time budget, ``runs`` seeds
    from ``seed``; ``timing`` the parametrization of the solved paths (None: not timed).
    ``toppra=False`` (older callers) is ``timing=None``."""

    scenarios: list[str]
    planners: list[str]
    runs: int = 10
    times: list[float] = field(default_factory=lambda: [5.0])
    seed: int = 1
    objective: str = "length"
    timing: str | None = "toppra"
    save_paths: bool = False
    toppra: InitVar[bool | None] = None

    def __post_init__(self, toppra: bool | None) -> None:
        if toppra is False:
            self.timing = None

    def validate(self) -> "BenchRequest":
        from planner.planning.ompl_planner import OBJECTIVES

        if not self.scenarios:
            raise InputError("scenarios", "", "name at least one scenario")
        if not self.planners:
            raise InputError("planners", "", "name at least one planner")
        for p in self.planners:
            check_planner(p)
        if len(set(self.planners)) != len(self.planners):
            raise InputError("planners", "", f"a planner is named twice: {','.join(self.planners)}")
        if not isinstance(self.runs, int) or self.runs < 1:
            raise InputError("runs", "", f"must be an integer >= 1, got {self.runs!r}")
        if not self.times or any(not (math.isfinite(t) and t > 0) for t in self.times):
            raise InputError("time", "", f"every time budget must be a finite number > 0 s, got {self.times}")
        if len(set(self.times)) != len(self.times):
            raise InputError("time", "", f"a time budget is named twice: {self.times}")
        if not isinstance(self.seed, int) or not 1 <= self.seed or self.seed + self.runs - 1 > 2 ** 63 - 1:
            raise InputError("seed", "", f"must be an integer >= 1 with seed + runs - 1 <= 2**63 - 1, "
                             f"got {self.seed!r}")
        if self.objective not in OBJECTIVES:
            raise InputError("objective", "", f"unknown objective {self.objective!r}; choose from {', '.join(OBJECTIVES)}")
        if self.timing is not None:
            from planner.timing.parametrize import METHODS

            if self.timing not in METHODS:
                raise InputError("timing", "", f"unknown parametrization {self.timing!r}; choose from "
                                 f"{', '.join(METHODS)} or none")
        keys = [resolve_scenario_file(s).stem for s in self.scenarios]
        if len(set(keys)) != len(keys):
            raise InputError("scenarios", "", f"two scenarios share a file name: {', '.join(keys)}")
        return self

    @property
    def seeds(self) -> list[int]:
        return list(range(self.seed, self.seed + self.runs))

    def run_specs(self) -> list[RunSpec]:
        """Every run, seeds outermost (an interrupted benchmark has every planner on every
        scenario for its first seeds), then time budgets, scenarios and planners."""
        self.validate()
        scen = []
        for s in self.scenarios:
            f = resolve_scenario_file(s)
            scen.append((portable_ref(s), f.stem, file_sha256(f)))
        return [RunSpec(ref, key, planner, seed, float(t), self.objective, sha, self.timing, self.save_paths)
                for seed in self.seeds for t in self.times for ref, key, sha in scen for planner in self.planners]

    def to_dict(self) -> dict:
        return asdict(self)
