"""The RobotBody interface: what the loop reads from and commands to a chair.

A body is simulated (``tourguide.sim``), a log replay (``tourguide.robot.log_body``), the
text body below (no motion; for the console and transcripts) or, later, a middleware bridge.
"""

from __future__ import annotations

import abc
from dataclasses import dataclass, field

import numpy as np

from .messages import Odometry, Pose2D, SensorFrame, VelocityCommand

__all__ = ["Footprint", "LidarMount", "RobotBody", "TextBody", "BodyError"]


class BodyError(RuntimeError):
    """A body cannot start or deliver data (missing file, device, malformed log ...)."""


@dataclass(frozen=True)
class Footprint:
    """The chair's outline in the robot frame: a rectangle ``length`` × ``width`` (m) whose
    centre sits ``center_x`` (m) ahead of the axle. The defaults are a powered wheelchair's."""

    length: float = 1.1
    width: float = 0.7
    center_x: float = 0.25

    @property
    def radius(self) -> float:
        """Radius (m) of the smallest axle-centred circle that holds the footprint."""
        half_w = self.width / 2
        front = self.center_x + self.length / 2
        back = self.length / 2 - self.center_x
        return float(np.hypot(max(front, back), half_w))

    def corners(self) -> np.ndarray:
        """The four corners (4×2, m, robot frame), counter-clockwise from front-left."""
        f = self.center_x + self.length / 2
        b = self.center_x - self.length / 2
        h = self.width / 2
        return np.array([[f, h], [b, h], [b, -h], [f, -h]])


@dataclass(frozen=True)
class LidarMount:
    """A planar lidar on the chair: its pose in the robot frame, field of view (rad) and beam
    count, range limits (m), rate (Hz) and height above the floor (m; decides what it sees)."""

    name: str
    pose: Pose2D
    fov: float = float(np.deg2rad(270.0))
    beams: int = 1081
    range_min: float = 0.02
    range_max: float = 30.0
    rate_hz: float = 40.0
    height: float = 0.2

    @property
    def angle_min(self) -> float:
        return -self.fov / 2

    @property
    def angle_increment(self) -> float:
        return self.fov / (self.beams - 1)


class RobotBody(abc.ABC):
    """A chair the loop drives.

    Contract: ``read()`` returns the next SensorFrame, or None once the body has no more data
    (end of a log); ``send(cmd)`` requests velocities until the next command; ``stop()``
    halts at once. Bodies that cannot move (text, log) accept and record commands.
    """

    name: str = "body"

    @property
    def footprint(self) -> Footprint:
        return Footprint()

    @property
    def lidars(self) -> tuple[LidarMount, ...]:
        return ()

    @abc.abstractmethod
    def read(self) -> SensorFrame | None:
        """The next frame of sensor data, or None when the body has no more."""

    @abc.abstractmethod
    def send(self, cmd: VelocityCommand) -> None:
        """Command velocities (m/s, rad/s) until the next command."""

    def stop(self) -> None:
        """Halt at once."""
        self.send(VelocityCommand.stop())

    def close(self) -> None:
        """Release files or devices."""


@dataclass
class TextBody(RobotBody):
    """A body that does not move: it reports a pose someone sets (``set_pose``) and no scans.

    Used by the text console and the transcript runner before a simulator is chosen. Every
    command sent is kept in ``commands`` so tests can assert what the chair would have done.
    """

    pose: Pose2D = field(default_factory=Pose2D)
    time: float = 0.0
    dt: float = 0.025
    commands: list[VelocityCommand] = field(default_factory=list)
    name: str = "text"

    def set_pose(self, pose: Pose2D) -> None:
        self.pose = pose

    def read(self) -> SensorFrame:
        self.time += self.dt
        return SensorFrame(self.time, Odometry(self.time, self.pose), ())

    def send(self, cmd: VelocityCommand) -> None:
        self.commands.append(cmd)

    @property
    def last_command(self) -> VelocityCommand:
        return self.commands[-1] if self.commands else VelocityCommand.stop("none yet")
