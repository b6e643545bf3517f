"""Planner options typed on the command line: ``--set KEY=VALUE`` (repeatable) parsed as
TOML values and checked by the planner that takes them (:mod:`planner.planning.options`
for the shipped ones, through the planner registry); errors name ``--set``. OMPL planners
take none (their settings are ``--time``, ``--objective``, ``--seed``).
"""

from __future__ import annotations

import tomllib

from planner.errors import InputError
from planner.scenario.model import Scenario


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


def apply(scenario: Scenario, planner: str, options: dict) -> tuple[Scenario, object]:
    """The scenario and the options record ``planner`` runs with (see the module docstring;
    no options: the planner's defaults)."""
    from planner.planning.registry import get_planner

    entry = get_planner(planner)
    if options and not entry.scenario_level and entry.check_options is None:
        raise InputError("--set", next(iter(options)), f"the OMPL planner {planner} takes no --set options (its "
                         "settings are --time, --objective and --seed); they are for iterative, transcription and "
                         "hybrid")
    try:
        return entry.options_for(scenario, options)
    except InputError as exc:
        if exc.source == "options":
            raise InputError("--set", exc.field, exc.problem) from None
        raise
