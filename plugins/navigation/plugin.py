"""The default ``tourguide.navigation`` plug-in: localize, plan, drive, arrive.

Life of a request (thesis §3.4.3, §3.5.3):

1. ``tourguide_navigation_start(destination, semantic_map, time)``: pick the goal point (the
   region's ``goal``, else its centroid; moved to the nearest traversable cell of the region
   within ``goal_snap_m`` when it lies in or too near an obstacle), compute the cost-to-goal
   field on the inflated cost map and check that the localized chair can reach it. Returns
   False (and keeps ``last_failure`` with the reason) when not. A destination on another floor
   sends the chair to the elevator of the current floor (see docs/navigation.md).
2. ``tourguide_navigation_command(frame, tracking)`` each frame: MCL update; pause while the
   estimate is uncertain (relocalizing); mark new lidar obstacles in the cost map's dynamic
   layer and replan when they block the path ahead; follow the path's lookahead point with the
   bucket controller; pause for people in the way; ARRIVED when the estimate is within
   ``arrive_tolerance_m`` of the goal; NAVIGATION_FAILED with what to say when the way stays
   blocked or the chair is stuck.
3. ``tourguide_navigation_cancel(time)``: stop at once.

MCL keeps running across requests: the odometry change between two runs is applied at the
next frame. The first pose comes from ``set_initial_pose`` (the navigate command, the bench)
or, when nobody gave one, from global localization.
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass, fields
from typing import Any

import numpy as np

from ...robot.body import Footprint
from ...robot.messages import (
    ControlOutput,
    Event,
    EventKind,
    LaserScan,
    Pose2D,
    SensorFrame,
    TrackingResult,
    VelocityCommand,
    wrap_angle,
)
from ...robot.semantic_map import Region, SemanticMap
from .. import hookimpl
from ..following import Follower, FollowingParams
from ..tracking.tracker import scan_points
from .controller import (
    DriveParams,
    DriveResult,
    _escape,
    _moved,
    drive_toward,
    footprint_clearance,
    rotation_clear,
    swept_limit,
)
from .costmap import CostMap, CostMapParams
from .footprint import FootprintParams, OrientedFootprint, plan_footprint, shortcut_footprint
from .mcl import MCLParams, MonteCarloLocalizer
from .planner import CostToGoal, PlanError, cost_to_goal, extract_path, path_length, shortcut

__all__ = ["NavigationParams", "NavigationPlugin", "make_plugin"]

log = logging.getLogger(__name__)


@dataclass(frozen=True)
class NavigationParams:
    """The ``[navigation]`` section (see defaults.toml for each key)."""

    arrive_tolerance_m: float = 0.4
    arrive_near_m: float = 0.8
    arrive_stall_s: float = 8.0
    goal_snap_m: float = 1.0
    path_clearance_margin: float = 0.12
    offpath_replan_m: float = 1.0
    obstacle_check_s: float = 0.5
    obstacle_min_static_clearance: float = 0.3
    person_exclusion_m: float = 0.5
    clear_seen_m: float = 4.0
    mark_range_m: float = 4.0
    forget_unseen: bool = True
    lookahead_path_m: float = 5.0
    person_wait_s: float = 6.0
    give_way_s: float = 12.0
    give_way_back_m: float = 1.0
    give_way_hold_s: float = 5.0
    blocked_timeout_s: float = 30.0
    stuck_timeout_s: float = 20.0
    max_replans: int = 12
    footprint_planning: bool = True
    escape_m: float = 0.35
    map_guard_m: float = 0.03
    start_person_replan: bool = True
    near_clear_m: float = 1.5
    vertex_stop_deg: float = 30.0
    vertex_reach_m: float = 0.3
    pivot_clearance_m: float = 1.2
    pivot_approach_m: float = 1.0
    pivot_speed: float = 0.25
    people_slow_m: float = 3.0
    people_max_vel: float = 0.35
    destinations_file: str = ""
    elevator_labels: tuple[str, ...] = ("elevator", "elevator lobby", "lift")
    mcl: MCLParams = MCLParams()
    costmap: CostMapParams = CostMapParams()
    drive: DriveParams = DriveParams()
    footprint: FootprintParams = FootprintParams()

    @staticmethod
    def from_config(config: dict[str, Any] | None) -> NavigationParams:
        section = dict((config or {}).get("navigation", {}))
        subs = {
            "mcl": MCLParams,
            "costmap": CostMapParams,
            "drive": DriveParams,
            "footprint": FootprintParams,
        }
        kw: dict[str, Any] = {}
        known = {f.name for f in fields(NavigationParams)}
        for key, value in section.items():
            if key not in known:
                raise ValueError(f"[navigation]: unknown key {key!r}")
            if key in subs:
                cls = subs[key]
                sub_known = {f.name for f in fields(cls)}
                bad = set(value) - sub_known
                if bad:
                    raise ValueError(f"[navigation.{key}]: unknown keys {sorted(bad)}")
                kw[key] = cls(**value)
            elif key == "elevator_labels":
                kw[key] = tuple(str(v).lower() for v in value)
            else:
                kw[key] = value
        return NavigationParams(**kw)


@dataclass
class _Floor:
    smap: SemanticMap
    costmap: CostMap
    mcl: MonteCarloLocalizer
    oriented: OrientedFootprint | None = None


class NavigationPlugin:
    """See the module docstring. State: ``state`` is "idle", "localizing" or "driving"."""

    def __init__(self, config: dict[str, Any]) -> None:
        self.params = NavigationParams.from_config(config)
        self.config = config
        self.rng = np.random.default_rng(0)
        self.footprint = Footprint()
        self.follower = Follower(FollowingParams.from_config(config), self.footprint)
        self.floors: dict[str, _Floor] = {}
        self.floor: str | None = None
        self.state = "idle"
        self.destination: Region | None = None
        self.goal: tuple[float, float] | None = None
        self.field: CostToGoal | None = None
        self.path: np.ndarray | None = None
        self.last_failure = ""
        self._initial: Pose2D | None = None
        self._initial_odom: Pose2D | None = None
        self._reset_run(0.0)
        #: per-request statistics the bench reads: start time, first motion, replans ...
        self.runs: list[dict[str, Any]] = []

    # ------------------------------------------------------------------ set-up
    def _reset_run(self, time: float) -> None:
        self._path_index = 0
        self._turns = np.zeros(0)
        self._pivots = np.zeros(0, dtype=bool)
        self._pivoted = -1
        self._pivot_turn: int | None = None
        self._to_vertex = math.inf
        self.footprint_path = False
        self._next_obstacle_check = time
        self._pause_since: float | None = None
        self._person_since: float | None = None
        self._give_way: tuple[str, float] | None = None  # ("back" | "hold", until time)
        self._backed = 0
        self._stuck_replans = 0
        self._blocked_since: float | None = None
        self._progress_time = time
        self._progress_cost = math.inf
        self._closest = math.inf
        self._closest_time = time
        self._replans = 0
        self._active: set[EventKind] = set()
        self._elevator_for: str | None = None
        self._static_ok: bool | None = None
        self._next_retry = time
        self._start_replanned = False

    @hookimpl
    def tourguide_session_start(self, config, clock, rng, body) -> None:
        self.config = config
        self.params = NavigationParams.from_config(config)
        self.rng = rng
        fp = getattr(body, "footprint", None) if body is not None else None
        self.footprint = fp if isinstance(fp, Footprint) else Footprint()
        self.follower = Follower(FollowingParams.from_config(config), self.footprint)
        self.floors.clear()
        self.floor = None
        self.state = "idle"

    def set_maps(self, maps: list[SemanticMap]) -> None:
        """Make every floor of a bundle known (for multi-floor requests)."""
        for smap in maps:
            self._floor(smap)
        if self.floor is None and maps:
            self.floor = maps[0].floor

    def set_initial_pose(self, pose: Pose2D, floor: str | None = None) -> None:
        """The chair's last known map-frame pose (seeds MCL at the next request)."""
        self._initial = pose
        if floor is not None:
            self.floor = floor
        for f in self.floors.values():
            if f.smap.floor == (floor or self.floor):
                f.mcl.init_pose(pose)

    def _floor(self, smap: SemanticMap) -> _Floor:
        f = self.floors.get(smap.floor)
        if f is None or f.smap is not smap:
            cm = CostMap(smap.grid, self.footprint, self.params.costmap)
            mcl = MonteCarloLocalizer(smap.grid, self.params.mcl, self.rng)
            oriented = None
            if self.params.footprint_planning and abs(smap.grid.origin.theta) < 1e-9:
                # built once per map (about 1-3 s): the rectangle's free axle positions
                oriented = OrientedFootprint(cm, self.footprint, self.params.footprint)
            f = _Floor(smap, cm, mcl, oriented)
            self.floors[smap.floor] = f
        return f

    @property
    def current(self) -> _Floor | None:
        return self.floors.get(self.floor) if self.floor is not None else None

    def pose(self) -> Pose2D | None:
        """The current MCL estimate (map frame) on the current floor, or None."""
        cur = self.current
        if cur is None or not cur.mcl.initialized:
            return None
        return cur.mcl.estimate()

    # ------------------------------------------------------------------ goal
    def goal_point(self, region: Region, floor: _Floor) -> tuple[float, float]:
        """The goal to drive to inside ``region`` (see the module docstring); PlanError when
        the region has no traversable cell near its goal point."""
        gx, gy = region.goal if region.goal is not None else region.centroid
        cm = floor.costmap
        if cm.traversable_at((gx, gy)) and floor.smap.region_at(gx, gy) is region:
            return (float(gx), float(gy))
        mask = cm.coarse_mask(floor.smap.labels == region.id)
        near = cm.nearest_traversable((gx, gy), self.params.goal_snap_m, mask=mask)
        if near is None:
            near = cm.nearest_traversable((gx, gy), 3.0 * self.params.goal_snap_m, mask=mask)
        if near is None:
            name = region.label or f"region {region.id}"
            raise PlanError(
                f"the goal point of {name} ({gx:.2f}, {gy:.2f}) is inside an obstacle and no "
                f"free spot of {name} is near it"
            )
        return near

    # ------------------------------------------------------------------ hooks
    @hookimpl
    def tourguide_navigation_start(
        self, destination: Region, semantic_map: SemanticMap, time: float
    ) -> bool | str:
        self._reset_run(time)
        self.last_failure = ""
        target = self._floor(semantic_map)
        if self.floor is None:
            self.floor = semantic_map.floor
        name = destination.label or f"region {destination.id}"
        run = {"label": name, "start": time, "first_motion": None, "replans": 0, "floor": None}
        self.runs.append(run)
        floor = target
        if semantic_map.floor != self.floor:
            elevator = self._elevator_region()
            if elevator is None:
                return self._fail_start(
                    f"{name} is on floor {semantic_map.floor} and I do not know where the "
                    f"elevator is on floor {self.floor}"
                )
            self._elevator_for = semantic_map.floor
            floor = self.current
            destination = elevator
            run["floor"] = semantic_map.floor
        assert floor is not None
        # obstacles seen during the last run are stale by now (the layer only expires while
        # driving): a walker marked at the last goal must not wall the chair in for good
        floor.costmap.expire(time)
        try:
            self.goal = self.goal_point(destination, floor)
            self.field = cost_to_goal(floor.costmap, self.goal)
        except PlanError as exc:
            return self._fail_start(str(exc))
        self.destination = destination
        if not floor.mcl.initialized:
            if self._initial is not None:
                floor.mcl.init_pose(self._initial)
            else:
                floor.mcl.init_global()
        pose = floor.mcl.estimate()
        if not floor.mcl.uncertain:
            # marks right around the chair (someone who stood beside it) would wall it in
            # and hold the start; what is that close is the lidar checks' business
            if floor.costmap.clear_dynamic_near((pose.x, pose.y), self.params.near_clear_m):
                self.field = cost_to_goal(floor.costmap, self.goal)
            try:
                try:
                    self._plan_from(pose)
                except PlanError:
                    if not self._forget_unseen(floor, pose):
                        raise
                    self.field = cost_to_goal(floor.costmap, self.goal)
                    self._plan_from(pose)
            except PlanError as exc:
                self._static_ok = None
                if not self._static_way(floor):
                    return self._fail_start(f"no way to {name}: {exc}")
                # only obstacles seen just now (people) block it: wait for them like any
                # blocked way (the per-frame branch retries and fails after blocked_timeout_s)
                self.path = None
            self.state = "driving"
        else:
            self.path = None
            self.state = "localizing"
        log.info("navigation to %s goal %s state %s", name, self.goal, self.state)
        return True

    def _fail_start(self, reason: str) -> str:
        """Give up on a request: the reason is returned for the dialog to speak."""
        self.last_failure = reason
        self.state = "idle"
        log.warning("navigation: %s", reason)
        return reason

    def _elevator_region(self) -> Region | None:
        cur = self.current
        if cur is None:
            return None
        labels = self.params.elevator_labels
        for r in cur.smap.regions:
            if r.label.lower() in labels or r.type.lower() == "elevator":
                return r
        return None

    @hookimpl
    def tourguide_navigation_set_pose(self, pose: Pose2D, floor: str, time: float) -> None:
        self.set_initial_pose(pose, floor)

    @hookimpl
    def tourguide_navigation_cancel(self, time: float) -> None:
        self.state = "idle"
        self.path = None

    @hookimpl
    def tourguide_slam_set_floor(self, floor: str, time: float) -> None:
        """The floor changed (we took the elevator): relocalize globally on that floor's map."""
        if floor == self.floor or floor not in self.floors:
            return
        self.floor = floor
        f = self.floors[floor]
        odom = None
        f.mcl.init_global(odom)

    # ------------------------------------------------------------------ per frame
    def _plan_from(self, pose: Pose2D) -> None:
        """A path from ``pose``: footprint-aware (hybrid A* over headings, guided by the
        cost-to-goal field) when it finds one, else the axle-only path read off the field."""
        cur = self.current
        assert cur is not None and self.field is not None
        raw = extract_path(self.field, (pose.x, pose.y))  # PlanError when unreachable
        clearance = cur.costmap.inscribed + self.params.path_clearance_margin
        path = None
        found = None
        if cur.oriented is not None and self.goal is not None:
            start = (pose.x, pose.y, pose.theta)
            found = plan_footprint(cur.oriented, self.field.dist, start, self.goal)
            if found is None and not cur.oriented.fits(np.array([start[:2]]), pose.theta)[0]:
                # the rectangle already touches the margin here (brushed a door frame): let
                # the search leave the start spot instead of giving up on the footprint
                found = plan_footprint(
                    cur.oriented, self.field.dist, start, self.goal, escape=self.params.escape_m
                )
            if found is not None:
                path = shortcut_footprint(cur.oriented, found[0], clearance, pose.theta)
            else:
                log.info("navigation: no footprint-feasible path; using the axle-only path")
        if path is None:
            path = shortcut(cur.costmap, raw, clearance)
        self.path = path
        self.footprint_path = found is not None
        self._path_index = 0
        # turn (rad) at each vertex: the lookahead stops at sharp ones (see _lookahead)
        turns = np.zeros(len(path))
        if len(path) > 2:
            d = np.diff(path, axis=0)
            hd = np.arctan2(d[:, 1], d[:, 0])
            turns[1:-1] = np.abs(np.angle(np.exp(1j * (hd[1:] - hd[:-1]))))
        self._turns = turns
        self._pivots = self._pivot_vertices(cur, path, pose.theta, turns)
        self._pivoted = -1
        self._pivot_turn = None

    def _replan(self, pose: Pose2D, time: float) -> bool:
        cur = self.current
        assert cur is not None and self.goal is not None
        self._replans += 1
        if self.runs:
            self.runs[-1]["replans"] = self._replans
        try:
            self.field = cost_to_goal(cur.costmap, self.goal)
            self._plan_from(pose)
            return True
        except PlanError:
            self.path = None
            return False

    def _raise(self, kind: EventKind, cond: bool, time: float, msg: str, out: list) -> None:
        if cond and kind not in self._active:
            self._active.add(kind)
            out.append(Event(time, kind, msg))
        elif not cond:
            self._active.discard(kind)

    def _finish(self, kind: EventKind, time: float, msg: str, events: list) -> ControlOutput:
        name = self.destination.label if self.destination else ""
        events.append(Event(time, kind, msg, {"label": name}))
        if self.runs:
            self.runs[-1]["end"] = time
            self.runs[-1]["result"] = kind.value
        self.state = "idle"
        self.path = None
        return ControlOutput(VelocityCommand.stop(kind.value), tuple(events))

    def _lookahead(self, pose: Pose2D) -> tuple[np.ndarray, float]:
        """The lookahead point (map frame) and the remaining path length (m)."""
        path = self.path
        assert path is not None
        p = np.array([pose.x, pose.y])
        i0 = self._path_index
        best_i, best_d, best_t = i0, math.inf, 0.0
        # the projection does not run past a vertex still to be pivoted at (near it the
        # outgoing segment is as close as the incoming one)
        pending = self._next_pivot()
        last = min(len(path) - 1, i0 + 4, pending if pending is not None else len(path))
        for i in range(i0, max(last, i0 + 1)):
            a, b = path[i], path[i + 1]
            ab = b - a
            L2 = float(ab @ ab)
            t = 0.0 if L2 < 1e-12 else min(1.0, max(0.0, float((p - a) @ ab) / L2))
            d = float(np.hypot(*(a + t * ab - p)))
            if d < best_d:
                best_i, best_d, best_t = i, d, t
        self._path_index = best_i
        self._offpath = best_d
        seg = np.hypot(*np.diff(path, axis=0).T)
        remaining = (1.0 - best_t) * seg[best_i] + float(seg[best_i + 1 :].sum())
        # walk the lookahead distance along the path, stopping at the next sharp vertex
        # (turn > vertex_stop_deg) until the chair is within vertex_reach_m of it: the chair
        # turns where the footprint-aware path turns instead of cutting the corner
        L = self.params.drive.lookahead
        pos = path[best_i] + best_t * (path[best_i + 1] - path[best_i])
        left = L
        i = best_i
        self._to_vertex = math.inf
        stop = math.radians(self.params.vertex_stop_deg)
        turns = getattr(self, "_turns", None)
        walked = 0.0
        while i < len(path) - 1:
            nxt = path[i + 1]
            d = float(np.hypot(*(nxt - pos)))
            if d >= left:
                pos = pos + (nxt - pos) * (left / max(d, 1e-9))
                break
            left -= d
            walked += d
            pos = nxt
            i += 1
            if (
                turns is not None
                and i < len(path) - 1
                and turns[i] > stop
                and float(np.hypot(*(nxt - p))) > self.params.vertex_reach_m
            ):
                self._to_vertex = walked
                break
        return pos, remaining

    @hookimpl
    def tourguide_navigation_command(
        self, frame: SensorFrame, tracking: TrackingResult
    ) -> ControlOutput | None:
        cur = self.current
        if cur is None or self.state == "idle":
            return None
        t = frame.time
        events: list[Event] = []
        scans = tracking.scans_without_guide or frame.scans
        mcl = cur.mcl
        mcl.update(t, frame.odometry.pose, scans)
        name = self.destination.label if self.destination else ""
        if mcl.uncertain:
            self._raise(EventKind.ERROR, True, t, "I am not sure where I am; one moment", events)
            self.state = "localizing"
            return ControlOutput(VelocityCommand.stop("localizing"), tuple(events))
        self._raise(EventKind.ERROR, False, t, "", events)
        pose = mcl.estimate()
        points = scan_points(scans)[0]
        if self.state == "localizing" or self.path is None:
            if t < self._next_retry:
                return ControlOutput(VelocityCommand.stop("way blocked"), tuple(events))
            # while waiting, keep the dynamic layer current: obstacles that went away (a
            # walker who stood on the goal) must expire, or the way stays blocked for good
            self._update_obstacles(cur, pose, points, tracking, t, scans)
            cur.costmap.clear_dynamic_near((pose.x, pose.y), self.params.near_clear_m)
            if not self._replan(pose, t) and not (
                self._forget_unseen(cur, pose) and self._replan(pose, t)
            ):
                self._next_retry = t + self.params.obstacle_check_s
                return self._blocked(t, name, events)
            self._blocked_since = None
            self._raise(EventKind.NO_PATH, False, t, "", events)
            self.state = "driving"
        assert self.goal is not None and self.path is not None
        dist_goal = math.hypot(self.goal[0] - pose.x, self.goal[1] - pose.y)
        if dist_goal < self._closest - 0.05:
            self._closest, self._closest_time = dist_goal, t
        if dist_goal <= self.params.arrive_tolerance_m or self._near_enough(cur, pose, t):
            if self._elevator_for is not None:
                return self._finish(
                    EventKind.NAVIGATION_FAILED,
                    t,
                    f"We are at the elevator. Please take it to floor {self._elevator_for}, "
                    "then ask me again.",
                    events,
                )
            return self._finish(EventKind.ARRIVED, t, f"We are in the {name}.", events)

        # dynamic obstacles: returns well away from mapped walls and from tracked people
        if t >= self._next_obstacle_check:
            self._next_obstacle_check = t + self.params.obstacle_check_s
            self._update_obstacles(cur, pose, points, tracking, t, scans)
            if self._path_blocked(cur, pose):
                if not self._replan(pose, t):
                    return self._blocked(t, name, events)
                self._blocked_since = None
                self._raise(EventKind.NO_PATH, False, t, "", events)

        target_map, remaining = self._lookahead(pose)
        if self._offpath > self.params.offpath_replan_m:
            self._plan_from(pose)
            target_map, remaining = self._lookahead(pose)
        target = pose.inverse_transform_points(target_map[None])[0]
        if self._give_way is not None:
            out = self._giving_way(points, t)
            if out is not None:
                return ControlOutput(self._map_guard(cur, pose, out), tuple(events))
        slow_for = min(dist_goal, self._to_vertex + 0.3)
        res = self._pivot_step(pose, points, tracking, frame)
        if res is None:
            res = self._drive(points, target, tracking, slow_for, frame)
        self._raise(
            EventKind.COLLISION_STOP,
            res.status == "collision",
            t,
            "I stopped: something is too close to me",
            events,
        )
        if res.status == "person" and self._at_start() and not self._start_replanned:
            # someone stands in front of the chair before it has moved: plan around them at
            # once (not after person_wait_s) and turn toward the new way if it leads aside
            self._start_replanned = True
            self._mark_people(cur, pose, tracking, t)
            if self._replan(pose, t):
                target_map, remaining = self._lookahead(pose)
                target = pose.inverse_transform_points(target_map[None])[0]
                res = self._drive(points, target, tracking, slow_for, frame)
                if res.status == "person":
                    res = self._turn_aside(points, target, res)
            else:
                self.path = None
                self._next_retry = t + self.params.obstacle_check_s
                return self._blocked(t, name, events)
        if res.status == "person":
            self._pause_since = self._pause_since if self._pause_since is not None else t
            self._person_since = self._person_since if self._person_since is not None else t
            if t - self._pause_since > self.params.person_wait_s:
                self._mark_people(cur, pose, tracking, t)
                self._replan(pose, t)
                self._pause_since = None
            if t - self._person_since > self.params.give_way_s and self._backed < 3:
                self._backed += 1
                self._give_way = ("back", t + self.params.give_way_back_m / 0.15)
        else:
            self._pause_since = None
            if res.status == "drive":
                self._person_since = None
        # progress watchdog
        cost = self.field.cost_at((pose.x, pose.y)) if self.field is not None else math.inf
        if cost < self._progress_cost - 0.3:
            self._progress_cost, self._progress_time = cost, t
        elif t - self._progress_time > self.params.stuck_timeout_s:
            # only the watchdog's own replans count (not those around people or obstacles)
            self._stuck_replans += 1
            if self._stuck_replans > self.params.max_replans:
                return self._finish(
                    EventKind.NAVIGATION_FAILED, t, f"I am stuck on the way to the {name}.", events
                )
            self._progress_time = t
            if not self._replan(pose, t):
                # no way now (people or new obstacles marked): wait like any blocked way
                self._next_retry = t + self.params.obstacle_check_s
                return self._blocked(t, name, events)
        cmd = self._map_guard(cur, pose, res.command)
        if cmd is not res.command:
            # the map guard's alternatives (turn only, straight) were not swept against returns
            cmd = self._swept(points, cmd, frame) or VelocityCommand.stop("swept check")
        if not cmd.is_stop and self.runs and self.runs[-1]["first_motion"] is None:
            self.runs[-1]["first_motion"] = t
        return ControlOutput(cmd, tuple(events))

    # ------------------------------------------------------------------ pivots
    def _pivot_vertices(
        self, cur: _Floor, path: np.ndarray, theta0: float, turns: np.ndarray
    ) -> np.ndarray:
        """Which vertices of a footprint-feasible ``path`` the chair drives onto and turns
        in place at (bool per vertex): the sharp ones (turn > ``vertex_stop_deg``; at the
        start, the chair's heading ``theta0`` against the first segment's) closer than
        ``pivot_clearance_m`` to a mapped obstacle. There the planner's turn in place is
        what fits (a 1.1 m door off a hallway); the bucket controller's arc cuts the corner
        by 0.25-0.3 m and wedges the chair against the jamb."""
        piv = np.zeros(len(path), dtype=bool)
        p = self.params
        if not self.footprint_path or p.pivot_clearance_m <= 0 or len(path) < 2:
            return piv
        stop = math.radians(p.vertex_stop_deg)
        sharp = turns > stop
        d0 = path[1] - path[0]
        sharp[0] = (
            bool(np.hypot(*d0) > 1e-9)
            and abs(wrap_angle(math.atan2(float(d0[1]), float(d0[0])) - theta0)) > stop
        )
        sharp[-1] = False
        if not sharp.any():
            return piv
        cm = cur.costmap
        rc = cm.world_to_cell(path)
        ok = cm.in_bounds(rc)
        clear = np.full(len(path), np.inf)
        clear[ok] = cm.static_clearance[rc[ok, 0], rc[ok, 1]]
        return sharp & (clear < p.pivot_clearance_m)

    def _next_pivot(self) -> int | None:
        """The index of the next vertex still to be pivoted at, if any."""
        later = np.flatnonzero(self._pivots[self._pivoted + 1 :])
        return int(later[0]) + self._pivoted + 1 if len(later) else None

    def _pivot_step(
        self, pose: Pose2D, points: np.ndarray, tracking: TrackingResult, frame: SensorFrame
    ) -> DriveResult | None:
        """Drive onto the next pivot vertex along its incoming segment and turn in place
        there to the outgoing segment's heading (map frame). None when no pivot is near
        (within ``pivot_approach_m`` along the segment), done, or refused by the swept
        check for a reason other than a person (then the bucket controller drives)."""
        j = self._next_pivot()
        path = self.path
        if j is None or path is None or j >= len(path) - 1:
            return None
        p = self.params
        here = np.array([pose.x, pose.y])
        out = path[j + 1] - path[j]
        out_th = math.atan2(float(out[1]), float(out[0]))
        turning = j == 0 or self._pivot_turn == j
        if not turning:
            a, b = path[j - 1], path[j]
            seg = b - a
            length = float(np.hypot(*seg))
            u = seg / max(length, 1e-9)
            ahead = float((b - here) @ u)  # along-segment distance still to go (m)
            if ahead > p.pivot_approach_m:
                return None
            turning = ahead < 0.03
        if turning:
            self._pivot_turn = j  # latched: MCL jitter does not send it back to the approach
            err = wrap_angle(out_th - pose.theta)
            if abs(err) < math.radians(3.0):
                self._pivoted = j
                self._path_index = max(self._path_index, j)
                return None
            w = _pivot_rate(err)
            cmd = VelocityCommand(0.0, w, "pivot")
        else:
            lateral = float(u[0] * (here[1] - a[1]) - u[1] * (here[0] - a[0]))  # left +
            line_th = math.atan2(float(u[1]), float(u[0]))
            herr = wrap_angle(line_th - math.atan(2.5 * lateral) - pose.theta)
            if abs(herr) > math.radians(35.0):
                w = _pivot_rate(herr)
                cmd = VelocityCommand(0.0, w, "pivot approach (turn)")
            else:
                v = min(p.pivot_speed, max(0.05, 0.8 * ahead)) * math.cos(herr)
                # at most 3 rad of turn per metre: at creeping speed a sharper arc sweeps
                # the nose through tens of degrees within the swept check's horizon
                cap = min(0.6, 3.0 * v)
                w = max(-cap, min(cap, 2.0 * herr))
                if tracking.people and self.follower.person_in_path(tracking, 0.0):
                    return DriveResult(VelocityCommand.stop("person in path"), "person", 0.0)
                cmd = VelocityCommand(v, w, "pivot approach")
        if self.follower.footprint_hit(points):
            return None
        safe = self._swept(points, cmd, frame)
        if safe is None and cmd.v > 0:
            safe = self._swept(points, VelocityCommand(cmd.v, 0.0, cmd.reason), frame)
        if safe is not None:
            return DriveResult(safe, "drive" if safe.v else "turn", 0.0)
        if self._person_refused(points, cmd, tracking, frame):
            return DriveResult(VelocityCommand.stop("swept check"), "person", 0.0)
        log.info("navigation: pivot at vertex %d refused by the swept check; driving on", j)
        self._pivoted = j
        return None

    def _near_enough(self, cur: _Floor, pose: Pose2D, t: float) -> bool:
        """Inside the destination region, within ``arrive_near_m`` of its goal, and no closer
        for ``arrive_stall_s``: the last few centimetres cannot be driven (a walker resting on
        the goal, furniture the footprint cannot pass), and the chair is in the place it was
        asked for."""
        p = self.params
        if self._closest > p.arrive_near_m or t - self._closest_time < p.arrive_stall_s:
            return False
        region = cur.smap.region_at(pose.x, pose.y)
        return (
            region is not None
            and self.destination is not None
            and (region.id == self.destination.id)
        )

    def _at_start(self) -> bool:
        """The chair has not moved yet in this request."""
        return bool(self.runs) and self.runs[-1]["first_motion"] is None

    def _turn_aside(self, points: np.ndarray, target: np.ndarray, res):
        """A person is in the way of the chosen heading at the start of a request: turn in
        place toward the lookahead point ``target`` (robot frame) when it lies more than 15°
        aside and the rotated footprint stays clear; else keep waiting (``res``)."""
        bearing = math.atan2(float(target[1]), float(target[0]))
        if abs(bearing) < math.radians(15.0) or not rotation_clear(self.follower, points, bearing):
            return res
        w = math.copysign(min(0.5, self.params.drive.max_rot_vel), bearing)
        return type(res)(VelocityCommand(0.0, w, "turn toward the way round"), "turn", bearing)

    # -------------------------------------------------------------- map guard
    def _outline(self) -> np.ndarray:
        """Points every 5 cm along the footprint rectangle's outline (robot frame, m)."""
        cached = getattr(self, "_outline_pts", None)
        if cached is not None and cached[0] is self.footprint:
            return cached[1]
        c = self.footprint.corners()
        pts = []
        for a, b in zip(c, np.roll(c, -1, axis=0), strict=True):
            n = max(2, int(math.ceil(float(np.hypot(*(b - a))) / 0.05)))
            pts.append(a + np.linspace(0.0, 1.0, n, endpoint=False)[:, None] * (b - a))
        out = np.vstack(pts)
        self._outline_pts = (self.footprint, out)
        return out

    def map_clearance(self, cur: _Floor, poses: list[Pose2D]) -> np.ndarray:
        """Smallest distance (m) from the footprint outline at each map-frame pose to a
        non-free cell of the saved map: the fine distance field (cell centre to cell centre)
        read bilinearly, less one cell (half a cell on each side); 0 off the map."""
        cm = cur.costmap
        g = cm.grid
        res = g.resolution
        outline = self._outline()
        field = cm.clearance_fine
        h, w = field.shape
        out = np.zeros(len(poses))
        for i, p in enumerate(poses):
            # continuous cell coordinates of the outline points (0 = first cell's centre)
            local = g.origin.inverse_transform_points(p.transform_points(outline))
            u = local[:, 0] / res - 0.5
            v = local[:, 1] / res - 0.5
            c0 = np.floor(u).astype(np.int64)
            r0 = np.floor(v).astype(np.int64)
            if c0.min() < 0 or r0.min() < 0 or c0.max() >= w - 1 or r0.max() >= h - 1:
                continue
            fu, fv = u - c0, v - r0
            val = (
                field[r0, c0] * (1 - fu) * (1 - fv)
                + field[r0, c0 + 1] * fu * (1 - fv)
                + field[r0 + 1, c0] * (1 - fu) * fv
                + field[r0 + 1, c0 + 1] * fu * fv
            )
            out[i] = max(0.0, float(val.min()) - res)
        return out

    def _map_guard(self, cur: _Floor, pose: Pose2D, cmd: VelocityCommand) -> VelocityCommand:
        """Check a command against the saved map at the localized pose: the lidars do not
        see a door frame beside the chair's axle, so the reactive checks alone let a chair
        that cut into a door grind along the jamb. A command whose footprint would come
        within ``map_guard_m`` of a mapped obstacle in the next 0.5 s, closer than it is now,
        is replaced by the first of slower / turn only / straight / back off that does not
        bring it closer (below ``map_guard_m`` a move must increase the clearance); none →
        stop. The check reads the static map only (people and new obstacles are the lidar
        checks' business)."""
        thr = self.params.map_guard_m
        if cmd.is_stop or thr <= 0.0:
            return cmd
        c0 = float(self.map_clearance(cur, [pose])[0])

        def worst(v: float, w: float) -> float:
            poses = []
            for dt in (0.15, 0.3, 0.5):
                th = w * dt
                if abs(w) < 1e-9:
                    dx, dy = v * dt, 0.0
                else:
                    dx, dy = v / w * math.sin(th), v / w * (1.0 - math.cos(th))
                poses.append(pose.compose(Pose2D(dx, dy, th)))
            return float(self.map_clearance(cur, poses).min())

        def ok(v: float, w: float) -> bool:
            c1 = worst(v, w)
            return c1 >= thr or c1 > c0 + 0.003

        if ok(cmd.v, cmd.w):
            return cmd
        turn = cmd.w if abs(cmd.w) > 1e-3 else 0.3
        options = [(0.5 * cmd.v, cmd.w), (0.0, turn), (cmd.v, 0.0), (0.0, -turn)]
        options += [(-0.1, 0.0), (-0.1, turn), (-0.1, -turn)]
        for v, w in options:
            if (v != 0.0 or w != 0.0) and ok(v, w):
                return VelocityCommand(v, w, cmd.reason + " (map guard)")
        return VelocityCommand.stop("map guard: a mapped obstacle is too close")

    def _giving_way(self, points: np.ndarray, t: float) -> VelocityCommand | None:
        """Someone has stood in the chair's way for ``give_way_s`` (in the runs: a walker
        who wants through the door the chair waits at, keeping off the chair while the chair
        waits for them): back off at 0.15 m/s by ``give_way_back_m`` while the rear is
        clear, hold still ``give_way_hold_s``, then drive on (at most 3 times a request).
        Returns the command, or None when giving way is over."""
        assert self._give_way is not None
        phase, until = self._give_way
        if phase == "back":
            near = points[
                np.hypot(points[:, 0], points[:, 1]) < self.follower.footprint.radius + 0.6
            ]
            rear_clear = (
                len(near) == 0
                or footprint_clearance(self.follower, _moved(near, -0.15, 0.0, 0.5)) >= 0.1
            )
            if t < until and rear_clear:
                return VelocityCommand(-0.15, 0.0, "give way")
            self._give_way = phase, until = ("hold", t + self.params.give_way_hold_s)
        if t < until:
            return VelocityCommand.stop("giving way")
        self._give_way = None
        self._person_since = None
        self._progress_time = t  # the wait was deliberate: do not count it as stuck
        return None

    def _drive(
        self,
        points: np.ndarray,
        target: np.ndarray,
        tracking: TrackingResult,
        slow_for: float,
        frame: SensorFrame,
    ) -> DriveResult:
        """One step of the bucket controller toward ``target`` (robot frame), capped near
        people and by the swept-footprint check. A command the swept check refuses becomes
        a stop with status "person" when a tracked person's returns are what refused it (the
        waiting and giving-way logic then applies), else an escape move (status "blocked")."""
        res = drive_toward(self.follower, self.params.drive, points, target, tracking, slow_for)
        res = self._slow_near_people(res, tracking)
        if res.status == "collision":
            return res  # the escape moves have their own clearance check
        cmd = self._swept(points, res.command, frame)
        if cmd is res.command:
            return res
        if cmd is not None:
            return DriveResult(cmd, res.status, res.heading)
        if self._person_refused(points, res.command, tracking, frame):
            return DriveResult(VelocityCommand.stop("swept check"), "person", res.heading)
        # a jamb or wall corner the wanted arc would swing into: creep, turn or back off in
        # a way that brings no return closer (standing still here waited for ever: the
        # office's mail-room door, 63 replans of the same arc, with a walker 2 m off)
        esc = _escape(self.follower, self.params.drive, points, target)
        return DriveResult(esc.command, "blocked", res.heading)

    def _person_refused(
        self,
        points: np.ndarray,
        cmd: VelocityCommand,
        tracking: TrackingResult,
        frame: SensorFrame,
    ) -> bool:
        """Whether a tracked person is what the swept check refused ``cmd`` for: the
        command passes once the returns within 0.45 m of every tracked person (robot frame)
        are left out."""
        if not tracking.people or len(points) == 0:
            return False
        ppl = np.array([[q.x, q.y] for q in tracking.people])
        d = np.hypot(points[:, None, 0] - ppl[None, :, 0], points[:, None, 1] - ppl[None, :, 1])
        theirs = (d < 0.45).any(axis=1)
        return bool(theirs.any()) and self._swept(points[~theirs], cmd, frame) is not None

    def _swept(
        self, points: np.ndarray, cmd: VelocityCommand, frame: SensorFrame
    ) -> VelocityCommand | None:
        odo = frame.odometry
        v_now, w_now = (odo.v, odo.w) if odo is not None else (0.0, 0.0)
        return swept_limit(self.follower, points, cmd, v_now, w_now)

    def _slow_near_people(self, res, tracking: TrackingResult):
        """Cap the speed at ``people_max_vel`` while a tracked person is within
        ``people_slow_m``: at the chair's braking (0.8 m/s² in the simulator) 0.35 m/s comes
        to rest within 0.5 s of a "stop", one frame of latency included (docs/navigation.md)."""
        cap = self.params.people_max_vel
        cmd = res.command
        if cmd.v <= cap or not tracking.people:
            return res
        near = any(
            math.hypot(q.x, q.y) < self.params.people_slow_m
            for q in tracking.people
            if not q.is_guide
        )
        if not near:
            return res
        scaled = VelocityCommand(cap, cmd.w * cap / cmd.v, cmd.reason + " (people near)")
        return type(res)(scaled, res.status, res.heading)

    def _blocked(self, t: float, name: str, events: list) -> ControlOutput:
        """No way exists now: wait (people move, obstacles expire), fail after a while. A
        way that the static map alone does not give fails at once."""
        cur = self.current
        assert cur is not None and self.goal is not None
        self._blocked_since = self._blocked_since if self._blocked_since is not None else t
        waited = t - self._blocked_since
        if waited > self.params.blocked_timeout_s or not self._static_way(cur):
            return self._finish(
                EventKind.NAVIGATION_FAILED, t, f"The way to the {name} is blocked.", events
            )
        self._raise(EventKind.NO_PATH, True, t, "The way is blocked; waiting", events)
        return ControlOutput(VelocityCommand.stop("way blocked"), tuple(events))

    def _forget_unseen(self, cur: _Floor, pose: Pose2D) -> bool:
        """No way exists: forget the dynamic marks beyond ``mark_range_m`` of the chair,
        where its lidars neither mark nor clear (seen from elsewhere, up to
        ``dynamic_timeout_s`` ago: a walker who has since left held a start 2.1 s). What
        is still there is marked again once the chair comes within range. Returns whether
        any mark was forgotten (a replan is worth trying)."""
        if not self.params.forget_unseen:
            return False
        return cur.costmap.clear_dynamic_far((pose.x, pose.y), self.params.mark_range_m) > 0

    def _static_way(self, cur: _Floor) -> bool:
        if self._static_ok is None:
            saved = cur.costmap._dyn_cells.copy()
            cur.costmap.clear_dynamic()
            pose = cur.mcl.estimate()
            try:
                f = cost_to_goal(cur.costmap, self.goal)
                extract_path(f, (pose.x, pose.y))
                self._static_ok = True
            except PlanError:
                self._static_ok = False
            cur.costmap._dyn_cells[:] = saved
            cur.costmap._dyn_dirty = True
        return self._static_ok

    def _update_obstacles(
        self,
        cur: _Floor,
        pose: Pose2D,
        points: np.ndarray,
        tracking: TrackingResult,
        t: float,
        scans: tuple[LaserScan, ...] | list[LaserScan],
    ) -> None:
        cm = cur.costmap
        cm.expire(t)
        if self.params.clear_seen_m > 0 and scans:
            # what the lidars see through is gone (a walker who walked off): forget it now,
            # not after the marks' lifetime; tracked people's marks stay
            origins, ends = self._seen_rays(scans, self.params.clear_seen_m)
            people = [(p.x, p.y) for p in tracking.people if not p.is_guide]
            cm.clear_seen(
                pose.transform_points(origins),
                pose.transform_points(ends),
                protect=pose.transform_points(np.array(people)) if people else None,
                protect_radius=self.params.person_exclusion_m,
            )
        if len(points) == 0:
            return
        r = np.hypot(points[:, 0], points[:, 1])
        pts = points[r < self.params.mark_range_m]
        for person in tracking.people:
            if len(pts) == 0:
                break
            pts = pts[
                np.hypot(pts[:, 0] - person.x, pts[:, 1] - person.y)
                > self.params.person_exclusion_m
            ]
        if len(pts) == 0:
            return
        world = pose.transform_points(pts)
        rc = cm.world_to_cell(world)
        ok = cm.in_bounds(rc)
        world, rc = world[ok], rc[ok]
        far = cm.static_clearance[rc[:, 0], rc[:, 1]] >= self.params.obstacle_min_static_clearance
        cm.add_obstacles(world[far], t)

    @staticmethod
    def _seen_rays(
        scans: tuple[LaserScan, ...] | list[LaserScan], max_range: float, stride: int = 2
    ) -> tuple[np.ndarray, np.ndarray]:
        """Rays (robot frame, m) of every ``stride``-th beam: (origins N×2 at the sensor,
        ends N×2 at the return or at ``max_range`` for a beam with no return, i.e. a range
        at or beyond the sensor's maximum). Beams with NaN or below-minimum ranges (no
        information) are left out."""
        origins, ends = [], []
        for scan in scans:
            r = np.asarray(scan.ranges, dtype=float)[::stride]
            if r.ndim != 1 or r.size == 0:
                continue
            a = scan.angle_min + scan.angle_increment * stride * np.arange(r.size)
            with np.errstate(invalid="ignore"):
                none = (r >= scan.range_max) | np.isposinf(r)
                ok = none | (np.isfinite(r) & (r >= scan.range_min))
            rr = np.where(none, max_range, np.minimum(r, max_range))[ok]
            local = np.column_stack([rr * np.cos(a[ok]), rr * np.sin(a[ok])])
            ends.append(scan.mount.transform_points(local))
            origins.append(np.repeat([[scan.mount.x, scan.mount.y]], len(rr), axis=0))
        if not ends:
            z = np.zeros((0, 2))
            return z, z
        return np.concatenate(origins), np.concatenate(ends)

    def _mark_people(self, cur: _Floor, pose: Pose2D, tracking: TrackingResult, t: float) -> None:
        pts = []
        for person in tracking.people:
            if person.is_guide:
                continue
            ang = np.linspace(0, 2 * np.pi, 12, endpoint=False)
            ring = np.column_stack([person.x + 0.25 * np.cos(ang), person.y + 0.25 * np.sin(ang)])
            pts.append(ring)
        if pts:
            cur.costmap.add_obstacles(pose.transform_points(np.vstack(pts)), t)

    def _path_blocked(self, cur: _Floor, pose: Pose2D) -> bool:
        path = self.path
        if path is None:
            return True
        ahead = [np.array([pose.x, pose.y])] + list(path[self._path_index + 1 :])
        pts = np.array(ahead)
        samples = []
        total = 0.0
        for a, b in zip(pts[:-1], pts[1:], strict=False):
            n = max(2, int(np.hypot(*(b - a)) / 0.1) + 1)
            samples.append(a + np.linspace(0, 1, n)[:, None] * (b - a))
            total += float(np.hypot(*(b - a)))
            if total > self.params.lookahead_path_m:
                break
        s = np.vstack(samples)
        d = np.hypot(s[:, 0] - pose.x, s[:, 1] - pose.y)
        s = s[(d > 0.3) & (d < self.params.lookahead_path_m)]
        if len(s) == 0:
            return False
        return bool(np.any(cur.costmap.clearance_at(s) < cur.costmap.inscribed))

    def plan_length(self) -> float:
        return path_length(self.path) if self.path is not None else math.nan


def _pivot_rate(err: float) -> float:
    """Turn-in-place rate (rad/s) toward a heading error ``err`` (rad): 1.5 rad/s per rad,
    at least 0.15 and at most 0.6 rad/s."""
    return math.copysign(min(0.6, max(0.15, 1.5 * abs(err))), err)


def make_plugin(config: dict[str, Any]) -> NavigationPlugin:
    """Factory named in DEFAULT_PLUGINS."""
    return NavigationPlugin(config)
