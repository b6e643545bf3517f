"""``mcdpr bench`` through a parser built with its register(): a small run writes every
output and prints one summary line; bad input is an InputError (one line from main)."""

from __future__ import annotations

import pytest

from planner.cli import bench_cmd
from planner.cli.main import OneLineParser, as_flags
from planner.errors import InputError


def parser():
    p = OneLineParser(prog="mcdpr")
    sub = p.add_subparsers(dest="command", parser_class=OneLineParser)
    bench_cmd.register(sub)
    return p


def run(argv):
    """The command as mcdpr runs it: library errors named by their flags."""
    args = parser().parse_args(argv)
    try:
        return args.func(args)
    except InputError as exc:
        raise as_flags(exc) from None


def test_small_benchmark(tmp_path, capsys):
    out = tmp_path / "cli"
    rc = run(["bench", "planar_2base", "--planners", "RRTConnect", "--runs", "2", "--time", "0.5,1",
              "--out", str(out), "--save-paths"])
    assert rc == 0
    cap = capsys.readouterr()
    assert cap.out.count("\n") == 1 and "4 of 4 runs stored" in cap.out
    assert "[4/4] planar_2base RRTConnect t=1 seed 2: ok" in cap.err  # the progress lines
    for name in ("bench.json", "benchmark.db", "summary.md", "summary.csv", "environment.json",
                 "logs/planar_2base_t0.5.log", "logs/planar_2base_t1.log", "figures/time.png", "report.html"):
        assert (out / name).exists(), name
    # report.html: the summary's table and every figure, by links that resolve from the report
    import re

    page = (out / "report.html").read_text()
    imgs = re.findall(r'<img src="([^"]+)"', page)
    assert sorted(imgs) == sorted(f"figures/{p.name}" for p in (out / "figures").glob("*.png")) and len(imgs) == 6
    assert "<table>" in page and "RRTConnect" in page and "planar_2base" in page
    assert len(list((out / "paths").glob("*.path.json"))) == 4
    rc = run(["bench", "planar_2base", "--planners", "RRTConnect", "--runs", "2", "--time", "0.5,1", "--out", str(out)])
    assert rc == 0 and "0 run now, 4 kept" in capsys.readouterr().out


@pytest.mark.parametrize("argv, match", [
    (["--planners", "RRTconnect"], "did you mean RRTConnect"),
    (["--planners", "RRTConnect,RRTConnect"], "named twice"),
    (["--runs", "0"], "--runs"),
    (["--time", "0"], "--time"),
    (["--time", "fast"], "--time"),
    (["--seed", "0"], "--seed"),
    (["--objective", "speed"], "objective"),
    (["--workers", "2", "--cluster", "tcp://127.0.0.1:1"], "not both"),
    (["--cluster", "127.0.0.1:8786"], "tcp://HOST"),
])
def test_bad_input(tmp_path, argv, match):
    with pytest.raises(InputError, match=match):
        run(["bench", "planar_2base", "--out", str(tmp_path / "x"), *argv])


def test_missing_scenario(tmp_path):
    with pytest.raises(InputError, match="no_such_scenario.*shipped scenarios"):
        run(["bench", "no_such_scenario", "--out", str(tmp_path / "x")])


def test_usage_error_is_one_line(capsys):
    with pytest.raises(SystemExit) as exc:
        parser().parse_args(["bench", "planar_2base"])  # --out is required
    assert exc.value.code == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "--out" in err
