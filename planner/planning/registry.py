"""Planners by name: the ones the package ships and any a user adds.

Every planner is a :class:`PlannerEntry`: a ``name``, a ``solve(request) -> PlanResult``
function over a :class:`PlanRequest` (the scenario, the time limit, the seed and the
planner's own options), whether it plans the whole scenario itself (``scenario_level``) or
one segment at a time through OMPL, and a function that checks its options before any
planning. :func:`planner.planning.multi_segment.plan_scenario`, and so the CLI, ``mcdpr
bench`` and the jobs, find planners here only.

A user adds a planner without touching the package, either in the process
(:func:`register_planner`) or, so that every process sees it (``mcdpr`` and the benchmark's
worker processes), through an entry point of their own distribution::

    [project.entry-points."mcdpr.planners"]
    my_planner = "my_package.module:entry"     # a PlannerEntry

Entry points are loaded the first time a planner name is looked up. A name that is already
taken is refused (the shipped planners keep theirs).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from importlib.metadata import entry_points

from planner.errors import InputError
from planner.planning.result import PlanResult
from planner.scenario.model import Scenario

#: entry-point group of user planners
ENTRY_POINT_GROUP = "mcdpr.planners"


@dataclass(frozen=True)
class PlanRequest:
    """What every planner is given: ``scenario``; ``time_limit`` [s] (per segment for the
    OMPL planners, the whole run for scenario-level ones; None: the scenario's own);
    ``seed`` of the random number generators; ``objective`` (OMPL's optimisation objective:
    length, margin or combined); ``options`` the planner's own: the typed record its
    entry's ``check_options`` returned (shipped planners: :mod:`planner.planning.options`),
    or a mapping of keyword options from code that calls ``plan_scenario`` with keywords."""

    scenario: Scenario
    time_limit: float | None
    seed: int
    objective: str = "length"
    options: object = field(default_factory=dict)


def _no_options(name: str) -> Callable[[Scenario, Mapping], tuple[Scenario, dict]]:
    def check(scenario: Scenario, options: Mapping) -> tuple[Scenario, dict]:
        if options:
            raise InputError("options", next(iter(options)), f"the {name} planner takes no options")
        return scenario, {}

    return check


@dataclass(frozen=True)
class PlannerEntry:
    """A planner: ``name``; ``solve(request) -> PlanResult``; ``scenario_level`` (False:
    planned segment by segment, way-point to way-point); ``check_options(scenario, options)
    -> (scenario, options)`` refuses unknown or bad options with an :class:`InputError`
    naming the option, and returns the scenario and the options record the planner runs
    with (default: no options taken); ``summary`` one line for listings."""

    name: str
    solve: Callable[[PlanRequest], PlanResult]
    scenario_level: bool = True
    check_options: Callable[[Scenario, Mapping], tuple[Scenario, object]] | None = None
    summary: str = ""

    def options_for(self, scenario: Scenario, options: Mapping) -> tuple[Scenario, object]:
        check = self.check_options or _no_options(self.name)
        return check(scenario, dict(options))


_REGISTRY: dict[str, PlannerEntry] = {}
_entry_points_loaded: list[bool] = []


def register_planner(entry: PlannerEntry) -> PlannerEntry:
    """Add ``entry`` under its name; a name already taken is an :class:`InputError`."""
    if not isinstance(entry, PlannerEntry):
        raise InputError("planner", "", f"expected a PlannerEntry, got {type(entry).__name__}")
    if not entry.name or not isinstance(entry.name, str) or not entry.name.replace("_", "").isalnum():
        raise InputError("planner", "name", f"must be letters, digits and underscores, got {entry.name!r}")
    _builtins()
    if entry.name in _REGISTRY and _REGISTRY[entry.name] is not entry:
        raise InputError("planner", "name", f"{entry.name!r} is taken by another planner")
    _REGISTRY[entry.name] = entry
    return entry


def unregister_planner(name: str) -> None:
    """Remove a planner a user registered (the shipped ones stay)."""
    from planner.planning import builtin_planners

    if name in builtin_planners.names():
        raise InputError("planner", "name", f"{name!r} is a shipped planner")
    _REGISTRY.pop(name, None)


def _builtins() -> None:
    if not _REGISTRY:
        from planner.planning import builtin_planners

        for entry in builtin_planners.entries():
            _REGISTRY[entry.name] = entry


def _load_entry_points() -> None:
    if _entry_points_loaded:
        return
    _entry_points_loaded.append(True)
    for ep in entry_points(group=ENTRY_POINT_GROUP):
        try:
            entry = ep.load()
        except Exception as exc:  # a broken plug-in must not break the shipped planners
            raise InputError(f"entry point {ep.name} ({ep.value})", "", f"cannot be loaded: {exc}") from exc
        register_planner(entry)


def planners() -> dict[str, PlannerEntry]:
    """Every planner by name: the shipped ones, then the registered ones."""
    _builtins()
    _load_entry_points()
    return dict(_REGISTRY)


def planner_names() -> tuple[str, ...]:
    return tuple(planners())


def get_planner(name: str) -> PlannerEntry:
    """The planner called ``name``, or an :class:`InputError` listing the names (and the
    name meant, when only its case differs)."""
    table = planners()
    if name in table:
        return table[name]
    close = [p for p in table if p.lower() == str(name).lower()]
    hint = f" (did you mean {close[0]}?)" if close else ""
    raise InputError("planner", "", f"unknown planner {name!r}{hint}; choose from {', '.join(table)}")
