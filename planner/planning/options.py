"""Options of the shipped scenario-level planners, checked before any planning (one
definition each; the CLI's ``--set KEY=VALUE`` and the Python API pass them here through
:meth:`planner.planning.registry.PlannerEntry.options_for`).

- ``transcription`` and ``hybrid``: fields of the scenario's ``[transcription]`` table
  (``k3``, ``k4``, ``steps``, ``waypoint_steps``, ``dt``, ...; validated as in a scenario
  file, returned in the scenario) and the solver's ``tol``, ``max_iter``,
  ``margin_repairs``, ``active_distance``;
- ``iterative``: the fields of :class:`planner.planning.iterative.IterativeOptions`.

Each check returns the scenario the planner runs on and the planner's typed options record
(:class:`TranscriptionOptions`, :class:`HybridOptions`,
:class:`~planner.planning.iterative.IterativeOptions`); unset fields mean the planner's own
default, which is written once, in the planner. Errors are
:class:`~planner.errors.InputError` with source ``options`` and the option's name as the
field.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass

from planner.errors import InputError
from planner.scenario.model import Scenario

#: solver options of the transcription (and hybrid) planner: name -> (type, least value, largest value)
SOLVER_OPTIONS = {"tol": (float, 0.0, 1.0), "max_iter": (int, 1, 2 ** 31 - 1), "margin_repairs": (int, 0, 100),
                  "active_distance": (float, 0.0, 1e3), "accept_iterate": (int, 0, 1)}


@dataclass(frozen=True)
class TranscriptionOptions:
    """Options of the transcription planner beyond the scenario's ``[transcription]`` table:
    IPOPT's ``tol`` and ``max_iter``, ``margin_repairs`` (re-solves raising the floors of
    steps whose margin dips between them), ``active_distance`` [m] (pairs farther than this
    at the guess get no rows), ``accept_iterate`` (1: at IPOPT's stop, keep its last iterate
    when the independent check accepts it); None: the planner's default. ``progress(iteration,
    objective, seconds)`` is called every few seconds of IPOPT's run."""

    tol: float | None = None
    max_iter: int | None = None
    margin_repairs: int | None = None
    active_distance: float | None = None
    accept_iterate: int | None = None
    progress: Callable[[int, float, float], None] | None = None

    def keywords(self) -> dict:
        """The set fields, as the planner function's keyword arguments."""
        return {f.name: getattr(self, f.name) for f in dataclasses.fields(self) if getattr(self, f.name) is not None}


@dataclass(frozen=True)
class HybridOptions:
    """The hybrid planner's ``seed_planner`` (whose path seeds the transcription) and the
    transcription's options."""

    seed_planner: str | None = None
    transcription: TranscriptionOptions = TranscriptionOptions()

    def keywords(self) -> dict:
        out = self.transcription.keywords()
        if self.seed_planner is not None:
            out["seed_planner"] = self.seed_planner
        return out


def transcription_options(scenario: Scenario, options: Mapping,
                          planner: str = "transcription") -> tuple[Scenario, TranscriptionOptions]:
    """The scenario with its ``[transcription]`` fields replaced, and the solver options."""
    from planner.scenario.loader import with_overrides
    from planner.scenario.model import TranscriptionSettings

    fields = {f.name for f in dataclasses.fields(TranscriptionSettings)}
    table = {k: v for k, v in options.items() if k in fields}
    planning = {k: options[k] for k in ("margin_min",) if k in options}  # the scenario's [planning] value
    kwargs = {}
    for k, v in options.items():
        if k in fields or k in planning:
            continue
        if k not in SOLVER_OPTIONS:
            raise InputError("options", k, f"unknown option of the {planner} planner; choose from "
                             f"{', '.join(sorted(fields | set(SOLVER_OPTIONS) | {'margin_min'}))}")
        kind, least, most = SOLVER_OPTIONS[k]
        ok = (isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)
              and (kind is float or isinstance(v, int)) and (v > least if kind is float else v >= least)
              and v <= most)
        if not ok:
            need = f"a number in ({least:g}, {most:g}]" if kind is float else f"an integer from {least} to {most}"
            raise InputError("options", k, f"must be {need}, got {v!r}")
        kwargs[k] = kind(v)
    over = {**({"transcription": table} if table else {}), **({"planning": planning} if planning else {})}
    return (with_overrides(scenario, "options", **over) if over else scenario), TranscriptionOptions(**kwargs)


def hybrid_options(scenario: Scenario, options: Mapping) -> tuple[Scenario, HybridOptions]:
    """The transcription's options, and ``seed_planner`` (the name of the planner whose path
    seeds the transcription)."""
    options = dict(options)
    seed_planner = options.pop("seed_planner", None)
    scenario, transcription = transcription_options(scenario, options, "hybrid")
    if seed_planner is not None:
        from planner.planning.registry import get_planner

        if not isinstance(seed_planner, str):
            raise InputError("options", "seed_planner", f"must be a planner name, got {seed_planner!r}")
        try:
            get_planner(seed_planner)
        except InputError as exc:
            raise InputError("options", "seed_planner", exc.problem) from None
    return scenario, HybridOptions(seed_planner, transcription)


def iterative_options(scenario: Scenario, options: Mapping):
    """The :class:`~planner.planning.iterative.IterativeOptions` of ``options`` (its fields
    typed and checked)."""
    from planner.planning.iterative import IterativeOptions

    kwargs = {}
    defaults = IterativeOptions()
    for k, v in options.items():
        if not hasattr(defaults, k):
            names = ", ".join(f.name for f in dataclasses.fields(IterativeOptions))
            raise InputError("options", k, f"unknown option of the iterative planner; choose from {names}")
        d = getattr(defaults, k)
        if isinstance(d, bool):
            ok = isinstance(v, bool)
        elif isinstance(d, int):
            ok = isinstance(v, int) and not isinstance(v, bool)
        elif isinstance(d, tuple):  # smoothing levels [m]; "raw" = the unsmoothed polyline
            ok = isinstance(v, (list, tuple)) and all(
                x is None or x == "raw" or (isinstance(x, (int, float)) and not isinstance(x, bool)) for x in v)
            v = tuple(None if x is None or x == "raw" else float(x) for x in v) if ok else v
        else:  # float or None (platform_step)
            ok = isinstance(v, (int, float)) and not isinstance(v, bool)
            v = float(v) if ok else v
        if not ok:
            what = {bool: "true or false", int: "an integer", tuple: 'a list of numbers (or "raw")'}.get(
                type(d), "a number")
            raise InputError("options", k, f"must be {what}, got {v!r}")
        kwargs[k] = v
    try:
        return scenario, IterativeOptions.of(kwargs)
    except InputError as exc:  # a value the record refuses (e.g. min_step > step)
        raise InputError("options", exc.field, exc.problem) from None
