"""Footprint-aware planning (oriented swept-rectangle maps, hybrid A*, footprint shortcut) and
the plug-in's waiting on a way blocked by a dynamic obstacle that later goes away.

Constructed grid: a 12 × 8 m box split by a wall with a 1.2 m door (x = 6, y 5.6–6.8).
"""

from __future__ import annotations

import math

import numpy as np

from tourguide.config import default_config
from tourguide.plugins.navigation.costmap import CostMap
from tourguide.plugins.navigation.footprint import (
    FootprintParams,
    OrientedFootprint,
    plan_footprint,
    shortcut_footprint,
)
from tourguide.plugins.navigation.planner import cost_to_goal, extract_path, shortcut
from tourguide.plugins.navigation.plugin import make_plugin
from tourguide.robot.body import Footprint
from tourguide.robot.messages import (
    EventKind,
    Odometry,
    PersonEstimate,
    Pose2D,
    SensorFrame,
    TrackingResult,
)

RES = 0.05


def segment_fits(of: OrientedFootprint, a: np.ndarray, b: np.ndarray) -> bool:
    th = math.atan2(b[1] - a[1], b[0] - a[0])
    t = np.linspace(0.0, 1.0, 60)[1:, None]
    return bool(np.all(of.fits(a + t * (b - a), th)))


def test_oriented_maps_hold_the_rectangle_not_a_circle(door_grid):
    grid = door_grid()
    cm = CostMap(grid, Footprint())
    of = OrientedFootprint(cm, Footprint(), FootprintParams())
    # in the door, facing through it: fits; turned along the wall: the 1.1 m body hits it
    assert of.fits(np.array([[6.0, 6.2]]), 0.0)[0]
    assert of.fits(np.array([[6.0, 6.2]]), math.pi)[0]
    assert not of.fits(np.array([[6.0, 6.2]]), math.pi / 2)[0]
    # 0.5 m from the outer wall: the axle is clear (inscribed radius 0.4) but facing the
    # wall the front (0.8 m ahead of the axle) is in it; facing away it fits
    p = np.array([[11.3, 3.0]])
    assert cm.traversable_at((11.3, 3.0))
    assert not of.fits(p, 0.0)[0]
    assert of.fits(p, math.pi)[0]
    # a turn in place in the door is not possible; in open space it is
    assert not of.turn_fits((6.0, 6.2), 0.0, math.pi / 2)
    assert of.turn_fits((3.0, 4.0), 0.0, math.pi)


def test_footprint_path_fits_where_the_axle_path_clips(door_grid):
    grid = door_grid()
    cm = CostMap(grid, Footprint())
    of = OrientedFootprint(cm, Footprint(), FootprintParams())
    # start just beside the door, facing away from it; the goal just beyond it, off to the
    # side: the axle-only path crosses the door diagonally
    start, goal = (5.2, 7.2, math.pi), (7.0, 4.6)
    field = cost_to_goal(cm, goal)
    clearance = cm.inscribed + 0.05
    axle = shortcut(cm, extract_path(field, start[:2]), clearance)
    assert not all(segment_fits(of, a, b) for a, b in zip(axle[:-1], axle[1:], strict=True))
    found = plan_footprint(of, field.dist, start, goal)
    assert found is not None
    path = shortcut_footprint(of, found[0], clearance, start[2])
    assert np.allclose(path[0], start[:2]) and np.allclose(path[-1], goal)
    for a, b in zip(path[:-2], path[1:-1], strict=True):  # the last step may snap to goal
        assert segment_fits(of, a, b)
    heading = start[2]
    for a, b in zip(path[:-1], path[1:], strict=True):
        th = math.atan2(b[1] - a[1], b[0] - a[0])
        assert of.turn_fits((a[0], a[1]), heading, th)
        heading = th
    # it goes through the door, nearly straight across
    cross = [i for i in range(len(path) - 1) if (path[i][0] - 6.0) * (path[i + 1][0] - 6.0) < 0]
    assert len(cross) == 1
    a, b = path[cross[0]], path[cross[0] + 1]
    assert abs(math.atan2(b[1] - a[1], b[0] - a[0])) < math.radians(25)


def test_a_way_blocked_by_someone_standing_in_it_clears_when_they_leave(door_map, scan_at):
    """The nurse's-station failure: a walker stood in the way (there: on the goal), the
    dynamic layer marked it, and while the way was blocked nothing expired the mark: the way
    stayed "blocked" until the request failed."""
    smap = door_map()
    rooms = smap.regions
    nav = make_plugin(default_config())
    nav.set_maps([smap])
    pose = Pose2D(3.0, 4.0, 0.0)
    nav.set_initial_pose(pose, "1")
    assert nav.tourguide_navigation_start(rooms[1], smap, 0.0) is True
    cm = nav.current.costmap
    # somebody standing in the door (the only way), seen at t = 0
    cm.add_obstacles(np.array([[6.0, y] for y in np.arange(5.6, 6.85, 0.1)]), 0.0)
    scan = scan_at(smap.grid, pose)
    outs = []
    for k in range(1, 80):  # 0.125 s steps, the chair held still (odometry constant)
        t = k * 0.125
        frame = SensorFrame(t, Odometry(t, Pose2D(0.0, 0.0, 0.0)), (scan,))
        outs.append(nav.tourguide_navigation_command(frame, TrackingResult(t, ())))
    kinds = [e.kind for o in outs if o is not None for e in o.events]
    assert EventKind.NO_PATH in kinds  # it waited ...
    assert EventKind.NAVIGATION_FAILED not in kinds  # ... without giving up
    timeout = cm.params.dynamic_timeout_s
    moving = [k * 0.125 for k, o in enumerate(outs, 1) if o is not None and o.command.v > 0]
    assert moving and timeout < moving[0] < timeout + 2.0  # and drove once the mark expired
    assert nav.path is not None and np.allclose(nav.path[-1], (9.0, 4.0))


def test_marks_the_lidars_see_through_are_forgotten_at_once(door_grid):
    """A ray that passes a marked cell clears it, except near its own return and near a
    tracked person; the cell where the return lies keeps its mark."""
    cm = CostMap(door_grid())
    cm.add_obstacles(np.array([[3.0, 4.0], [4.0, 4.0], [5.0, 4.0], [3.0, 6.0]]), 0.0)
    # a ray from (1, 4) ending on the obstacle at (5, 4); a person stands at (4, 4)
    n = cm.clear_seen(np.array([[1.0, 4.0]]), np.array([[5.0, 4.0]]))
    assert n == 2  # (3, 4) and (4, 4): seen through
    assert cm.traversable_at((3.0, 4.6)) and not cm.traversable_at((5.0, 4.0))
    assert not cm.traversable_at((3.0, 6.0))  # not on the ray
    cm.add_obstacles(np.array([[3.0, 4.0], [4.0, 4.0]]), 1.0)
    n = cm.clear_seen(
        np.array([[1.0, 4.0]]),
        np.array([[5.0, 4.0]]),
        protect=np.array([[4.0, 4.0]]),
        protect_radius=0.5,
    )
    assert n == 1 and not cm.traversable_at((4.0, 4.0))  # the person's mark stays


def _door_marked_run(door_map, scan_at, people):
    """The door (the only way) marked at t = 0; a dense 360° scan of the empty room from
    (3, 4) each 0.125 s, ``people`` (robot frame) tracked. Returns the times (s) the chair
    drove forward."""
    smap = door_map()
    nav = make_plugin(default_config())
    nav.set_maps([smap])
    pose = Pose2D(3.0, 4.0, 0.0)
    nav.set_initial_pose(pose, "1")
    assert nav.tourguide_navigation_start(smap.regions[1], smap, 0.0) is True
    nav.current.costmap.add_obstacles(np.array([[6.0, y] for y in np.arange(5.6, 6.85, 0.1)]), 0.0)
    scan = scan_at(smap.grid, pose, n=1440)
    moving = []
    for k in range(1, 40):
        t = k * 0.125
        frame = SensorFrame(t, Odometry(t, Pose2D(0.0, 0.0, 0.0)), (scan,))
        est = tuple(PersonEstimate(i, t, x, y) for i, (x, y) in enumerate(people))
        out = nav.tourguide_navigation_command(frame, TrackingResult(t, est))
        if out is not None and out.command.v > 0:
            moving.append(t)
    return moving


def test_a_walker_who_left_the_door_stops_blocking_it_once_the_lidar_sees_through(
    door_map, scan_at
):
    """Care-home bundle, fifth pass: a start waited 3.5 s ("way blocked") with nobody within
    3.5 m, on the marks of a walker who had gone (kept for their 6 s lifetime). The marks
    the lidar sees through now go at the next obstacle check; a walker still tracked in the
    door keeps the way blocked."""
    moving = _door_marked_run(door_map, scan_at, [])
    assert moving and moving[0] <= 1.0
    assert not _door_marked_run(door_map, scan_at, [(3.0, 2.2)])  # (6.0, 6.2) in the map


def test_obstacles_marked_in_an_earlier_run_do_not_wall_the_chair_in(door_map):
    """After arriving, a walker marked around the chair at the goal stayed in the dynamic
    layer (it expired only while driving): every later request failed with "no way"."""
    smap = door_map()
    rooms = smap.regions
    nav = make_plugin(default_config())
    nav.set_maps([smap])
    nav.set_initial_pose(Pose2D(3.0, 4.0, 0.0), "1")
    cm = nav.current.costmap
    ang = np.linspace(0, 2 * np.pi, 36, endpoint=False)
    r = nav.params.near_clear_m + 0.5  # beyond the marks forgotten right around the chair
    ring = np.column_stack([3.0 + r * np.cos(ang), 4.0 + r * np.sin(ang)])
    cm.add_obstacles(ring, 0.0)  # people all around the chair, seen at t = 0
    # right away: no way now, but the static map has one -> wait (True), no path yet
    assert nav.tourguide_navigation_start(rooms[1], smap, 1.0) is True
    assert nav.path is None and nav.state == "driving"
    nav.tourguide_navigation_cancel(2.0)
    # a later request: the marks are stale and expire at the start
    assert nav.tourguide_navigation_start(rooms[1], smap, 60.0) is True
    assert nav.path is not None and np.allclose(nav.path[-1], (9.0, 4.0))


def test_marks_right_beside_the_chair_do_not_hold_its_start(door_map):
    """A walker who stood beside the parked chair (marked, not tracked) walled it in at the
    next request: first motion came only when the marks expired (6 s). Marks within
    near_clear_m of the chair are forgotten when a request starts; farther ones stay."""
    smap = door_map()
    rooms = smap.regions
    nav = make_plugin(default_config())
    nav.set_maps([smap])
    nav.set_initial_pose(Pose2D(3.0, 4.0, 0.0), "1")
    cm = nav.current.costmap
    ang = np.linspace(0, 2 * np.pi, 24, endpoint=False)
    ring = np.column_stack([3.0 + 0.6 * np.cos(ang), 4.0 + 0.6 * np.sin(ang)])
    cm.add_obstacles(ring, 0.5)
    cm.add_obstacles(np.array([[8.0, 2.0]]), 0.5)  # far away: kept
    assert nav.tourguide_navigation_start(rooms[1], smap, 1.0) is True
    assert nav.path is not None and np.allclose(nav.path[-1], (9.0, 4.0))
    rc = cm.world_to_cell(np.array([[8.0, 2.0], [3.6, 4.0]]))
    assert cm._dyn_cells[rc[0, 0], rc[0, 1]] == 0.5
    assert cm._dyn_cells[rc[1, 0], rc[1, 1]] == -np.inf


def _held_still(nav, smap, scan_at, start: Pose2D, seconds: float) -> list:
    """Navigation commands while the chair does not move at ``start`` (odometry constant)."""
    nav.set_maps([smap])
    nav.set_initial_pose(start, "1")
    assert nav.tourguide_navigation_start(smap.regions[1], smap, 0.0) is True
    scan = scan_at(smap.grid, start)
    outs = []
    for k in range(1, int(seconds / 0.125)):
        t = k * 0.125
        frame = SensorFrame(t, Odometry(t, Pose2D(0.0, 0.0, 0.0)), (scan,))
        outs.append(nav.tourguide_navigation_command(frame, TrackingResult(t, ())))
    return [e.kind for o in outs if o is not None for e in o.events]


def test_arrives_when_the_last_centimetres_cannot_be_driven(door_map, scan_at):
    """Office "cubicle" requests timed out 0.45 m from the goal, inside the cubicle (the
    tolerance is 0.4 m): within arrive_near_m of the goal, in the region, and no closer for
    arrive_stall_s, the chair has arrived; 1.2 m away it has not."""
    cfg = default_config()
    near = _held_still(make_plugin(cfg), door_map(), scan_at, Pose2D(8.4, 4.0, 0.0), 10.0)
    assert EventKind.ARRIVED in near
    far = _held_still(make_plugin(cfg), door_map(), scan_at, Pose2D(7.8, 4.0, 0.0), 10.0)
    assert EventKind.ARRIVED not in far
    cfg["navigation"]["arrive_near_m"] = 0.0  # the rule off: held 0.6 m short, no arrival
    off = _held_still(make_plugin(cfg), door_map(), scan_at, Pose2D(8.4, 4.0, 0.0), 10.0)
    assert EventKind.ARRIVED not in off


def test_marks_out_of_lidar_range_do_not_hold_a_start(door_map):
    """Office bundle request #10 waited 2.1 s to move: the last run's marks of a walker in
    a doorway beyond the lidars' marking range (so never seen through and cleared) closed
    the only way until they aged out. With no way, marks beyond ``mark_range_m`` are
    forgotten and the plan retried; with ``forget_unseen`` off the start waits."""
    for forget in (True, False):
        smap = door_map()
        cfg = default_config()
        cfg["navigation"]["forget_unseen"] = forget
        nav = make_plugin(cfg)
        nav.set_maps([smap])
        nav.set_initial_pose(Pose2D(1.0, 4.0, 0.0), "1")
        cm = nav.current.costmap
        door = np.column_stack([np.full(13, 6.0), np.linspace(5.6, 6.8, 13)])
        cm.add_obstacles(door, 0.5)  # the whole door, 5 m from the chair
        assert nav.params.mark_range_m < 5.0
        assert nav.tourguide_navigation_start(smap.regions[1], smap, 1.0) is True
        if forget:
            assert nav.path is not None and np.allclose(nav.path[-1], (9.0, 4.0))
        else:
            assert nav.path is None
