"""Readers for recorded robot data: CARMEN text logs and ROS 1 bags.

CARMEN logs (``.clf``, ``.log``, ``.gfs``; one message per line, ``#`` starts a comment):

- ``ODOM x y theta tv rv accel timestamp hostname logger_timestamp``
- ``FLASER n r1 .. rn x y theta odom_x odom_y odom_theta timestamp hostname logger_timestamp``
  (a front laser covering 180°: beam i at -pi/2 + i*pi/(n-1); ``x y theta`` is the laser's pose
  and ``odom_*`` the robot's odometry, so the mount is their difference)
- ``ROBOTLASER1 laser_type start_angle fov resolution max_range accuracy remission_mode n r1 .. rn
  m rem1 .. remm laser_x laser_y laser_theta robot_x robot_y robot_theta tv rv forward_safety
  side_safety turn_axis timestamp hostname logger_timestamp``

Times are the ``timestamp`` field (the IPC time the scan was taken; the SLAM benchmark's
relations use it). Other message types (PARAM, SYNC, RAWLASER ...) are skipped silently; a line
of a known type that does not parse is reported as a :class:`LogIssue` with its line number and
skipped.

ROS 1 bags are read with the pure-Python ``rosbags`` package: :func:`bag_messages` yields
``(topic, time, msg)`` for any topics (register extra message definitions with
``extra_types``), :func:`bag_scans` yields :class:`LaserScan` of one topic, and
:func:`read_bag` yields the same records as :func:`read_carmen` (scans with their mount taken
from ``/tf_static``/``/tf``, odometry from ``nav_msgs/Odometry``).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable, Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from .messages import LaserScan, Odometry, Pose2D

__all__ = [
    "LogFormatError",
    "LogIssue",
    "OdomRecord",
    "ScanRecord",
    "LogRecord",
    "read_carmen",
    "parse_carmen_line",
    "bag_messages",
    "bag_scans",
    "read_bag",
    "read_log",
    "log_kind",
    "yaw_from_quaternion",
    "CARMEN_NO_RETURN",
]

#: FLASER ranges at or above this (m) mean "no return" (81.91 m in the CARMEN logs).
CARMEN_NO_RETURN = 81.0


class LogFormatError(ValueError):
    """A log cannot be read at all (missing file, unknown format); the message names the file."""


@dataclass(frozen=True)
class LogIssue:
    """A problem found in a log: the file, the line (CARMEN) or message index (bag; 1-based) and
    what was wrong. Logs with issues are still replayed: the bad line is skipped."""

    path: str
    line: int
    message: str

    def __str__(self) -> str:
        return f"{self.path}:{self.line}: {self.message}"


@dataclass(frozen=True)
class OdomRecord:
    """Wheel odometry read from a log (``line`` is the line or message number)."""

    odometry: Odometry
    line: int = 0


@dataclass(frozen=True)
class ScanRecord:
    """A laser scan read from a log; ``odometry`` is the robot's odometry at the scan's time when
    the log stores it with the scan (CARMEN FLASER/ROBOTLASER1), else None."""

    scan: LaserScan
    odometry: Odometry | None = None
    line: int = 0


LogRecord = OdomRecord | ScanRecord
IssueSink = Callable[[LogIssue], None]


def _ignore(_issue: LogIssue) -> None:
    return None


# --------------------------------------------------------------------------- CARMEN


def _floats(fields: list[str], start: int, count: int, what: str) -> np.ndarray:
    if len(fields) < start + count:
        raise ValueError(f"{what}: expected {count} values, line ends after {len(fields) - start}")
    try:
        return np.array(fields[start : start + count], dtype=float)
    except ValueError as exc:
        raise ValueError(f"{what}: not a number ({exc})") from None


def _number(fields: list[str], index: int, what: str) -> float:
    if index >= len(fields):
        raise ValueError(f"missing field {what}")
    try:
        value = float(fields[index])
    except ValueError:
        raise ValueError(f"field {what} is not a number: {fields[index]!r}") from None
    if not math.isfinite(value):
        raise ValueError(f"field {what} is not finite: {fields[index]!r}")
    return value


def _count(fields: list[str], index: int, what: str) -> int:
    value = _number(fields, index, what)
    if value < 0 or value != int(value) or value > 100000:
        raise ValueError(f"field {what} must be a beam count, got {fields[index]!r}")
    return int(value)


def parse_carmen_line(line: str, lineno: int = 0, frame: str = "front") -> LogRecord | None:
    """One CARMEN log line as a record, or None for comments and message types not used here.

    Raises ValueError (naming the field) when a known message type does not parse.
    """
    fields = line.split()
    if not fields or fields[0].startswith("#"):
        return None
    kind = fields[0]
    if kind == "ODOM":
        x, y, th = (_number(fields, i, n) for i, n in ((1, "x"), (2, "y"), (3, "theta")))
        tv, rv = _number(fields, 4, "tv"), _number(fields, 5, "rv")
        t = _number(fields, 7, "timestamp")
        return OdomRecord(Odometry(t, Pose2D(x, y, th), tv, rv), lineno)
    if kind == "FLASER":
        n = _count(fields, 1, "num_readings")
        if n < 2:
            raise ValueError(f"FLASER with {n} readings")
        ranges = _floats(fields, 2, n, "range_readings")
        k = 2 + n
        laser = Pose2D(*(_number(fields, k + i, f) for i, f in enumerate(("x", "y", "theta"))))
        odom = Pose2D(
            *(
                _number(fields, k + 3 + i, f)
                for i, f in enumerate(("odom_x", "odom_y", "odom_theta"))
            )
        )
        t = _number(fields, k + 6, "timestamp")
        ranges = np.where(ranges >= CARMEN_NO_RETURN, np.inf, ranges)
        scan = LaserScan(
            t,
            ranges,
            -math.pi / 2,
            math.pi / (n - 1),
            range_min=0.0,
            range_max=CARMEN_NO_RETURN,
            mount=odom.between(laser),
            frame=frame,
        )
        return ScanRecord(scan, Odometry(t, odom), lineno)
    if kind == "ROBOTLASER1":
        start = _number(fields, 2, "start_angle")
        resolution = _number(fields, 4, "angular_resolution")
        max_range = _number(fields, 5, "maximum_range")
        n = _count(fields, 8, "num_readings")
        ranges = _floats(fields, 9, n, "range_readings")
        k = 9 + n
        m = _count(fields, k, "num_remissions")
        k += 1 + m
        names = ("laser_pose_x", "laser_pose_y", "laser_pose_theta")
        laser = Pose2D(*(_number(fields, k + i, f) for i, f in enumerate(names)))
        names = ("robot_pose_x", "robot_pose_y", "robot_pose_theta")
        robot = Pose2D(*(_number(fields, k + 3 + i, f) for i, f in enumerate(names)))
        tv, rv = _number(fields, k + 6, "laser_tv"), _number(fields, k + 7, "laser_rv")
        t = _number(fields, k + 11, "timestamp")
        if max_range <= 0:
            max_range = CARMEN_NO_RETURN
        ranges = np.where(ranges >= max_range, np.inf, ranges)
        scan = LaserScan(
            t,
            ranges,
            start,
            resolution,
            range_min=0.0,
            range_max=max_range,
            mount=robot.between(laser),
            frame=frame,
        )
        return ScanRecord(scan, Odometry(t, robot, tv, rv), lineno)
    return None


def read_carmen(path: str | Path, on_issue: IssueSink | None = None) -> Iterator[LogRecord]:
    """Records of a CARMEN log in file order; bad lines go to ``on_issue`` and are skipped."""
    path = Path(path)
    report = on_issue or _ignore
    try:
        handle = path.open("r", encoding="utf-8", errors="replace")
    except OSError as exc:
        raise LogFormatError(f"{path}: cannot read log: {exc.strerror}") from exc
    with handle:
        for lineno, line in enumerate(handle, start=1):
            try:
                record = parse_carmen_line(line, lineno)
            except ValueError as exc:
                kind = line.split(maxsplit=1)[0] if line.strip() else "?"
                report(LogIssue(str(path), lineno, f"{kind}: {exc}; line skipped"))
                continue
            if record is not None:
                yield record


# --------------------------------------------------------------------------- ROS 1 bags


def yaw_from_quaternion(x: float, y: float, z: float, w: float) -> float:
    """Heading (rad) of a quaternion's rotation about z (planar robots)."""
    return math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))


def _stamp(msg: Any, fallback_ns: int) -> float:
    header = getattr(msg, "header", None)
    if header is not None:
        t = header.stamp.sec + header.stamp.nanosec * 1e-9
        if t > 0:
            return float(t)
    return fallback_ns * 1e-9


def _typestore(extra_types: dict[str, str] | None):
    from rosbags.typesys import Stores, get_types_from_msg, get_typestore

    store = get_typestore(Stores.ROS1_NOETIC)
    if extra_types:
        types: dict = {}
        for name, text in extra_types.items():
            types.update(get_types_from_msg(text, name))
        store.register(types)
    return store


def bag_messages(
    path: str | Path,
    topics: Iterable[str] | None = None,
    extra_types: dict[str, str] | None = None,
    on_issue: IssueSink | None = None,
) -> Iterator[tuple[str, float, Any]]:
    """``(topic, time, msg)`` for every message of ``topics`` (all when None) in time order.

    ``time`` is the message's header stamp (s) when it has one, else the bag's receive time.
    ``extra_types`` maps a message type name (``"leg_tracker/msg/Person"``) to its ``.msg``
    definition text, for types the bag does not describe. A message that cannot be decoded is
    reported (its 1-based index in the stream) and skipped.
    """
    from rosbags.highlevel import AnyReader

    path = Path(path)
    report = on_issue or _ignore
    if not path.exists():
        raise LogFormatError(f"{path}: no such bag")
    try:
        reader = AnyReader([path], default_typestore=_typestore(extra_types))
        reader.open()
    except Exception as exc:  # rosbags raises its own error types
        raise LogFormatError(f"{path}: cannot open as a ROS 1 bag: {exc}") from exc
    try:
        wanted = None if topics is None else set(topics)
        conns = [c for c in reader.connections if wanted is None or c.topic in wanted]
        if wanted is not None:
            missing = wanted - {c.topic for c in conns}
            if missing:
                have = ", ".join(sorted({c.topic for c in reader.connections}))
                raise LogFormatError(
                    f"{path}: no topic {', '.join(sorted(missing))} (topics: {have})"
                )
        for index, (conn, t_ns, raw) in enumerate(reader.messages(connections=conns), start=1):
            try:
                msg = reader.deserialize(raw, conn.msgtype)
            except Exception as exc:
                report(LogIssue(str(path), index, f"{conn.topic}: cannot decode: {exc}; skipped"))
                continue
            yield conn.topic, _stamp(msg, t_ns), msg
    finally:
        reader.close()


def bag_topics(path: str | Path) -> dict[str, str]:
    """Topic → message type of a bag."""
    from rosbags.highlevel import AnyReader

    with AnyReader([Path(path)]) as reader:
        return {c.topic: c.msgtype for c in reader.connections}


def scan_from_msg(msg: Any, time: float, mount: Pose2D, frame: str) -> LaserScan:
    """A ``sensor_msgs/LaserScan`` message as a LaserScan (ranges ≥ range_max: no return)."""
    ranges = np.asarray(msg.ranges, dtype=float)
    return LaserScan(
        time,
        ranges,
        float(msg.angle_min),
        float(msg.angle_increment),
        float(msg.range_min),
        float(msg.range_max),
        mount,
        frame,
    )


def bag_scans(
    path: str | Path,
    topic: str = "/scan",
    extra_types: dict[str, str] | None = None,
    on_issue: IssueSink | None = None,
    mount: Pose2D | None = None,
) -> Iterator[LaserScan]:
    """The LaserScans of one topic (frame = the message's frame id; mount identity unless
    given)."""
    for _topic, t, msg in bag_messages(path, [topic], extra_types, on_issue):
        yield scan_from_msg(msg, t, mount or Pose2D(), msg.header.frame_id or topic)


def _transform_pose(tf: Any) -> Pose2D:
    tr, q = tf.translation, tf.rotation
    return Pose2D(float(tr.x), float(tr.y), yaw_from_quaternion(q.x, q.y, q.z, q.w))


def _static_transforms(path: Path, topics: set[str]) -> dict[str, tuple[str, Pose2D]]:
    """child frame → (parent frame, pose of child in parent) from /tf_static and the first
    messages of /tf (which older bags use for fixed transforms too)."""
    table: dict[str, tuple[str, Pose2D]] = {}
    tf_topics = [t for t in ("/tf_static", "/tf") if t in topics]
    if not tf_topics:
        return table
    seen = 0
    for topic, _t, msg in bag_messages(path, tf_topics):
        for ts in msg.transforms:
            child = ts.child_frame_id.lstrip("/")
            if topic == "/tf_static" or child not in table:
                table[child] = (ts.header.frame_id.lstrip("/"), _transform_pose(ts.transform))
        seen += 1
        if seen > 200 and topic == "/tf":
            break
    return table


def _mount(table: dict[str, tuple[str, Pose2D]], frame: str, base: str) -> Pose2D | None:
    pose = Pose2D()
    current = frame.lstrip("/")
    for _ in range(20):
        if current == base:
            return pose
        if current not in table:
            return None
        parent, rel = table[current]
        pose = rel.compose(pose)
        current = parent
    return None


def read_bag(
    path: str | Path,
    scan_topics: Iterable[str] | None = None,
    odom_topic: str | None = "/odom",
    base_frame: str = "base_link",
    on_issue: IssueSink | None = None,
) -> Iterator[LogRecord]:
    """Scan and odometry records of a ROS 1 bag in time order.

    ``scan_topics`` default to every ``sensor_msgs/LaserScan`` topic; each scan's ``frame`` is
    its topic name without the leading slash and its mount the transform from the laser's frame
    id to ``base_frame`` (identity, with an issue reported once, when the transforms do not
    give it). ``odom_topic`` None or absent: no odometry records.
    """
    path = Path(path)
    report = on_issue or _ignore
    if not path.exists():
        raise LogFormatError(f"{path}: no such bag")
    topics = bag_topics(path)
    if scan_topics is None:
        scan_topics = [t for t, ty in topics.items() if ty.endswith("LaserScan")]
    scan_topics = list(scan_topics)
    if not scan_topics:
        raise LogFormatError(f"{path}: no sensor_msgs/LaserScan topic")
    want = list(scan_topics)
    if odom_topic and odom_topic in topics:
        want.append(odom_topic)
    table = _static_transforms(path, set(topics))
    mounts: dict[str, Pose2D] = {}
    for index, (topic, t, msg) in enumerate(bag_messages(path, want, on_issue=report), 1):
        if topic == odom_topic:
            p, tw = msg.pose.pose, msg.twist.twist
            yaw = yaw_from_quaternion(
                p.orientation.x, p.orientation.y, p.orientation.z, p.orientation.w
            )
            pose = Pose2D(float(p.position.x), float(p.position.y), yaw)
            if not all(math.isfinite(v) for v in pose.as_tuple()):
                report(LogIssue(str(path), index, f"{topic}: non-finite pose; skipped"))
                continue
            yield OdomRecord(Odometry(t, pose, float(tw.linear.x), float(tw.angular.z)), index)
            continue
        frame_id = msg.header.frame_id
        if frame_id not in mounts:
            mount = _mount(table, frame_id, base_frame)
            if mount is None:
                report(
                    LogIssue(
                        str(path),
                        index,
                        f"{topic}: no transform from {frame_id!r} to {base_frame!r}; "
                        "using the identity mount",
                    )
                )
                mount = Pose2D()
            mounts[frame_id] = mount
        yield ScanRecord(scan_from_msg(msg, t, mounts[frame_id], topic.lstrip("/")), None, index)


def log_kind(path: str | Path) -> str:
    """ "bag" or "carmen", from the file name and its first bytes."""
    path = Path(path)
    try:
        with path.open("rb") as handle:
            head = handle.read(13)
    except OSError as exc:
        raise LogFormatError(f"{path}: cannot read log: {exc.strerror}") from exc
    if head.startswith(b"#ROSBAG V2.0"):
        return "bag"
    if path.suffix == ".bag":
        raise LogFormatError(f"{path}: not a ROS 1 bag (no #ROSBAG V2.0 header)")
    return "carmen"


def read_log(
    path: str | Path, on_issue: IssueSink | None = None, **bag_options
) -> Iterator[LogRecord]:
    """Records of a CARMEN log or a ROS 1 bag (chosen by :func:`log_kind`)."""
    if log_kind(path) == "bag":
        return read_bag(path, on_issue=on_issue, **bag_options)
    return read_carmen(path, on_issue)
