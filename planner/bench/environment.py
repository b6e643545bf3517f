"""The environment a benchmark ran in, recorded so it can be repeated: package versions,
Python, OS, CPU model and count, memory, host, the project's source revision (read from
``.git`` when the checkout has one), and the executor."""

from __future__ import annotations

import datetime as _dt
import os
import platform
import socket
import sys
from importlib import metadata
from pathlib import Path

PACKAGES = ("mcdpr-planner", "numpy", "scipy", "numba", "ompl", "casadi", "toppra", "ruckig", "python-fcl",
            "shapely", "pydantic", "matplotlib", "dask", "distributed")


def package_versions() -> dict[str, str | None]:
    out: dict[str, str | None] = {}
    for name in PACKAGES:
        try:
            out[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            out[name] = None
    return out


def cpu_model() -> str:
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.lower().startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()


def memory_gib() -> float | None:
    try:
        for line in Path("/proc/meminfo").read_text().splitlines():
            if line.startswith("MemTotal:"):
                return round(int(line.split()[1]) / 2**20, 1)
    except (OSError, ValueError, IndexError):
        pass
    return None


def source_revision() -> str | None:
    """The checked-out commit of the project's git work tree, read from the files in .git
    (no git command is run); None when there is none."""
    root = Path(__file__).resolve().parents[2] / ".git"
    try:
        head = (root / "HEAD").read_text().strip()
        if head.startswith("ref: "):
            ref = head[5:]
            f = root / ref
            if f.exists():
                return f.read_text().strip()
            packed = root / "packed-refs"
            if packed.exists():
                for line in packed.read_text().splitlines():
                    if line.endswith(" " + ref):
                        return line.split()[0]
            return None
        return head
    except OSError:
        return None


def load_average() -> list[float] | None:
    """The 1, 5 and 15 minute load averages (other work on the machine slows runs down)."""
    try:
        return [round(x, 2) for x in os.getloadavg()]
    except (AttributeError, OSError):
        return None


def environment(executor: str = "") -> dict:
    from planner.bench.executors import cores

    return {
        "date": _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds"),
        "host": socket.gethostname(),
        "python": sys.version.split()[0],
        "platform": platform.platform(),
        "cpu": cpu_model(),
        "cores": cores(),
        "memory_gib": memory_gib(),
        "packages": package_versions(),
        "source_revision": source_revision(),
        "executor": executor,
        "load_average": load_average(),
        "env": {k: os.environ[k] for k in ("NUMBA_NUM_THREADS", "OMP_NUM_THREADS") if k in os.environ},
    }


def cpuinfo_text(env: dict) -> str:
    """The few lines the OMPL log's cpuinfo block holds."""
    return (f"CPU: {env.get('cpu')}\ncores: {env.get('cores')}\nmemory: {env.get('memory_gib')} GiB\n"
            f"platform: {env.get('platform')}\npython: {env.get('python')}\n")
