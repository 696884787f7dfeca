"""Offline readers for the tracker: recorded scans (ROS 1 bag or CARMEN log) as frames.

``read_log(path, topic)`` yields :class:`LogFrame` objects in recording order: one per laser
scan of ``topic`` with the latest odometry pose (None when the log has none) and, for the
annotated leg-tracking bag, the ground-truth people written after that scan (the data set
writes one ``leg_tracker/Person`` message per annotated scan, between scans, positions in the
laser frame). Scans keep the recording's frame: ``mount`` is the identity, so the tracker's
"robot frame" *is* the laser frame of the recording.

ROS bags are read with the pure-Python ``rosbags`` package; the ``leg_tracker/msg/Person``
type (``geometry_msgs/Pose pose``, ``uint32 id``) is registered with its type store.
CARMEN logs: ``FLASER n r1..rn x y theta odom_x odom_y odom_theta ipc_timestamp host
logger_timestamp`` lines (180° field of view, 1° steps; 81.91 m or more = no return);
``ROBOTLASER1`` lines are read too.
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ...robot.messages import LaserScan, Pose2D

__all__ = ["LogFrame", "LogError", "read_log", "read_bag", "read_carmen", "PERSON_MSG"]

PERSON_MSG = "geometry_msgs/Pose pose\nuint32 id\n"


class LogError(ValueError):
    """A log cannot be read; the message names the file (and line or topic)."""


@dataclass
class LogFrame:
    """One scan of a log with the odometry pose then (None: no odometry) and ground truth
    (person id → (x, y), m, laser frame; None when the scan is not annotated)."""

    scan: LaserScan
    odom: Pose2D | None = None
    truth: dict[int, tuple[float, float]] | None = field(default=None)


def read_log(path: str | Path, topic: str = "/scan") -> Iterator[LogFrame]:
    """Frames of a ROS 1 bag (``.bag``) or a CARMEN log (anything else)."""
    path = Path(path)
    if not path.exists():
        raise LogError(f"{path}: no such file")
    if path.suffix == ".zip":
        raise LogError(f"{path}: unzip the bag first (the tracker reads .bag files)")
    if path.suffix == ".bag":
        return read_bag(path, topic)
    return read_carmen(path)


def _yaw(q) -> float:
    return math.atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z))


def read_bag(path: Path, topic: str) -> Iterator[LogFrame]:
    """Scans of ``topic`` in a ROS 1 bag, with odometry (any nav_msgs/Odometry topic) and
    ground truth (any leg_tracker/msg/Person topic)."""
    from rosbags.rosbag1 import Reader
    from rosbags.typesys import Stores, get_types_from_msg, get_typestore

    store = get_typestore(Stores.ROS1_NOETIC)
    store.register(get_types_from_msg(PERSON_MSG, "leg_tracker/msg/Person"))
    try:
        reader = Reader(path)
        reader.open()
    except Exception as exc:  # rosbags raises its own error types
        raise LogError(f"{path}: not a readable ROS 1 bag: {exc}") from exc
    try:
        topics = {c.topic: c.msgtype for c in reader.connections}
        if topic not in topics:
            scans = sorted(t for t, m in topics.items() if m.endswith("LaserScan"))
            raise LogError(f"{path}: no topic {topic!r} (laser topics: {', '.join(scans)})")
        wanted = [
            c
            for c in reader.connections
            if c.topic == topic or c.msgtype in ("nav_msgs/msg/Odometry", "leg_tracker/msg/Person")
        ]
        pending: LogFrame | None = None
        odom: Pose2D | None = None
        for conn, _t, raw in reader.messages(connections=wanted):
            msg = store.deserialize_ros1(raw, conn.msgtype)
            if conn.msgtype == "nav_msgs/msg/Odometry":
                p = msg.pose.pose
                odom = Pose2D(p.position.x, p.position.y, _yaw(p.orientation))
            elif conn.msgtype == "leg_tracker/msg/Person":
                if pending is not None:
                    if pending.truth is None:
                        pending.truth = {}
                    pending.truth[int(msg.id)] = (
                        float(msg.pose.position.x),
                        float(msg.pose.position.y),
                    )
            else:
                if pending is not None:
                    yield pending
                stamp = msg.header.stamp.sec + 1e-9 * msg.header.stamp.nanosec
                scan = LaserScan(
                    time=stamp,
                    ranges=np.asarray(msg.ranges, dtype=float),
                    angle_min=float(msg.angle_min),
                    angle_increment=float(msg.angle_increment),
                    range_min=float(msg.range_min),
                    range_max=float(msg.range_max),
                    frame=msg.header.frame_id or topic,
                )
                pending = LogFrame(scan, odom)
        if pending is not None:
            yield pending
    finally:
        reader.close()


def read_carmen(path: Path) -> Iterator[LogFrame]:
    """FLASER / ROBOTLASER1 lines of a CARMEN log; odometry from the line's odom pose."""
    with path.open(encoding="utf-8", errors="replace") as fh:
        for lineno, line in enumerate(fh, 1):
            parts = line.split()
            if not parts or parts[0] not in ("FLASER", "ROBOTLASER1"):
                continue
            try:
                if parts[0] == "FLASER":
                    n = int(parts[1])
                    ranges = np.array(parts[2 : 2 + n], dtype=float)
                    rest = parts[2 + n :]
                    odom = Pose2D(float(rest[3]), float(rest[4]), float(rest[5]))
                    stamp = float(rest[6])
                    angle_min, inc, rmax = -math.pi / 2, math.pi / max(n - 1, 1), 81.9
                else:
                    angle_min, fov, inc = float(parts[2]), float(parts[3]), float(parts[4])
                    rmax = float(parts[5])
                    n = int(parts[8])
                    ranges = np.array(parts[9 : 9 + n], dtype=float)
                    rest = parts[9 + n :]
                    k = int(rest[0])
                    rest = rest[1 + k :]
                    odom = Pose2D(float(rest[3]), float(rest[4]), float(rest[5]))
                    stamp = float(rest[13])
                    del fov
            except (ValueError, IndexError) as exc:
                raise LogError(f"{path}:{lineno}: malformed {parts[0]} line: {exc}") from exc
            if len(ranges) != n:
                raise LogError(f"{path}:{lineno}: {parts[0]} says {n} ranges, has {len(ranges)}")
            scan = LaserScan(stamp, ranges, angle_min, inc, 0.02, rmax, frame="laser")
            yield LogFrame(scan, odom)
