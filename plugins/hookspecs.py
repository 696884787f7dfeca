"""Hook specifications: the one contract between the dialog manager and every stage.

Marker name ``tourguide``; every hook is named ``tourguide_<stage>_<verb>``. Stateful stages
(tracker, SLAM, navigation, questions) are plug-in *objects* built per session; stateless ones
may be modules of functions. Units and frames follow ``tourguide.robot.messages``: metres,
radians, seconds on the loop clock; "robot frame" is x forward, y left; "map frame" is SLAM's.

``firstresult`` hooks stop at the first implementation that returns something other than
None; pluggy calls the most recently registered implementation first, so a third-party
plug-in loaded from the entry-point group overrides a default one. A stage's default plug-in
returns None only when it cannot answer (for example the tracker before any scan).

docs/plugins.md documents each hook for plug-in authors; a meta-test keeps the two in step.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Any

import pluggy

if TYPE_CHECKING:  # imported for annotations only; keeps plug-in import cheap
    import numpy as np

    from ..robot.body import RobotBody
    from ..robot.clock import Clock
    from ..robot.mapio import OccupancyGrid
    from ..robot.messages import (
        ControlOutput,
        Event,
        PersonEstimate,
        Pose2D,
        Question,
        SensorFrame,
        SlamState,
        SpatialDescription,
        Tag,
        TrackingResult,
        Utterance,
    )
    from ..robot.semantic_map import Region, SemanticMap

hookspec = pluggy.HookspecMarker("tourguide")

# --------------------------------------------------------------------------- session


@hookspec
def tourguide_session_start(
    config: dict[str, Any], clock: Clock, rng: np.random.Generator, body: RobotBody
) -> None:
    """A session (a tour, a navigation run, a transcript) begins.

    Every plug-in gets the merged configuration (read your own section), the loop's clock,
    the session's one seeded random generator (draw all randomness from it so runs are
    deterministic) and the body (for its footprint and lidar mounts). Broadcast: all are called.
    """


@hookspec
def tourguide_session_end() -> None:
    """The session ends: flush files, release resources. Broadcast."""


# --------------------------------------------------------------------------- tracking


@hookspec(firstresult=True)
def tourguide_tracking_update(frame: SensorFrame) -> TrackingResult | None:
    """Track people in one frame's scans (thesis §5.1).

    ``frame`` carries the odometry (use its change since the last frame to compensate the
    motion of the chair) and the scans. Return every tracked person in the robot frame, the
    guide if locked and seen, the scans with the guide's leg returns set to no-return (what
    SLAM gets, §5.1.10) and events (GUIDE_LOST when the guide's filter ends). firstresult.
    """


@hookspec(firstresult=True)
def tourguide_tracking_lock_guide(time: float) -> PersonEstimate | None:
    """Select the guide: the closest person in the region in front of the chair (§5.1.8).

    Called when the guide says "I am in front of you". Return the locked estimate, or None
    when nobody stands there (the dialog then asks the guide to stand in front). firstresult.
    """


@hookspec(firstresult=True)
def tourguide_tracking_guide() -> PersonEstimate | None:
    """The guide's latest estimate (robot frame), or None when not locked or lost.

    Answers "do you see me". firstresult.
    """


# --------------------------------------------------------------------------- following


@hookspec(firstresult=True)
def tourguide_following_command(
    frame: SensorFrame, tracking: TrackingResult
) -> ControlOutput | None:
    """Velocity toward the guide for this frame (thesis §5.2.1, seed 001 §IV).

    Called only while the dialog is in the following state. Zones: personal (< 1 m: stop),
    intermediate (1-2 m: rotate to face), followable (> 2 m: follow to a 2 m standoff), with
    the safety checks. Return the command (m/s, rad/s) and events (GUIDE_TOO_FAR, GUIDE_HIDDEN,
    NO_PATH, COLLISION_STOP). firstresult.
    """


# --------------------------------------------------------------------------- SLAM


@hookspec(firstresult=True)
def tourguide_slam_update(frame: SensorFrame, tracking: TrackingResult) -> SlamState | None:
    """Add one frame to the map (thesis §6.1; seed 000 §IV.A).

    Use ``tracking.scans_without_guide`` (the guide's legs removed), the frame's odometry and
    the guide's relative position. Return the chair's map-frame pose and the node added (if
    any). firstresult.
    """


@hookspec(firstresult=True)
def tourguide_slam_mark(time: float, guide: PersonEstimate | None) -> int | None:
    """Add a pose-graph node at ``time`` (the start of a detected utterance, §6.1.2).

    Store the guide's relative position with it; return the node id a tag can later attach
    to. firstresult.
    """


@hookspec(firstresult=True)
def tourguide_slam_locate(node: int, perspective: str) -> Pose2D | None:
    """The optimized map-frame pose of node ``node``: the chair's (perspective "robot") or
    the guide's at that node ("guide", "both"). Always from the current graph. firstresult.
    """


@hookspec
def tourguide_slam_set_floor(floor: str, time: float) -> None:
    """The dialog learned the floor changed ("we are on the second floor"). Broadcast."""


@hookspec(firstresult=True)
def tourguide_slam_grid(floor: str | None) -> OccupancyGrid | None:
    """The current occupancy grid of ``floor`` (None: the current floor). firstresult."""


@hookspec(firstresult=True)
def tourguide_slam_finalize(out_dir: Path) -> dict[str, OccupancyGrid] | None:
    """End of the tour: optimize fully, write each floor's grid to ``out_dir`` as map_server
    YAML + PGM (``floor_<name>.yaml``) and return floor name → grid. firstresult."""


# --------------------------------------------------------------------------- segmentation


@hookspec(firstresult=True)
def tourguide_segmentation_segment(
    grid: OccupancyGrid, tags: list[Tag], method: str, floor: str
) -> SemanticMap | None:
    """Segment ``grid`` into regions using the place/object ``tags`` (map frame) (thesis
    §6.2, seed 001 §V). ``method`` is "semantic" or "basic" (spatial only). firstresult."""


# --------------------------------------------------------------------------- grounding


@hookspec(firstresult=True)
def tourguide_grounding_describe(description: SpatialDescription) -> int | None:
    """Record a description of a (possibly distant) place (seed 000 §IV.B); return its id.

    The plug-in keeps a distribution over which region is the figure and re-grounds it when
    the regions change. firstresult.
    """


@hookspec(firstresult=True)
def tourguide_grounding_distribution(description_id: int) -> dict[int, float] | None:
    """Current probability of each region id being the figure of a description. firstresult."""


# --------------------------------------------------------------------------- questions


@hookspec(firstresult=True)
def tourguide_questions_select(time: float, pose: Pose2D | None) -> Question | None:
    """The question worth asking now (seed 000 §V.A, QMDP), or None (follow / stay).

    Called only when the dialog is free. firstresult.
    """


@hookspec
def tourguide_questions_answer(question: Question, answer: str, time: float) -> None:
    """The guide's answer ("yes", "no", "invalid") to ``question``. Broadcast."""


# --------------------------------------------------------------------------- navigation


@hookspec(firstresult=True)
def tourguide_navigation_resolve(
    request: str, semantic_maps: list[SemanticMap], pose: Pose2D | None, floor: str
) -> list[tuple[Region, SemanticMap]] | None:
    """Where a navigation request (the ``label`` slot: a place, an object, a type such as
    "restroom", an activity such as "watch television") can take the chair: candidate
    (region, floor map) pairs, best first, at most one per floor (on the current ``floor``
    the nearest to ``pose``, map frame). Return [] when nothing matches; None lets the dialog
    fall back to exact labels and objects (``SemanticMap.find``). firstresult."""


@hookspec
def tourguide_navigation_set_pose(pose: Pose2D, floor: str, time: float) -> None:
    """The chair's map-frame pose is known (the end of the tour: SLAM's last pose, on the
    map the tour built): seed localization with it. Broadcast."""


@hookspec(firstresult=True)
def tourguide_navigation_start(
    destination: Region, semantic_map: SemanticMap, time: float
) -> bool | str | None:
    """Begin driving to ``destination`` on ``semantic_map`` (thesis §3.4.3). Return True when a
    plan exists; otherwise a short sentence saying why not, which the dialog speaks ("the goal
    is inside an obstacle"). firstresult."""


@hookspec(firstresult=True)
def tourguide_navigation_command(
    frame: SensorFrame, tracking: TrackingResult
) -> ControlOutput | None:
    """Velocity for this frame while navigating; events ARRIVED or NAVIGATION_FAILED end the
    run. firstresult."""


@hookspec
def tourguide_navigation_cancel(time: float) -> None:
    """Stop navigating at once ("stop"). Broadcast."""


# --------------------------------------------------------------------------- observers


@hookspec
def tourguide_utterance_heard(utterance: Utterance) -> None:
    """An utterance reached the dialog manager (recognized or typed). Broadcast."""


@hookspec
def tourguide_robot_said(text: str, time: float, end_time: float) -> None:
    """The chair says ``text`` from ``time`` to ``end_time`` (s, loop clock; the speaker's
    estimate of when the speech ends). A listener that answers (the simulated guide) should
    reply after ``end_time``: until then the chair does not listen (half duplex). Broadcast."""


@hookspec
def tourguide_event_raised(event: Event) -> None:
    """Any event the dialog manager handled (tags recorded, guide lost ...). Broadcast."""


@hookspec
def tourguide_frame_processed(
    frame: SensorFrame, tracking: TrackingResult, slam: SlamState | None
) -> None:
    """One frame went through tracking and SLAM (called by the Session right after
    ``tourguide_slam_update``, before the dialog handles utterances). Broadcast.

    For observers that build their own representation from the frames (the grounding
    plug-in's semantic graph: trajectory nodes every 1 m with their scans). ``frame``: the
    body's frame (odometry frame, robot-frame scans); ``tracking``: the tracker's result
    (``scans_without_guide``: the scans with the guide's legs removed); ``slam``: SLAM's answer
    (``slam.pose``: the chair's map-frame pose) or None when no SLAM runs (then the odometry
    pose stands in for the map pose). Must not modify its arguments; return value ignored.
    """
