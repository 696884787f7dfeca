"""Waypoint following with the follower's obstacle-avoiding bucket controller.

The follower (``tourguide.plugins.following``, thesis §5.2.1) drives toward a goal point
2 m along the guide's bearing; here the goal point is the *lookahead point* on the planned
path (robot frame). Reused from the follower, unchanged: the 2.5° buckets and their
collision-free distances with obstacles expanded by half the chair's width
(``bucket_scores``), the 90° rule (no bucket more than 90° from the target is chosen), the
footprint stop, the side-gap and person-in-path checks. Different from the follower: the
rotational velocity is proportional to the chosen heading (gain ``turn_gain``, rad/s per
rad, instead of the π/4 clamp, which steers too softly to hold a path through 1.1 m doors),
and the chair turns in place only when the footprint, rotated by up to 30° toward the turn,
stays clear of every return (a finer check than the follower's radius circle).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ...robot.messages import TrackingResult, VelocityCommand
from ..following import Follower, bucket_scores

__all__ = ["DriveParams", "DriveResult", "drive_toward", "swept_limit"]


@dataclass(frozen=True)
class DriveParams:
    """Waypoint-following parameters (m, m/s, rad/s, deg)."""

    max_trans_vel: float = 0.7
    max_rot_vel: float = 0.8
    turn_gain: float = 1.5
    lookahead: float = 2.0
    turn_in_place_deg: float = 50.0
    bias_deg: float = 75.0
    side_gap_ref: float = 0.4
    min_side_factor: float = 0.25
    slowdown_distance: float = 1.2
    min_trans_vel: float = 0.08


@dataclass(frozen=True)
class DriveResult:
    """The command and why: ``status`` is "drive", "turn", "blocked" (no free bucket),
    "person" (someone in the way) or "collision" (a return inside the footprint margin)."""

    command: VelocityCommand
    status: str
    heading: float = 0.0


def rotation_clear(follower: Follower, points: np.ndarray, direction: float) -> bool:
    """Whether the footprint rotated about the axle by 10°, 20°, 30° toward ``direction``
    (sign of the turn) stays clear of ``points`` (robot frame)."""
    if len(points) == 0:
        return True
    near = points[np.hypot(points[:, 0], points[:, 1]) <= follower.footprint.radius + 0.1]
    if len(near) == 0:
        return True
    for deg in (10.0, 20.0, 30.0):
        a = math.copysign(math.radians(deg), direction)
        c, s = math.cos(a), math.sin(a)
        # points in the frame of the rotated chair: R(-a) p
        local = np.column_stack([c * near[:, 0] + s * near[:, 1], -s * near[:, 0] + c * near[:, 1]])
        if follower.footprint_hit(local):
            return False
    return True


def drive_toward(
    follower: Follower,
    params: DriveParams,
    points: np.ndarray,
    target: np.ndarray,
    tracking: TrackingResult | None,
    distance_to_goal: float,
) -> DriveResult:
    """One control step toward ``target`` (x, y, m, robot frame) among obstacle ``points``
    (N×2, robot frame); ``distance_to_goal`` (m) slows the chair near the final goal."""
    p = params
    if follower.footprint_hit(points):
        return _escape(follower, params, points, target)
    bearing = math.atan2(float(target[1]), float(target[0]))
    goal = p.lookahead * np.array([math.cos(bearing), math.sin(bearing)])
    dist_t = float(np.hypot(*target))
    if dist_t < p.lookahead:
        goal = np.asarray(target, dtype=float)
    k = follower.p.smoothing_buckets
    dcf, _score, avg = bucket_scores(points, goal, follower.angles, follower.expand, p.lookahead, k)
    diff = np.angle(np.exp(1j * (follower.angles - bearing)))
    away = np.abs(diff) > math.radians(follower.p.max_away_deg)
    if k:
        pad = np.concatenate([dcf[-k:], dcf, dcf[:k]])
        dcf_avg = np.convolve(pad, np.ones(2 * k + 1) / (2 * k + 1), mode="valid")
    else:
        dcf_avg = dcf
    avg = np.where(away, -np.inf, avg)
    best = int(np.argmax(avg))
    if not np.isfinite(avg[best]) or dcf_avg[best] <= 0.05:
        if abs(bearing) > math.radians(p.turn_in_place_deg) and rotation_clear(
            follower, points, bearing
        ):
            w = math.copysign(p.max_rot_vel * 0.6, bearing)
            return DriveResult(VelocityCommand(0.0, w, "turn to path"), "turn", bearing)
        return DriveResult(VelocityCommand.stop("no free way"), "blocked", bearing)
    heading = float(follower.angles[best])
    if tracking is not None and follower.person_in_path(tracking, heading):
        return DriveResult(VelocityCommand.stop("person in path"), "person", heading)
    w = max(-p.max_rot_vel, min(p.max_rot_vel, p.turn_gain * heading))
    if abs(bearing) > math.radians(p.turn_in_place_deg):
        if rotation_clear(follower, points, bearing):
            w = math.copysign(max(abs(w), 0.3), bearing)
            return DriveResult(VelocityCommand(0.0, w, "turn in place"), "turn", heading)
    r_ad = max(0.0, 1.0 - abs(heading) / math.radians(p.bias_deg))
    r_do = min(float(dcf_avg[best]) / p.lookahead, 1.0)
    gap = follower.side_gap(points)
    r_so = max(p.min_side_factor, min(gap / p.side_gap_ref, 1.0))
    r_goal = min(1.0, distance_to_goal / p.slowdown_distance)
    v = p.max_trans_vel * r_ad * r_do * r_so * r_goal
    if r_ad > 0 and r_do > 0.1:
        v = max(v, p.min_trans_vel)
    return DriveResult(VelocityCommand(v, w, "navigate"), "drive", heading)


#: speed factors tried, in order, by :func:`swept_limit` (same arc, slower)
_SWEPT_FACTORS = (1.0, 0.7, 0.5, 0.35, 0.25, 0.15)


def swept_limit(
    follower: Follower, points: np.ndarray, cmd: VelocityCommand, v_now: float, w_now: float
) -> VelocityCommand | None:
    """The swept-footprint check of the follower (its ``footprint_margin``, ``max_decel``,
    ``max_rot_decel``, ``latency_s``) applied to a navigation command: the fastest of
    ``cmd`` scaled by 1, 0.7, 0.5 … 0.15 along the same arc (v and w together) from which
    the chair, now moving at ``v_now`` m/s and turning at ``w_now`` rad/s, can stop before
    its footprint swept along the arc comes within the margin of a return in ``points``
    (robot frame, m). ``cmd`` itself when it is a stop or already clear; None when no
    factor is (the caller stops). The bucket controller picks a heading from clear
    *distances* alone; this check is what keeps a turning chair's front corner off a person
    standing at its nose."""
    if cmd.is_stop or len(points) == 0:
        return cmd
    for f in _SWEPT_FACTORS:
        v, w = cmd.v * f, cmd.w * f
        horizon = follower.stop_horizon(v, w, v_now, w_now)
        if follower.swept_clearance(points, v, w, horizon) >= horizon - 1e-9:
            if f == 1.0:
                return cmd
            return VelocityCommand(v, w, cmd.reason + " (swept)")
    return None


def footprint_clearance(follower: Follower, points: np.ndarray) -> float:
    """Smallest distance (m) from ``points`` (robot frame) to the footprint rectangle
    (0 for points inside it); inf without points."""
    if len(points) == 0:
        return math.inf
    fp = follower.footprint
    f, b, h = fp.center_x + fp.length / 2, fp.center_x - fp.length / 2, fp.width / 2
    dx = np.maximum(np.maximum(b - points[:, 0], points[:, 0] - f), 0.0)
    dy = np.maximum(np.abs(points[:, 1]) - h, 0.0)
    return float(np.hypot(dx, dy).min())


def _moved(points: np.ndarray, v: float, w: float, dt: float) -> np.ndarray:
    """``points`` (robot frame now) seen from the chair after driving (v, w) for ``dt``."""
    th = w * dt
    if abs(th) < 1e-9:
        dx, dy = v * dt, 0.0
    else:
        r = v / w
        dx, dy = r * math.sin(th), r * (1 - math.cos(th))
    c, s = math.cos(th), math.sin(th)
    q = points - np.array([dx, dy])
    return np.column_stack([c * q[:, 0] + s * q[:, 1], -s * q[:, 0] + c * q[:, 1]])


def _escape(
    follower: Follower, params: DriveParams, points: np.ndarray, target: np.ndarray
) -> DriveResult:
    """Something is within the footprint margin: only a slow move that does not bring any
    return closer to the footprint is allowed (creep along the path, back off, or turn);
    otherwise stop. This keeps a chair that brushed a wall from being stuck for good."""
    near = points[np.hypot(points[:, 0], points[:, 1]) < follower.footprint.radius + 0.5]
    c0 = footprint_clearance(follower, near)
    bearing = math.atan2(float(target[1]), float(target[0]))
    slow = 0.12
    options = [
        (slow, max(-0.3, min(0.3, bearing))),
        (slow, 0.0),
        (0.0, math.copysign(0.3, bearing)),
        (0.0, -math.copysign(0.3, bearing)),
        (-slow, 0.0),
    ]
    for v, w in options:
        c1 = min(footprint_clearance(follower, _moved(near, v, w, dt)) for dt in (0.1, 0.3))
        if c1 > c0 + 1e-3 or (c1 >= c0 - 1e-4 and c0 > 0.01):
            return DriveResult(VelocityCommand(v, w, "edge away"), "collision")
    return DriveResult(VelocityCommand.stop("collision stop"), "collision")
