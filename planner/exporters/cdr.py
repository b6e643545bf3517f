"""CDR serialisation (ROS 2's wire format, little endian) of the bag's messages with numpy,
byte for byte what ``rosbags``' ``serialize_cdr`` writes (tests/exporters/test_cdr.py),
without one Python object per trajectory point or per sample.

A CDR message is a 4-byte encapsulation header (``00 01 00 00``: CDR, little endian)
followed by the body; every primitive sits at an offset (from the body's start) that is a
multiple of its size; a sequence is its uint32 length then its elements (a float64
sequence aligned to 8 only when it has elements, as rosbags writes it); a string is its
uint32 length counting a terminating NUL, its UTF-8 bytes and the NUL.

* :func:`joint_trajectory` -- one ``trajectory_msgs/msg/JointTrajectory`` of K points;
* :func:`joint_states` and :func:`float64s` -- K ``sensor_msgs/msg/JointState`` or
  ``std_msgs/msg/Float64`` messages of one layout (all the same size), as rows of a
  structured array that the bag writer lays out as MCAP records.
"""

from __future__ import annotations

import numpy as np
from numpy.lib.stride_tricks import as_strided

HEADER = b"\x00\x01\x00\x00"


def _align(o: int, n: int) -> int:
    return (o + n - 1) // n * n


def stamps(t) -> tuple[np.ndarray, np.ndarray]:
    """(sec, nanosec) int64 arrays of the times ``t`` [s], rounded to the nanosecond
    (half to even, as :func:`planner.exporters.ros.stamp`)."""
    ns = np.rint(np.asarray(t, dtype=np.float64) * 1e9).astype(np.int64)
    return np.divmod(ns, 1_000_000_000)


def _string(o: int, text: str) -> tuple[int, bytes]:
    """(offset after, bytes from ``o``) of a CDR string at offset ``o`` (4-aligned)."""
    data = text.encode() + b"\x00"
    return o + 4 + len(data), len(data).to_bytes(4, "little") + data


class _Body:
    """A CDR body built front to back: fixed parts as bytes at known offsets."""

    def __init__(self):
        self.parts: list[tuple[int, bytes]] = []
        self.o = 0

    def pad(self, n: int) -> None:
        self.o = _align(self.o, n)

    def raw(self, data: bytes) -> int:
        at = self.o
        self.parts.append((at, data))
        self.o += len(data)
        return at

    def u32(self, v: int) -> int:
        self.pad(4)
        return self.raw(int(v).to_bytes(4, "little", signed=v < 0))

    def string(self, text: str) -> None:
        self.pad(4)
        self.o, data = _string(self.o, text)
        self.parts.append((self.o - len(data), data))

    def header(self, frame_id: str) -> int:
        """std_msgs/Header with a zero stamp; returns the stamp's offset."""
        at = self.u32(0)
        self.u32(0)
        self.string(frame_id)
        return at

    def doubles(self, count: int) -> int:
        """A float64 sequence of ``count`` (its length written, the values left); returns
        the offset of the first value."""
        self.u32(count)
        if count:
            self.pad(8)
        at = self.o
        self.o += 8 * count
        return at

    def fill(self, buf: np.ndarray, base: int = 0) -> None:
        for at, data in self.parts:
            buf[base + at:base + at + len(data)] = np.frombuffer(data, dtype=np.uint8)


def joint_trajectory(joint_names, t, P, V, A, E=None, frame_id: str = "world") -> bytes:
    """``trajectory_msgs/msg/JointTrajectory`` (header stamp 0) of the joints ``joint_names``
    with one point per time ``t`` (K,) [s from the start]: positions, velocities and
    accelerations ``P``, ``V``, ``A`` (K, n), effort ``E`` (K, n) or empty (None)."""
    t = np.asarray(t, dtype=np.float64)
    K, n = len(t), len(joint_names)
    arrays = [np.asarray(X, dtype=np.float64).reshape(K, n) for X in (P, V, A)]
    arrays.append(np.zeros((K, 0)) if E is None else np.asarray(E, dtype=np.float64).reshape(K, n))
    head = _Body()
    head.header(frame_id)
    head.u32(n)
    for name in joint_names:
        head.string(name)
    head.u32(K)
    start = head.o
    # a point's layout depends only on its offset modulo 8 (4 or 0: every point ends on a
    # 4-aligned uint32), so two layouts serve every point
    layouts = {}
    for res in (0, 4):
        pt = _Body()
        pt.o = res
        offs = [pt.doubles(X.shape[1]) - res for X in arrays]
        counts = [pt.parts[k][0] - res for k in range(4)]
        dur = pt.u32(0) - res
        pt.u32(0)
        layouts[res] = (pt.o - res, offs, counts, dur)
    # residues r_k+1 = (r_k + size(r_k)) % 8 in {0, 4}: after the first step either fixed
    # or alternating
    r0 = start % 8
    r1 = (r0 + layouts[r0][0]) % 8
    r2 = (r1 + layouts[r1][0]) % 8
    if r2 == r1:
        res = np.full(K, r1, dtype=np.int64)
    else:
        res = np.where(np.arange(K) % 2 == 0, r0, r1).astype(np.int64)
    if K:
        res[0] = r0
    size = np.where(res == 0, layouts[0][0], layouts[4][0]).astype(np.int64)
    begin = start + np.concatenate([[0], np.cumsum(size)[:-1]]) if K else np.zeros(0, dtype=np.int64)
    total = int(start + size.sum())
    # the body at byte 8 of the buffer: 8-aligned body offsets are 8-aligned in memory
    buf = np.zeros(8 + _align(total, 8), dtype=np.uint8)
    buf[4:8] = np.frombuffer(HEADER, dtype=np.uint8)
    head.fill(buf, 8)
    sec, nsec = stamps(t)
    # the points of one residue are equally spaced (every point, or every other one): write
    # each field through a strided view
    for r in (0, 4):
        sel = np.flatnonzero(res == r)
        if not len(sel):
            continue
        step = int(sel[1] - sel[0]) if len(sel) > 1 else 1
        pts = slice(int(sel[0]), int(sel[-1]) + 1, step)
        b0 = int(begin[sel[0]])
        D = int(begin[sel[1]] - b0) if len(sel) > 1 else 0
        _, offs, counts, dur = layouts[r]

        n = len(sel)
        for X, off, cnt in zip(arrays, offs, counts):
            _strided(buf, b0 + cnt, "<u4", n, 1, D)[:, 0] = X.shape[1]
            if X.shape[1]:
                _strided(buf, b0 + off, "<f8", n, X.shape[1], D)[:] = X[pts]
        _strided(buf, b0 + dur, "<i4", n, 1, D)[:, 0] = sec[pts]
        _strided(buf, b0 + dur + 4, "<u4", n, 1, D)[:, 0] = nsec[pts]
    return buf[4:8 + total].tobytes()


def _strided(buf, at: int, dtype: str, n: int, cols: int, step: int) -> np.ndarray:
    """(n, cols) of ``dtype`` at body offset ``at`` (a multiple of the item size; the body
    starts at byte 8 of ``buf``), rows ``step`` bytes apart."""
    width = np.dtype(dtype).itemsize
    return as_strided(buf[8:].view(dtype)[at // width:], shape=(n, cols), strides=(step, width))


def _fixed_layout(fields) -> tuple[np.dtype, bytes]:
    """A structured dtype of one CDR message of fixed layout (encapsulation header
    included) and its constant bytes: ``fields`` are ("header", frame_id), ("strings",
    names) or ("doubles", name, count) / ("double", name) in message order; the dtype has
    ``stamp_sec``, ``stamp_nsec`` for a header and a field per float part."""
    body = _Body()
    names, formats, offsets = [], [], []
    for f in fields:
        if f[0] == "header":
            at = body.header(f[1])
            names += ["stamp_sec", "stamp_nsec"]
            formats += ["<i4", "<u4"]
            offsets += [4 + at, 8 + at]
        elif f[0] == "strings":
            body.u32(len(f[1]))
            for s in f[1]:
                body.string(s)
        elif f[0] == "doubles":
            at = body.doubles(f[2])
            names.append(f[1])
            formats.append(("<f8", (f[2],)))
            offsets.append(4 + at)
        else:  # one float64
            body.pad(8)
            names.append(f[1])
            formats.append("<f8")
            offsets.append(4 + body.o)
            body.o += 8
    size = 4 + body.o
    const = np.zeros(size, dtype=np.uint8)
    const[:4] = np.frombuffer(HEADER, dtype=np.uint8)
    body.fill(const, 4)
    return np.dtype({"names": names, "formats": formats, "offsets": offsets, "itemsize": size}), const.tobytes()


def joint_state_layout(names, frame_id: str = "world") -> tuple[np.dtype, bytes]:
    """The layout of ``sensor_msgs/msg/JointState`` with ``names`` and position, velocity
    and effort of that length (fields ``stamp_sec``, ``stamp_nsec``, ``position``,
    ``velocity``, ``effort``) and its constant bytes (see :func:`_fixed_layout`)."""
    n = len(names)
    return _fixed_layout([("header", frame_id), ("strings", list(names)), ("doubles", "position", n),
                          ("doubles", "velocity", n), ("doubles", "effort", n)])


def float64_layout() -> tuple[np.dtype, bytes]:
    """The layout of ``std_msgs/msg/Float64`` (field ``data``)."""
    return _fixed_layout([("double", "data")])


def messages(layout: tuple[np.dtype, bytes], K: int, **values) -> np.ndarray:
    """K messages of a fixed ``layout`` as a structured array (one message per row; its
    bytes by ``.view(np.uint8)``), the fields set from ``values`` (arrays of K rows)."""
    dtype, const = layout
    out = np.empty(K, dtype=dtype)
    out.view(np.uint8).reshape(K, dtype.itemsize)[:] = np.frombuffer(const, dtype=np.uint8)
    for name, v in values.items():
        out[name] = v
    return out


def joint_states(names, t, position, velocity, effort, frame_id: str = "world") -> np.ndarray:
    """K ``sensor_msgs/msg/JointState`` messages (header stamp ``t`` [s]) as rows of a
    structured array of :func:`joint_state_layout`."""
    sec, nsec = stamps(t)
    return messages(joint_state_layout(names, frame_id), len(sec), stamp_sec=sec, stamp_nsec=nsec,
                    position=position, velocity=velocity, effort=effort)


def float64s(data) -> np.ndarray:
    """K ``std_msgs/msg/Float64`` messages as rows of a structured array."""
    data = np.asarray(data, dtype=np.float64)
    return messages(float64_layout(), len(data), data=data)
