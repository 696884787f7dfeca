"""Lidar geometry against analytic cases: beam angles, wall ranges, legs, occlusion."""

from __future__ import annotations

import math

import numpy as np

from tourguide.robot.messages import Pose2D
from tourguide.sim.body import SimBody, SimSettings
from tourguide.sim.people import Gait, StandingPerson
from tourguide.sim.raycast import cast_circles


def quiet() -> SimSettings:
    return SimSettings(range_noise=0.0, dropout_rate=0.0, odom_scale_sigma=0.0,
                       odom_drift_deg_per_m=0.0, odom_noise_dist=0.0,
                       odom_noise_heading_deg=0.0, odom_noise_rot=0.0)  # fmt: skip


def test_beam_geometry_matches_the_hokuyo(box_world):
    body = SimBody(box_world, np.random.default_rng(0), quiet())
    frame = body.read()
    front, rear = frame.scan("front"), frame.scan("rear")
    for scan in (front, rear):
        assert len(scan.ranges) == 1081
        assert math.isclose(scan.angle_increment, math.radians(0.25), rel_tol=1e-9)
        assert math.isclose(scan.angle_min, -math.radians(135), rel_tol=1e-9)
    assert front.mount.x > 0 and rear.mount.x < front.mount.x
    assert math.isclose(rear.mount.theta, math.pi)
    # together the two scans cover every direction around the chair
    pts = np.vstack([front.points_robot(), rear.points_robot()])
    bearings = np.degrees(np.arctan2(pts[:, 1], pts[:, 0]))
    hist, _ = np.histogram(bearings, bins=36, range=(-180, 180))
    assert (hist > 0).all()


def test_wall_ranges_are_exact(box_world):
    body = SimBody(box_world, np.random.default_rng(0), quiet(), pose=Pose2D(5.0, 3.0, 0.0))
    frame = body.read()
    front = frame.scan("front")
    fx = 5.0 + front.mount.x
    mid = 540  # beam 0 degrees
    assert abs(front.ranges[mid] - (10.0 - fx)) < 1e-6
    # +90 degrees: the wall y = 6 is 3 m away; beams at angle a hit at 3 / sin(a)
    for deg in (30.0, 60.0, 90.0):
        i = int(round((math.radians(deg) - front.angle_min) / front.angle_increment))
        a = front.angle_min + i * front.angle_increment
        expect = min((10.0 - fx) / math.cos(a) if math.cos(a) > 1e-9 else 1e9, 3.0 / math.sin(a))
        assert abs(front.ranges[i] - expect) < 1e-6, deg
    rear = frame.scan("rear")
    rx = 5.0 + rear.mount.x
    assert abs(rear.ranges[540] - rx) < 1e-6  # backward to the wall x = 0


def test_rotated_chair_sees_rotated_walls(box_world):
    body = SimBody(box_world, np.random.default_rng(0), quiet(), pose=Pose2D(5.0, 3.0, math.pi / 2))
    front = body.read().scan("front")
    fy = 3.0 + front.mount.x
    assert abs(front.ranges[540] - (6.0 - fy)) < 1e-6


def test_max_range_is_no_return(box_world):
    s = quiet()
    s.range_max = 2.0
    body = SimBody(box_world, np.random.default_rng(0), s, pose=Pose2D(5.0, 3.0, 0.0))
    front = body.read().scan("front")
    assert np.all(front.ranges <= 2.0)
    assert not front.valid[540]  # the wall is 4.2 m away: nothing within 2 m


def test_ray_circle_intersection_analytic():
    angles = np.array([0.0, 0.02, math.pi])
    ranges = np.full(3, 30.0)
    cast_circles(0.0, 0.0, angles, np.array([[2.0, 0.0, 0.06]]), ranges)
    assert abs(ranges[0] - 1.94) < 1e-12
    off = 2.0 * math.sin(0.02)
    expect = 2.0 * math.cos(0.02) - math.sqrt(0.06**2 - off**2)
    assert abs(ranges[1] - expect) < 1e-12
    assert ranges[2] == 30.0  # behind the ray origin


def test_legs_are_seen_by_the_front_lidar_only_when_in_view(box_world):
    person = StandingPerson("p", 7.0, 3.0, math.pi, gait=Gait(leg_radius=0.06, hip=0.1))
    body = SimBody(
        box_world, np.random.default_rng(0), quiet(), agents=[person], pose=Pose2D(5.0, 3.0, 0.0)
    )
    front = body.read().scan("front")
    fx = 5.0 + front.mount.x
    legs = person.circles()
    # the beam toward each leg centre stops on the leg's near surface
    for lx, ly, r in legs:
        a = math.atan2(ly - 3.0, lx - fx)
        i = int(round((a - front.angle_min) / front.angle_increment))
        assert abs(front.ranges[i] - (math.hypot(lx - fx, ly - 3.0) - r)) < 0.01
    # 0.1-0.4 m apart (standing: one hip width)
    assert 0.1 <= math.hypot(*(legs[0, :2] - legs[1, :2])) <= 0.4
    # the rear lidar faces away: none of its returns lies on the legs
    frame = body.read()
    rear_pts = body.pose.transform_points(frame.scan("rear").points_robot())
    d = np.hypot(rear_pts[:, None, 0] - legs[None, :, 0], rear_pts[:, None, 1] - legs[None, :, 1])
    assert d.min() > 0.3


def test_walking_gait_legs_alternate():
    g = Gait(leg_radius=0.06, hip=0.08, stride=0.34, step_length=0.65)
    seps, leads = [], []
    for _ in range(100):
        g.advance(0.025)
        legs = g.legs(0.0, 0.0, 0.0, 1.0)
        seps.append(math.hypot(*(legs[0, :2] - legs[1, :2])))
        leads.append(legs[0, 0] > legs[1, 0])
    assert 0.1 <= min(seps) and max(seps) <= 0.4
    assert any(leads) and not all(leads)  # each leg leads in turn


def test_fan_circle_test_matches_the_full_test():
    from tourguide.sim.raycast import cast_circles_fan

    rng = np.random.default_rng(4)
    a0, inc, n = 2.5, math.radians(0.25), 1081  # a fan that wraps past +pi
    angles = a0 + inc * np.arange(n)
    circles = np.column_stack(
        [rng.uniform(-6, 6, 40), rng.uniform(-6, 6, 40), rng.uniform(0.05, 0.3, 40)]
    )
    full = cast_circles(0.1, -0.2, angles, circles, np.full(n, 30.0))
    fan = cast_circles_fan(0.1, -0.2, a0, inc, circles, np.full(n, 30.0))
    assert np.allclose(full, fan, atol=1e-9)
