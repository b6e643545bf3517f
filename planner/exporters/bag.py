"""The export as a rosbag2 bag (MCAP storage, written with ``rosbags``), for ``ros2 bag
play`` and Foxglove. Topics (``<ns>`` = ``/mcdpr``), bag times [ns] from 0 = the start:

* ``<ns>/<base>/joint_trajectory`` (``trajectory_msgs/msg/JointTrajectory``, one message at
  time 0): the base's controller group (:func:`planner.exporters.ros.controller_groups`);
* ``<ns>/tensions`` (``sensor_msgs/msg/JointState``, one per sample at its time; header
  stamp = the sample time): ``name`` the cable joints, ``position`` lengths [m],
  ``velocity`` speeds [m/s], ``effort`` tensions [N] (NaN where the TDA has no solution);
* ``<ns>/margin`` (``std_msgs/msg/Float64``, one per sample at its time): the capacity margin.

The bag directory is built beside its target and moved into place."""

from __future__ import annotations

import os
import shutil
from pathlib import Path

import numpy as np

from planner.exporters.ros import controller_groups, joint_arrays, ros_joint_names
from planner.model.robot import Robot

NAMESPACE = "/mcdpr"
#: rosbag2 metadata version. 8, not rosbags' latest 9: version 9 writes
#: ``offered_qos_profiles`` as a YAML list, which ROS 2 Humble's reader
#: (rosbag2_storage/metadata_io.cpp, ``as<std::string>()``) rejects with "bad conversion";
#: version 8 writes it as a string, which Humble, Iron and Jazzy read
BAG_VERSION = 8


def typestore():
    from rosbags.typesys import Stores, get_typestore

    return get_typestore(Stores.ROS2_HUMBLE)


def bag_topics(robot: Robot) -> dict[str, str]:
    """Topic -> message type of the bag of ``robot``."""
    out = {f"{NAMESPACE}/{name}/joint_trajectory": "trajectory_msgs/msg/JointTrajectory"
           for name, _ in controller_groups(robot)}
    out[f"{NAMESPACE}/tensions"] = "sensor_msgs/msg/JointState"
    out[f"{NAMESPACE}/margin"] = "std_msgs/msg/Float64"
    return out


#: rosbags' MCAP writer closes a chunk once it holds more than this many bytes
CHUNK_BYTES = 2**20


def _bulk_writer():
    """rosbags' ``Writer`` with an MCAP storage that also takes many messages at once
    (:meth:`write_pairs`), laid out exactly as one ``write`` per message would lay them
    out (tests/exporters/test_ros_bag.py compares the files byte for byte). Built on first
    use: rosbags loads only when a bag is written."""
    from io import BytesIO

    from rosbags.rosbag2 import StoragePlugin, Writer
    from rosbags.rosbag2.storage_mcap import McapWriter, PendingChunk, write_record, write_string, \
        write_uint16, write_uint32, write_uint64

    class BulkMcap(McapWriter):
        def write_pairs(self, cids, t_ns, stream, sizes):
            """Messages alternating between the channels ``cids`` (a, b), message 2k and
            2k + 1 at time ``t_ns[k]``, already laid out as MCAP message records back to
            back in ``stream`` (uint8), of record sizes ``sizes`` (a's, b's)."""
            K = len(t_ns)
            if not K:
                return
            ra, rb = sizes
            n = 2 * K
            idx = np.arange(n + 1, dtype=np.int64)
            begins = (idx // 2) * (ra + rb) + (idx % 2) * ra  # begins[n] = the stream's end
            times = np.repeat(np.asarray(t_ns, dtype=np.int64), 2)
            self.message_start_time = min(int(times.min()), self.message_start_time)
            self.message_end_time = max(int(times.max()), self.message_end_time)
            pos = 0
            while pos < n:
                room = CHUNK_BYTES - self.chunk.bio.tell()
                # the first message after which the chunk holds more than CHUNK_BYTES
                last = int(np.searchsorted(begins[1:], begins[pos] + room, side="right")) + 0
                last = min(last, n - 1)
                full = begins[last + 1] - begins[pos] > room
                ch = self.chunk
                at = ch.bio.tell() - begins[pos]
                seg = times[pos:last + 1]
                ch.message_start_time = min(int(seg.min()), ch.message_start_time)
                ch.message_end_time = max(int(seg.max()), ch.message_end_time)
                for first in (pos, pos + 1):
                    if first > last:
                        continue
                    cid = cids[first % 2]
                    sel = np.arange(first, last + 1, 2)
                    ch.msgs[cid].append(np.column_stack([times[sel], begins[sel] + at]).astype(np.uint64))
                    self.channel_stats[cid] += len(sel)
                ch.bio.write(stream[begins[pos]:begins[last + 1]].data)
                pos = last + 1
                if full:
                    self.close_chunk()

        def close_chunk(self):
            """As rosbags' (the message index of each channel written at once)."""
            # the chunk record: its fields, then the messages straight from the chunk's
            # buffer (rosbags copies them into the record first)
            data = self.chunk.bio.getbuffer()
            compressed = self.compressor(data) if self.compression else data
            rec = BytesIO()
            write_uint64(rec, self.chunk.message_start_time)
            write_uint64(rec, self.chunk.message_end_time)
            write_uint64(rec, len(data))
            write_uint32(rec, 0)
            write_string(rec, self.compression)
            write_uint64(rec, len(compressed))
            chunk_start = self.bio.tell()
            self.bio.write(b"\x06" + (rec.tell() + len(compressed)).to_bytes(8, "little"))
            self.bio.write(rec.getbuffer())
            self.bio.write(compressed)
            size, size_compressed = len(data), len(compressed)
            del data, compressed
            chunk_end = self.bio.tell()
            offsets = []
            for cid, msgs in self.chunk.msgs.items():
                offsets.append((cid, self.bio.tell()))
                entries = np.concatenate([np.asarray(x, dtype=np.uint64).reshape(-1, 2) for x in msgs])
                rec = BytesIO()
                write_uint16(rec, cid)
                write_uint32(rec, len(entries) * 16)
                rec.write(entries.astype("<u8").tobytes())
                write_record(self.bio, 0x07, rec)
            rec = BytesIO()
            write_uint64(rec, self.chunk.message_start_time)
            write_uint64(rec, self.chunk.message_end_time)
            write_uint64(rec, chunk_start)
            write_uint64(rec, chunk_end - chunk_start)
            write_uint32(rec, len(offsets) * 10)
            for cid, offset in offsets:
                write_uint16(rec, cid)
                write_uint64(rec, offset)
            write_uint64(rec, self.bio.tell() - chunk_end)
            write_string(rec, self.compression)
            write_uint64(rec, size_compressed)
            write_uint64(rec, size)
            self.chunks.append(rec)
            from collections import defaultdict

            self.chunk = PendingChunk(2**63 - 1, 0, BytesIO(), defaultdict(list))

    class BulkWriter(Writer):
        STORAGE_PLUGINS = {**Writer.STORAGE_PLUGINS, StoragePlugin.MCAP: BulkMcap}

        def write_pairs(self, conns, t_ns, a, b):
            """Samples k = 0..K-1 as two messages each at time ``t_ns[k]``: ``a[k]`` on
            ``conns[0]``, then ``b[k]`` on ``conns[1]`` (``a``, ``b``: structured arrays of
            serialised messages, one per row, :mod:`planner.exporters.cdr`)."""
            K = len(t_ns)
            sa, sb = a.dtype.itemsize, b.dtype.itemsize
            ra, rb = 31 + sa, 31 + sb
            S = np.empty((K, ra + rb), dtype=np.uint8)
            t8 = np.asarray(t_ns, dtype="<u8").view(np.uint8).reshape(K, 8)
            for o, conn, size, msgs in ((0, conns[0], sa, a), (ra, conns[1], sb, b)):
                head = bytes([5]) + (size + 22).to_bytes(8, "little") + conn.id.to_bytes(2, "little") + bytes(4)
                S[:, o:o + 15] = np.frombuffer(head, dtype=np.uint8)
                S[:, o + 15:o + 23] = t8
                S[:, o + 23:o + 31] = t8
                S[:, o + 31:o + 31 + size] = msgs.view(np.uint8).reshape(K, size)
            self.storage.write_pairs((conns[0].id, conns[1].id), t_ns, S.reshape(-1), (ra, rb))
            for conn in conns:
                self.counts[conn.id] += K
            if K:
                self.min_timestamp = min(int(np.min(t_ns)), self.min_timestamp)
                self.max_timestamp = max(int(np.max(t_ns)), self.max_timestamp)

    return BulkWriter, StoragePlugin


def write_bag(robot: Robot, samples, target, effort: str = "none", frame_id: str = "world") -> Path:
    """Write the bag directory ``target`` (replaced) of ``samples``
    (:class:`planner.timing.samples.TrajectorySamples`). The messages are serialised with
    numpy (:mod:`planner.exporters.cdr`) and the per-sample ones written at once; the
    files are those rosbags writes one message at a time."""
    from planner.exporters import cdr

    Writer, StoragePlugin = _bulk_writer()
    target = Path(target)
    # rosbags names the storage file after the bag directory: build the bag as
    # <hidden dir>/<target name> so the file is <target name>.mcap once moved
    work = target.with_name(f".{target.name}.tmp{os.getpid()}")
    shutil.rmtree(work, ignore_errors=True)
    work.mkdir(parents=True)
    tmp = work / target.name
    ts = typestore()
    names = ros_joint_names(robot)
    P, V, A, E = joint_arrays(robot, samples, effort)
    t = np.asarray(samples.t, dtype=float)
    cables = [f"cable_{c.name}" for c in robot.cables]
    try:
        with Writer(tmp, version=BAG_VERSION, storage_plugin=StoragePlugin.MCAP) as w:
            for name, idx in controller_groups(robot):
                conn = w.add_connection(f"{NAMESPACE}/{name}/joint_trajectory", "trajectory_msgs/msg/JointTrajectory",
                                        typestore=ts)
                w.write(conn, 0, cdr.joint_trajectory([names[i] for i in idx], t, P[:, idx], V[:, idx], A[:, idx],
                                                      None if E is None else E[:, idx], frame_id))
            c_t = w.add_connection(f"{NAMESPACE}/tensions", "sensor_msgs/msg/JointState", typestore=ts)
            c_m = w.add_connection(f"{NAMESPACE}/margin", "std_msgs/msg/Float64", typestore=ts)
            sec, ns = cdr.stamps(t)
            js = cdr.joint_states(cables, t, samples.cable_length, samples.cable_speed, samples.tension, frame_id)
            w.write_pairs((c_t, c_m), sec * 1_000_000_000 + ns, js, cdr.float64s(samples.margin))
        old = target.with_name(f".{target.name}.old{os.getpid()}")
        if target.exists():
            os.replace(target, old)
        os.replace(tmp, target)
        shutil.rmtree(old, ignore_errors=True)
    finally:
        shutil.rmtree(work, ignore_errors=True)
    return target


def read_bag(path) -> dict[str, list[tuple[int, object]]]:
    """Topic -> [(bag time ns, message)] of a bag (rosbags' reader)."""
    from rosbags.rosbag2 import Reader

    ts = typestore()
    out: dict[str, list] = {}
    with Reader(path) as r:
        for conn, t_ns, raw in r.messages():
            out.setdefault(conn.topic, []).append((t_ns, ts.deserialize_cdr(raw, conn.msgtype)))
    return out
