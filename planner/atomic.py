"""Atomic file writing: a temporary file beside the target, flushed to disk, then
``os.replace``, so a reader (or a resumed run) sees the old file or the whole new one."""

from __future__ import annotations

import os
from pathlib import Path


def _temporary(path: Path) -> Path:
    # keeps the suffix last, so matplotlib still infers the format from the name
    return path.with_name(f".{path.stem}.tmp{os.getpid()}{path.suffix}")


def write_text_atomic(path, text: str) -> Path:
    """Write ``text`` (UTF-8) to ``path`` atomically; creates the parent directory."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = _temporary(path)
    try:
        with open(tmp, "w", encoding="utf-8") as f:
            f.write(text)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    finally:
        if tmp.exists():
            tmp.unlink()
    return path


def save_figure_atomic(fig, path, **savefig) -> Path:
    """``fig.savefig(path, **savefig)`` atomically; creates the parent directory."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = _temporary(path)
    try:
        fig.savefig(tmp, **savefig)
        os.replace(tmp, path)
    finally:
        if tmp.exists():
            tmp.unlink()
    return path
