"""Typed records of what each shipped planner reports beside its path
(:attr:`planner.planning.result.PlanResult.extras`).

A planner's statistics are stored in ``path.json`` as the ``extra`` mapping (documented in
docs/formats.md); :func:`extras_of` reads that mapping into the record of the planner that
wrote it, so code that uses a result reads typed fields (``result.extras.ipopt_status``)
rather than string keys. Every record keeps the whole mapping as ``record`` (nothing is
lost, and fields a later version adds stay reachable). A planner without a record of its
own (a user's planner) gets :class:`PlannerExtras`.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import ClassVar


def _float(x) -> float | None:
    return None if x is None else float(x)


def _int(x) -> int | None:
    return None if x is None else int(x)


@dataclass(frozen=True)
class PlannerExtras:
    """Any planner: ``record`` the planner's ``extra`` mapping as written."""

    record: dict = field(default_factory=dict, repr=False)

    #: the mapping keys this record reads into fields
    KEYS: ClassVar[tuple[str, ...]] = ()

    @classmethod
    def of(cls, extra: dict) -> "PlannerExtras":
        return cls(record=dict(extra))


@dataclass(frozen=True)
class OmplExtras(PlannerExtras):
    """An OMPL planner, way-point by way-point (per-segment statistics are in
    :attr:`PlanResult.segments`): ``wall_time`` [s] of the whole run (kernel set-up
    included; None on a failure), ``failed_segment`` (0-based, None on success)."""

    wall_time: float | None = None
    failed_segment: int | None = None

    KEYS: ClassVar[tuple[str, ...]] = ("wall_time", "failed_segment")

    @classmethod
    def of(cls, extra: dict) -> "OmplExtras":
        return cls(record=dict(extra), wall_time=_float(extra.get("wall_time")),
                   failed_segment=_int(extra.get("failed_segment")))


@dataclass(frozen=True)
class IterativeExtras(PlannerExtras):
    """The iterative planner, summed over its segments: ``iterations`` of the base search,
    ``combinations`` of base steps tried, ``validity_checks``, ``margin_evaluations``,
    ``step_reductions``; ``options`` the options it ran with; ``failed_segment``."""

    iterations: int = 0
    combinations: int = 0
    validity_checks: int = 0
    margin_evaluations: int = 0
    step_reductions: int = 0
    options: dict = field(default_factory=dict)
    failed_segment: int | None = None

    COUNTS: ClassVar[tuple[str, ...]] = ("iterations", "combinations", "validity_checks", "margin_evaluations",
                                         "step_reductions")
    KEYS: ClassVar[tuple[str, ...]] = COUNTS + ("options", "failed_segment")

    @classmethod
    def of(cls, extra: dict) -> "IterativeExtras":
        return cls(record=dict(extra), **{k: int(extra.get(k, 0)) for k in cls.COUNTS},
                   options=dict(extra.get("options") or {}), failed_segment=_int(extra.get("failed_segment")))


@dataclass(frozen=True)
class TranscriptionExtras(PlannerExtras):
    """The direct transcription: ``ipopt_status`` and ``iterations`` of IPOPT's last solve,
    ``build_time``, ``solve_time``, ``total_time`` [s], ``cache_hit`` (the built NLP was
    reused), ``objective`` (the NLP's cost at the solution), ``dt`` [s] the step time and
    ``steps`` their number, ``n_variables``, ``n_constraints``, ``initial`` (the initial
    guess used), ``accepted_iterate`` (IPOPT's last iterate accepted by the check with dt
    raised; None when IPOPT converged), ``check`` (the independent check's summary)."""

    ipopt_status: str = ""
    iterations: int = 0
    build_time: float = 0.0
    solve_time: float = 0.0
    total_time: float = 0.0
    cache_hit: bool = False
    objective: float | None = None
    dt: float | None = None
    steps: int = 0
    n_variables: int = 0
    n_constraints: int = 0
    initial: str = ""
    accepted_iterate: dict | None = None
    check: str = ""

    KEYS: ClassVar[tuple[str, ...]] = ("ipopt_status", "iterations", "build_time", "solve_time", "total_time",
                                       "cache_hit", "objective", "dt", "steps", "n_variables", "n_constraints",
                                       "initial", "accepted_iterate", "check")

    @classmethod
    def of(cls, extra: dict) -> "TranscriptionExtras":
        g = extra.get
        return cls(record=dict(extra), ipopt_status=str(g("ipopt_status", "")), iterations=int(g("iterations") or 0),
                   build_time=float(g("build_time") or 0.0), solve_time=float(g("solve_time") or 0.0),
                   total_time=float(g("total_time") or 0.0), cache_hit=bool(g("cache_hit", False)),
                   objective=_float(g("objective")), dt=_float(g("dt")), steps=int(g("steps") or 0),
                   n_variables=int(g("n_variables") or 0), n_constraints=int(g("n_constraints") or 0),
                   initial=str(g("initial") or ""), accepted_iterate=g("accepted_iterate"),
                   check=str(g("check") or ""))


@dataclass(frozen=True)
class HybridExtras(TranscriptionExtras):
    """The hybrid planner: the transcription's fields (of the optimized path; of the failed
    attempt under ``transcription`` when the seed path is returned), ``seed_path`` (the seed
    planner's name, status, reason, planning time, lengths, and ``retry`` when it ran the
    transcription again without the seed) and ``not_optimized`` (IPOPT's reason when the
    validated seed path is returned; empty otherwise)."""

    seed_path: dict = field(default_factory=dict)
    not_optimized: str = ""

    KEYS: ClassVar[tuple[str, ...]] = TranscriptionExtras.KEYS + ("seed_path", "not_optimized")

    @classmethod
    def of(cls, extra: dict) -> "HybridExtras":
        tx = extra.get("transcription") if extra.get("not_optimized") else None
        base = TranscriptionExtras.of(tx if isinstance(tx, dict) else extra)
        fields = {k: getattr(base, k) for k in TranscriptionExtras.KEYS}
        return cls(record=dict(extra), seed_path=dict(extra.get("seed_path") or {}),
                   not_optimized=str(extra.get("not_optimized") or ""), **fields)


#: the record of each shipped scenario-level planner; OMPL planners share OmplExtras
_BY_PLANNER: dict[str, type[PlannerExtras]] = {
    "iterative": IterativeExtras, "transcription": TranscriptionExtras, "hybrid": HybridExtras}


@dataclass(frozen=True)
class SegmentExtras:
    """What an OMPL planner measured on one segment (``extra["segments"][k]`` in
    ``path.json``, docs/formats.md): ``solve_time`` [s] in the planner, ``setup_time`` [s]
    before it, ``layout_search_time`` [s] of the goal layouts (``goal_layouts`` of them),
    ``state_checks`` (OMPL's validity calls), ``edges_checked``, ``full_checks`` (every
    configuration the checker evaluated, edge samples included) and ``checks_per_second``,
    ``graph_states`` / ``graph_motions`` (the planner data's vertices and edges),
    ``approximate`` (OMPL stopped with an approximate solution only), ``raw_states`` and
    ``raw_platform_length`` [m] of the path before simplification, ``simplify_time`` [s];
    None where the segment did not get that far. ``record`` keeps the whole mapping."""

    solve_time: float | None = None
    setup_time: float | None = None
    layout_search_time: float | None = None
    goal_layouts: int | None = None
    state_checks: int | None = None
    edges_checked: int | None = None
    full_checks: int | None = None
    checks_per_second: float | None = None
    graph_states: int | None = None
    graph_motions: int | None = None
    approximate: bool | None = None
    raw_states: int | None = None
    raw_platform_length: float | None = None
    simplify_time: float | None = None
    record: dict = field(default_factory=dict, repr=False)

    _FLOATS: ClassVar[tuple[str, ...]] = ("solve_time", "setup_time", "layout_search_time", "checks_per_second",
                                          "raw_platform_length", "simplify_time")
    _INTS: ClassVar[tuple[str, ...]] = ("goal_layouts", "state_checks", "edges_checked", "full_checks", "graph_states",
                                        "graph_motions", "raw_states")

    @classmethod
    def of(cls, stats: dict) -> "SegmentExtras":
        approx = stats.get("approximate")
        return cls(**{k: _float(stats.get(k)) for k in cls._FLOATS}, **{k: _int(stats.get(k)) for k in cls._INTS},
                   approximate=None if approx is None else bool(approx), record=dict(stats))


def extras_class(planner_name: str) -> type[PlannerExtras]:
    """The extras record of the planner called ``planner_name``."""
    if planner_name in _BY_PLANNER:
        return _BY_PLANNER[planner_name]
    from planner.planning.ompl_planner import PLANNERS

    return OmplExtras if planner_name in PLANNERS else PlannerExtras


def extras_of(planner_name: str, extra: dict) -> PlannerExtras:
    """``extra`` (a path's statistics mapping) read into the record of its planner."""
    return extras_class(planner_name).of(extra or {})
