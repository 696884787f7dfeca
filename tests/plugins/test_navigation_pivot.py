"""Pivots: at a sharp vertex of a footprint-feasible path close to a wall, the chair drives
onto the vertex and turns in place there, as the planner's turn assumed.

Constructed grid: a wide hallway (y 0.2-3) along a 12 m wall with a 1.05 m door (x 6.45-7.5) into
a room above (y 3.2-7.8); the office's mail room is this shape. Closed loop: a unicycle driven
by the plug-in's commands, perfect odometry, a 360° scan ray-marched from the true pose.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.ndimage import distance_transform_edt

from tourguide.config import default_config
from tourguide.plugins.following import Follower, FollowingParams
from tourguide.plugins.navigation.plugin import make_plugin
from tourguide.robot.body import Footprint
from tourguide.robot.mapio import OccupancyGrid
from tourguide.robot.messages import (
    EventKind,
    LaserScan,
    Odometry,
    Pose2D,
    SensorFrame,
    TrackingResult,
)
from tourguide.robot.semantic_map import Region, SemanticMap
from tourguide.sim.raycast import cast_rays, compact_distance

RES = 0.05


def hallway_door_map() -> SemanticMap:
    data = np.zeros((int(8.0 / RES), int(12.0 / RES)))
    data[:4, :] = data[-4:, :] = 1.0  # outer walls (0.2 m)
    data[:, :4] = data[:, -4:] = 1.0
    data[int(3.0 / RES) : int(3.2 / RES), :] = 1.0  # the room's wall, y 3.0-3.2
    data[int(3.0 / RES) : int(3.2 / RES), int(6.45 / RES) : int(7.5 / RES)] = 0.0  # its door
    grid = OccupancyGrid(data, RES, Pose2D(0.0, 0.0, 0.0))
    labels = np.zeros(grid.shape, dtype=np.int32)
    labels[: int(3.1 / RES), :] = 1
    labels[int(3.1 / RES) :, :] = 2
    rooms = [
        Region(1, "hallway", centroid=(6.0, 2.0), goal=(1.5, 2.0)),
        Region(2, "mail room", centroid=(7.0, 5.5), goal=(7.0, 6.0)),
    ]
    return SemanticMap(grid, labels, rooms, "1")


def _drive(pivot_clearance: float, seconds: float = 60.0, start_y: float = 2.05):
    """Closed loop from (3.5, ``start_y``) facing east to the mail room; returns (arrived, the
    closest the true rectangle came to a wall (m), the command reasons)."""
    smap = hallway_door_map()
    cfg = default_config()
    cfg["navigation"]["pivot_clearance_m"] = pivot_clearance
    nav = make_plugin(cfg)
    nav.set_maps([smap])
    start = Pose2D(3.5, start_y, 0.0)
    nav.set_initial_pose(start, "1")
    assert nav.tourguide_navigation_start(smap.regions[1], smap, 0.0) is True
    assert nav.footprint_path
    occ = ~smap.grid.free()
    rr, cc = np.nonzero(occ)
    walls = np.column_stack([(cc + 0.5) * RES, (rr + 0.5) * RES])
    fol = Follower(FollowingParams(), Footprint())
    dist = compact_distance(distance_transform_edt(smap.grid.free()))
    beams = -math.pi + 2 * math.pi * np.arange(180) / 180

    def scan(at: Pose2D) -> LaserScan:  # 180 beams at the axle, 1 cm accurate
        r = cast_rays(dist, at.x / RES, at.y / RES, beams + at.theta, 300.0) * RES
        return LaserScan(0.0, r, -math.pi, 2 * math.pi / 180, 0.02, 15.0)

    pose, v, w, dt = start, 0.0, 0.0, 0.05
    closest, reasons, arrived = math.inf, [], False
    for k in range(1, int(seconds / dt)):
        t = k * dt
        th = pose.theta + w * dt
        pose = Pose2D(
            pose.x + v * dt * math.cos(pose.theta), pose.y + v * dt * math.sin(pose.theta), th
        )
        near = walls[np.hypot(walls[:, 0] - pose.x, walls[:, 1] - pose.y) < 1.5]
        if len(near):
            closest = min(
                closest, float(fol._rect_distance(pose.inverse_transform_points(near)).min())
            )
        odo = Odometry(t, start.inverse().compose(pose), v, w)
        out = nav.tourguide_navigation_command(
            SensorFrame(t, odo, (scan(pose),)), TrackingResult(t, ())
        )
        if out is None:
            break
        if any(e.kind == EventKind.ARRIVED for e in out.events):
            arrived = True
            break
        v, w = out.command.v, out.command.w
        reasons.append(out.command.reason)
    # the wall cells' centres: the rectangle's true clearance is this less half a cell
    return arrived, closest - RES / 2, reasons


def test_the_vertex_before_a_side_door_is_a_pivot():
    smap = hallway_door_map()
    nav = make_plugin(default_config())
    nav.set_maps([smap])
    nav.set_initial_pose(Pose2D(1.5, 2.0, 0.0), "1")
    assert nav.tourguide_navigation_start(smap.regions[1], smap, 0.0) is True
    piv = np.flatnonzero(nav._pivots)
    assert len(piv) >= 1
    # the pivots lie in the hallway below the door, within a metre of it
    for j in piv:
        x, y = nav.path[j]
        assert 6.0 < x < 8.0 and 1.0 < y < 3.0
    off = default_config()
    off["navigation"]["pivot_clearance_m"] = 0.0
    nav0 = make_plugin(off)
    nav0.set_maps([smap])
    nav0.set_initial_pose(Pose2D(1.5, 2.0, 0.0), "1")
    nav0.tourguide_navigation_start(smap.regions[1], smap, 0.0)
    assert not nav0._pivots.any()


def test_pivoting_at_the_door_keeps_the_chair_off_the_jambs():
    """Driving onto the vertex and turning there keeps 0.11 m between the rectangle and the
    jambs. With pivots off, the bucket controller's arc cuts the corner and the chair stands
    at the jamb refused by the swept check (the office mail-room failure, 0.26-0.31 m off
    the vertex)."""
    arrived, closest, reasons = _drive(1.2)
    assert arrived
    assert "pivot" in reasons and "pivot approach" in reasons
    assert closest > 0.09, closest
