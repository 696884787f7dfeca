"""Socially acceptable following of the guide (thesis §5.2.1; seed 001 §IV), with safety.

All geometry is in the **robot frame** (x forward, y left, axle origin); obstacle points are
the returns of every scan (front and rear, through each scan's mount) with the guide's legs
removed by the tracker (``TrackingResult.scans_without_guide``).

Per control cycle:

1. *Scan timeout*: no scan for ``scan_timeout_s`` (0.2 s) → stop, SCAN_TIMEOUT.
2. *Footprint check*: an obstacle point within ``footprint_margin`` of the footprint
   rectangle → stop, COLLISION_STOP ("stop and say so").
3. *Zones* around the guide at distance d: personal (d < 1.0 m) no motion at all;
   intermediate (1.0–2.0 m) rotate in place to face the guide (only when no obstacle lies within
   the footprint radius + margin, and beyond a 10° dead band); followable (> 2.0 m) follow.
4. *Buckets* of 2.5° over the full 360° (the two lidars see all around): for each bucket the
   collision-free distance D_CF along its ray, up to D_L = 2 m, with obstacles expanded by
   ``expansion`` (the footprint radius by default, §5.2.1); the goal P_G lies D_L along the
   guide's bearing; score = D_CF / (1 + D_G²) with D_G = |P_CF − P_G|; scores are averaged over
   5 buckets on each side (circular); buckets more than 90° from the guide's bearing are never
   chosen (safety: "never drive more than 90° away from the guide"); the best average is the
   target heading θ_B.
5. *Velocities*: RV = clamp(−π/4, θ_B, π/4) / (π/2) · RV_max (thesis Eq. 5.6 = seed 001 Eq. 2).
   TV follows seed 001 Eqs. 3–6: TV = R_SO · R_DO · R_AD · TV_max with
   R_AD = max(0, 1 − |θ_GR| / θ_BIAS) (θ_GR the guide's bearing, θ_BIAS = 100°),
   R_DO = min(D_DO / D_L, 1) (D_DO the averaged D_CF at θ_B), R_SO = min(D_SO / 0.6, 1)
   (D_SO the closest side gap). We chose seed 001's form because the thesis' Eq. 5.9 writes
   ``max(·, 1.0)`` (always ≥ 1, so it could never slow the chair: a typo for min) and its
   Eq. 5.13 drops R_AD although Eq. 5.11 defines it and the text says TV "should be high only
   if the robot is facing towards the tour guide". One addition makes the 2 m standoff a
   stand-off rather than a hard stop: R_GAP = clamp((d − standoff) / standoff_ramp, 0, 1).
6. *Turn in place* when |θ_B| > 80°: TV = 0 when the radius check is clear; otherwise the chair
   drives along θ_B (still within 90° of the guide) as the thesis says.
7. *People*: pause while a tracked person (not the guide) stands in the rectangle of the
   chair's width along θ_B reaching ``person_box_length`` (1 m) beyond the chair's front.
8. *Keeping pace* (options, see docs/tracking.md): ``speed_match`` replaces R_GAP·TV_max by
   min(TV_max, v_guide + speed_gain·(d − standoff)) (v_guide: the guide's speed away from the
   chair); ``standoff_narrow``: while the guide walks the follow zone starts at that distance,
   and it is the standoff while an obstacle lies within ``narrow_clearance`` of the line of
   sight to the guide (door frames, corners), so the chair closes up before doors.
   ``ratio_cap`` (seventh pass): TV = min(v_match, R_SO · R_DO · R_AD · TV_max), the ratios
   limiting the speed as in seed 001 (they scale TV_max) instead of scaling the matched
   speed, which slowed a chair that was already at the guide's pace twice.
   ``unseen_sigma`` (seventh pass): while the guide's estimate is uncertain (its ``sigma``
   above this, m: a prediction while the guide is hidden) the follow zone starts, and the
   standoff is, ``unseen_standoff``: the chair goes on to where the guide was going.
   ``look_after_s`` (tenth pass, option): once the guide has been unseen for more than this
   while its estimate is inside the intermediate zone, the chair drives (reason ``look``) to
   ``look_standoff`` of the place where the guide was last seen, with no zones and the
   buckets steering round obstacles (door hairpins: the estimate stands at the jamb).
9. *Backing out* (``escape_speed`` > 0, our extension): when the swept check blocks every
   wanted motion (wedged at a wall after a turn), or no bucket is free while something is
   within twice ``footprint_margin`` of the footprint, the chair backs straight out at
   ``escape_speed`` if the footprint swept backwards over ``escape_distance`` is free.
   With ``escape_hold`` > 0 (off by default: tried, not adopted) it keeps backing for
   ``escape_hold`` m (``escape_hold / escape_speed`` s) while the swept rear stays clear;
   0 re-decides every cycle (procedural 16: a chair that overshot a door alternated backing
   out and creeping at the wall every few cycles and backed 0.6 m in 8 s, docs/tracking.md
   "Eighth pass, follow-up"). With ``escape_until_clear`` (off) the hold lasts until the
   swept turn in place toward the blocked heading is clear (then a held turn in place
   through that part of the turn) or the forward way toward it is clear beyond the
   stopping distance plus ``escape_distance``, at most that long (:meth:`Follower._held`;
   docs/tracking.md, "Backing-out hold until clear").
10. *Events*: GUIDE_TOO_FAR ("please slow down") when the guide is beyond 5 m, NO_PATH when no
   bucket within 90° of the guide has free space, COLLISION_STOP, SCAN_TIMEOUT, and (our
   extension, ``hidden_prompt_s`` > 0) GUIDE_HIDDEN ("please stay in view") once the guide's
   estimate has gone unseen for ``hidden_prompt_s`` s: a guide who walked on round a door
   jamb is asked to come back into the lidars' view before the hidden-guide limit ends the
   track (docs/tracking.md, "Twelfth pass"). Each event is raised once when its condition
   begins (and again only after it has cleared).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..config import dataclass_from_section
from ..robot.body import Footprint
from ..robot.messages import (
    ControlOutput,
    Event,
    EventKind,
    LaserScan,
    SensorFrame,
    TrackingResult,
    VelocityCommand,
    wrap_angle,
)
from . import hookimpl
from .tracking.tracker import scan_points

__all__ = [
    "FollowingParams",
    "Follower",
    "FollowingPlugin",
    "make_plugin",
    "bucket_scores",
    "moving_average",
]


@dataclass(frozen=True)
class FollowingParams:
    """The ``[following]`` section (m, s, rad unless the name says deg)."""

    personal_zone: float = 1.0
    intermediate_zone: float = 2.0
    standoff: float = 2.0
    standoff_ramp: float = 0.5
    lookahead: float = 2.0
    bucket_deg: float = 2.5
    smoothing_buckets: int = 5
    expansion: str = "half_width"
    max_trans_vel: float = 1.2
    max_rot_vel: float = 1.2
    turn_in_place_deg: float = 80.0
    max_away_deg: float = 90.0
    bias_deg: float = 100.0
    side_gap_ref: float = 0.6
    face_deadband_deg: float = 10.0
    footprint_margin: float = 0.05
    radius_margin: float = 0.05
    person_box_length: float = 1.0
    too_far: float = 5.0
    scan_timeout_s: float = 0.2
    goal: str = "trail"
    trail_spacing: float = 0.2
    trail_lookahead: float = 1.5
    max_decel: float = 0.8
    max_rot_decel: float = 1.5
    latency_s: float = 0.1
    speed_match: bool = False
    speed_gain: float = 1.0
    standoff_narrow: float = 0.0
    narrow_clearance: float = 0.5
    walking_speed: float = 0.3
    escape_speed: float = 0.0
    escape_distance: float = 0.3
    escape_hold: float = 0.0
    escape_until_clear: bool = False
    stop_notice_s: float = 0.0
    stop_rearm_s: float = 0.0
    prefer_open: bool = False
    side_gap_floor: float = 0.0
    turn_when_blocked: bool = False
    memory_s: float = 0.0
    memory_radius: float = 1.5
    ratio_cap: bool = False
    unseen_sigma: float = 0.0
    unseen_standoff: float = 1.0
    look_after_s: float = 0.0
    look_standoff: float = 0.3
    hidden_prompt_s: float = 0.0

    @staticmethod
    def from_config(config: dict[str, Any] | None) -> FollowingParams:
        section = dict((config or {}).get("following", {}))
        if "scan_timeout_s" not in section and config and "loop" in config:
            section["scan_timeout_s"] = float(config["loop"].get("scan_timeout_s", 0.2))
        params = dataclass_from_section(FollowingParams, section, "following")
        if params.expansion not in ("radius", "half_width"):
            raise ValueError(
                f"[following] expansion: {params.expansion!r} is not 'radius' or 'half_width'"
            )
        if params.goal not in ("guide", "trail"):
            raise ValueError(f"[following] goal: {params.goal!r} is not 'guide' or 'trail'")
        if params.max_decel <= 0 or params.max_rot_decel <= 0:
            raise ValueError("[following] max_decel, max_rot_decel: must be positive")
        if params.bucket_deg <= 0 or 360.0 % params.bucket_deg > 1e-9:
            raise ValueError("[following] bucket_deg: must divide 360")
        return params


def bucket_scores(
    points: np.ndarray,
    goal: np.ndarray,
    angles: np.ndarray,
    expand: float,
    lookahead: float,
    smoothing: int,
    circular: bool = True,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Per-bucket collision-free distance D_CF (m), score D_CF / (1 + D_G²) and its moving
    average over ``smoothing`` buckets on each side.

    ``points`` are obstacles (N×2, robot frame), ``goal`` the goal point P_G (2,), ``angles``
    the bucket headings (B,), ``expand`` the obstacle expansion radius (m). ``circular``:
    the buckets cover 360° and the average wraps around; otherwise they are a contiguous
    window and the ``smoothing`` buckets at each end (incomplete averages) get -inf."""
    u = np.column_stack([np.cos(angles), np.sin(angles)])  # B×2
    dcf = np.full(len(angles), lookahead)
    if len(points):
        near = points[np.hypot(points[:, 0], points[:, 1]) <= lookahead + expand]
        if len(near) > 64:
            # thin to one point per 5 cm cell (its centre); the expansion grows by the cell's
            # half diagonal so the thinned obstacles never shrink
            cell = 0.05
            ij = np.floor(near / cell).astype(np.int64)
            key = np.unique((ij[:, 0] << 32) + (ij[:, 1] & 0xFFFFFFFF))
            kx = key >> 32
            ky = ((key & 0xFFFFFFFF) ^ 0x80000000) - 0x80000000  # back to signed
            near = (np.column_stack([kx, ky]) + 0.5) * cell
            expand = expand + cell * math.sqrt(0.5)
        if len(near):
            # an obstacle already within the expansion of the axle (another wheelchair
            # wedged beside the chair) blocks only the rays that come closer to it than it is
            # now (less 2 cm), not every ray: its radius shrinks to that distance (the
            # swept footprint check decides whether a motion is safe)
            r = np.clip(np.hypot(near[:, 0], near[:, 1]) - 0.02, 0.0, expand)[None, :]
            along = u @ near.T  # B×N
            perp = u[:, 0:1] * near[None, :, 1] - u[:, 1:2] * near[None, :, 0]
            inside = r**2 - perp**2
            hit = (inside > 0) & (along + np.sqrt(np.maximum(inside, 0)) > 0)
            enter = np.where(hit, along - np.sqrt(np.maximum(inside, 0)), np.inf)
            dcf = np.clip(enter.min(axis=1), 0.0, lookahead)
    pcf = u * dcf[:, None]
    dg = np.hypot(pcf[:, 0] - goal[0], pcf[:, 1] - goal[1])
    score = dcf / (1.0 + dg**2)
    return dcf, score, moving_average(score, int(smoothing), circular)


def moving_average(values: np.ndarray, k: int, circular: bool = True) -> np.ndarray:
    """Mean over ``k`` neighbours on each side (2k + 1 values). ``circular`` wraps around;
    otherwise the k values at each end, whose window is incomplete, get -inf."""
    if k <= 0:
        return values.astype(float, copy=True)
    kernel = np.ones(2 * k + 1) / (2 * k + 1)
    if circular:
        return np.convolve(np.concatenate([values[-k:], values, values[:k]]), kernel, "valid")
    out = np.full(len(values), -np.inf)
    if len(values) > 2 * k:
        out[k:-k] = np.convolve(values, kernel, "valid")
    return out


class Follower:
    """The following controller (no pluggy; the plug-in wraps it)."""

    def __init__(self, params: FollowingParams, footprint: Footprint | None = None) -> None:
        self.p = params
        self.footprint = footprint or Footprint()
        n = int(round(360.0 / params.bucket_deg))
        self.angles = np.radians(-180.0 + params.bucket_deg * np.arange(n))
        # half-width (in buckets) of the window evaluated around the guide's bearing: the
        # selectable ±max_away_deg plus the smoothing buckets on each side
        self._half = min(
            n // 2 - 1,
            int(math.ceil(params.max_away_deg / params.bucket_deg)) + params.smoothing_buckets,
        )
        self.last_scan_time: float | None = None
        self._active: set[EventKind] = set()
        self.last_debug: dict[str, float] = {}
        self.trail: list[tuple[float, float]] = []  # the guide's path, odometry frame (m)
        self._trail_guide: int | None = None
        # look_after_s: (guide id, odometry-frame position, m) where the guide was last seen
        self._seen: tuple[int, np.ndarray] | None = None
        self._w_now = 0.0  # |odometry turn rate| of the current frame (rad/s)
        self._backing_until: float | None = None  # backing out latched until (s)
        # escape_until_clear: the backing-out hold (None when not holding)
        self._hold: _Hold | None = None
        # this cycle's follow-branch heading (rad, robot frame; None outside the follow
        # zone), whether a person in the path paused the chair, the chair's odometry heading
        # (rad) and the safety checks' obstacle points, for the hold
        self._cycle_heading: float | None = None
        self._cycle_person = False
        self._theta_now = 0.0
        self._cycle_safety: np.ndarray = np.zeros((0, 2))
        # safety-stop notice: start of the current blocked episode, last blocked frame (s),
        # and whether this episode has been announced
        self._block_since: float | None = None
        self._last_blocked = -math.inf
        self._stop_said = False
        # obstacle memory for the safety checks: points (odometry frame) and when seen (s)
        self._mem = np.zeros((0, 2))
        self._mem_t = np.zeros(0)

    # ---------------------------------------------------------------- helpers
    @property
    def expand(self) -> float:
        if self.p.expansion == "half_width":
            return self.footprint.width / 2 + self.p.radius_margin
        return self.footprint.radius

    def _raise(self, kind: EventKind, cond: bool, time: float, msg: str, out: list) -> None:
        """Edge-triggered events: raise once when ``cond`` becomes true."""
        if cond and kind not in self._active:
            self._active.add(kind)
            out.append(Event(time, kind, msg))
        elif not cond:
            self._active.discard(kind)

    def _with_memory(self, frame: SensorFrame, points: np.ndarray) -> np.ndarray:
        """The safety checks' obstacles: this frame's points plus those seen within the
        last ``memory_s`` within ``memory_radius`` of the chair (kept in the odometry frame,
        one per 5 cm cell, brought back into the robot frame). A door jamb beside the axle
        drops out of both lidars' views while the chair turns past it; the swept check must
        still see it. Off (``memory_s`` = 0) or without odometry: the points unchanged."""
        p = self.p
        if p.memory_s <= 0 or frame.odometry is None:
            return points
        pose = frame.odometry.pose
        t = frame.time
        near = (
            points[np.hypot(points[:, 0], points[:, 1]) <= p.memory_radius]
            if len(points)
            else points
        )
        now = pose.transform_points(near) if len(near) else np.zeros((0, 2))
        keep = self._mem_t >= t - p.memory_s
        mem = np.concatenate([self._mem[keep], now])
        mt = np.concatenate([self._mem_t[keep], np.full(len(now), t)])
        if len(mem):
            # one point per 5 cm cell, the latest (np.unique keeps the first: newest first)
            order = np.argsort(-mt, kind="stable")
            mem, mt = mem[order], mt[order]
            ij = np.floor(mem / 0.05).astype(np.int64)
            _, first = np.unique((ij[:, 0] << 32) + (ij[:, 1] & 0xFFFFFFFF), return_index=True)
            mem, mt = mem[first], mt[first]
        self._mem, self._mem_t = mem, mt
        old = mt < t
        if not old.any():
            return points
        back = pose.inverse_transform_points(mem[old])
        back = back[np.hypot(back[:, 0], back[:, 1]) <= p.memory_radius]
        return np.concatenate([points, back]) if len(back) else points

    def _stop_notice(self, blocked: bool, time: float, events: list, now: bool = False) -> None:
        """COLLISION_STOP to the dialog ("stop and say so"), debounced: said when the chair
        has been held by the safety check for ``stop_notice_s`` (at once for a contact,
        ``now``), and not again until nothing held it for ``stop_rearm_s``. Brief holds
        at door jambs (the swept check zeroing the speed for a frame or two) stay silent;
        with both at 0 every new stop is said, as before."""
        p = self.p
        if blocked:
            if self._block_since is None or time - self._last_blocked > 0.25:
                self._block_since = time  # a new episode (gaps under 0.25 s join episodes)
            self._last_blocked = time
            if not self._stop_said and (now or time - self._block_since >= p.stop_notice_s):
                self._stop_said = True
                events.append(
                    Event(time, EventKind.COLLISION_STOP, "I stopped: something is too close to me")
                )
        elif self._stop_said and time - self._last_blocked >= max(p.stop_rearm_s, 1e-9):
            self._stop_said = False
            self._block_since = None

    def _rect_distance(self, local: np.ndarray) -> np.ndarray:
        """Distance (m) of robot-frame points (…×2) to the footprint rectangle (0 inside)."""
        fp = self.footprint
        front, back, half = fp.center_x + fp.length / 2, fp.center_x - fp.length / 2, fp.width / 2
        dx = np.maximum(np.maximum(back - local[..., 0], local[..., 0] - front), 0.0)
        dy = np.maximum(np.abs(local[..., 1]) - half, 0.0)
        return np.hypot(dx, dy)

    def footprint_hit(self, points: np.ndarray) -> bool:
        """Any obstacle point inside the footprint rectangle (contact: stop whatever the
        command)."""
        if len(points) == 0:
            return False
        return bool((self._rect_distance(points) <= 1e-9).any())

    def swept_clearance(self, points: np.ndarray, v: float, w: float, horizon: float) -> float:
        """How far (m of travel, or rad of turn when v = 0) the chair can move along the arc
        of (v, w) before an obstacle point comes within ``footprint_margin`` of the footprint;
        ``horizon`` when nothing does. When something is already closer than the margin
        (a door frame, a wall alongside) the limit becomes that distance less 2 cm (range
        noise), so motions that keep the distance (driving along the wall) or increase it
        stay possible and the chair never locks itself in."""
        m = self.p.footprint_margin
        if len(points) == 0 or horizon <= 0:
            return horizon
        r_max = self.footprint.radius + m + (horizon if abs(v) > 1e-6 else 0.0)
        pts = points[np.hypot(points[:, 0], points[:, 1]) <= r_max]
        if len(pts) == 0:
            return horizon
        rotate = abs(v) <= 1e-6
        step = 0.05
        if not rotate and abs(w) > 1e-9:
            # sample so that consecutive poses differ by <= 5 cm AND <= 0.05 rad: a slow
            # forward creep with a fast turn (v 0.005, w 1) is mostly rotation, and one 5 cm
            # step of that arc is 10 rad of turn (the check skipped the corner's swing and
            # the chair turned its front corner into a wall: the RV_max 2.0 wedging)
            step = min(step, 0.05 * abs(v) / abs(w))
        k = max(1, min(400, int(math.ceil(horizon / step))))
        s = np.minimum(horizon * np.arange(1, k + 1) / k, horizon)  # travel (m) or turn (rad)
        if rotate:
            th = math.copysign(1.0, w) * s
            x = np.zeros(k)
            y = np.zeros(k)
        else:
            kappa = w / v
            th = kappa * s * math.copysign(1.0, v)
            sv = math.copysign(1.0, v) * s
            if abs(kappa) < 1e-6:
                x, y = sv, np.zeros(k)
            else:
                x = np.sin(th) / kappa
                y = (1.0 - np.cos(th)) / kappa
        c, sn = np.cos(th), np.sin(th)
        dx = pts[None, :, 0] - x[:, None]
        dy = pts[None, :, 1] - y[:, None]
        local = np.stack(
            [c[:, None] * dx + sn[:, None] * dy, -sn[:, None] * dx + c[:, None] * dy], -1
        )
        d0 = self._rect_distance(pts)
        dk = self._rect_distance(local)
        closest = float(d0.min())
        # already closer than the margin (driving along a wall): the limit is what the chair
        # has now, less a tolerance for range noise, so it can always drive on or away
        limit = m if closest >= m else max(0.0, closest - 0.02)
        bad = ((dk < limit) | (dk <= 0.0)).any(axis=1)  # never into the footprint
        if not bad.any():
            return horizon
        first = int(np.argmax(bad))
        return float(s[first - 1]) if first > 0 else 0.0

    def stop_horizon(self, v: float, w: float, v_now: float = 0.0, w_now: float = 0.0) -> float:
        """How far (m of travel; rad of turn when v = 0) the swept check must look for the
        command (v, w) with the chair now at (``v_now``, ``w_now``): the stopping distance
        from the larger speed at ``max_decel`` after ``latency_s``, plus 5 cm; for an arc,
        at least the travel over which the turn stops at ``max_rot_decel`` (with a fast turn
        and a slow creep the rotation, not the travel, decides how far the corners swing)."""
        p = self.p
        lat = p.latency_s
        turn = max(abs(w), abs(w_now))
        rot = _stop_distance(turn, p.max_rot_decel, lat) + 0.05
        if abs(v) <= 1e-6:
            return rot
        horizon = _stop_distance(max(abs(v), abs(v_now)), p.max_decel, lat) + 0.05
        kappa = abs(w) / abs(v)
        return max(horizon, rot / kappa) if kappa > 1e-6 else horizon

    def radius_hit(self, points: np.ndarray) -> bool:
        """Any obstacle point within the footprint radius + radius_margin (turn-in-place check)."""
        if len(points) == 0:
            return False
        r = self.footprint.radius + self.p.radius_margin
        return bool((np.hypot(points[:, 0], points[:, 1]) <= r).any())

    def side_gap(self, points: np.ndarray) -> float:
        """Closest lateral gap (m) between the chair's sides and points alongside it (from
        its back to half a metre ahead of its front, outside the chair's width: a point
        straight ahead is not a side gap but R_DO's and the footprint check's business; it
        used to make the gap 0 and stop the chair for good in front of a door jamb)."""
        fp = self.footprint
        front = fp.center_x + fp.length / 2 + 0.5
        back = fp.center_x - fp.length / 2
        if len(points):
            beside = (points[:, 0] >= back) & (points[:, 0] <= front)
            beside &= np.abs(points[:, 1]) > fp.width / 2
            side = points[beside]
        else:
            side = points
        if len(side) == 0:
            return math.inf
        return float((np.abs(side[:, 1]) - fp.width / 2).min())

    def sight_clearance(self, points: np.ndarray, gx: float, gy: float) -> float:
        """Smallest distance (m) of an obstacle point to the line of sight from the chair's
        axle to the guide at (gx, gy) (robot frame), over the part of it more than 0.5 m
        from the guide (the guide's own legs and what it walks past are left out);
        inf when nothing is near."""
        d = math.hypot(gx, gy)
        if len(points) == 0 or d < 1e-6:
            return math.inf
        u = np.array([gx, gy]) / d
        along = points @ u
        sel = (along > 0.0) & (along < d - 0.5)
        if not sel.any():
            return math.inf
        perp = np.abs(points[sel, 0] * u[1] - points[sel, 1] * u[0])
        return float(perp.min())

    def person_in_path(self, tracking: TrackingResult, heading: float) -> bool:
        fp = self.footprint
        c, s = math.cos(heading), math.sin(heading)
        for person in tracking.people:
            if person.is_guide or (tracking.guide is not None and person.id == tracking.guide.id):
                continue
            along = c * person.x + s * person.y
            lateral = -s * person.x + c * person.y
            reach = fp.center_x + fp.length / 2 + self.p.person_box_length
            if 0.0 <= along <= reach and abs(lateral) <= fp.width / 2:
                return True
        return False

    def _look_point(self, frame: SensorFrame, guide) -> tuple[float, float] | None:
        """``look_after_s`` (tenth pass, option): (distance m, bearing rad, robot frame) of
        the place where the guide was last seen (its estimate in the last frame it took an
        observation, kept in the odometry frame) while the guide has been unseen for more
        than ``look_after_s`` s, its estimate lies inside the intermediate zone (where the
        thesis' chair only turns to face it) and that place is more than ``look_standoff`` m
        away; else None. The guide that turned round a door jamb is hidden behind the wall
        while its estimate stands at the jamb 1-2 m away: the chair goes to the door and
        looks instead of turning in place until the guide is lost."""
        p = self.p
        if p.look_after_s <= 0 or frame.odometry is None:
            return None
        pose = frame.odometry.pose
        if guide.unseen_s <= 0.0:
            self._seen = (guide.id, pose.transform_points(np.array([[guide.x, guide.y]]))[0])
            return None
        if self._seen is None or self._seen[0] != guide.id:
            return None
        if guide.unseen_s <= p.look_after_s or guide.distance >= p.intermediate_zone:
            return None
        local = pose.inverse_transform_points(self._seen[1][None, :])[0]
        dist = float(np.hypot(*local))
        if dist <= p.look_standoff:
            return None
        return dist, math.atan2(float(local[1]), float(local[0]))

    def _target_bearing(self, frame: SensorFrame, guide) -> float:
        """Bearing (rad, robot frame) of the point the chair steers for: the guide itself
        (``goal = "guide"``, thesis) or, with ``goal = "trail"``, the first point of the
        guide's recent path (kept in the odometry frame every ``trail_spacing`` m) that lies
        at least ``trail_lookahead`` m away, so the chair goes through doors and around
        corners where the guide went instead of cutting toward the guide."""
        p = self.p
        bearing = guide.bearing
        if p.goal != "trail" or frame.odometry is None:
            return bearing
        pose = frame.odometry.pose
        if guide.id != self._trail_guide:
            self.trail, self._trail_guide = [], guide.id
        gw = pose.transform_points(np.array([[guide.x, guide.y]]))[0]
        if self.trail and math.hypot(gw[0] - self.trail[-1][0], gw[1] - self.trail[-1][1]) > 1.0:
            self.trail = []  # the estimate jumped (a new lock or re-association): start over
        if not self.trail or math.hypot(gw[0] - self.trail[-1][0], gw[1] - self.trail[-1][1]) > (
            p.trail_spacing
        ):
            self.trail.append((float(gw[0]), float(gw[1])))
        local = pose.inverse_transform_points(np.asarray(self.trail))
        dist = np.hypot(local[:, 0], local[:, 1])
        # drop the points the chair has reached (or passed: behind its axle and near)
        reached = (dist < 0.6) | ((local[:, 0] < 0.0) & (dist < 1.5))
        last = int(np.flatnonzero(reached)[-1]) + 1 if reached.any() else 0
        if last:
            self.trail = self.trail[last:]
            local, dist = local[last:], dist[last:]
        if len(self.trail) > 400:  # bound the memory; a straight guide leaves few points
            self.trail = self.trail[-400:]
            local, dist = local[-400:], dist[-400:]
        far = np.flatnonzero(dist >= min(p.trail_lookahead, guide.distance))
        if far.size == 0:
            return bearing
        tx, ty = local[int(far[0])]
        return math.atan2(ty, tx)

    # ---------------------------------------------------------------- control
    def command(self, frame: SensorFrame, tracking: TrackingResult) -> ControlOutput:
        """One control cycle: the velocity command for ``frame`` and the events to say
        (module docstring, steps 1-10)."""
        self._cycle_heading = None
        self._cycle_person = False
        self._theta_now = frame.odometry.pose.theta if frame.odometry is not None else 0.0
        out = self._command(frame, tracking)
        if self._hold is not None:
            out = self._held(frame, out)
        return out

    def _command(self, frame: SensorFrame, tracking: TrackingResult) -> ControlOutput:
        p = self.p
        t = frame.time
        events: list[Event] = []
        self._w_now = abs(frame.odometry.w) if frame.odometry is not None else 0.0
        if frame.scans:
            self.last_scan_time = t
        elif self.last_scan_time is None:
            self.last_scan_time = t
        stale = t - self.last_scan_time > p.scan_timeout_s
        self._raise(
            EventKind.SCAN_TIMEOUT, stale, t, "I stopped: no laser scan for a moment", events
        )
        if stale:
            return ControlOutput(VelocityCommand.stop("scan timeout"), tuple(events))

        scans: tuple[LaserScan, ...] = tracking.scans_without_guide or tuple(frame.scans)
        points = scan_points(scans)[0]
        if len(points):
            points = points[np.hypot(points[:, 0], points[:, 1]) <= p.lookahead + 1.5]

        hit = self.footprint_hit(points)
        safety = self._with_memory(frame, points)
        self._cycle_safety = safety
        if hit:
            self._stop_notice(True, t, events, now=True)
            return ControlOutput(VelocityCommand.stop("collision stop"), tuple(events))

        guide = tracking.guide
        if guide is None:
            self._stop_notice(False, t, events)
            return ControlOutput(VelocityCommand.stop("no guide"), tuple(events))
        d = guide.distance
        bearing = guide.bearing
        look = self._look_point(frame, guide)
        if look is not None:
            d, bearing = look  # go to where the guide was last seen (look_after_s)
        if self._backing_until is not None:
            if t < self._backing_until and self._can_back_out(safety, self._v_now(frame)):
                return ControlOutput(
                    VelocityCommand(-p.escape_speed, 0.0, "backing out (held)"), tuple(events)
                )
            self._backing_until = None
        self._raise(EventKind.GUIDE_TOO_FAR, d > p.too_far, t, "Please slow down", events)
        hidden = p.hidden_prompt_s > 0 and guide.unseen_s >= p.hidden_prompt_s
        self._raise(EventKind.GUIDE_HIDDEN, hidden, t, "Please stay in view", events)
        target = self._target_bearing(frame, guide) if look is None else bearing
        # the guide's ground speed away from the chair (m/s; the tracker's velocity is
        # odometry compensated)
        v_guide = max(0.0, (guide.vx * guide.x + guide.vy * guide.y) / max(d, 1e-6))
        standoff, follow_from = p.standoff, p.intermediate_zone
        personal = p.personal_zone
        if look is not None:
            # nobody stands there: no zones, drive up to look_standoff of the place
            v_guide, standoff, follow_from, personal = 0.0, p.look_standoff, 0.0, 0.0
        if p.standoff_narrow > 0 and math.hypot(guide.vx, guide.vy) >= p.walking_speed:
            # a walking guide near a door frame or a corner: close up so the legs stay in
            # sight (the follow zone starts at the narrow standoff while the guide walks)
            follow_from = min(follow_from, p.standoff_narrow)
            if self.sight_clearance(points, guide.x, guide.y) < p.narrow_clearance:
                standoff = p.standoff_narrow
        if p.unseen_sigma > 0 and guide.sigma > p.unseen_sigma:
            # the guide's estimate is a prediction (its particles spread: no observation for
            # a few scans; a guide who turned through a door): it is a place to go and look,
            # not a person standing there, so drive on to unseen_standoff of it instead of
            # stopping in the intermediate zone (the chair stood 1.5 m short of the door the
            # guide had gone through, turned to face nobody, and lost it: seventh pass)
            follow_from = min(follow_from, p.unseen_standoff)
            standoff = min(standoff, p.unseen_standoff)

        if d < personal:
            return self._safe(frame, safety, 0.0, 0.0, "personal zone", events)
        if d < follow_from:
            if abs(bearing) < math.radians(p.face_deadband_deg):
                return self._safe(frame, safety, 0.0, 0.0, "facing guide", events)
            if self.radius_hit(points):
                return self._safe(frame, safety, 0.0, 0.0, "no room to turn", events)
            return self._safe(frame, safety, 0.0, self._rv(bearing), "rotate", events)

        goal = p.lookahead * np.array([math.cos(target), math.sin(target)])
        n = len(self.angles)
        centre = int(round((bearing + math.pi) / math.radians(p.bucket_deg))) % n
        idx = (centre + np.arange(-self._half, self._half + 1)) % n
        angles = self.angles[idx]
        k = p.smoothing_buckets
        dcf, _score, avg = bucket_scores(
            points, goal, angles, self.expand, p.lookahead, k, circular=False
        )
        diff = np.angle(np.exp(1j * (angles - bearing)))
        away = np.abs(diff) > math.radians(p.max_away_deg)
        dcf_avg = moving_average(dcf, k, circular=False)
        avg = np.where(away, -np.inf, avg)
        best = int(np.argmax(avg))
        if p.prefer_open and dcf[best] < 0.95 * min(p.lookahead, d):
            # the moving average can peak between two openings, on a bucket whose own ray
            # is blocked (a door seen at an angle: the chair drove at the jamb and stuck);
            # take the best average among the buckets whose own ray is open, if any
            open_ = np.isfinite(avg) & (dcf >= 0.95 * min(p.lookahead, d))
            if open_.any():
                best = int(np.argmax(np.where(open_, avg, -np.inf)))
        no_path = not np.isfinite(avg[best]) or dcf_avg[best] <= 0.05
        self._raise(EventKind.NO_PATH, no_path, t, "I cannot find a way to follow you", events)
        if no_path:
            self._cycle_heading = bearing  # no free bucket: the turn that matters is to the guide
            odo = frame.odometry
            v_now = abs(odo.v) if odo is not None else 0.0
            near = len(points) and float(self._rect_distance(points).min()) < 2 * p.footprint_margin
            if p.escape_speed > 0 and near and self._can_back_out(safety, v_now):
                # nose against a wall with no way toward the guide: back out to open one
                return self._back_out(t, events)
            return self._safe(frame, safety, 0.0, 0.0, "no path", events)
        heading = float(angles[best])
        if self.person_in_path(tracking, heading):
            self._cycle_person = True
            return self._safe(frame, safety, 0.0, 0.0, "person in path", events)
        self._cycle_heading = heading

        rv = self._rv(heading)
        aim = target if p.goal == "trail" else bearing
        r_ad = max(0.0, 1.0 - abs(aim) / math.radians(p.bias_deg))
        r_do = min(float(dcf_avg[best]) / p.lookahead, 1.0)
        # (side_gap_floor: a jamb at the chair's edge just ahead no longer zeroes the speed;
        # the swept footprint check decides whether the chair fits)
        r_so = min(max(self.side_gap(points) / p.side_gap_ref, p.side_gap_floor), 1.0)
        r_gap = min(max((d - standoff) / p.standoff_ramp, 0.0), 1.0)
        if p.speed_match:
            # keep pace: the guide's speed away from the chair plus a proportional term
            # that closes the gap to the standoff (no ramp-down to zero at the standoff)
            v_match = v_guide + p.speed_gain * (d - standoff)
            if p.ratio_cap:
                # seed 001 Eqs. 3-6 as a speed limit: the ratios scale TV_max (as in the
                # paper), the matched speed is taken when it is below that limit
                tv = min(max(v_match, 0.0), r_so * r_do * r_ad * p.max_trans_vel)
            else:
                tv = r_so * r_do * r_ad * min(max(v_match, 0.0), p.max_trans_vel)
        else:
            tv = r_so * r_do * r_ad * r_gap * p.max_trans_vel
        self.last_debug = {
            "heading": heading,
            "target": target,
            "r_ad": r_ad,
            "r_do": r_do,
            "r_so": r_so,
            "r_gap": r_gap,
            "standoff": standoff,
            "v_guide": v_guide,
        }
        follow = "follow" if look is None else "look"
        if abs(heading) > math.radians(p.turn_in_place_deg):
            if not self.radius_hit(points):
                return self._safe(frame, safety, 0.0, rv, "turn in place", events)
            return self._safe(frame, safety, tv, rv, f"{follow} (no room to turn)", events)
        return self._safe(frame, safety, tv, rv, follow, events)

    def _safe(
        self,
        frame: SensorFrame,
        points: np.ndarray,
        v: float,
        w: float,
        reason: str,
        events: list[Event],
    ) -> ControlOutput:
        """The footprint check of every cycle: the chair must be able to stop (at
        ``max_decel``, after ``latency_s``) before the footprint, swept along the arc of the
        command, comes within ``footprint_margin`` of an obstacle. The speed is capped to
        what the free arc allows; when the wanted motion is not possible at all the chair
        stops and COLLISION_STOP goes to the dialog (once per episode)."""
        p = self.p
        t = frame.time
        odo = frame.odometry
        v_now = abs(odo.v) if odo is not None else 0.0
        w_now = abs(odo.w) if odo is not None else 0.0
        blocked = False
        if abs(v) > 1e-6:
            lat = p.latency_s
            kappa = abs(w) / abs(v)
            horizon = self.stop_horizon(v, w, v_now, w_now)
            free = self.swept_clearance(points, v, w, horizon)
            if free < horizon:
                # scale v and w together (same arc) so that both stop within the free arc
                f = _stop_cap(max(0.0, free - 0.05), p.max_decel, lat) / abs(v)
                if kappa > 1e-6:
                    room_rot = max(0.0, free * kappa - 0.05)
                    f = min(f, _stop_cap(room_rot, p.max_rot_decel, lat) / abs(w))
                f = min(1.0, f)
                if f * abs(v) < 0.05 and f * abs(w) < 0.05:
                    v_want, w_want = v, w
                    blocked = True
                    v = w = 0.0
                    if p.turn_when_blocked and abs(w_want) > 1e-6 and v_want > 0:
                        # forward is blocked (a corner at a wall) but the chair wants to
                        # turn: turn in place toward the heading when the footprint swept
                        # over that turn is clear (the exact form of the thesis' radius
                        # check); backing out and driving at the wall again was a livelock
                        turn = max(abs(w_want), w_now)
                        need = _stop_distance(turn, p.max_rot_decel, lat) + 0.05
                        if self.swept_clearance(points, 0.0, w_want, need) >= need:
                            w, blocked, reason = w_want, False, f"{reason} (turn, front blocked)"
                else:
                    v, w = v * f, w * f
        if abs(w) > 1e-6 and abs(v) <= 1e-6:
            horizon = self.stop_horizon(0.0, w, v_now, w_now)
            if self.swept_clearance(points, 0.0, w, horizon) < horizon:
                blocked = True
                w = 0.0
        self._stop_notice(blocked and v == 0.0 and w == 0.0, t, events)
        if blocked and v == 0.0 and w == 0.0:
            if p.escape_speed > 0 and self._can_back_out(points, v_now):
                # wedged (a turn in place would swing a corner into the wall, forward is
                # blocked): back out slowly along a swept-free straight line
                return self._back_out(t, events)
            return ControlOutput(VelocityCommand.stop("collision stop"), tuple(events))
        if blocked:
            reason = f"{reason} (slowed)"
        return ControlOutput(VelocityCommand(v, w, reason), tuple(events))

    @staticmethod
    def _v_now(frame: SensorFrame) -> float:
        """|odometry speed| of ``frame`` (m/s; 0 without odometry)."""
        return abs(frame.odometry.v) if frame.odometry is not None else 0.0

    def _back_out(self, t: float, events: list[Event]) -> ControlOutput:
        """Back straight out at ``escape_speed``. With ``escape_hold`` > 0 the backing is
        held: for ``escape_hold / escape_speed`` s from ``t`` (s) while the rear stays clear
        (checked again every cycle in :meth:`command`), or, with ``escape_until_clear``,
        by :meth:`_held` until the turn or the forward way is clear (at most that long).
        With ``escape_until_clear`` a back-out in the follow zone starts the hold, or, while
        it is backing, makes this cycle's (blocked) heading the one to face."""
        p = self.p
        if p.escape_hold > 0 and p.escape_until_clear:
            heading = self._cycle_heading
            if heading is not None:
                target = wrap_angle(self._theta_now + heading)
                if self._hold is None:
                    until = t + p.escape_hold / p.escape_speed
                    self._hold = _Hold("back", until, until, target)
                elif self._hold.phase == "back":
                    self._hold.target = target
        elif p.escape_hold > 0 and self._backing_until is None:
            self._backing_until = t + p.escape_hold / p.escape_speed
        return ControlOutput(VelocityCommand(-p.escape_speed, 0.0, "backing out"), tuple(events))

    def turn_clear(self, points: np.ndarray, heading: float) -> bool:
        """Whether the footprint swept over the turn in place toward ``heading`` (rad,
        robot frame; at most a quarter turn of it) stays beyond ``footprint_margin`` of
        every point (the swept-turn check of ``turn_when_blocked``, over the whole turn
        instead of the stopping distance). Headings within ``face_deadband_deg`` need no
        turn: False."""
        a = abs(heading)
        if a <= math.radians(self.p.face_deadband_deg):
            return False
        a = min(a, math.pi / 2)
        return self.swept_clearance(points, 0.0, math.copysign(1.0, heading), a) >= a - 1e-9

    def forward_clear(
        self,
        points: np.ndarray,
        out: ControlOutput,
        heading: float,
        want: float,
        v_now: float = 0.0,
    ) -> bool:
        """Whether ``out`` is a plain forward follow (reason "follow": within
        ``turn_in_place_deg`` of its ``heading``, not cut by the swept check) toward
        ``want`` (rad, robot frame: ``heading`` within ``turn_in_place_deg`` of it) whose
        arc is swept clear over the stopping distance plus ``escape_distance`` (m), not only
        over the stopping distance of a slow creep. A creep toward the wall 5 cm beyond its
        stopping distance, or the other of two headings the buckets alternate between,
        is not a clear way (procedural 16)."""
        c = out.command
        if c.v <= 0.0 or c.reason != "follow":
            return False
        if abs(wrap_angle(heading - want)) > math.radians(self.p.turn_in_place_deg):
            return False
        horizon = self.stop_horizon(c.v, c.w, v_now, self._w_now) + self.p.escape_distance
        return self.swept_clearance(points, c.v, c.w, horizon) >= horizon - 1e-9

    def _held(self, frame: SensorFrame, out: ControlOutput) -> ControlOutput:
        """The backing-out hold of ``escape_until_clear`` applied to this cycle's command
        ``out`` (hysteresis instead of re-deciding every cycle: procedural 16 alternated
        backing out, creeping at the wall and stopping about 200 times in 9 s).

        The hold faces a fixed heading (odometry frame): the follow heading of the latest
        cycle whose own command was a back-out (the blocked one; the buckets may alternate
        between two headings meanwhile). Phase "back": keep backing at ``escape_speed``
        until the turn in place toward it is clear (:meth:`turn_clear`; then phase "turn")
        or the forward way toward it is (:meth:`forward_clear`), for at most
        ``escape_hold / escape_speed`` s from the first back-out; the hold ends at once when
        the swept rear is not clear. Phase "turn": turn in place (the swept check of every
        cycle, :meth:`_safe`) through the part of the turn that was checked clear (at most a
        quarter turn, fixed when the phase starts), until within ``face_deadband_deg``, the
        forward way is clear, or the turn's time is up; a turn cut by the swept check backs
        out again within the same time limit (the hold always ends). The thesis' turn in
        place (nothing within the radius) ends the hold. A person in the path pauses the
        chair (the hold stays, its time runs); outside the follow zone (personal and
        intermediate zones, no guide, contact, scan timeout) the hold ends; in both cases
        ``out`` stands."""
        p = self.p
        hold = self._hold
        assert hold is not None
        if self._cycle_person:
            return out
        t = frame.time
        heading = self._cycle_heading
        if heading is None or t >= hold.until or out.command.reason == "turn in place":
            self._hold = None
            return out
        v_now = self._v_now(frame)
        safety = self._cycle_safety
        want = wrap_angle(hold.target - self._theta_now)  # the heading to face, robot frame
        if self.forward_clear(safety, out, heading, want, v_now):
            self._hold = None
            return out
        events = list(out.events)
        if hold.phase == "back":
            # (the held back-out commands no turn: a residual or noisy odometry turn rate
            # is swept along, not a reason to end the hold; proc16 ended it ~40 times so)
            w_odo = frame.odometry.w if frame.odometry is not None else 0.0
            if not self._can_back_out(safety, v_now, w_odo):
                self._hold = None
                return out
            if not self.turn_clear(safety, want):
                return ControlOutput(
                    VelocityCommand(-p.escape_speed, 0.0, "backing out (held)"), tuple(events)
                )
            want = math.copysign(min(abs(want), math.pi / 2), want)
            turn_s = abs(want) / max(abs(self._rv(want)), 1e-3)
            hold.phase, hold.until = "turn", t + turn_s + 1.0
            hold.target = wrap_angle(self._theta_now + want)
        if abs(want) <= math.radians(p.face_deadband_deg):
            self._hold = None
            return out
        turned = self._safe(frame, safety, 0.0, self._rv(want), "turn (after backing out)", [])
        if turned.command.v < 0.0:
            # the turn was cut (something new within the swept turn) and the chair backs out:
            # back to backing, within the hold's first time limit (no endless back-and-turn)
            hold.phase, hold.until = "back", hold.back_until
        return ControlOutput(turned.command, tuple(events) + turned.events)

    def _can_back_out(self, points: np.ndarray, v_now: float, w_arc: float | None = None) -> bool:
        """Whether backing straight out at ``escape_speed`` is clear: the footprint swept
        backwards over the braking distance plus ``escape_distance`` stays beyond the margin
        (the rear lidar sees behind the chair). While the chair turns (odometry above
        0.05 rad/s) a straight sweep is not the motion it gets: refused, unless ``w_arc``
        (rad/s, signed: the odometry's turn rate while a held back-out commands none) is
        given, and then the sweep along the arc of that turn must be clear as well (the
        real path lies between the straight line and that arc as the turn decays)."""
        p = self.p
        speed = max(p.escape_speed, v_now)
        need = speed * speed / (2 * p.max_decel) + speed * p.latency_s + p.escape_distance
        if self._w_now > 0.05:
            if w_arc is None:
                return False  # still turning: a straight sweep would not be the motion we get
            if self.swept_clearance(points, -p.escape_speed, w_arc, need) < need - 1e-9:
                return False
        return self.swept_clearance(points, -p.escape_speed, 0.0, need) >= need - 1e-9

    def _rv(self, angle: float) -> float:
        q = math.pi / 4
        return min(max(angle, -q), q) / (math.pi / 2) * self.p.max_rot_vel


@dataclass
class _Hold:
    """The backing-out hold of ``escape_until_clear``: its phase ("back": backing out,
    "turn": turning in place toward the heading afterwards), when the phase ends at the
    latest and when the backing does (s, frame time; ``back_until`` is fixed when the hold
    starts), and the heading to face (rad, odometry frame)."""

    phase: str
    until: float
    back_until: float
    target: float


def _stop_distance(speed: float, decel: float, latency: float) -> float:
    """Travel (m, or rad for a turn) until stopped from ``speed`` after ``latency`` s at
    ``decel``."""
    return speed * speed / (2 * decel) + speed * latency


def _stop_cap(room: float, decel: float, latency: float) -> float:
    """The largest speed whose :func:`_stop_distance` fits in ``room``."""
    return -decel * latency + math.sqrt((decel * latency) ** 2 + 2 * decel * room)


class FollowingPlugin:
    """The default ``tourguide.following`` plug-in."""

    def __init__(self, config: dict[str, Any]) -> None:
        self.params = FollowingParams.from_config(config)
        self.follower = Follower(self.params)
        #: (frame time s, wall ms, command reason) of every call, for the benchmarks
        self.log: list[tuple[float, float, str]] = []
        #: the thread's CPU ms of every call (same order as ``log``)
        self.cpu_ms: list[float] = []

    @hookimpl
    def tourguide_session_start(self, config, clock, rng, body) -> None:
        self.params = FollowingParams.from_config(config)
        footprint = getattr(body, "footprint", None) if body is not None else None
        self.follower = Follower(self.params, footprint)
        self.log = []
        self.cpu_ms = []

    @hookimpl
    def tourguide_following_command(
        self, frame: SensorFrame, tracking: TrackingResult
    ) -> ControlOutput:
        t0, c0 = time.perf_counter(), time.thread_time()
        out = self.follower.command(frame, tracking)
        self.log.append((frame.time, (time.perf_counter() - t0) * 1e3, out.command.reason))
        self.cpu_ms.append((time.thread_time() - c0) * 1e3)
        return out


def make_plugin(config: dict[str, Any]) -> FollowingPlugin:
    """Factory named in DEFAULT_PLUGINS."""
    return FollowingPlugin(config)
