"""The numbers of the text exports (CSV, JSON, YAML) written once: orjson formats every
distinct number of the export (shortest round-trip decimals) in one call per block of
samples, and compiled passes copy each number's text to where every file needs it.

A 1 kHz export holds millions of numbers, most of them in two or three files (a cable
length is a CSV column, a JSON column and a YAML position): formatting is the cost, so each
number is formatted once. :class:`Numbers` holds the matrix U (K, C) of all of them and the
text of a block of its rows with the position of each number's text (:func:`_tokens`);
:func:`_emit_rows` writes rows of chosen columns with separators (CSV lines, YAML points)
and :func:`_emit_column` one column as a JSON array. Non-finite values are written as each
format writes them (CSV nan, inf, -inf; YAML .nan, .inf, -.inf; JSON null), integral
columns (the segment, the stamps) without orjson's ".0".
"""

from __future__ import annotations

import numpy as np
import orjson
from numba import njit

#: how :func:`_emit_rows` and :func:`_emit_column` write a non-finite value
CSV, YAML, JSON = 0, 1, 2
#: samples per orjson call (a block's text stays in the CPU's caches)
BLOCK = 2048


@njit(cache=True, nogil=True)
def _tokens(src, K, C, starts, ends) -> None:
    """Where each number of orjson's text of a (K, C) float matrix ``[[a,b],[c,d]]``
    starts and ends (``starts``, ``ends`` (K, C))."""
    i = 1
    for k in range(K):
        i += 1  # the row's "["
        for j in range(C):
            starts[k, j] = i
            while src[i] != 44 and src[i] != 93:  # "," or "]"
                i += 1
            ends[k, j] = i
            i += 1
        i += 1  # "," between rows (or the closing "]")


@njit(cache=True, nogil=True, inline="always")
def _put_number(src, a, b, x, style, strip, out, o) -> int:
    """Write one number into ``out`` at ``o``: orjson's text ``src[a:b]`` (without ".0" when
    ``strip``), or the format's word for a non-finite ``x``; returns the new end."""
    if not np.isfinite(x):
        if style == 2:  # null
            out[o], out[o + 1], out[o + 2], out[o + 3] = 110, 117, 108, 108
            return o + 4
        if x != x:  # nan / .nan
            if style == 1:
                out[o] = 46
                o += 1
            out[o], out[o + 1], out[o + 2] = 110, 97, 110
            return o + 3
        if x < 0:
            out[o] = 45
            o += 1
        if style == 1:
            out[o] = 46
            o += 1
        out[o], out[o + 1], out[o + 2] = 105, 110, 102  # inf
        return o + 3
    if strip and b - a > 2 and src[b - 2] == 46 and src[b - 1] == 48:  # ".0"
        b -= 2
    out[o:o + b - a] = src[a:b]
    return o + b - a


@njit(cache=True, nogil=True)
def _emit_rows(src, starts, ends, U, cols, strip, seps, sep_start, style, out) -> int:
    """Rows of the columns ``cols`` of U into ``out``: per row separator 0, then each
    column's number followed by separator j + 1 (``seps[sep_start[j]:sep_start[j + 1]]``);
    returns the bytes written."""
    o = 0
    for k in range(U.shape[0]):
        for q in range(sep_start[0], sep_start[1]):
            out[o] = seps[q]
            o += 1
        for j in range(cols.shape[0]):
            c = cols[j]
            o = _put_number(src, starts[k, c], ends[k, c], U[k, c], style, strip[j], out, o)
            for q in range(sep_start[j + 1], sep_start[j + 2]):
                out[o] = seps[q]
                o += 1
    return o


@njit(cache=True, nogil=True)
def _emit_columns(src, starts, ends, U, cols, strip, out, offsets) -> None:
    """The columns ``cols`` of U one after the other into ``out``, each as comma-separated
    JSON numbers (null where not finite); column q ends at ``offsets[q]``."""
    o = 0
    for q in range(cols.shape[0]):
        c = cols[q]
        for k in range(U.shape[0]):
            if k:
                out[o] = 44
                o += 1
            o = _put_number(src, starts[k, c], ends[k, c], U[k, c], 2, strip[q], out, o)
        offsets[q] = o


class Numbers:
    """The export's numbers: columns added by name (:meth:`add`), then formatted a block of
    rows at a time (:meth:`block`)."""

    def __init__(self, K: int):
        self.K = K
        self.arrays: list[np.ndarray] = []
        self.index: dict[str, int] = {}
        self.integral: list[bool] = []

    def add(self, key: str, values, integral: bool = False) -> int:
        if key not in self.index:
            self.index[key] = len(self.arrays)
            self.arrays.append(np.asarray(values, dtype=np.float64).reshape(self.K))
            self.integral.append(integral)
        return self.index[key]

    def matrix(self) -> np.ndarray:
        U = np.empty((self.K, len(self.arrays)))
        for j, a in enumerate(self.arrays):
            U[:, j] = a
        return U

    def blocks(self, block: int = BLOCK):
        """(U's block (B, C), its orjson text (uint8), starts, ends) per block of rows."""
        U = self.matrix()
        C = U.shape[1]
        for k0 in range(0, self.K, block):
            B = U[k0:k0 + block]
            src = np.frombuffer(orjson.dumps(B, option=orjson.OPT_SERIALIZE_NUMPY), dtype=np.uint8)
            starts = np.empty(B.shape, dtype=np.int64)
            ends = np.empty(B.shape, dtype=np.int64)
            _tokens(src, B.shape[0], C, starts, ends)
            yield B, src, starts, ends


class RowFormat:
    """Rows of chosen columns: ``seps[0]`` before each row, ``seps[j + 1]`` after its
    column j; non-finite values as ``style`` writes them."""

    def __init__(self, numbers: Numbers, keys: list[str], seps: list[bytes], style: int):
        assert len(seps) == len(keys) + 1
        self.cols = np.array([numbers.index[k] for k in keys], dtype=np.int64)
        self.strip = np.array([numbers.integral[c] for c in self.cols], dtype=np.bool_)
        joined = b"".join(seps)
        self.seps = np.frombuffer(joined, dtype=np.uint8) if joined else np.zeros(1, dtype=np.uint8)
        self.start = np.cumsum([0] + [len(x) for x in seps]).astype(np.int64)
        self.extra = len(joined)
        self.style = style

    def text(self, B, src, starts, ends) -> bytes:
        out = np.empty(len(src) + B.shape[0] * (self.extra + 6 * len(self.cols)) + 1, dtype=np.uint8)
        n = _emit_rows(src, starts, ends, B, self.cols, self.strip, self.seps, self.start, self.style, out)
        return out[:n].tobytes()


class ColumnFormat:
    """Chosen columns as JSON arrays' contents (comma-separated numbers, null where not
    finite): :meth:`text` of each block, then :meth:`arrays` of them all."""

    def __init__(self, numbers: Numbers, keys: list[str]):
        self.cols = np.array([numbers.index[k] for k in keys], dtype=np.int64)
        self.strip = np.array([numbers.integral[c] for c in self.cols], dtype=np.bool_)

    def text(self, B, src, starts, ends) -> list[memoryview]:
        """The block's part of each column."""
        out = np.empty(len(src) + 6 * B.shape[0] * len(self.cols) + 1, dtype=np.uint8)
        offsets = np.empty(len(self.cols), dtype=np.int64)
        _emit_columns(src, starts, ends, B, self.cols, self.strip, out, offsets)
        text = memoryview(out[:offsets[-1] if len(offsets) else 0].tobytes())
        bounds = [0] + offsets.tolist()
        return [text[a:b] for a, b in zip(bounds[:-1], bounds[1:])]

    def arrays(self, blocks: list[list[memoryview]]) -> list[bytes]:
        """Each column as a JSON array, from :meth:`text` of every block in order."""
        return [b"[" + b",".join(p) + b"]" for p in zip(*blocks)] if blocks else [b"[]"] * len(self.cols)
