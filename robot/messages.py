"""Typed messages passed between the body, the plug-ins and the dialog manager.

Conventions (everywhere in tourguide):

- distances in metres, angles in radians (counter-clockwise positive, wrapped to (-pi, pi]),
  times in seconds on the loop's clock (virtual in simulation, wall time on a real chair);
- the **robot frame** has x forward, y to the left, origin at the centre of the wheel axle;
- the **odometry frame** is where wheel odometry integrates from its start;
- the **map frame** is the SLAM map (or a simulator world's map) coordinate frame.

Every message is a dataclass; arrays are numpy float64 unless said otherwise.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from enum import StrEnum
from typing import Any

import numpy as np

__all__ = [
    "wrap_angle",
    "Pose2D",
    "Odometry",
    "LaserScan",
    "SensorFrame",
    "PersonEstimate",
    "TrackingResult",
    "VelocityCommand",
    "ControlOutput",
    "SlamState",
    "SpatialDescription",
    "Question",
    "Utterance",
    "Tag",
    "EventKind",
    "Event",
]


def wrap_angle(theta: float) -> float:
    """The angle ``theta`` (radians) wrapped to (-pi, pi]."""
    wrapped = math.atan2(math.sin(theta), math.cos(theta))
    return math.pi if wrapped == -math.pi else wrapped


@dataclass(frozen=True)
class Pose2D:
    """A planar pose: position ``x``, ``y`` (m) and heading ``theta`` (rad).

    ``a.compose(b)`` is b expressed in a's frame carried into a's parent frame
    (a ⊕ b); ``a.between(b)`` is b relative to a (a⁻¹ ⊕ b).
    """

    x: float = 0.0
    y: float = 0.0
    theta: float = 0.0

    def compose(self, other: Pose2D) -> Pose2D:
        c, s = math.cos(self.theta), math.sin(self.theta)
        return Pose2D(
            self.x + c * other.x - s * other.y,
            self.y + s * other.x + c * other.y,
            wrap_angle(self.theta + other.theta),
        )

    def inverse(self) -> Pose2D:
        c, s = math.cos(self.theta), math.sin(self.theta)
        return Pose2D(-c * self.x - s * self.y, s * self.x - c * self.y, wrap_angle(-self.theta))

    def between(self, other: Pose2D) -> Pose2D:
        return self.inverse().compose(other)

    def transform_points(self, points: np.ndarray) -> np.ndarray:
        """Points (N×2, in this pose's frame) expressed in the parent frame."""
        pts = np.asarray(points, dtype=float).reshape(-1, 2)
        c, s = math.cos(self.theta), math.sin(self.theta)
        rot = np.array([[c, -s], [s, c]])
        return pts @ rot.T + np.array([self.x, self.y])

    def inverse_transform_points(self, points: np.ndarray) -> np.ndarray:
        """Points (N×2, in the parent frame) expressed in this pose's frame."""
        pts = np.asarray(points, dtype=float).reshape(-1, 2) - np.array([self.x, self.y])
        c, s = math.cos(self.theta), math.sin(self.theta)
        rot = np.array([[c, -s], [s, c]])
        return pts @ rot

    def distance_to(self, other: Pose2D) -> float:
        return math.hypot(other.x - self.x, other.y - self.y)

    def as_tuple(self) -> tuple[float, float, float]:
        return (self.x, self.y, self.theta)


@dataclass(frozen=True)
class Odometry:
    """Wheel odometry at ``time`` (s): the integrated ``pose`` in the odometry frame and the
    measured translational ``v`` (m/s) and rotational ``w`` (rad/s) velocities."""

    time: float
    pose: Pose2D
    v: float = 0.0
    w: float = 0.0


@dataclass(frozen=True, eq=False)
class LaserScan:
    """One planar lidar sweep.

    ``ranges`` (m) has one entry per beam; beam i points at ``angle_min + i * angle_increment``
    (rad) in the sensor's frame, which sits at ``mount`` in the robot frame. A range that is not
    finite, or outside [range_min, range_max], means no return. ``frame`` names the sensor
    ("front", "rear", or the frame id of a recording).
    """

    time: float
    ranges: np.ndarray
    angle_min: float
    angle_increment: float
    range_min: float = 0.02
    range_max: float = 30.0
    mount: Pose2D = field(default_factory=Pose2D)
    frame: str = "front"

    @property
    def angles(self) -> np.ndarray:
        """Beam angles (rad) in the sensor frame."""
        return self.angle_min + self.angle_increment * np.arange(len(self.ranges))

    @property
    def valid(self) -> np.ndarray:
        """Boolean mask of beams with a usable return."""
        r = np.asarray(self.ranges, dtype=float)
        with np.errstate(invalid="ignore"):
            return np.isfinite(r) & (r >= self.range_min) & (r < self.range_max)

    def points_sensor(self, only_valid: bool = True) -> np.ndarray:
        """Returns as N×2 points (m) in the sensor frame."""
        r = np.asarray(self.ranges, dtype=float)
        a = self.angles
        if only_valid:
            m = self.valid
            r, a = r[m], a[m]
        return np.column_stack([r * np.cos(a), r * np.sin(a)])

    def points_robot(self, only_valid: bool = True) -> np.ndarray:
        """Returns as N×2 points (m) in the robot frame."""
        return self.mount.transform_points(self.points_sensor(only_valid))

    def with_ranges(self, ranges: np.ndarray) -> LaserScan:
        """A copy of this scan with other ranges (same geometry and time)."""
        return LaserScan(
            self.time,
            np.asarray(ranges, dtype=float),
            self.angle_min,
            self.angle_increment,
            self.range_min,
            self.range_max,
            self.mount,
            self.frame,
        )


@dataclass(frozen=True)
class SensorFrame:
    """What the body delivers once per loop step: wheel odometry and the scans taken since the
    last frame (normally the front and the rear lidar, robot frame mounts inside each)."""

    time: float
    odometry: Odometry
    scans: tuple[LaserScan, ...] = ()

    def scan(self, frame: str) -> LaserScan | None:
        """The scan of the named sensor, or None when this frame has none."""
        for s in self.scans:
            if s.frame == frame:
                return s
        return None


@dataclass(frozen=True)
class PersonEstimate:
    """A tracked person at ``time``: position ``x``, ``y`` (m, robot frame), velocity
    ``vx``, ``vy`` (m/s, robot frame; 0 when the tracker keeps no velocity), the positional
    standard deviation ``sigma`` (m), whether this track is the locked guide, and ``unseen_s``:
    the time (s) since the track last took an observation (0: seen in this frame; above 0 the
    position is a prediction)."""

    id: int
    time: float
    x: float
    y: float
    vx: float = 0.0
    vy: float = 0.0
    sigma: float = 0.0
    is_guide: bool = False
    unseen_s: float = 0.0

    @property
    def distance(self) -> float:
        return math.hypot(self.x, self.y)

    @property
    def bearing(self) -> float:
        return math.atan2(self.y, self.x)


@dataclass(frozen=True)
class TrackingResult:
    """The tracker's output for one frame: all people (robot frame), the guide (if locked and
    seen), the scans with the guide's leg returns set to no-return (for SLAM), and events."""

    time: float
    people: tuple[PersonEstimate, ...] = ()
    guide: PersonEstimate | None = None
    scans_without_guide: tuple[LaserScan, ...] = ()
    events: tuple[Event, ...] = ()


@dataclass(frozen=True)
class VelocityCommand:
    """Translational ``v`` (m/s, forward positive) and rotational ``w`` (rad/s, CCW positive),
    with a short ``reason`` for logs ("follow", "rotate", "personal zone", "safety stop" ...)."""

    v: float = 0.0
    w: float = 0.0
    reason: str = ""

    @staticmethod
    def stop(reason: str = "stop") -> VelocityCommand:
        return VelocityCommand(0.0, 0.0, reason)

    @property
    def is_stop(self) -> bool:
        return self.v == 0.0 and self.w == 0.0


@dataclass(frozen=True)
class ControlOutput:
    """A controller's answer for one frame: the command and the events it raised."""

    command: VelocityCommand
    events: tuple[Event, ...] = ()


@dataclass(frozen=True)
class SlamState:
    """SLAM's answer for one frame: the chair's ``pose`` in the map frame, the id of the node
    added at this frame (None when none was), the current ``floor`` name, and events."""

    time: float
    pose: Pose2D
    node: int | None = None
    floor: str = "1"
    events: tuple[Event, ...] = ()


@dataclass(frozen=True)
class SpatialDescription:
    """A spatial description clause (seed 000 §IV.B): ``figure`` (the place described),
    ``relation`` (near, away, front, behind, left, right, down, across, next_to, past ...),
    ``landmark`` (a place label, or "robot"/"guide" for egocentric descriptions), the
    ``time`` (s) the utterance began and the chair's map-frame ``pose`` then (if known)."""

    figure: str
    relation: str
    landmark: str
    time: float = 0.0
    pose: Pose2D | None = None
    text: str = ""


@dataclass(frozen=True)
class Question:
    """A yes/no question the question plug-in wants asked: the words to say, what it is
    about (``figure``, ``relation``, ``landmark``; landmark "robot" for situated questions),
    the description it serves (``description_id``) and an opaque ``key`` for the answer."""

    text: str
    figure: str = ""
    relation: str = ""
    landmark: str = ""
    description_id: int | None = None
    key: str = ""


@dataclass(frozen=True)
class Utterance:
    """A recognized (or typed) utterance.

    ``intent`` and ``slots`` come from the grammar's parser (intent ``none`` when out of
    domain); ``confidence`` is in [0, 1]; ``source`` names the input ("text", "mic", "wav",
    "sim"); ``start_time``/``end_time`` (s, loop clock) bound the speech: the start decides where
    a tag is placed. ``alternatives`` are next-best hypotheses (best first), each an Utterance.
    """

    text: str
    intent: str = "none"
    slots: dict[str, str] = field(default_factory=dict)
    confidence: float = 1.0
    source: str = "text"
    start_time: float = 0.0
    end_time: float = 0.0
    alternatives: tuple[Utterance, ...] = ()


@dataclass(frozen=True)
class Tag:
    """A confirmed label of a place or object.

    ``kind`` is "place" or "object"; ``perspective`` "guide", "robot" or "both" (whose pose
    the tag takes: the guide's for "I am", the chair's for "you are", the guide's for "we are");
    ``position`` "at", "entering", "facing", "approaching" or "near"; ``time`` (s) is the start
    of the utterance; ``pose`` is where the tag lies in the map frame (None until SLAM gives it);
    ``node`` is the SLAM node it is attached to (None when no SLAM runs); ``floor`` the floor
    it was said on (multi-floor tours).
    """

    label: str
    kind: str = "place"
    perspective: str = "guide"
    position: str = "at"
    time: float = 0.0
    pose: Pose2D | None = None
    node: int | None = None
    floor: str = "1"


class EventKind(StrEnum):
    """The kinds of events stages report to the dialog manager."""

    GUIDE_LOCKED = "guide_locked"
    GUIDE_NOT_FOUND = "guide_not_found"
    GUIDE_LOST = "guide_lost"
    GUIDE_TOO_FAR = "guide_too_far"
    GUIDE_HIDDEN = "guide_hidden"
    NO_PATH = "no_path"
    COLLISION_STOP = "collision_stop"
    SCAN_TIMEOUT = "scan_timeout"
    COLLISION = "collision"
    QUESTION_READY = "question_ready"
    ARRIVED = "arrived"
    NAVIGATION_FAILED = "navigation_failed"
    FLOOR_CHANGED = "floor_changed"
    TAG_RECORDED = "tag_recorded"
    MODE_CHANGED = "mode_changed"
    TOUR_FINISHED = "tour_finished"
    ERROR = "error"


@dataclass(frozen=True)
class Event:
    """Something a stage reports at ``time`` (s): its ``kind``, a human-readable ``message``
    and free-form ``data`` (JSON-serializable values)."""

    time: float
    kind: EventKind
    message: str = ""
    data: dict[str, Any] = field(default_factory=dict)
