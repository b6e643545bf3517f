"""Benchmarks of planners across scenarios (``mcdpr bench``).

* :mod:`~planner.bench.spec`: the request and the single run (:class:`BenchRequest`, :class:`RunSpec`);
* :mod:`~planner.bench.execute`: one run in a worker (:func:`execute_run`);
* :mod:`~planner.bench.metrics`: lengths, dense margins and the independent re-check of a path;
* :mod:`~planner.bench.timing_hook`: :func:`timed_trajectory` (timing and verification as ``mcdpr plan --timing``);
* :mod:`~planner.bench.record`: the run record and its atomic, resumable storage;
* :mod:`~planner.bench.executors`: in-process, local worker processes, Dask cluster;
* :mod:`~planner.bench.runner`: :func:`run_benchmark` and :func:`write_reports`;
* :mod:`~planner.bench.ompl_log`, :mod:`~planner.bench.database`: OMPL logs and the Planner Arena database;
* :mod:`~planner.bench.summary`, :mod:`~planner.viz.bench` (figures), :mod:`~planner.bench.environment`.
"""

from planner.bench.execute import execute_run
from planner.bench.executors import DaskExecutor, LocalExecutor
from planner.bench.record import comparable, load_records
from planner.bench.runner import BenchOutcome, run_benchmark, write_reports
from planner.bench.spec import BenchRequest, RunSpec
from planner.bench.timing_hook import TimingResult, duration_after_toppra, timed_trajectory

__all__ = ["BenchOutcome", "BenchRequest", "DaskExecutor", "LocalExecutor", "RunSpec", "TimingResult", "comparable",
           "duration_after_toppra", "execute_run", "load_records", "run_benchmark", "timed_trajectory",
           "write_reports"]
