"""The SLAM plug-in: an online 2-D pose graph optimized incrementally with gtsam's ISAM2.

Thesis §6.1 and seed 000 §IV.A. Per frame (the hot path) the plug-in integrates odometry and,
when ``track_scans`` is on, refines the pose with a short point-to-line ICP against the local
map (after a heading search on the local map's likelihood field while turning). Every ``node_distance_m`` of travel or ``node_angle_rad`` of turn it adds a pose-graph node:

1. correlative search of the node's scan in the local map (the last ``local_map_nodes`` nodes
   of this floor visit) around the predicted pose, then ICP: a scan-matching factor to the
   previous node with the match's covariance, beside the odometry factor;
2. loop-closure candidates: older nodes of the same floor within a radius grown from the
   node's marginal covariance; each is verified by a correlative search over that window on a
   submap around the candidate plus ICP, accepted only when the score, the inlier fraction,
   the residual and the ambiguity (best rival pose far from the winner) all pass, and added
   with a robust (Cauchy or Huber) noise model so that one false closure cannot break the map;
3. an ISAM2 update; only the poses needed are read back (``calculateEstimatePose2``);
4. the node's scan is ray-cast into the floor's log-odds grid; after a loop closure the grid
   is re-rendered from the optimized poses when it is next asked for.

``slam_mark`` adds a leaf node at the pose the chair had at the given time (the start of an
utterance) so a tag attaches to it; every node stores the guide's relative position.

Floors: one grid per floor, one graph. ``slam_set_floor`` starts (or returns to) a floor: the
next node is linked to the last one by a weak "transit" factor and the local map restarts.
With ``floor_auto`` the plug-in also starts an unnamed floor ("auto1", ...) when
``floor_mismatch_nodes`` nodes in a row match the local map badly while their scans are rich;
a later ``slam_set_floor`` names it.

Bad input: non-finite ranges are dropped; a frame whose time goes backwards or whose odometry
jumps more than physically possible is reported (an ERROR event) and handled by a new node
tied to the previous one by a weak factor, localized by a wide correlative search.
"""

from __future__ import annotations

import json
import math
import time as _time
from collections import deque
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import gtsam
import numpy as np
from scipy.spatial import cKDTree

from ...config import dataclass_from_section
from ...robot.mapio import OccupancyGrid, save_map
from ...robot.messages import (
    Event,
    EventKind,
    PersonEstimate,
    Pose2D,
    SensorFrame,
    SlamState,
    TrackingResult,
    wrap_angle,
)
from .. import hookimpl
from .grid import LogOddsGrid
from .scanmatch import Reference, correlative_search, icp, voxel_filter

__all__ = ["SlamPlugin", "SlamConfig", "Node", "make_plugin"]

X = gtsam.symbol_shorthand.X
_PRIOR = gtsam.noiseModel.Diagonal.Sigmas(np.array([1e-3, 1e-3, 1e-4]))


@dataclass
class SlamConfig:
    """The ``[slam]`` section of the configuration (see defaults.toml for each key)."""

    node_distance_m: float = 1.0
    node_angle_rad: float = 0.5
    max_range_m: float = 25.0
    voxel_m: float = 0.05
    track_scans: bool = True
    track_interval_s: float = 0.1
    track_voxel_m: float = 0.1
    track_turn_factor: float = 1.5
    track_max_rad: float = 0.35
    local_map_nodes: int = 12
    match_window_m: float = 0.3
    match_window_rad: float = 0.15
    match_min_inliers: float = 0.5
    odom_sigma_xy_per_m: float = 0.05
    odom_sigma_xy_per_rad: float = 0.0
    odom_sigma_theta_per_rad: float = 0.05
    odom_sigma_theta_per_m: float = 0.02
    loop_min_nodes_apart: int = 20
    loop_radius_m: float = 2.0
    loop_sigma_scale: float = 3.0
    loop_max_window_m: float = 4.0
    loop_window_rad: float = 0.35
    loop_submap_nodes: int = 5
    loop_min_score: float = 0.45
    loop_max_ambiguity: float = 0.92
    loop_min_inliers: float = 0.65
    loop_max_rmse_m: float = 0.06
    robust_kernel: str = "huber"
    robust_kernel_large: str = "huber"
    loop_small_m: float = 1.0
    loop_small_rad: float = 0.2
    loop_confirm_nodes: int = 10
    robust_k: float = 1.0
    final_batch: bool = True
    final_unconfirmed: bool = True
    final_robust_k: float = 3.0
    final_chi2: float = 400.0
    final_loop_search: bool = False
    final_loop_radius_m: float = 1.5
    final_loop_window_m: float = 0.5
    final_loop_window_rad: float = 0.15
    final_loop_visits: int = 3
    grid_resolution_m: float = 0.05
    max_speed_m_s: float = 3.0
    max_turn_rad_s: float = 4.0
    floor_initial: str = "1"
    floor_auto: bool = True
    floor_mismatch_nodes: int = 3
    floor_mismatch_score: float = 0.15

    @staticmethod
    def from_config(config: dict[str, Any]) -> SlamConfig:
        cfg = dataclass_from_section(SlamConfig, config.get("slam"), "slam")
        for key in ("robust_kernel", "robust_kernel_large"):
            if getattr(cfg, key) not in ("cauchy", "huber", "none"):
                raise ValueError(
                    f"[slam] {key} must be cauchy, huber or none, got {getattr(cfg, key)!r}"
                )
        if cfg.node_distance_m <= 0 or cfg.node_angle_rad <= 0:
            raise ValueError("[slam] node_distance_m and node_angle_rad must be positive")
        return cfg


@dataclass
class Node:
    """A pose-graph node: id, time (s), floor, the chair's odometry pose then, its scan points
    (robot frame, filtered), the beams to ray-cast (sensor origins and endpoints, robot frame),
    the guide's position (robot frame) if seen, and for a mark node the node it hangs off."""

    id: int
    time: float
    floor: str
    segment: int
    odom: Pose2D
    points: np.ndarray
    origins: np.ndarray
    endpoints: np.ndarray
    guide: tuple[float, float] | None = None
    mark_of: int | None = None
    rendered_at: Pose2D | None = None
    # how the node was reached: the previous trajectory node, the odometry pose relative to
    # it when this node was made, the path length (m + rad/2) since it; None after a jump or
    # a floor change (then the odometry from the previous node says nothing)
    pred: int | None = None
    pred_rel: Pose2D | None = None
    pred_progress: float = 0.0


@dataclass
class _History:
    time: float
    anchor: int
    rel: Pose2D
    guide: tuple[float, float] | None


@dataclass
class SlamStats:
    """Counters and timings (s) of one run: ``node_times`` wall clock, ``node_cpu_times``
    process CPU time of each node update."""

    frames: int = 0
    nodes: int = 0
    marks: int = 0
    loop_attempts: int = 0
    loop_closures: int = 0
    loop_pending: int = 0
    match_failures: int = 0
    jumps: int = 0
    track_searches: int = 0
    node_times: list[float] = field(default_factory=list)
    node_cpu_times: list[float] = field(default_factory=list)
    frame_times: list[float] = field(default_factory=list)
    loop_log: list[dict] = field(default_factory=list)
    final: dict[str, float] = field(default_factory=dict)


def _gauss(cov: np.ndarray):
    return gtsam.noiseModel.Gaussian.Covariance(np.asarray(cov, dtype=float))


@dataclass
class _Factor:
    """A between factor as added (for the final batch solve): ``b`` at ``rel`` in ``a``'s
    frame with covariance ``cov`` (3×3, m and rad)."""

    kind: str
    a: int
    b: int
    rel: Pose2D
    cov: np.ndarray


def _pose(p: Pose2D) -> gtsam.Pose2:
    return gtsam.Pose2(p.x, p.y, p.theta)


def _from(p: gtsam.Pose2) -> Pose2D:
    return Pose2D(float(p.x()), float(p.y()), float(p.theta()))


class SlamPlugin:
    """The default SLAM stage (see the module docstring)."""

    def __init__(self, config: dict[str, Any] | None = None) -> None:
        self.cfg = SlamConfig.from_config(config or {})
        self._reset()

    # ------------------------------------------------------------------ state

    def _reset(self) -> None:
        params = gtsam.ISAM2Params()
        params.setRelinearizeThreshold(0.05)
        params.relinearizeSkip = 1
        self.isam = gtsam.ISAM2(params)
        self.nodes: list[Node] = []
        self.stats = SlamStats()
        self.floor = self.cfg.floor_initial
        self.floor_named: dict[str, bool] = {self.floor: True}
        self.segment = 0
        self.grids: dict[str, LogOddsGrid] = {}
        self.grid_dirty: set[str] = set()
        # (time, anchor node, pose relative to it, path length since it) of every scan frame
        self.trajectory: list[tuple[float, int, Pose2D, float]] = []
        self.history: deque[_History] = deque(maxlen=4000)
        self._last_odom: Pose2D | None = None
        self._last_time: float | None = None
        self._anchor: int | None = None  # the latest trajectory node
        self._rel = Pose2D()  # chair pose relative to the anchor
        self._odom_at_anchor = Pose2D()
        self._since_node = (0.0, 0.0)
        self._local: Reference | None = None
        self._est: dict[int, Pose2D] = {}
        self._guide: tuple[float, float] | None = None
        self._force_node = False
        self._weak_next = False
        self._jump_delta: Pose2D | None = None
        self._mismatch = 0
        self._pending: list[tuple[int, int, Pose2D, np.ndarray, Pose2D]] = []
        self._factors: list[_Factor] = []  # every between factor in the graph
        self._unconfirmed: list[_Factor] = []  # verified large closures never confirmed
        self._prior: Pose2D | None = None
        self._auto_floors = 0
        self._events: list[Event] = []
        self._beam_cache: dict[tuple, tuple[np.ndarray, np.ndarray]] = {}
        self._since_track = math.inf  # s since the last tracking ICP
        self._track_turn = 0.0  # rad of odometry turn since the last tracking ICP

    @hookimpl
    def tourguide_session_start(self, config, clock, rng, body) -> None:
        self.cfg = SlamConfig.from_config(config)
        self._reset()

    # ------------------------------------------------------------------ helpers

    def estimate(self, node: int) -> Pose2D:
        """The current optimized map-frame pose of ``node``."""
        return _from(self.isam.calculateEstimatePose2(X(node)))

    def current_pose(self) -> Pose2D:
        if self._anchor is None:
            return Pose2D()
        return self._est[self._anchor].compose(self._rel)

    def _scan_data(self, frame: SensorFrame, tracking: TrackingResult | None):
        """(points, origins): every usable beam end point of the frame's scans (the tracker's
        scans without the guide when given) and its sensor origin, both N×2 in the robot
        frame. Beam directions are cached per scan geometry, so this is a few vector ops."""
        scans = (
            tracking.scans_without_guide
            if tracking and tracking.scans_without_guide
            else frame.scans
        )
        pts, origins = [], []
        for s in scans:
            r = np.asarray(s.ranges, dtype=float)
            key = (len(r), s.angle_min, s.angle_increment, s.mount.as_tuple())
            geo = self._beam_cache.get(key)
            if geo is None:
                a = s.angle_min + s.angle_increment * np.arange(len(r))
                c, sn = math.cos(s.mount.theta), math.sin(s.mount.theta)
                # beam unit vectors in the robot frame
                ux, uy = np.cos(a), np.sin(a)
                geo = (c * ux - sn * uy, sn * ux + c * uy)
                if len(self._beam_cache) > 16:
                    self._beam_cache.clear()
                self._beam_cache[key] = geo
            with np.errstate(invalid="ignore"):
                ok = (
                    np.isfinite(r)
                    & (r >= s.range_min)
                    & (r < s.range_max)
                    & (r <= self.cfg.max_range_m)
                )
            if not ok.any():
                continue
            rr = r[ok]
            p = np.column_stack([s.mount.x + rr * geo[0][ok], s.mount.y + rr * geo[1][ok]])
            pts.append(p)
            origins.append(np.broadcast_to([s.mount.x, s.mount.y], p.shape))
        if not pts:
            return np.zeros((0, 2)), np.zeros((0, 2))
        return np.vstack(pts), np.vstack(origins)

    def _odom_cov(self, rel: Pose2D) -> np.ndarray:
        d = math.hypot(rel.x, rel.y)
        c = self.cfg
        sxy = max(0.01, c.odom_sigma_xy_per_m * d + c.odom_sigma_xy_per_rad * abs(rel.theta))
        sth = max(0.005, c.odom_sigma_theta_per_rad * abs(rel.theta) + c.odom_sigma_theta_per_m * d)
        return np.diag([sxy**2, sxy**2, sth**2])

    def _between(
        self,
        graph,
        a: int,
        b: int,
        rel: Pose2D,
        cov: np.ndarray,
        kind: str,
        kernel: str = "none",
    ) -> None:
        """Add a between factor (``b`` at ``rel`` in ``a``'s frame, 3×3 ``cov``) to ``graph``
        and remember it (kind: odom, match, weak, mark, loop) for the final batch solve."""
        noise = self._robust(cov, kernel) if kind == "loop" else _gauss(cov)
        graph.add(gtsam.BetweenFactorPose2(X(a), X(b), _pose(rel), noise))
        self._factors.append(_Factor(kind, a, b, rel, np.array(cov, dtype=float)))

    def _robust(self, cov: np.ndarray, kernel: str | None = None, k: float | None = None):
        kernel = kernel or self.cfg.robust_kernel
        k = self.cfg.robust_k if k is None else k
        base = gtsam.noiseModel.Gaussian.Covariance(cov)
        if kernel == "none":
            return base
        if kernel == "huber":
            est = gtsam.noiseModel.mEstimator.Huber.Create(k)
        else:
            est = gtsam.noiseModel.mEstimator.Cauchy.Create(k)
        return gtsam.noiseModel.Robust.Create(est, base)

    def _local_nodes(self) -> list[Node]:
        traj = [n for n in self.nodes if n.mark_of is None and n.segment == self.segment]
        return traj[-self.cfg.local_map_nodes :]

    def _rebuild_local(self) -> None:
        nodes = self._local_nodes()
        if not nodes:
            self._local = None
            return
        here = self.current_pose()
        pts = []
        for n in nodes:
            pose = self.estimate(n.id)
            self._est[n.id] = pose
            pts.append(pose.transform_points(n.points))
        allp = np.vstack(pts)
        near = np.hypot(allp[:, 0] - here.x, allp[:, 1] - here.y) <= self.cfg.max_range_m + 2
        allp = voxel_filter(allp[near], self.cfg.voxel_m)
        self._local = Reference(allp, resolution=self.cfg.grid_resolution_m, sigma=0.1)

    def _grid(self, floor: str) -> LogOddsGrid:
        if floor not in self.grids:
            self.grids[floor] = LogOddsGrid(
                self.cfg.grid_resolution_m, max_range=self.cfg.max_range_m
            )
        return self.grids[floor]

    def _event(self, time: float, kind: EventKind, message: str, **data) -> None:
        self._events.append(Event(time, kind, message, data))

    # ------------------------------------------------------------------ per frame

    @hookimpl
    def tourguide_slam_update(self, frame: SensorFrame, tracking: TrackingResult) -> SlamState:
        """One frame. The hot path is odometry only: the scans are converted to points only
        when a node is due or, with ``track_scans``, for a short ICP against the local map at
        most every ``track_interval_s`` (10 Hz: every 4th frame of the simulator's 40 Hz
        lidars; every frame of the ~5 Hz benchmark logs)."""
        t0 = _time.perf_counter()
        self._events = []
        odom = frame.odometry.pose
        guide = None
        if tracking is not None and tracking.guide is not None:
            guide = (tracking.guide.x, tracking.guide.y)
        self._guide = guide
        node_id: int | None = None
        if self._anchor is None:
            points, origins = self._scan_data(frame, tracking)
            if len(points) == 0:
                return SlamState(frame.time, odom, None, self.floor, ())
            node_id = self._add_node(frame.time, odom, points, origins, first=True)
        else:
            delta = self._last_odom.between(odom)
            dt = frame.time - self._last_time
            trans = math.hypot(delta.x, delta.y)
            jump = dt < 0 or (
                trans > self.cfg.max_speed_m_s * dt + 0.2
                or abs(delta.theta) > self.cfg.max_turn_rad_s * dt + 0.3
            )
            if jump:
                self._report_jump(frame.time, dt, trans, delta)
            else:
                self._rel = self._rel.compose(delta)
                d, ang = self._since_node
                self._since_node = (d + trans, ang + abs(delta.theta))
            if not jump:
                self._since_track += max(dt, 0.0)
                self._track_turn += abs(delta.theta)
            if (
                self.cfg.track_scans
                and not jump
                and self._local is not None
                and self._since_track >= self.cfg.track_interval_s - 1e-6
            ):
                self._since_track = 0.0
                self._track(frame, tracking)
            rel = self._rel
            d, ang = self._since_node
            far = (
                math.hypot(rel.x, rel.y) >= self.cfg.node_distance_m
                or d >= 2 * self.cfg.node_distance_m
            )
            if far or abs(rel.theta) >= self.cfg.node_angle_rad or self._force_node:
                points, origins = self._scan_data(frame, tracking)
                if len(points):
                    node_id = self._add_node(frame.time, odom, points, origins)
        self._last_odom = odom
        self._last_time = (
            frame.time if self._last_time is None else max(frame.time, self._last_time)
        )
        if frame.scans:
            d, ang = self._since_node
            self.trajectory.append((frame.time, self._anchor, self._rel, d + 0.5 * ang))
        self.history.append(_History(frame.time, self._anchor, self._rel, guide))
        self.stats.frames += 1
        self.stats.frame_times.append(_time.perf_counter() - t0)
        return SlamState(frame.time, self.current_pose(), node_id, self.floor, tuple(self._events))

    def _report_jump(self, time: float, dt: float, trans: float, delta: Pose2D) -> None:
        self.stats.jumps += 1
        why = (
            f"time went backwards by {-dt:.3f} s"
            if dt < 0
            else f"odometry jumped {trans:.2f} m / {math.degrees(delta.theta):.0f}° in {dt:.3f} s"
        )
        self._event(
            time,
            EventKind.ERROR,
            f"SLAM: {why}; new node with a weak factor",
            dt=dt,
            jump_m=trans,
            jump_rad=delta.theta,
        )
        self._force_node = True
        self._weak_next = True
        self._jump_delta = delta

    def _track(self, frame: SensorFrame, tracking: TrackingResult | None) -> None:
        """Decimated frame-to-local-map ICP (points thinned to ``track_voxel_m``)."""
        points, _ = self._scan_data(frame, tracking)
        sub = voxel_filter(points, self.cfg.track_voxel_m) if len(points) else points
        if len(sub) < 20:
            return
        c = self.cfg
        turn, self._track_turn = self._track_turn, 0.0
        guess = start = self.current_pose()
        window = min(c.track_turn_factor * turn, c.track_max_rad)
        if window >= 0.03:
            # turning fast: the odometry's heading can be off by a sizeable fraction of the
            # turn since the last scan (MIT CSAIL's odometry leads its scans by ~0.2-0.4 s,
            # 20 deg at 90 deg/s), beyond the ICP's reach: search the heading first
            start, score, _ = correlative_search(
                self._local,
                voxel_filter(sub, 0.2),
                guess,
                0.1,
                window,
                angular_step=0.01,
                coarse=2,
                keep=4,
                rivals=False,
            )
            self.stats.track_searches += 1
        m = icp(self._local, sub, start, max_distance=0.25, iterations=8)
        if m.ok and m.inlier_fraction >= c.match_min_inliers:
            moved = start.between(m.pose)
            if math.hypot(moved.x, moved.y) < 0.3 and abs(moved.theta) < 0.2:
                self._rel = self._est[self._anchor].between(m.pose)

    # ------------------------------------------------------------------ nodes

    def _add_node(
        self,
        time: float,
        odom: Pose2D,
        points: np.ndarray,
        origins: np.ndarray,
        first: bool = False,
    ) -> int:
        t0 = _time.perf_counter()
        c0 = _time.process_time()
        c = self.cfg
        nid = len(self.nodes)
        filtered = voxel_filter(points, c.voxel_m)
        node = Node(
            nid, time, self.floor, self.segment, odom, filtered, origins, points, self._guide
        )
        graph = gtsam.NonlinearFactorGraph()
        values = gtsam.Values()
        if first:
            guess = odom
            graph.add(gtsam.PriorFactorPose2(X(nid), _pose(guess), _PRIOR))
            self._prior = guess
            self.nodes.append(node)
            values.insert(X(nid), _pose(guess))
            self.isam.update(graph, values)
        else:
            prev = self._anchor
            prev_est = self._est[prev]
            guess = prev_est.compose(self._rel)
            odom_rel = self._odom_at_anchor.between(odom)
            weak = self._weak_next
            if not weak:
                d, ang = self._since_node
                node.pred, node.pred_rel, node.pred_progress = prev, self._rel, d + 0.5 * ang
            if weak:
                self._between(graph, prev, nid, self._rel, np.diag([4.0, 4.0, 1.0]), "weak")
            else:
                self._between(graph, prev, nid, odom_rel, self._odom_cov(odom_rel), "odom")
            matched = None
            sub = voxel_filter(filtered, 0.1)
            if self._local is not None and len(sub) >= 20:
                lw = 1.5 if weak else c.match_window_m
                aw = 0.5 if weak else c.match_window_rad
                # after a jump, search around both "the jump was real" and "it was not"
                guesses = [guess]
                if weak and self._jump_delta is not None:
                    guesses.append(guess.compose(self._jump_delta))
                cpose, score = guess, -1.0
                for g in guesses:
                    cp, sc, amb = correlative_search(
                        self._local, sub, g, lw, aw, angular_step=0.01, coarse=4 if not weak else 8
                    )
                    if sc > score:
                        cpose, score = cp, sc
                m = icp(self._local, filtered, cpose, max_distance=0.3)
                if m.ok and m.inlier_fraction >= c.match_min_inliers:
                    matched = m
                    self._mismatch = 0
                else:
                    self.stats.match_failures += 1
                    if len(sub) >= 60 and score < c.floor_mismatch_score:
                        self._mismatch += 1
            if matched is not None:
                rel = prev_est.between(matched.pose)
                self._between(graph, prev, nid, rel, matched.covariance, "match")
                guess = matched.pose
            self.nodes.append(node)
            values.insert(X(nid), _pose(guess))
            self.isam.update(graph, values)
            self._weak_next = False
            self._jump_delta = None
        self._est[nid] = self.estimate(nid)
        self._anchor = nid
        self._rel = Pose2D()
        self._odom_at_anchor = odom
        self._since_node = (0.0, 0.0)
        self._force_node = False
        self.stats.nodes += 1
        closed = False if first else self._close_loops(node)
        if closed:
            self._est[nid] = self.estimate(nid)
        # auto floor detection: several rich scans in a row that match nothing here
        if c.floor_auto and self._mismatch >= c.floor_mismatch_nodes:
            self._mismatch = 0
            self._auto_floors += 1
            name = f"auto{self._auto_floors}"
            self._event(
                time,
                EventKind.FLOOR_CHANGED,
                f"SLAM: scans no longer match floor {self.floor}; new floor {name}",
                floor=name,
                auto=True,
                previous=self.floor,
            )
            self._change_floor(name, named=False)
            node.floor = self.floor
            node.segment = self.segment
        self._rebuild_local()
        grid = self._grid(node.floor)
        grid.insert(self._est[nid], node.origins, node.endpoints)
        node.rendered_at = self._est[nid]
        self.stats.node_times.append(_time.perf_counter() - t0)
        self.stats.node_cpu_times.append(_time.process_time() - c0)
        return nid

    def _close_loops(self, node: Node) -> bool:
        c = self.cfg
        cands = [
            n
            for n in self.nodes
            if n.mark_of is None
            and n.floor == node.floor
            and n.id <= node.id - c.loop_min_nodes_apart
        ]
        if not cands:
            return False
        here = self._est[node.id]
        try:
            cov = self.isam.marginalCovariance(X(node.id))
            sigma = math.sqrt(max(np.linalg.eigvalsh(cov[:2, :2]).max(), 0.0))
        except RuntimeError:
            sigma = 0.0
        radius = min(c.loop_radius_m + c.loop_sigma_scale * sigma, c.loop_max_window_m)
        ids = np.array([n.id for n in cands])
        est = np.array([self._est_cached(i).as_tuple()[:2] for i in ids])
        dist = np.hypot(est[:, 0] - here.x, est[:, 1] - here.y)
        inside = np.flatnonzero(dist <= radius)
        if len(inside) == 0:
            return False
        best = ids[inside[np.argmin(dist[inside])]]
        self.stats.loop_attempts += 1
        return self._try_closure(node, int(best), radius)

    def _est_cached(self, nid: int) -> Pose2D:
        if nid not in self._est:
            self._est[nid] = self.estimate(nid)
        return self._est[nid]

    def _try_closure(self, node: Node, cand: int, radius: float) -> bool:
        """Verify an online candidate (window ±``radius`` m, ±``loop_window_rad``) and hand
        an accepted closure to :meth:`add_loop_closure`."""
        found = self._verify_closure(
            node.id, cand, radius, self.cfg.loop_window_rad, self._est_cached, "online"
        )
        if found is None:
            return False
        rel, cov, record = found
        added = self.add_loop_closure(cand, node.id, rel, cov)
        record["accepted"] = added
        return added

    def _submap(self, cand: int, node_id: int, pose_of) -> Reference | None:
        """The points of the trajectory nodes within ``loop_submap_nodes`` ids of ``cand`` (and
        at least ``loop_min_nodes_apart`` from ``node_id``), on ``cand``'s floor, in
        ``cand``'s frame."""
        c = self.cfg
        cand_pose = pose_of(cand)
        floor = self.nodes[cand].floor
        pts = []
        for k in range(max(cand - c.loop_submap_nodes, 0), cand + c.loop_submap_nodes + 1):
            if k >= len(self.nodes) or abs(k - node_id) < c.loop_min_nodes_apart:
                continue
            n = self.nodes[k]
            if n.mark_of is None and n.floor == floor and len(n.points):
                pts.append(cand_pose.between(pose_of(n.id)).transform_points(n.points))
        if not pts:
            return None
        return Reference(voxel_filter(np.vstack(pts), c.voxel_m), resolution=0.05, sigma=0.1)

    def _verify_closure(
        self,
        node_id: int,
        cand: int,
        radius: float,
        window_rad: float,
        pose_of,
        phase: str,
        ref: Reference | None = None,
    ) -> tuple[Pose2D, np.ndarray, dict] | None:
        """Match node ``node_id``'s scan (plus the two trajectory nodes before it) against the
        submap around ``cand``: a correlative search over ±``radius`` m / ±``window_rad`` rad
        around the relative pose ``pose_of`` (node id -> map pose) gives, then ICP. Accepted
        (score, ambiguity, inliers, residual, ICP shift all within the ``loop_*`` limits):
        (pose of the node in ``cand``'s frame, covariance, the log record); else None. Every
        attempt is logged in ``stats.loop_log``."""
        c = self.cfg
        node = self.nodes[node_id]
        ref = self._submap(cand, node_id, pose_of) if ref is None else ref
        if ref is None or len(ref) < 20:
            return None
        # the query: this node's scan plus the two before it, in this node's frame
        here = pose_of(node_id)
        q = [node.points]
        for k in range(max(node_id - 3, 0), node_id):
            n = self.nodes[k]
            if n.mark_of is None and n.segment == node.segment:
                q.append(here.between(pose_of(k)).transform_points(n.points))
        query = voxel_filter(np.vstack(q), 0.05)
        coarse_q = voxel_filter(query, 0.15)
        guess = pose_of(cand).between(here)
        pose, score, amb = correlative_search(
            ref, coarse_q, guess, radius, window_rad, angular_step=0.015, coarse=8, keep=12
        )
        record = {
            "phase": phase,
            "node": node_id,
            "candidate": cand,
            "radius": radius,
            "score": score,
            "ambiguity": amb,
            "accepted": False,
        }
        self.stats.loop_log.append(record)
        if score < c.loop_min_score or amb > c.loop_max_ambiguity:
            return None
        m = icp(ref, query, pose, max_distance=0.3)
        record.update(inliers=m.inlier_fraction, rmse=m.rmse, shift=pose.distance_to(m.pose))
        if not m.ok or m.inlier_fraction < c.loop_min_inliers or m.rmse > c.loop_max_rmse_m:
            return None
        if pose.distance_to(m.pose) > 0.3:
            return None
        record["correction_m"] = guess.distance_to(m.pose)
        cov = m.covariance + np.diag([0.03**2, 0.03**2, 0.01**2])
        return m.pose, cov, record

    def add_loop_closure(self, a: int, b: int, rel: Pose2D, cov: np.ndarray) -> bool:
        """Add a verified closure: node ``b`` at ``rel`` in node ``a``'s frame (3×3 ``cov``).

        A closure that agrees with the current estimate (it moves ``b`` less than
        ``loop_small_m`` / ``loop_small_rad``) is added at once with the robust kernel
        ``robust_kernel``. A larger correction is held until a second closure within
        ``loop_confirm_nodes`` nodes implies the same correction (pairwise consistency); then
        both are added with ``robust_kernel_large`` (convex, so the graph moves all the way).
        A lone large closure is never added. Returns whether anything was added.
        """
        c = self.cfg
        est_a, est_b = self._est_cached(a), self._est_cached(b)
        implied = est_a.compose(rel)
        move = implied.distance_to(est_b)
        turn = abs(wrap_angle(implied.theta - est_b.theta))
        graph = gtsam.NonlinearFactorGraph()
        if move <= c.loop_small_m and turn <= c.loop_small_rad:
            self._between(graph, a, b, rel, cov, "loop", c.robust_kernel)
        else:
            correction = implied.compose(est_b.inverse())  # map-frame change of b's region
            agree = None
            for k, (_a, pb, _rel, _cov, pcorr) in enumerate(self._pending):
                d = pcorr.between(correction)
                if (
                    abs(pb - b) <= c.loop_confirm_nodes
                    and math.hypot(d.x, d.y) <= c.loop_small_m
                    and abs(d.theta) <= c.loop_small_rad
                ):
                    agree = k
                    break
            if agree is None:
                self._pending = [p for p in self._pending if b - p[1] <= c.loop_confirm_nodes]
                self._pending.append((a, b, rel, cov, correction))
                self._unconfirmed.append(_Factor("loop", a, b, rel, np.array(cov, dtype=float)))
                self.stats.loop_pending += 1
                return False
            pa, pb, prel, pcov, _ = self._pending.pop(agree)
            self._between(graph, pa, pb, prel, pcov, "loop", c.robust_kernel_large)
            self._between(graph, a, b, rel, cov, "loop", c.robust_kernel_large)
            self._unconfirmed = [f for f in self._unconfirmed if not (f.a == pa and f.b == pb)]
            self.stats.loop_closures += 1
        self.isam.update(graph, gtsam.Values())
        self.isam.update()
        self.isam.update()
        self.stats.loop_closures += 1
        self._est.clear()
        self.grid_dirty.add(self.nodes[b].floor)
        return True

    # ------------------------------------------------------------------ marks and tags

    @hookimpl
    def tourguide_slam_mark(self, time: float, guide: PersonEstimate | None) -> int | None:
        if self._anchor is None:
            return None
        entry = None
        for h in reversed(self.history):
            entry = h
            if h.time <= time:
                break
        if entry is None or entry.anchor is None:
            return None
        g = (guide.x, guide.y) if guide is not None else entry.guide
        nid = len(self.nodes)
        anchor = self.nodes[entry.anchor]
        node = Node(
            nid,
            time,
            anchor.floor,
            anchor.segment,
            Pose2D(),
            np.zeros((0, 2)),
            np.zeros((0, 2)),
            np.zeros((0, 2)),
            g,
            mark_of=entry.anchor,
        )
        self.nodes.append(node)
        graph = gtsam.NonlinearFactorGraph()
        self._between(graph, entry.anchor, nid, entry.rel, self._odom_cov(entry.rel), "mark")
        values = gtsam.Values()
        values.insert(X(nid), _pose(self._est_cached(entry.anchor).compose(entry.rel)))
        self.isam.update(graph, values)
        self.stats.marks += 1
        return nid

    @hookimpl
    def tourguide_slam_locate(self, node: int, perspective: str) -> Pose2D | None:
        if not 0 <= node < len(self.nodes):
            return None
        pose = self.estimate(node)
        if perspective == "robot":
            return pose
        g = self.nodes[node].guide
        if g is None:
            return pose
        gx, gy = pose.transform_points(np.array([g]))[0]
        return Pose2D(float(gx), float(gy), pose.theta)

    # ------------------------------------------------------------------ floors

    def _change_floor(self, floor: str, named: bool = True) -> None:
        self.floor = floor
        self.floor_named.setdefault(floor, named)
        self.segment += 1
        self._weak_next = True
        self._force_node = True
        self._local = None

    @hookimpl
    def tourguide_slam_set_floor(self, floor: str, time: float) -> None:
        floor = str(floor)
        if floor == self.floor:
            return
        if not self.floor_named.get(self.floor, True) and floor not in self.floor_named:
            # name the floor found automatically
            old = self.floor
            for n in self.nodes:
                if n.floor == old:
                    n.floor = floor
            if old in self.grids:
                self.grids[floor] = self.grids.pop(old)
            if old in self.grid_dirty:
                self.grid_dirty.discard(old)
                self.grid_dirty.add(floor)
            del self.floor_named[old]
            self.floor_named[floor] = True
            self.floor = floor
            return
        self._change_floor(floor)

    # ------------------------------------------------------------------ grids and the end

    def _render(self, floor: str, force: bool = False) -> None:
        nodes = [n for n in self.nodes if n.floor == floor and n.mark_of is None]
        if not nodes:
            return
        if floor not in self.grid_dirty and not force:
            return
        poses = {n.id: self._est_cached(n.id) for n in nodes}
        moved = max(
            (
                n.rendered_at.distance_to(poses[n.id])
                + 10 * abs(wrap_angle(n.rendered_at.theta - poses[n.id].theta))
                if n.rendered_at is not None
                else math.inf
            )
            for n in nodes
        )
        self.grid_dirty.discard(floor)
        if moved < 0.5 * self.cfg.grid_resolution_m and not force:
            return
        grid = self._grid(floor)
        grid.clear()
        for n in nodes:
            grid.insert(poses[n.id], n.origins, n.endpoints)
            n.rendered_at = poses[n.id]

    @hookimpl
    def tourguide_slam_grid(self, floor: str | None) -> OccupancyGrid | None:
        floor = self.floor if floor is None else str(floor)
        if floor not in self.grids:
            return None
        self._render(floor)
        return self.grids[floor].to_occupancy()

    def final_trajectory(self) -> list[tuple[float, Pose2D]]:
        """(time, map-frame pose) of every frame with a scan, from the current graph.

        Between two trajectory nodes the frames carry odometry relative to the first; the
        difference between where odometry put the second node and where the graph has it is
        spread over the frames in proportion to the path length (so the poses join up at
        both nodes rather than jumping at the second)."""
        est = self.isam.calculateEstimate()
        cache: dict[int, Pose2D] = {}

        def pose(nid: int) -> Pose2D:
            if nid not in cache:
                cache[nid] = _from(est.atPose2(X(nid)))
            return cache[nid]

        # anchor -> (the node made from it, the local correction (twist) at that node, progress)
        follow: dict[int, tuple[np.ndarray, float]] = {}
        for n in self.nodes:
            if n.mark_of is None and n.pred is not None and n.pred_rel is not None:
                predicted = pose(n.pred).compose(n.pred_rel)
                e = predicted.between(pose(n.id))
                follow[n.pred] = (np.array(e.as_tuple()), max(n.pred_progress, 1e-9))
        out = []
        for t, anchor, rel, progress in self.trajectory:
            p = pose(anchor).compose(rel)
            fix = follow.get(anchor)
            if fix is not None:
                f = min(progress / fix[1], 1.0) * fix[0]
                p = p.compose(Pose2D(float(f[0]), float(f[1]), float(f[2])))
            out.append((t, p))
        return out

    def _batch_graph(self, loops: list[_Factor], kernel: str):
        graph = gtsam.NonlinearFactorGraph()
        if self._prior is not None:
            graph.add(gtsam.PriorFactorPose2(X(0), _pose(self._prior), _PRIOR))
        for f in self._factors:
            if f.kind != "loop":
                graph.add(gtsam.BetweenFactorPose2(X(f.a), X(f.b), _pose(f.rel), _gauss(f.cov)))
        for f in loops:
            noise = self._robust(f.cov, kernel, self.cfg.final_robust_k)
            graph.add(gtsam.BetweenFactorPose2(X(f.a), X(f.b), _pose(f.rel), noise))
        return graph

    @staticmethod
    def _chi2(f: _Factor, values) -> float:
        a, b = _from(values.atPose2(X(f.a))), _from(values.atPose2(X(f.b)))
        e = np.array(a.compose(f.rel).between(b).as_tuple())
        e[2] = wrap_angle(e[2])
        return float(e @ np.linalg.solve(f.cov, e))

    def batch_optimize(self) -> dict[str, float]:
        """The final batch solve (``final_batch``): every factor of the graph plus, with
        ``final_unconfirmed``, the verified large closures that never found a second one.

        1. Levenberg-Marquardt from the current estimate with every closure under a Cauchy
           kernel of width ``final_robust_k`` (σ), so no single closure can pull far;
        2. closures whose χ² (3 dof) at that solution exceeds ``final_chi2`` are dropped as
           outliers (a false closure contradicts odometry, scan matching and the others);
        3. LM again with the remaining closures under ``robust_kernel``; the result replaces
           the ISAM2 state (a fresh ISAM2 seeded with it), so marks, locate and grids use it.

        Returns counts (closures used, dropped) and the graph error before/after.
        """
        c = self.cfg
        if self._prior is None or not self.nodes:
            return {}
        initial = self.isam.calculateEstimate()
        loops = [f for f in self._factors if f.kind == "loop"]
        if c.final_unconfirmed:
            loops += self._unconfirmed
        params = gtsam.LevenbergMarquardtParams()
        params.setMaxIterations(100)
        first = gtsam.LevenbergMarquardtOptimizer(
            self._batch_graph(loops, "cauchy"), initial, params
        ).optimize()
        keep = [f for f in loops if self._chi2(f, first) <= c.final_chi2]
        graph = self._batch_graph(keep, c.robust_kernel)
        result = gtsam.LevenbergMarquardtOptimizer(graph, first, params).optimize()
        before = graph.error(initial)
        after = graph.error(result)
        p = gtsam.ISAM2Params()
        p.setRelinearizeThreshold(0.05)
        p.relinearizeSkip = 1
        self.isam = gtsam.ISAM2(p)
        self.isam.update(graph, result)
        self._factors = [f for f in self._factors if f.kind != "loop"] + keep
        self._unconfirmed = [f for f in self._unconfirmed if f not in keep]
        self._est.clear()
        self.grid_dirty.update(self.grids)
        out = {
            "closures_used": float(len(keep)),
            "closures_dropped": float(len(loops) - len(keep)),
            "error_before": float(before),
            "error_after": float(after),
        }
        self.stats.final = out
        return out

    def final_loop_search(self) -> int:
        """Look for the closures the online search missed, on the converged graph.

        For every trajectory node, the older nodes of its floor (at least
        ``loop_min_nodes_apart`` ids back) within ``final_loop_radius_m`` are grouped into
        visits (runs of ids no more than ``loop_submap_nodes`` apart); the nearest node of each
        of the ``final_loop_visits`` nearest visits not yet linked to this node by a closure is
        verified like an online candidate, but in a small window (±``final_loop_window_m``,
        ±``final_loop_window_rad``) since the estimate has converged. Accepted closures are
        added to the factor list (for the next batch solve, which may still drop them as
        outliers); returns how many."""
        c = self.cfg
        values = self.isam.calculateEstimate()
        cache: dict[int, Pose2D] = {}

        def pose_of(nid: int) -> Pose2D:
            if nid not in cache:
                cache[nid] = _from(values.atPose2(X(nid)))
            return cache[nid]

        traj = [n for n in self.nodes if n.mark_of is None and len(n.points)]
        if len(traj) <= c.loop_min_nodes_apart:
            return 0
        ids = np.array([n.id for n in traj])
        xy = np.array([pose_of(int(i)).as_tuple()[:2] for i in ids])
        floors = np.array([n.floor for n in traj])
        tree = cKDTree(xy)
        linked: set[tuple[int, int]] = set()
        for f in self._factors:
            if f.kind == "loop":
                linked.add((max(f.a, f.b), min(f.a, f.b)))

        def has_link(i: int, j: int) -> bool:
            w = c.loop_submap_nodes
            return any((i, k) in linked for k in range(j - w, j + w + 1))

        submaps: dict[int, Reference | None] = {}
        added = 0
        for pos, node in enumerate(traj):
            near = tree.query_ball_point(xy[pos], c.final_loop_radius_m)
            near = [
                k
                for k in near
                if ids[k] <= node.id - c.loop_min_nodes_apart and floors[k] == node.floor
            ]
            if not near:
                continue
            near.sort(key=lambda k: ids[k])
            visits: list[list[int]] = [[near[0]]]
            for k in near[1:]:
                if ids[k] - ids[visits[-1][-1]] > c.loop_submap_nodes:
                    visits.append([k])
                else:
                    visits[-1].append(k)
            here = xy[pos]
            best = [min(v, key=lambda k: float(np.hypot(*(xy[k] - here)))) for v in visits]
            best.sort(key=lambda k: float(np.hypot(*(xy[k] - here))))
            for k in best[: c.final_loop_visits]:
                cand = int(ids[k])
                if has_link(node.id, cand):
                    continue
                if cand not in submaps:
                    if len(submaps) > 64:
                        submaps.clear()
                    submaps[cand] = self._submap(cand, node.id, pose_of)
                found = self._verify_closure(
                    node.id,
                    cand,
                    c.final_loop_window_m,
                    c.final_loop_window_rad,
                    pose_of,
                    "final",
                    ref=submaps[cand],
                )
                if found is None:
                    continue
                rel, cov, record = found
                record["accepted"] = True
                self._factors.append(_Factor("loop", cand, node.id, rel, np.array(cov)))
                linked.add((node.id, cand))
                added += 1
        self.stats.final["final_closures"] = float(added)
        return added

    def finish(self) -> None:
        """The end-of-tour optimization: the batch solve (``final_batch``), the search for
        missed closures on the converged graph and a second batch solve with them
        (``final_loop_search``), then a few more ISAM2 iterations. Idempotent enough to call
        twice (the second batch starts from the first's answer)."""
        if self.cfg.final_batch and self.nodes:
            self.batch_optimize()
            if self.cfg.final_loop_search:
                found = self.final_loop_search()
                if found:
                    first = dict(self.stats.final)
                    self.batch_optimize()
                    self.stats.final.update(
                        final_closures=float(found),
                        first_closures_used=first.get("closures_used", 0.0),
                        first_closures_dropped=first.get("closures_dropped", 0.0),
                    )
        self.optimize()

    def optimize(self, iterations: int = 3) -> None:
        for _ in range(iterations):
            self.isam.update()
        self._est.clear()

    @hookimpl
    def tourguide_slam_finalize(self, out_dir: Path) -> dict[str, OccupancyGrid] | None:
        if not self.nodes:
            return None
        self.finish()
        out_dir = Path(out_dir)
        out_dir.mkdir(parents=True, exist_ok=True)
        grids = {}
        for floor in list(self.grids):
            self.grid_dirty.add(floor)
            self._render(floor)
            grid = self.grids[floor].to_occupancy()
            save_map(grid, out_dir / f"floor_{floor}.yaml")
            grids[floor] = grid
        nodes = []
        for n in self.nodes:
            p = self._est_cached(n.id)
            nodes.append(
                {
                    "id": n.id,
                    "time": n.time,
                    "floor": n.floor,
                    "pose": list(p.as_tuple()),
                    "guide": list(n.guide) if n.guide else None,
                    "mark_of": n.mark_of,
                }
            )
        (out_dir / "graph.json").write_text(json.dumps({"nodes": nodes}, indent=1))
        return grids


def make_plugin(config: dict[str, Any]) -> SlamPlugin:
    """The factory ``DEFAULT_PLUGINS`` names."""
    return SlamPlugin(config)
