"""Benchmarks of the tracker and the follower (registered with ``tourguide bench`` when the
simulator's ``sim/bench.py`` registries exist; callable directly until then).

- :func:`bag_clear_mot` (STANDALONE): CLEAR-MOT of both methods on the annotated leg-tracking
  bag (``../shared/data/tracking``), in guide mode (the followed person, the only annotated
  one) and in all-tracks mode (every other tracked person counts as a false positive).
- :func:`corridor_follow` (STANDALONE): a closed-loop run of tracker + follower in a small
  built-in L-shaped corridor with a walking guide (swinging legs) and a pedestrian, using a
  self-contained ray caster and unicycle kinematics (no dependency on ``tourguide.sim``):
  collisions, guide losses per km, tour time ratio, mean following distance, per-scan cost.
"""

from __future__ import annotations

import math
import time as _time
from dataclasses import dataclass

import numpy as np

from ...robot.body import Footprint
from ...robot.messages import (
    EventKind,
    LaserScan,
    Odometry,
    Pose2D,
    SensorFrame,
    VelocityCommand,
)
from ..following import Follower, FollowingParams
from .offline import default_bag_path, track_log
from .tracker import PeopleTracker, TrackingParams

__all__ = ["bag_clear_mot", "corridor_follow", "CorridorWorld", "cast_scan"]


def bag_clear_mot(quick: bool = False) -> dict[str, float]:
    """MOTA/MOTP on the annotated bag for ``thesis``, ``cv`` and ``best`` (defaults.toml);
    {} when the data is absent. Guide mode locks when the guide would say "I am in front of
    you" (``offline.DialogModel``: the first annotated scan, and after each loss once the
    annotated guide is back in the front region, 2 s after the prompt).
    ``quick`` scores the first 1500 scans only."""
    bag = default_bag_path()
    if bag is None:
        return {}
    from ...config import default_config

    out: dict[str, float] = {}
    methods = {
        "thesis": TrackingParams(method="thesis"),
        "cv": TrackingParams(method="cv"),
        # the shipped defaults (thesis filter + occlusion-aware guide track)
        "best": TrackingParams.from_config(default_config()),
    }
    for method, params in methods.items():
        for mode in ("guide", "all"):
            run = track_log(
                bag,
                "/scan_base2",
                params,
                mode,
                0,
                1500 if quick else None,
            )
            assert run.score is not None
            suffix = f"{method}" if mode == "guide" else f"{method}_all"
            out[f"mota_{suffix}"] = run.score.mota
            out[f"motp_m_{suffix}"] = run.score.motp
            out[f"id_switches_{suffix}"] = float(run.score.id_switches)
            if mode == "guide":
                out[f"guide_losses_{method}"] = float(run.guide_losses)
                ms = np.asarray(run.scan_ms)
                out[f"scan_ms_p50_{method}"] = float(np.median(ms))
    out["mota"] = max(out[f"mota_{m}"] for m in methods)
    out["motp_m"] = min(out[f"motp_m_{m}"] for m in methods)
    return out


# --------------------------------------------------------------------------- closed loop


def cast_scan(
    origin: np.ndarray,
    heading: float,
    walls: np.ndarray,
    circles: np.ndarray,
    beams: int = 1081,
    fov: float = math.radians(270.0),
    range_max: float = 30.0,
) -> np.ndarray:
    """Ranges (m) of a lidar at ``origin`` (world, m) facing ``heading`` (rad): ``walls`` K×4
    (x1, y1, x2, y2), ``circles`` C×3 (x, y, r), all in the world frame."""
    a = heading - fov / 2 + fov / (beams - 1) * np.arange(beams)
    d = np.column_stack([np.cos(a), np.sin(a)])
    r = np.full(beams, range_max)
    if len(walls):
        p1 = walls[:, :2] - origin
        e = walls[:, 2:] - walls[:, :2]
        denom = d[:, None, 0] * (-e[None, :, 1]) + d[:, None, 1] * e[None, :, 0]
        with np.errstate(divide="ignore", invalid="ignore"):
            t = (p1[None, :, 0] * (-e[None, :, 1]) + p1[None, :, 1] * e[None, :, 0]) / denom
            s = (d[:, None, 0] * p1[None, :, 1] - d[:, None, 1] * p1[None, :, 0]) / denom
        ok = (np.abs(denom) > 1e-12) & (t > 0) & (s >= 0) & (s <= 1)
        r = np.minimum(r, np.where(ok, t, np.inf).min(axis=1))
    if len(circles):
        oc = origin - circles[:, :2]
        b = d @ oc.T
        disc = b**2 - ((oc**2).sum(axis=1) - circles[:, 2] ** 2)[None, :]
        t = -b - np.sqrt(np.maximum(disc, 0))
        r = np.minimum(r, np.where((disc > 0) & (t > 0), t, np.inf).min(axis=1))
    return r


@dataclass
class CorridorWorld:
    """An L-shaped corridor 2.4 m wide: east 12 m, then north 10 m; the guide's route runs
    along its middle. Walls are K×4 segments (m, world frame)."""

    width: float = 2.4

    def walls(self) -> np.ndarray:
        h = self.width / 2
        return np.array(
            [
                [-3.0, -h, 12.0 + h, -h],  # south wall
                [12.0 + h, -h, 12.0 + h, 10.0],  # east wall
                [-3.0, h, 12.0 - h, h],  # north wall of the east leg
                [12.0 - h, h, 12.0 - h, 10.0],  # west wall of the north leg
                [-3.0, -h, -3.0, h],  # back end
                [4.0, -h, 4.0, -h + 0.4],  # a pillar stub on the south wall
            ]
        )

    def route(self) -> np.ndarray:
        return np.array([[2.0, 0.0], [12.0, 0.0], [12.0, 9.0]])


def _along(route: np.ndarray, s: float) -> tuple[np.ndarray, float]:
    seg = np.diff(route, axis=0)
    lens = np.hypot(seg[:, 0], seg[:, 1])
    cum = np.concatenate([[0], np.cumsum(lens)])
    s = min(max(s, 0.0), cum[-1])
    i = min(int(np.searchsorted(cum, s, side="right")) - 1, len(seg) - 1)
    u = seg[i] / lens[i]
    return route[i] + u * (s - cum[i]), math.atan2(u[1], u[0])


def _legs(pos: np.ndarray, heading: float, t: float, speed: float) -> np.ndarray:
    """Two leg circles (radius 0.06 m) 0.2 m apart across the walking direction, swinging."""
    side = np.array([-math.sin(heading), math.cos(heading)])
    fwd = np.array([math.cos(heading), math.sin(heading)])
    swing = 0.25 * math.sin(2 * math.pi * 1.8 * t) * min(speed, 1.0)
    return np.array(
        [
            [*(pos + 0.1 * side + swing * fwd), 0.06],
            [*(pos - 0.1 * side - swing * fwd), 0.06],
        ]
    )


def corridor_follow(
    quick: bool = False, method: str = "thesis", seed: int = 0, pedestrian: bool = True
) -> dict[str, float]:
    """Follow a guide along the corridor route; metrics from ground truth (see module doc)."""
    rng = np.random.default_rng(seed)
    world = CorridorWorld()
    walls = world.walls()
    route = world.route()
    fp = Footprint()
    tracker = PeopleTracker(TrackingParams(method=method), rng)
    follower = Follower(FollowingParams(), fp)
    dt = 0.025
    speed = 0.9
    route_len = float(np.hypot(*np.diff(route, axis=0).T).sum())
    guide_time_alone = route_len / speed
    pose = Pose2D(0.0, 0.0, 0.0)
    cmd = VelocityCommand()
    mounts = (Pose2D(0.55, 0.0, 0.0), Pose2D(-0.25, 0.0, math.pi))
    fov = math.radians(270)
    inc = fov / 1080
    t = 0.0
    start_walk = 1.0
    locked = False
    losses = 0
    collisions = 0
    in_contact = False
    travelled = 0.0
    dists: list[float] = []
    ms: list[float] = []
    end_time = None
    t_max = guide_time_alone + (20.0 if not quick else 10.0)
    wall_pts = np.concatenate(
        [np.linspace(w[:2], w[2:], max(2, int(np.hypot(*(w[2:] - w[:2])) / 0.05))) for w in walls]
    )
    while t < t_max:
        s = max(0.0, (t - start_walk) * speed)
        gpos, ghead = _along(route, s)
        moving = 0.0 < s < route_len
        circles = _legs(gpos, ghead, t, speed if moving else 0.0)
        if pedestrian:
            ppos = np.array([10.0 - 0.8 * t, -0.6]) if t < 15 else np.array([-10.0, -10.0])
            circles = np.concatenate([circles, _legs(ppos, math.pi, t, 0.8)])
        scans = []
        for m, name in zip(mounts, ("front", "rear"), strict=True):
            mp = pose.compose(m)
            r = cast_scan(np.array([mp.x, mp.y]), mp.theta, walls, circles, fov=fov)
            r = r + rng.normal(0, 0.01, r.shape)
            scans.append(LaserScan(t, r, -fov / 2, inc, 0.02, 30.0, m, name))
        frame = SensorFrame(t, Odometry(t, pose), tuple(scans))
        t0 = _time.perf_counter()
        res = tracker.update(t, pose, frame.scans)
        if not locked and t >= 0.5:
            locked = tracker.lock_guide(t) is not None
            if locked:
                res = tracker._result(t, frame.scans, tracker.last_obs, list(res.events))
        losses += sum(1 for e in res.events if e.kind == EventKind.GUIDE_LOST)
        if tracker.guide_id is None:
            locked = False
        out = follower.command(frame, res)
        ms.append(1e3 * (_time.perf_counter() - t0))
        cmd = out.command
        # true distance and contact
        dists.append(math.hypot(gpos[0] - pose.x, gpos[1] - pose.y))
        local = pose.inverse_transform_points(wall_pts)
        f, b, h = fp.center_x + fp.length / 2, fp.center_x - fp.length / 2, fp.width / 2
        hit = bool(((local[:, 0] <= f) & (local[:, 0] >= b) & (np.abs(local[:, 1]) <= h)).any())
        collisions += int(hit and not in_contact)
        in_contact = hit
        if not hit:
            nx = pose.x + cmd.v * dt * math.cos(pose.theta + 0.5 * cmd.w * dt)
            ny = pose.y + cmd.v * dt * math.sin(pose.theta + 0.5 * cmd.w * dt)
            travelled += abs(cmd.v) * dt
            pose = Pose2D(nx, ny, pose.theta + cmd.w * dt)
        t += dt
        if (
            s >= route_len
            and end_time is None
            and math.hypot(gpos[0] - pose.x, gpos[1] - pose.y) <= 2.6
        ):
            end_time = t - start_walk
            break
    following = [d for d, k in zip(dists, range(len(dists)), strict=True) if k * dt > start_walk]
    ms_arr = np.asarray(ms)
    return {
        "collisions": float(collisions),
        "guide_losses_per_km": losses / max(travelled, 1e-9) * 1000.0,
        "tour_time_ratio": (end_time / guide_time_alone) if end_time else float("inf"),
        "follow_distance_mean_m": float(np.mean(following)) if following else float("nan"),
        "scan_ms_p50": float(np.median(ms_arr)),
        "scan_ms_p99": float(np.percentile(ms_arr, 99)),
        "travelled_m": travelled,
    }
