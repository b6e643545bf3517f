"""planner.formats: every reader refuses, in one line, a file of another format or of a
newer version, and reads an older version's file without a format field where it allows."""

from __future__ import annotations

import json

import pytest

from planner.errors import InputError
from planner.formats import BENCH_RUN, JOB_REPORT, PATH, TRAJECTORY, WORKSPACE, Format


def test_stamp_and_check():
    f = Format("mcdpr-x", 2, "an x file")
    assert f.stamp() == {"format": "mcdpr-x", "version": 2}
    f.check({**f.stamp(), "a": 1}, "x.json")
    f.check({"a": 1}, "x.json", legacy=True)
    with pytest.raises(InputError, match=r"^x\.json: format: not an x file \(no format field; expected format "
                                         r"'mcdpr-x'\)$"):
        f.check({"a": 1}, "x.json")
    with pytest.raises(InputError, match=r"^x\.json: format: not an x file \(format 'mcdpr-path'"):
        f.check(PATH.stamp(), "x.json", legacy=True)
    with pytest.raises(InputError, match=r"^x\.json: version: 'mcdpr-x' version 3 was written by a newer mcdpr; this "
                                         r"one reads version 2 \(upgrade mcdpr-planner\)$"):
        f.check({"format": "mcdpr-x", "version": 3}, "x.json")
    with pytest.raises(InputError, match="knows version 2 of 'mcdpr-x', the file says '2'"):
        f.check({"format": "mcdpr-x", "version": "2"}, "x.json")
    with pytest.raises(InputError, match="not an x file .*got list"):
        f.check([1], "x.json")


def test_format_names_are_unique_and_documented():
    from documented import documented_fields

    names = [f.name for f in (PATH, TRAJECTORY, JOB_REPORT, WORKSPACE, BENCH_RUN)]
    assert len(set(names)) == len(names)
    import planner.formats as m

    every = {v.name for v in vars(m).values() if isinstance(v, Format)}
    assert every == documented_fields("Every JSON file and `--json` output of the `mcdpr` commands opens with")


def test_load_path_refuses_a_trajectory_and_a_newer_version(tmp_path):
    from planner.planning.path import load_path

    p = tmp_path / "trajectory.json"
    p.write_text(json.dumps({**TRAJECTORY.stamp(), "data": {}}))
    with pytest.raises(InputError, match="not a path file \\(format 'mcdpr-trajectory'; expected format 'mcdpr-path'\\)"):
        load_path(p)
    p.write_text(json.dumps({"format": "mcdpr-path", "version": 2}))
    with pytest.raises(InputError, match="version 2 was written by a newer mcdpr"):
        load_path(p)


def test_verify_refuses_a_path_file(tmp_path, capsys):
    from planner.cli.main import main

    p = tmp_path / "path.json"
    p.write_text(json.dumps({**PATH.stamp(), "states": []}))
    assert main(["verify", str(p)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "not an exported trajectory (format 'mcdpr-path'" in err[0], err


def test_bench_refuses_newer_records_and_foreign_manifests(tmp_path):
    from planner.bench.record import load_records, runs_dir
    from planner.bench.runner import _read_manifest

    runs_dir(tmp_path).mkdir(parents=True)
    old = {"id": "a", "status": "exact"}  # an older version's record: no format field
    (runs_dir(tmp_path) / "a.json").write_text(json.dumps(old))
    assert load_records(tmp_path) == {"a": old}
    (runs_dir(tmp_path) / "b.json").write_text(json.dumps({"format": "mcdpr-bench-run", "version": 9, "id": "b"}))
    with pytest.raises(InputError, match="b.json: version: 'mcdpr-bench-run' version 9 was written by a newer"):
        load_records(tmp_path)
    assert _read_manifest(tmp_path) == {"invocations": []}
    (tmp_path / "bench.json").write_text(json.dumps({"invocations": []}))  # an older version's
    assert _read_manifest(tmp_path)["invocations"] == []
    (tmp_path / "bench.json").write_text(json.dumps({"my": "notes"}))
    with pytest.raises(InputError, match="bench.json: invocations: not a benchmark manifest"):
        _read_manifest(tmp_path)
    (tmp_path / "bench.json").write_text(json.dumps(JOB_REPORT.stamp()))
    with pytest.raises(InputError, match="bench.json: format: not a benchmark manifest \\(format 'mcdpr-job-report'"):
        _read_manifest(tmp_path)
    assert json.loads((tmp_path / "bench.json").read_text()) == JOB_REPORT.stamp()  # not replaced
