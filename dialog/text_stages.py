"""Text versions of the tracking and following stages, for the text body.

With the text body there are no scans, so the console and the transcripts place the guide by
hand (``:guide 1.5 0`` or a transcript's ``guide: [1.5, 0]``). ``TextGuide`` then answers the
tracking hooks as a tracker would (lock on a person in front, report the guide, GUIDE_LOST
when the guide is removed) and ``TextFollower`` applies the thesis's zones (personal < 1 m:
still; intermediate 1-2 m: rotate to face; followable > 2 m: drive) without obstacle checks.
Both are registered after the defaults so they override the lidar-based plug-ins.
"""

from __future__ import annotations

import math

from ..plugins import hookimpl
from ..robot.messages import (
    ControlOutput,
    Event,
    EventKind,
    PersonEstimate,
    SensorFrame,
    TrackingResult,
    VelocityCommand,
)

__all__ = [
    "TextGuide",
    "TextFollower",
    "TextMapper",
    "TextNavigator",
    "text_stage_plugins",
    "text_config",
]

#: The region in front of the chair where "I am in front of you" finds the guide (m).
FRONT_MAX_X = 3.0
FRONT_HALF_WIDTH = 1.0


class TextGuide:
    """A guide placed by hand in the robot frame (m); see the module docstring."""

    def __init__(self) -> None:
        self.position: tuple[float, float] | None = None
        self.locked = False
        self.time = 0.0
        self._lost_pending = False

    def set_guide(self, position: tuple[float, float] | None) -> None:
        """Put the guide at (x, y) in the robot frame, or remove them (None)."""
        if position is None and self.locked:
            self._lost_pending = True
        self.position = position

    def _estimate(self) -> PersonEstimate | None:
        if self.position is None:
            return None
        return PersonEstimate(
            1, self.time, self.position[0], self.position[1], is_guide=self.locked
        )

    @hookimpl
    def tourguide_tracking_update(self, frame: SensorFrame) -> TrackingResult:
        self.time = frame.time
        events = ()
        if self._lost_pending:
            self._lost_pending = False
            self.locked = False
            events = (Event(frame.time, EventKind.GUIDE_LOST, "guide removed"),)
        person = self._estimate()
        people = (person,) if person is not None else ()
        guide = person if self.locked else None
        return TrackingResult(frame.time, people, guide, frame.scans, events)

    @hookimpl
    def tourguide_tracking_lock_guide(self, time: float) -> PersonEstimate | None:
        if self.position is None:
            return None
        x, y = self.position
        if 0.0 < x <= FRONT_MAX_X and abs(y) <= FRONT_HALF_WIDTH:
            self.locked = True
            return self._estimate()
        return None

    @hookimpl
    def tourguide_tracking_guide(self) -> PersonEstimate | None:
        return self._estimate() if self.locked else None


class TextFollower:
    """Zone-based following toward the guide, no obstacle checks (text body only)."""

    max_v = 0.8
    max_w = 1.0

    @hookimpl
    def tourguide_following_command(
        self, frame: SensorFrame, tracking: TrackingResult
    ) -> ControlOutput:
        guide = tracking.guide
        if guide is None:
            return ControlOutput(VelocityCommand.stop("no guide"))
        d, bearing = guide.distance, guide.bearing
        w = max(-self.max_w, min(self.max_w, 1.5 * bearing))
        if d < 1.0:
            return ControlOutput(VelocityCommand(0.0, 0.0, "personal zone"))
        if d < 2.0 or abs(bearing) > math.radians(80):
            return ControlOutput(VelocityCommand(0.0, w, "rotate to face"))
        v = min(self.max_v, 0.5 * (d - 2.0) + 0.3)
        return ControlOutput(VelocityCommand(v, w, "follow"))


class TextMapper:
    """The text body's stand-in for SLAM's bookkeeping: nodes at utterance starts hold the
    chair's pose and the guide's relative position, and the final "map" is an all-free grid
    (0.1 m cells) covering every node with a 3 m margin, so segmentation and navigation run on
    what the console typed. Real SLAM replaces it on any body with lidars."""

    margin = 3.0
    resolution = 0.1

    def __init__(self, guide: TextGuide, body) -> None:
        self._guide = guide
        self._body = body
        self.nodes: dict[int, tuple] = {}

    @hookimpl
    def tourguide_slam_mark(self, time: float, guide: PersonEstimate | None):
        node = len(self.nodes)
        self.nodes[node] = (self._body.pose, guide)
        return node

    @hookimpl
    def tourguide_slam_locate(self, node: int, perspective: str):
        from ..robot.messages import Pose2D

        if node not in self.nodes:
            return None
        pose, guide = self.nodes[node]
        if perspective in ("guide", "both") and guide is not None:
            gx, gy = pose.transform_points([[guide.x, guide.y]])[0]
            return Pose2D(float(gx), float(gy), pose.theta)
        return pose

    def _grid(self):
        import numpy as np

        from ..robot.mapio import OccupancyGrid
        from ..robot.messages import Pose2D

        pts = [self.tourguide_slam_locate(n, "both") for n in self.nodes] + [self._body.pose]
        xs = [p.x for p in pts]
        ys = [p.y for p in pts]
        x0, y0 = min(xs) - self.margin, min(ys) - self.margin
        w = int(math.ceil((max(xs) - x0 + self.margin) / self.resolution))
        h = int(math.ceil((max(ys) - y0 + self.margin) / self.resolution))
        data = np.zeros((h, w))
        data[0, :] = data[-1, :] = data[:, 0] = data[:, -1] = 1.0  # a wall around it
        return OccupancyGrid(data, self.resolution, Pose2D(x0, y0, 0.0))

    @hookimpl
    def tourguide_slam_grid(self, floor):
        return self._grid()

    @hookimpl
    def tourguide_slam_finalize(self, out_dir):
        from ..robot.mapio import save_map

        grid = self._grid()
        save_map(grid, out_dir / "floor_1.yaml")
        return {"1": grid}


class TextNavigator:
    """Navigation for the text body: the chair "arrives" at the destination's goal point
    after ``seconds_per_metre`` of loop time per metre, its pose set there (no motion)."""

    seconds_per_metre = 0.2

    def __init__(self, body) -> None:
        self._body = body
        self._goal = None
        self._arrive_at = 0.0

    @hookimpl
    def tourguide_navigation_start(self, destination, semantic_map, time):
        goal = destination.goal or destination.centroid
        d = math.hypot(goal[0] - self._body.pose.x, goal[1] - self._body.pose.y)
        self._goal = (destination, goal)
        self._arrive_at = time + self.seconds_per_metre * d
        return True

    @hookimpl
    def tourguide_navigation_command(self, frame, tracking):
        from ..robot.messages import Pose2D

        if self._goal is None:
            return None
        region, goal = self._goal
        if frame.time < self._arrive_at:
            return ControlOutput(VelocityCommand(0.5, 0.0, "navigate (text)"))
        self._body.set_pose(Pose2D(goal[0], goal[1], self._body.pose.theta))
        self._goal = None
        return ControlOutput(
            VelocityCommand.stop("arrived"),
            (Event(frame.time, EventKind.ARRIVED, region.label, {"label": region.label}),),
        )

    @hookimpl
    def tourguide_navigation_cancel(self, time):
        self._goal = None


#: Default plug-ins the text body replaces (disabled in text sessions).
REPLACED_DEFAULTS = (
    "tourguide.tracking",
    "tourguide.following",
    "tourguide.slam",
    "tourguide.navigation",
)


def text_stage_plugins(body) -> tuple[TextGuide, list[tuple[str, object]]]:
    """A fresh TextGuide and every text stage (name, plug-in) to register for ``body``."""
    guide = TextGuide()
    return guide, [
        ("text.tracking", guide),
        ("text.following", TextFollower()),
        ("text.mapping", TextMapper(guide, body)),
        ("text.navigation", TextNavigator(body)),
    ]


def text_config(config: dict) -> dict:
    """A copy of ``config`` with the lidar-based default plug-ins disabled."""
    import copy

    config = copy.deepcopy(config)
    disabled = list(config.setdefault("plugins", {}).get("disable", []))
    config["plugins"]["disable"] = disabled + [n for n in REPLACED_DEFAULTS if n not in disabled]
    return config
