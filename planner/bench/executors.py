"""Where runs execute: in this process, in local worker processes, or on a Dask
distributed cluster. Every executor maps a picklable top-level function over items and
yields ``(item, result)`` pairs as they finish; the result of a run depends only on the
item (the seeds are in it), not on the executor.

* :class:`LocalExecutor` (``workers`` = 1: in this process; > 1: a
  ``concurrent.futures.ProcessPoolExecutor`` with the ``spawn`` start method, so workers
  never inherit OMPL or numba state through ``fork``). Each worker's numba threads are
  capped at ``cores // workers``.
* :class:`DaskExecutor` (``tcp://HOST:PORT`` of a ``distributed`` scheduler): the same
  function and items through ``Client.map``; workers need the project installed (same
  version) and, for scenario files that are not shipped, the same files at the same paths.
"""

from __future__ import annotations

import os
from collections.abc import Callable, Iterable, Iterator
from typing import Any

from planner.errors import InputError


def cores() -> int:
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # not on Linux
        return max(1, os.cpu_count() or 1)


class WorkerLost(RuntimeError):
    """A worker died (the run it held is not recorded; starting the benchmark again
    repeats it)."""


class LocalExecutor:
    def __init__(self, workers: int = 1):
        if not isinstance(workers, int) or workers < 1:
            raise InputError("workers", "", f"must be an integer >= 1, got {workers!r}")
        self.workers = workers
        self.threads = None if workers == 1 else max(1, cores() // workers)
        self._pool = None

    def describe(self) -> str:
        return "in this process" if self.workers == 1 else f"{self.workers} local worker processes"

    def map_unordered(self, fn: Callable, items: Iterable, **kwargs) -> Iterator[tuple[Any, Any]]:
        items = list(items)
        if self.workers == 1:
            for it in items:
                yield it, fn(it, threads=self.threads, **kwargs)
            return
        import multiprocessing
        from concurrent.futures import ProcessPoolExecutor, as_completed
        from concurrent.futures.process import BrokenProcessPool

        pool = ProcessPoolExecutor(max_workers=min(self.workers, max(1, len(items))),
                                   mp_context=multiprocessing.get_context("spawn"))
        self._pool = pool
        try:
            futures = {pool.submit(fn, it, threads=self.threads, **kwargs): it for it in items}
            for fut in as_completed(futures):
                try:
                    yield futures[fut], fut.result()
                except BrokenProcessPool as exc:
                    raise WorkerLost(f"a local worker process died ({exc})") from None
        finally:
            pool.shutdown(wait=True, cancel_futures=True)
            self._pool = None

    def close(self) -> None:
        if self._pool is not None:
            self._pool.shutdown(wait=False, cancel_futures=True)


class DaskExecutor:
    """Runs on the Dask scheduler at ``address`` (``tcp://HOST:PORT``), or on a given
    ``distributed.Client``."""

    def __init__(self, address: str | None = None, client=None, timeout: float = 10.0):
        try:
            import distributed
        except ImportError:
            raise InputError("cluster", "", "needs the 'distributed' package (pip install dask distributed)") from None
        if client is None:
            if not address or "://" not in str(address):
                raise InputError("cluster", "", f"expected a scheduler address like tcp://HOST:8786, got {address!r}")
            try:
                client = distributed.Client(address, timeout=timeout)
            except (OSError, TimeoutError) as exc:
                raise InputError("cluster", "", f"no Dask scheduler reachable at {address} ({exc})") from None
            self._own = True
        else:
            self._own = False
        self.client = client
        self.address = address or client.scheduler.address

    def describe(self) -> str:
        n = len(self.client.scheduler_info().get("workers", {}))
        return f"Dask cluster at {self.address} ({n} workers)"

    def map_unordered(self, fn: Callable, items: Iterable, **kwargs) -> Iterator[tuple[Any, Any]]:
        from distributed import as_completed
        from distributed.client import FutureCancelledError

        items = list(items)
        if not items:
            return
        kwargs.setdefault("threads", 1)
        futures = self.client.map(fn, items, pure=False, **kwargs)
        index = {f.key: it for f, it in zip(futures, items)}
        try:
            for fut in as_completed(futures):
                try:
                    yield index[fut.key], fut.result()
                except FutureCancelledError as exc:
                    raise WorkerLost(f"a Dask run was cancelled ({exc})") from None
                except Exception as exc:  # KilledWorker and the like; runs never raise themselves
                    if type(exc).__name__ in ("KilledWorker", "CommClosedError"):
                        raise WorkerLost(f"a Dask worker died ({exc})") from None
                    raise
        finally:
            self.client.cancel([f for f in futures if not f.done()])

    def close(self) -> None:
        if self._own:
            self.client.close()
