"""Shared, cached inputs of the timing, export and verify tests: the MoPICK test scenario,
an RRTConnect path of it (seeded) and its three exported trajectories. Other test
directories import this module after putting tests/timing on sys.path."""

from __future__ import annotations

import atexit
import functools
import shutil
import sys
import tempfile
from pathlib import Path

_TMP = Path(tempfile.mkdtemp(prefix="mcdpr-timing-tests-"))
atexit.register(shutil.rmtree, _TMP, True)


def tmp_root() -> Path:
    return _TMP


@functools.lru_cache(maxsize=None)
def scenario(name: str = "mopick_test"):
    from planner.scenario import load_scenario

    return load_scenario(name)


@functools.lru_cache(maxsize=None)
def rrt_path(name: str = "mopick_test"):
    from planner.planning.multi_segment import plan_scenario

    p = plan_scenario(scenario(name), "RRTConnect", 10, seed=1)
    assert p.ok, p.reason
    return p


@functools.lru_cache(maxsize=None)
def path_file(name: str = "mopick_test") -> Path:
    f = _TMP / name / "path.json"
    rrt_path(name).to_json(f)
    return f


@functools.lru_cache(maxsize=None)
def exported(method: str, name: str = "mopick_test"):
    """ExportReport of time_and_export for ``method`` (files under a temporary directory)."""
    from planner.pipeline import time_and_export

    return time_and_export(scenario(name), rrt_path(name), method, _TMP / name / method)


def cli(module, argv: list[str]) -> tuple[int, str, str]:
    """Run a command module (register/run) through its own parser like ``mcdpr``: returns
    (exit status, stdout, stderr); InputErrors become one stderr line and status 2."""
    import contextlib
    import io

    from planner.cli.main import OneLineParser, as_flags
    from planner.errors import InputError

    parser = OneLineParser(prog="mcdpr")
    sub = parser.add_subparsers(dest="command", parser_class=OneLineParser)
    module.register(sub)
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            args = parser.parse_args(argv)
            rc = int(args.func(args) or 0)
        except InputError as exc:
            print(f"mcdpr {argv[0]}: error: {as_flags(exc)}", file=sys.stderr)  # as cli.main prints it
            rc = 2
        except SystemExit as exc:
            rc = int(exc.code or 0)
    return rc, out.getvalue(), err.getvalue()


__all__ = ["scenario", "rrt_path", "path_file", "exported", "cli", "tmp_root"]
