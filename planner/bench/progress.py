"""A progress line on stderr: runs done of all, successes, failures, elapsed time and an
estimate of the time left. On a terminal the line is redrawn in place; otherwise one line
per finished run."""

from __future__ import annotations

import sys
import time


class Progress:
    def __init__(self, total: int, skipped: int = 0, stream=None, enabled: bool = True):
        self.total, self.skipped = total, skipped
        self.stream = stream if stream is not None else sys.stderr
        self.enabled = enabled
        self.done = self.ok = self.failed = 0
        self.t0 = time.perf_counter()
        self.tty = bool(getattr(self.stream, "isatty", lambda: False)())
        if enabled and skipped:
            print(f"resuming: {skipped} of {total + skipped} runs already done", file=self.stream, flush=True)

    def update(self, record: dict) -> None:
        from planner.bench.summary import success

        self.done += 1
        if success(record):
            self.ok += 1
        else:
            self.failed += 1
        if not self.enabled:
            return
        el = time.perf_counter() - self.t0
        left = el / self.done * (self.total - self.done)
        what = "ok" if success(record) else record.get("status", "?")
        t = record.get("planning_time")
        line = (f"[{self.done + self.skipped}/{self.total + self.skipped}] {record['scenario']} {record['planner']} "
                f"t={record['time_budget']:g} seed {record['seed']}: {what}"
                f"{'' if t is None else f' {t:.2f} s'} | {self.ok} ok, {self.failed} not | "
                f"{el:.0f} s elapsed, ~{left:.0f} s left")
        if self.tty:
            self.stream.write("\r\x1b[2K" + line[:200])
            if self.done == self.total:
                self.stream.write("\n")
        else:
            self.stream.write(line + "\n")
        self.stream.flush()

    def close(self) -> None:
        if self.enabled and self.tty and 0 < self.done < self.total:
            self.stream.write("\n")
            self.stream.flush()
