"""The map guard (commands checked against the saved map at the localized pose), the
footprint search leaving a start spot that touches the margin, and the benchmark's tour
bundle anchoring.

Constructed grid: a 12 × 8 m box split by a wall with a 1.2 m door (x = 6, y 5.6–6.8).
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from tourguide.config import default_config
from tourguide.plugins.navigation.bench import tour_bundle
from tourguide.plugins.navigation.controller import _moved
from tourguide.plugins.navigation.costmap import CostMap
from tourguide.plugins.navigation.footprint import (
    FootprintParams,
    OrientedFootprint,
    plan_footprint,
)
from tourguide.plugins.navigation.planner import cost_to_goal
from tourguide.plugins.navigation.plugin import make_plugin
from tourguide.robot.body import Footprint
from tourguide.robot.messages import Pose2D, VelocityCommand
from tourguide.robot.semantic_map import save_bundle


def test_map_clearance_measures_the_rectangle_to_the_wall(door_map):
    nav = make_plugin(default_config())
    nav.set_maps([door_map()])
    cur = nav.current
    # facing the wall, the front edge (0.8 m ahead of the axle) 0.3 m from its face at 5.9
    c = nav.map_clearance(cur, [Pose2D(4.8, 4.0, 0.0), Pose2D(4.8, 4.0, math.pi / 2)])
    assert c[0] == pytest.approx(0.3, abs=0.03)
    assert c[1] == pytest.approx(5.9 - 4.8 - 0.35, abs=0.03)  # side to the wall


def test_map_guard_refuses_a_command_into_a_wall_the_lidars_would_miss(door_map):
    nav = make_plugin(default_config())
    nav.set_maps([door_map()])
    cur = nav.current
    thr = nav.params.map_guard_m
    near = Pose2D(5.05, 4.0, 0.0)  # front edge 5 cm from the wall
    ahead = nav._map_guard(cur, near, VelocityCommand(0.5, 0.0, "navigate"))
    assert ahead.v <= 0.0 and "guard" in ahead.reason
    # whatever it does instead does not bring the rectangle closer than the threshold
    c0 = nav.map_clearance(cur, [near])[0]
    th = ahead.w * 0.5
    moved = near.compose(Pose2D(ahead.v * 0.5, 0.0, th))
    assert nav.map_clearance(cur, [moved])[0] >= min(thr, c0)
    # a command that keeps well away from walls passes unchanged
    free = Pose2D(3.0, 4.0, 0.0)
    cmd = VelocityCommand(0.5, 0.1, "navigate")
    assert nav._map_guard(cur, free, cmd) is cmd
    # and with the guard off the command into the wall is not touched
    cfg = default_config()
    cfg["navigation"]["map_guard_m"] = 0.0
    off = make_plugin(cfg)
    off.set_maps([door_map()])
    into = VelocityCommand(0.5, 0.0, "navigate")
    assert off._map_guard(off.current, near, into) is into


def test_footprint_search_leaves_a_start_that_touches_the_margin(door_grid):
    """A chair that brushed the wall (its front in the margin) had no footprint successor
    at all: the search gave up and the axle-only path cut the next door."""
    grid = door_grid()
    cm = CostMap(grid, Footprint())
    of = OrientedFootprint(cm, Footprint(), FootprintParams())
    start, goal = (5.25, 4.0, 0.0), (9.0, 4.0)  # the front 0.15 m into the wall
    assert cm.traversable_at(start[:2])
    assert not of.fits(np.array([start[:2]]), start[2])[0]
    field = cost_to_goal(cm, goal)
    assert plan_footprint(of, field.dist, start, goal) is None
    found = plan_footprint(of, field.dist, start, goal, escape=0.35)
    assert found is not None
    pts, ths = found
    far = np.hypot(pts[:, 0] - start[0], pts[:, 1] - start[1]) > 0.45
    assert far.any() and np.allclose(pts[-1], goal)
    # beyond the escape radius every state fits
    for p, th in zip(pts[far][:-1], ths[far][:-1], strict=True):
        assert of.fits(p[None], float(th))[0]


def test_tour_bundle_is_anchored_at_the_tours_start_pose(tmp_path, door_map):
    smap = door_map()
    save_bundle([smap], tmp_path / "map")
    start = Pose2D(4.0, 12.5, 0.5)
    odom = Pose2D(0.05, 0.0, 0.01)  # the first record is one step after the start
    true = start.compose(odom)
    with open(tmp_path / "groundtruth.jsonl", "w", encoding="utf-8") as fh:
        fh.write(json.dumps({"type": "header", "world": "care_home"}) + "\n")
        rec = {"type": "step", "t": 0.025, "x": true.x, "y": true.y, "theta": true.theta}
        rec["odom"] = [odom.x, odom.y, odom.theta]
        fh.write(json.dumps(rec) + "\n")
    for where in (tmp_path, tmp_path / "map"):
        maps, anchor, world = tour_bundle(where)
        assert world == "care_home" and len(maps) == 1 and maps[0].floor == "1"
        assert (anchor.x, anchor.y, anchor.theta) == pytest.approx((4.0, 12.5, 0.5), abs=1e-9)
    (tmp_path / "groundtruth.jsonl").unlink()
    with pytest.raises(ValueError, match="--anchor"):
        tour_bundle(tmp_path)


def _drive_at_legs(follower, legs_world: np.ndarray, cmd: VelocityCommand, check: bool) -> float:
    """Smallest clearance (m) between the footprint and ``legs_world`` (points, m) over 3 s
    of repeating ``cmd`` from rest at the origin, with the simulator's acceleration limits
    (0.8 m/s² up, 2.0 m/s² braking, 1.5 rad/s²) and 25 ms frames; with ``check`` every
    frame's command goes through :func:`swept_limit` first (None = stop)."""
    from tourguide.plugins.navigation.controller import swept_limit

    pose, v, w, dt = Pose2D(0.0, 0.0, 0.0), 0.0, 0.0, 0.025
    worst = math.inf
    for _ in range(120):
        pts = pose.inverse_transform_points(legs_world)
        worst = min(worst, float(follower._rect_distance(pts).min()))
        out = swept_limit(follower, pts, cmd, v, w) if check else cmd
        tv, tw = (out.v, out.w) if out is not None else (0.0, 0.0)
        acc = 2.0 if abs(tv) < abs(v) and tv * v >= 0 else 0.8
        v += max(-acc * dt, min(acc * dt, tv - v))
        w += max(-1.5 * dt, min(1.5 * dt, tw - w))
        th = pose.theta + w * dt
        pose = Pose2D(pose.x + v * dt * math.cos(th), pose.y + v * dt * math.sin(th), th)
    return worst


def test_swept_check_keeps_a_turning_chair_off_a_person_at_its_nose():
    """Traced in the office bench: a walker stood just ahead of the nose and to the side;
    the bucket controller chose a heading beside them and commanded 0.35 m/s while turning
    toward them at 0.7 rad/s, and the front corner swung into their legs. Repeating that
    command with the swept check every frame keeps the footprint off the legs (it slows and
    stops); without it the chair drives into them. A clear command passes unchanged."""
    from tourguide.plugins.following import Follower, FollowingParams
    from tourguide.plugins.navigation.controller import swept_limit

    follower = Follower(FollowingParams.from_config(default_config()), Footprint())
    a = np.linspace(0.0, 2.0 * math.pi, 24, endpoint=False)
    # two legs of 6 cm radius, 0.25 m ahead of the nose and beside its left corner
    legs = np.vstack(
        [
            np.column_stack([c[0] + 0.06 * np.cos(a), c[1] + 0.06 * np.sin(a)])
            for c in ((1.11, 0.45), (1.11, 0.65))
        ]
    )
    cmd = VelocityCommand(0.35, 0.7, "navigate")
    assert _drive_at_legs(follower, legs, cmd, check=False) <= 0.0
    assert _drive_at_legs(follower, legs, cmd, check=True) > 0.0
    straight = VelocityCommand(0.35, 0.0, "navigate")
    assert swept_limit(follower, legs + np.array([0.0, 0.6]), straight, 0.35, 0.0) is straight


def test_an_arc_refused_by_the_swept_check_becomes_an_escape_move_not_a_wait():
    """Nobody near, a door jamb's end 3.5 cm beside the chair's left side and the path to
    the left: the controller's arc would swing the side into it. Standing still here waited for
    ever (the office's mail-room door: 63 replans of the same arc); the chair now makes a
    move that brings no return closer."""
    from tourguide.plugins.navigation.controller import drive_toward, footprint_clearance
    from tourguide.robot.messages import Odometry, SensorFrame, TrackingResult

    nav = make_plugin(default_config())
    wall = np.column_stack([np.linspace(0.66, 0.74, 5), np.full(5, 0.385)])  # a jamb's end
    target = 2.0 * np.array([math.cos(0.6), math.sin(0.6)])
    tracking = TrackingResult(time=0.0)
    frame = SensorFrame(time=0.0, odometry=Odometry(time=0.0, pose=Pose2D(0.0, 0.0, 0.0)))
    wanted = drive_toward(nav.follower, nav.params.drive, wall, target, tracking, 5.0)
    assert wanted.command.w > 0  # turning left swings the side into the jamb
    res = nav._drive(wall, target, tracking, 5.0, frame)
    assert not res.command.is_stop and res.status == "blocked"
    c0 = footprint_clearance(nav.follower, wall)
    for dt in (0.1, 0.3):
        moved = _moved(wall, res.command.v, res.command.w, dt)
        assert footprint_clearance(nav.follower, moved) >= c0 - 1e-4
