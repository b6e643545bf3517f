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


def write_chunks_atomic(path, chunks, pool=None):
    """Write the byte strings ``chunks`` (an iterable, consumed in this thread) to ``path``
    atomically. With ``pool`` (a one-worker ``concurrent.futures`` executor) the writes and
    the final flush to disk run in the pool's thread, overlapping whatever this thread does
    meanwhile (writing releases the GIL); returns a future whose result is the path (raising
    what the writing raised), or the path itself without a pool."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = _temporary(path)
    fh = open(tmp, "wb")
    failed: list[BaseException] = []

    def write(chunk):
        if not failed:
            try:
                fh.write(chunk)
            except BaseException as exc:  # reported by finish()
                failed.append(exc)

    def finish():
        try:
            if not failed:
                fh.flush()
                os.fsync(fh.fileno())
            fh.close()
            if failed:
                raise failed[0]
            os.replace(tmp, path)
        finally:
            if tmp.exists():
                tmp.unlink()
        return path

    try:
        for chunk in chunks:
            if pool is None:
                fh.write(chunk)
            else:
                pool.submit(write, chunk)
    except BaseException as exc:
        failed.append(exc)
        if pool is None:
            finish()
        else:
            pool.submit(finish).result()
        raise
    return finish() if pool is None else pool.submit(finish)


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
