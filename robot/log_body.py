"""A RobotBody that replays a recorded log (CARMEN text log or ROS 1 bag) as SensorFrames.

Each frame holds one laser scan and the wheel odometry at the scan's time: CARMEN
FLASER/ROBOTLASER1 lines carry it; for bags it is interpolated between the odometry messages
around the scan (held at the last one after the final message). Commands sent to the body are
recorded in ``commands`` (time, command) and not acted on: the recorded robot went where it went.

Problems in the log (corrupt lines, undecodable messages, a scan time earlier than the previous
one) are collected in ``issues`` (each names the file and line or message number) and, when an
``on_issue`` callback is given, reported as they are met; the replay goes on.
"""

from __future__ import annotations

import math
from collections import deque
from collections.abc import Callable, Iterator
from pathlib import Path

from .body import BodyError, LidarMount, RobotBody
from .logs import LogFormatError, LogIssue, OdomRecord, ScanRecord, log_kind, read_bag, read_carmen
from .messages import LaserScan, Odometry, Pose2D, SensorFrame, VelocityCommand, wrap_angle

__all__ = ["LogBody", "interpolate_odometry"]


def interpolate_odometry(a: Odometry, b: Odometry, t: float) -> Odometry:
    """Odometry at time ``t`` between ``a`` and ``b`` (linear in x, y; shortest-arc in theta)."""
    span = b.time - a.time
    f = 0.0 if span <= 0 else min(max((t - a.time) / span, 0.0), 1.0)
    pa, pb = a.pose, b.pose
    theta = wrap_angle(pa.theta + f * wrap_angle(pb.theta - pa.theta))
    pose = Pose2D(pa.x + f * (pb.x - pa.x), pa.y + f * (pb.y - pa.y), theta)
    return Odometry(t, pose, a.v + f * (b.v - a.v), a.w + f * (b.w - a.w))


class LogBody(RobotBody):
    """Replays ``path`` (CARMEN log or ROS 1 bag; detected from its header) frame by frame.

    ``max_duration`` (s) stops the replay that long after the first scan; ``scan_topics`` and
    ``odom_topic`` choose bag topics (default: every LaserScan topic and ``/odom``).
    """

    name = "log"

    def __init__(
        self,
        path: str | Path,
        *,
        max_duration: float | None = None,
        scan_topics: list[str] | None = None,
        odom_topic: str | None = "/odom",
        on_issue: Callable[[LogIssue], None] | None = None,
    ) -> None:
        self.path = Path(path)
        try:
            self.kind = log_kind(self.path)
        except LogFormatError as exc:
            raise BodyError(str(exc)) from exc
        self.max_duration = max_duration
        self.issues: list[LogIssue] = []
        self._on_issue = on_issue
        self.commands: list[tuple[float, VelocityCommand]] = []
        self._scan_topics = scan_topics
        self._odom_topic = odom_topic
        self._frames = self._generate()
        self._time = 0.0
        self._first: float | None = None
        self._last_time: float | None = None
        self._mounts: dict[str, LidarMount] = {}
        self.frames_read = 0

    # ------------------------------------------------------------------ issues

    def _issue(self, issue: LogIssue) -> None:
        self.issues.append(issue)
        if self._on_issue is not None:
            self._on_issue(issue)

    # ------------------------------------------------------------------ frames

    def _records(self) -> Iterator[OdomRecord | ScanRecord]:
        if self.kind == "bag":
            return read_bag(self.path, self._scan_topics, self._odom_topic, on_issue=self._issue)
        return read_carmen(self.path, self._issue)

    def _generate(self) -> Iterator[tuple[LaserScan, Odometry, int]]:
        prev_odom: Odometry | None = None
        pending: deque[tuple[LaserScan, int]] = deque()
        for record in self._records():
            if isinstance(record, ScanRecord):
                if record.odometry is not None:
                    yield record.scan, record.odometry, record.line
                elif self.kind == "bag" and self._odom_topic is None:
                    yield record.scan, Odometry(record.scan.time, Pose2D()), record.line
                else:
                    pending.append((record.scan, record.line))
                continue
            odom = record.odometry
            while pending and pending[0][0].time <= odom.time:
                scan, line = pending.popleft()
                base = prev_odom if prev_odom is not None else odom
                yield scan, interpolate_odometry(base, odom, scan.time), line
            prev_odom = odom
        while pending:
            scan, line = pending.popleft()
            odom = prev_odom or Odometry(scan.time, Pose2D())
            yield scan, Odometry(scan.time, odom.pose, odom.v, odom.w), line

    def read(self) -> SensorFrame | None:
        try:
            scan, odom, line = next(self._frames)
        except StopIteration:
            return None
        t = scan.time
        if not math.isfinite(t):
            self._issue(LogIssue(str(self.path), line, "scan time is not finite; skipped"))
            return self.read()
        if self._first is None:
            self._first = t
        if self.max_duration is not None and t - self._first > self.max_duration:
            return None
        if self._last_time is not None and t < self._last_time:
            self._issue(
                LogIssue(
                    str(self.path),
                    line,
                    f"time goes backwards ({t:.6f} s after {self._last_time:.6f} s)",
                )
            )
        self._last_time = t
        self._time = t
        if scan.frame not in self._mounts:
            self._mounts[scan.frame] = LidarMount(
                scan.frame,
                scan.mount,
                fov=abs(scan.angle_increment) * (len(scan.ranges) - 1),
                beams=len(scan.ranges),
                range_min=scan.range_min,
                range_max=scan.range_max,
            )
        self.frames_read += 1
        return SensorFrame(t, Odometry(t, odom.pose, odom.v, odom.w), (scan,))

    def send(self, cmd: VelocityCommand) -> None:
        """Record the command with the current log time; the replay is not affected."""
        self.commands.append((self._time, cmd))

    @property
    def lidars(self) -> tuple[LidarMount, ...]:
        """The lidars seen so far in the log (known after their first scan)."""
        return tuple(self._mounts.values())

    def close(self) -> None:
        close = getattr(self._frames, "close", None)
        if close is not None:
            close()
