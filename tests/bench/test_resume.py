"""An interrupted benchmark keeps every finished run and, started again, runs only the
missing ones: interrupted in-process (KeyboardInterrupt after two runs) and killed from
outside (SIGKILL of a running ``mcdpr bench`` process)."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from planner.bench import BenchRequest, LocalExecutor, load_records, run_benchmark
from planner.bench.record import runs_dir

ROOT = Path(__file__).resolve().parents[2]


class Stop(KeyboardInterrupt):
    pass


def _files(out: Path) -> dict[str, bytes]:
    return {f.name: f.read_bytes() for f in runs_dir(out).iterdir()}


def stored(out) -> list:
    """The run records written so far (not planner.atomic's temporary files, which start with a dot)."""
    d = runs_dir(out)
    return [f for f in d.glob("*.json") if not f.name.startswith(".")] if d.exists() else []


def test_interrupted_benchmark_resumes_without_repeating(tmp_path):
    req = BenchRequest(["planar_2base"], ["RRTConnect", "KPIECE1"], runs=3, times=[0.3])
    out = tmp_path / "b"
    seen = []

    def stop_after_two(rec):
        seen.append(rec["id"])
        if len(seen) == 2:
            raise Stop

    with pytest.raises(KeyboardInterrupt):
        run_benchmark(req, out, LocalExecutor(1), progress=False, on_record=stop_after_two)
    before = _files(out)
    assert sorted(f[:-5] for f in before) == sorted(seen)  # both finished runs stored, nothing else
    assert not (out / "summary.md").exists()

    ran = []
    res = run_benchmark(req, out, LocalExecutor(1), progress=False, on_record=lambda r: ran.append(r["id"]))
    assert res.executed == 4 and res.skipped == 2
    assert set(ran).isdisjoint(seen) and len(ran) == 4
    after = _files(out)
    assert len(after) == 6
    for name, data in before.items():  # the kept runs are untouched
        assert after[name] == data
    assert sorted(r["id"] for r in res.records) == sorted(s.run_id for s in req.run_specs())
    assert not list(runs_dir(out).glob(".*"))  # no temporary files left

    # nothing left to do: a third start runs nothing and only rewrites the reports
    res3 = run_benchmark(req, out, LocalExecutor(1), progress=False)
    assert res3.executed == 0 and res3.skipped == 6 and _files(out) == after


def test_stale_or_broken_records_are_run_again(tmp_path):
    req = BenchRequest(["planar_2base"], ["RRTConnect"], runs=2, times=[0.3])
    out = tmp_path / "b"
    run_benchmark(req, out, LocalExecutor(1), progress=False, report=False)
    first, second = sorted(runs_dir(out).glob("*.json"))
    rec = json.loads(first.read_text())
    rec["scenario_sha256"] = "0" * 64  # as if the scenario file had changed since
    first.write_text(json.dumps(rec))
    second.write_text(second.read_text()[:40])  # a half-written file (not by us: ours are atomic)
    ran = []
    res = run_benchmark(req, out, LocalExecutor(1), progress=False, report=False,
                        on_record=lambda r: ran.append(r["id"]))
    assert sorted(ran) == sorted([first.stem, second.stem]) and res.skipped == 0
    assert all(r["scenario_sha256"] != "0" * 64 for r in load_records(out).values())


def test_killed_benchmark_process_resumes(tmp_path):
    """SIGKILL a benchmark process mid-way; every stored record is complete and a new
    start runs only the missing runs."""
    out = tmp_path / "k"
    code = ("import sys; from planner.cli import bench_cmd; from planner.cli.main import OneLineParser; "
            "p = OneLineParser(prog='mcdpr'); s = p.add_subparsers(dest='command'); bench_cmd.register(s); "
            "a = p.parse_args(sys.argv[1:]); sys.exit(a.func(a))")
    argv = ["bench", "planar_2base", "--planners", "RRTstar", "--runs", "6", "--time", "0.25", "--quiet",
            "--no-toppra", "--out", str(out)]
    proc = subprocess.Popen([sys.executable, "-c", code, *argv], cwd=ROOT, stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL)
    try:
        t_end = time.time() + 60
        while time.time() < t_end and len(stored(out)) < 2:
            time.sleep(0.05)
        os.kill(proc.pid, signal.SIGKILL)
    finally:
        proc.wait(timeout=30)
    kept = load_records(out)
    assert 2 <= len(kept) < 6, "the process should have been killed with runs left"
    assert all(r["status"] == "exact" for r in kept.values())
    req = BenchRequest(["planar_2base"], ["RRTstar"], runs=6, times=[0.25], toppra=False)
    res = run_benchmark(req, out, LocalExecutor(1), progress=False, report=False)
    assert res.skipped == len(kept) and res.executed == 6 - len(kept)
    for rid, rec in kept.items():
        assert load_records(out)[rid] == rec
