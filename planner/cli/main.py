"""The ``mcdpr`` command line: one sub-command per module in this package."""

from __future__ import annotations

import argparse
import logging
import re
import sys

from planner.errors import InputError

_NUMERIC = re.compile(r"^-[\d.]")
#: the library's error sources that stand for a command-line flag
FLAGS = {"planner": "--planner", "options": "--set", "time_limit": "--time", "seed_planner": "--seed-planner",
         **{name: f"--{name}" for name in ("bases", "cluster", "duration", "dynamic", "grid", "method", "objective",
                                            "planners", "rate", "runs", "seed", "substeps", "time", "timing",
                                            "workers")}}


def as_flags(exc: InputError) -> InputError:
    """The library's error in the CLI's terms: a source that is a library argument
    (``planner``, ``options``, ``rate``, ...) is named by its flag."""
    if exc.source in FLAGS:
        return InputError(FLAGS[exc.source], exc.field, exc.problem)
    return exc


def join_negative_values(argv: list[str], value_options: set[str]) -> list[str]:
    """Let options take values that start with '-' (negative coordinates): turn
    ``--platform -1,2`` into ``--platform=-1,2`` so argparse does not read a flag."""
    out: list[str] = []
    i = 0
    while i < len(argv):
        tok = argv[i]
        if tok in value_options and i + 1 < len(argv) and _NUMERIC.match(argv[i + 1]):
            out.append(f"{tok}={argv[i + 1]}")
            i += 2
            continue
        out.append(tok)
        i += 1
    return out


class OneLineParser(argparse.ArgumentParser):
    """Usage mistakes are reported in one line (``mcdpr tda: error: ...``), exit status 2."""

    def error(self, message: str):
        self.exit(2, f"{self.prog}: error: {message} (see {self.prog} --help)\n")


def setup_logging(level: int, stream=None) -> logging.Handler:
    """Print the library's log records (loggers ``planner.*``, one per subpackage) of
    ``level`` and above on ``stream`` (stderr at the time of each record), one line each;
    replaces the handler an earlier call installed."""
    log = logging.getLogger("planner")
    for h in [h for h in log.handlers if getattr(h, "_mcdpr", False)]:
        log.removeHandler(h)
    handler = _StderrHandler(stream)
    handler._mcdpr = True
    handler.setFormatter(logging.Formatter("%(message)s"))
    log.addHandler(handler)
    log.setLevel(level)
    log.propagate = False
    return handler


class _StderrHandler(logging.StreamHandler):
    """A stream handler that looks ``sys.stderr`` up at each record (so redirected and
    captured stderr streams receive them)."""

    def __init__(self, stream=None):
        super().__init__(stream or sys.stderr)
        self._fixed = stream

    def emit(self, record):
        self.stream = self._fixed or sys.stderr
        super().emit(record)


def build_parser() -> argparse.ArgumentParser:
    from planner.cli import (animate_cmd, bench_cmd, margin_cmd, plan_cmd, redundancy_cmd, run_cmd, scenario_cmd, study_cmd, tda_cmd,
                             time_cmd, verify_cmd, view_cmd)

    from planner import __version__

    parser = OneLineParser(prog="mcdpr", description="Planning and analysis of Mobile Cable-Driven Parallel Robots.")
    parser.add_argument("--version", action="version", version=f"mcdpr {__version__}")
    noise = parser.add_mutually_exclusive_group()
    noise.add_argument("--quiet", dest="log_quiet", action="store_true",
                       help="print only warnings and errors on stderr (no progress lines)")
    noise.add_argument("--verbose", dest="log_verbose", action="store_true",
                       help="also print the library's debug messages on stderr")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=OneLineParser)
    for mod in (tda_cmd, margin_cmd, study_cmd, plan_cmd, time_cmd, verify_cmd, run_cmd, bench_cmd, redundancy_cmd, scenario_cmd, view_cmd, animate_cmd):
        mod.register(sub)
    return parser


VALUE_OPTIONS = {"--platform", "--bases", "--wrench", "--payload", "--config", "--out", "--rws-box", "--grid", "--twist",
                 "--twist-box", "--duration", "--rate", "--time", "--seed", "--margin-min", "--rho-range", "--masses",
                 "--fps", "--speed", "--size"}


#: commands that plan with the OMPL planners, whose first run on a machine compiles kernels
#: in a second process (planner.kernels) started before the parser imports the planners
PLANNING_COMMANDS = ("plan", "run")


def main(argv: list[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    command = next((a for a in argv if not a.startswith("-")), None)
    if command in PLANNING_COMMANDS and not {"-h", "--help"} & set(argv):
        from planner.kernels import announce_compiles, compile_margin_in_background

        announce_compiles(command)
        compile_margin_in_background()  # nothing on a warm cache; at most one per process
    parser = build_parser()
    args = parser.parse_args(join_negative_values(argv, VALUE_OPTIONS))
    if not getattr(args, "command", None):
        parser.print_help()
        return 2
    from planner.kernels import announce_compiles

    setup_logging(logging.WARNING if args.log_quiet else logging.DEBUG if args.log_verbose else logging.INFO)
    announce_compiles(args.command)
    try:
        for name in ("out", "export", "scenario", "path", "trajectory", "job", "config", "robot"):
            if getattr(args, name, None) == "":
                raise InputError(f"--{name}" if name in ("out", "export", "config") else name, "", "must not be empty")
        return int(args.func(args) or 0)
    except InputError as exc:
        print(f"mcdpr {args.command}: error: {as_flags(exc)}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"mcdpr {args.command}: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:  # output piped into head and closed: not an error of ours
        import os

        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 0
    except OSError as exc:
        if exc.filename is None:  # not a path the user gave (a library, a socket): a real error, shown whole
            raise
        # an output (or input) path the system refuses: say which, in one line
        print(f"mcdpr {args.command}: error: {exc.filename}: {exc.strerror or exc}", file=sys.stderr)
        return 2
    except MemoryError:
        print(f"mcdpr {args.command}: error: out of memory (a request this large, e.g. many samples or grid "
              "points, does not fit this machine)", file=sys.stderr)
        return 2
