"""The same runs give the same per-run results in this process, in two local worker
processes and on a Dask distributed cluster (a LocalCluster of two worker processes):
RRTConnect stops at its first solution, so with the same seeds everything but the timings
agrees exactly."""

from __future__ import annotations

import pytest

from planner.bench import BenchRequest, DaskExecutor, LocalExecutor, comparable, run_benchmark

REQUEST = dict(scenarios=["mopick_test"], planners=["RRTConnect"], runs=2, times=[2.0], seed=5, toppra=False)


@pytest.fixture(scope="module")
def local(tmp_path_factory):
    out = tmp_path_factory.mktemp("local")
    res = run_benchmark(BenchRequest(**REQUEST), out, LocalExecutor(1), progress=False, report=False)
    assert all(r["solved"] and r["verified"] for r in res.records)
    return {r["id"]: r for r in res.records}


def _same(a: dict, b: dict) -> None:
    assert a.keys() == b.keys()
    for k in a:
        assert comparable(a[k]) == comparable(b[k]), k


def test_dask_cluster_gives_the_local_results(local, tmp_path):
    import os

    import distributed

    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None,
                                  silence_logs=40) as cluster, distributed.Client(cluster) as client:
        ex = DaskExecutor(client=client)
        assert "2 workers" in ex.describe()
        res = run_benchmark(BenchRequest(**REQUEST), tmp_path / "dask", ex, progress=False, report=False)
    _same(local, {r["id"]: r for r in res.records})
    assert res.executed == 2 and all(r["pid"] != os.getpid() for r in res.records)


def test_local_worker_processes_give_the_local_results(local, tmp_path):
    import os

    res = run_benchmark(BenchRequest(**REQUEST), tmp_path / "pool", LocalExecutor(2), progress=False, report=False)
    assert all(r["pid"] != os.getpid() for r in res.records)  # ran in the worker processes
    _same(local, {r["id"]: r for r in res.records})


def test_bad_executor_arguments():
    from planner.errors import InputError

    with pytest.raises(InputError, match="^workers: "):
        LocalExecutor(0)
    with pytest.raises(InputError, match="tcp://HOST"):
        DaskExecutor("localhost")


def test_unreachable_scheduler_is_an_input_error():
    from planner.errors import InputError

    with pytest.raises(InputError, match="no Dask scheduler reachable at tcp://127.0.0.1:9"):
        DaskExecutor("tcp://127.0.0.1:9", timeout=1.0)
