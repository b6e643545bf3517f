"""Planner options typed on the command line: ``--set KEY=VALUE`` (repeatable) parsed as
TOML values and routed to the planner that takes them.

- ``transcription`` and ``hybrid``: fields of the scenario's ``[transcription]`` table
  (``k3``, ``k4``, ``steps``, ``waypoint_steps``, ``dt``, ...; validated as in a scenario
  file) and the solver's ``tol``, ``max_iter``, ``margin_repairs``, ``active_distance``,
  ``accept_iterate`` (0 or 1);
- ``iterative``: the fields of :class:`planner.planning.iterative.IterativeOptions`;
- OMPL planners take none (their settings are ``--time``, ``--objective``, ``--seed``).
"""

from __future__ import annotations

import dataclasses
import math
import tomllib

from planner.errors import InputError
from planner.scenario.model import Scenario

#: solver options of the transcription (and hybrid) planner: name -> (type, least value, largest value)
SOLVER_OPTIONS = {"tol": (float, 0.0, 1.0), "max_iter": (int, 1, 2 ** 31 - 1), "margin_repairs": (int, 0, 100),
                  "active_distance": (float, 0.0, 1e3), "accept_iterate": (int, 0, 1)}
TABLE_PLANNERS = ("transcription", "hybrid")


def parse_set(items: list[str] | None) -> dict:
    """``["k4=60", "waypoint_steps=[8, 32, 47]"]`` -> ``{"k4": 60, "waypoint_steps": [8, 32, 47]}``."""
    out: dict = {}
    for item in items or []:
        key, sep, text = item.partition("=")
        key = key.strip()
        if not sep or not key:
            raise InputError("--set", "", f"expected KEY=VALUE, got {item!r}")
        try:
            out[key] = tomllib.loads(f"v = {text.strip()}")["v"]
        except tomllib.TOMLDecodeError:
            raise InputError("--set", key, f"{text.strip()!r} is not a value (a number, true/false, a list "
                             "like [1, 2] or a quoted string)") from None
    return out


def apply(scenario: Scenario, planner: str, options: dict) -> tuple[Scenario, dict]:
    """The scenario with its ``[transcription]`` fields replaced and the keyword options of
    ``planner`` (see the module docstring)."""
    if not options:
        return scenario, {}
    if planner in TABLE_PLANNERS:
        from planner.scenario.loader import with_overrides
        from planner.scenario.model import TranscriptionSettings

        fields = {f.name for f in dataclasses.fields(TranscriptionSettings)}
        table = {k: v for k, v in options.items() if k in fields}
        kwargs = {}
        for k, v in options.items():
            if k in fields:
                continue
            if k not in SOLVER_OPTIONS:
                raise InputError("--set", k, f"unknown option of the {planner} planner; choose from "
                                 f"{', '.join(sorted(fields | set(SOLVER_OPTIONS)))}")
            kind, least, most = SOLVER_OPTIONS[k]
            ok = (isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)
                  and (kind is float or isinstance(v, int)) and (v > least if kind is float else v >= least)
                  and v <= most)
            if not ok:
                need = f"a number in ({least:g}, {most:g}]" if kind is float else f"an integer from {least} to {most}"
                raise InputError("--set", k, f"must be {need}, got {v!r}")
            kwargs[k] = kind(v)
        return with_overrides(scenario, "--set", transcription=table), kwargs
    if planner == "iterative":
        from planner.planning.iterative import IterativeOptions

        kwargs = {}
        defaults = IterativeOptions()
        for k, v in options.items():
            if not hasattr(defaults, k):
                names = ", ".join(f.name for f in dataclasses.fields(IterativeOptions))
                raise InputError("--set", k, f"unknown option of the iterative planner; choose from {names}")
            d = getattr(defaults, k)
            if isinstance(d, bool):
                ok = isinstance(v, bool)
            elif isinstance(d, int):
                ok = isinstance(v, int) and not isinstance(v, bool)
            elif isinstance(d, tuple):  # smoothing levels [m]; "raw" = the unsmoothed polyline
                ok = isinstance(v, list) and all(x == "raw" or (isinstance(x, (int, float)) and not isinstance(x, bool))
                                                 for x in v)
                v = tuple(None if x == "raw" else float(x) for x in v) if ok else v
            else:  # float or None (platform_step)
                ok = isinstance(v, (int, float)) and not isinstance(v, bool)
                v = float(v) if ok else v
            if not ok:
                what = {bool: "true or false", int: "an integer", tuple: 'a list of numbers (or "raw")'}.get(
                    type(d), "a number")
                raise InputError("--set", k, f"must be {what}, got {v!r}")
            kwargs[k] = v
        return scenario, kwargs
    raise InputError("--set", next(iter(options)), f"the OMPL planner {planner} takes no --set options (its "
                     "settings are --time, --objective and --seed); they are for iterative, transcription and hybrid")
