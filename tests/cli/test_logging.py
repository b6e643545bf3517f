"""The library logs (one logger per subpackage, ``planner.*``); the CLI prints the records
on stderr, fewer with ``--quiet``, more with ``--verbose``."""

from __future__ import annotations

import io
import logging

import pytest

from planner.cli.main import build_parser, setup_logging


@pytest.fixture(autouse=True)
def restore_logging():
    log = logging.getLogger("planner")
    handlers, level, propagate = list(log.handlers), log.level, log.propagate
    yield
    log.handlers[:] = handlers
    log.setLevel(level)
    log.propagate = propagate


@pytest.mark.parametrize("level, shown", [(logging.INFO, ["info", "warning"]), (logging.WARNING, ["warning"]),
                                          (logging.DEBUG, ["debug", "info", "warning"])])
def test_records_of_the_level_and_above_are_printed(level, shown):
    stream = io.StringIO()
    setup_logging(level, stream)
    log = logging.getLogger("planner.jobs")
    log.debug("debug")
    log.info("info")
    log.warning("warning")
    assert stream.getvalue().splitlines() == shown


def test_a_second_setup_replaces_the_first():
    first, second = io.StringIO(), io.StringIO()
    setup_logging(logging.INFO, first)
    setup_logging(logging.INFO, second)
    logging.getLogger("planner.bench").info("once")
    assert first.getvalue() == "" and second.getvalue() == "once\n"
    assert sum(getattr(h, "_mcdpr", False) for h in logging.getLogger("planner").handlers) == 1


def test_quiet_and_verbose_are_options_of_every_command():
    p = build_parser()
    a = p.parse_args(["--quiet", "tda", "mopick", "--platform", "0,0,0.5", "--bases", "1,1,0;-1,1,0;-1,-1,0;1,-1,0"])
    assert a.log_quiet and not a.log_verbose
    assert p.parse_args(["--verbose", "verify", "x.json", "--scenario", "mopick_test"]).log_verbose
    with pytest.raises(SystemExit):
        p.parse_args(["--quiet", "--verbose", "tda", "mopick"])
