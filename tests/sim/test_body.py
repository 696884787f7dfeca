"""Kinematics, odometry noise and collision counting of the simulated chair."""

from __future__ import annotations

import math

import numpy as np

from tourguide.robot.messages import Pose2D, VelocityCommand
from tourguide.sim.body import SimBody, SimSettings
from tourguide.sim.people import Gait, StandingPerson


def noiseless(**kw) -> SimSettings:
    s = SimSettings(range_noise=0.0, dropout_rate=0.0, odom_scale_sigma=0.0, odom_drift_deg_per_m=0.0,
                    odom_noise_dist=0.0, odom_noise_heading_deg=0.0, odom_noise_rot=0.0)  # fmt: skip
    for k, v in kw.items():
        setattr(s, k, v)
    return s


def test_velocity_and_acceleration_limits(box_world):
    body = SimBody(box_world, np.random.default_rng(0), noiseless(), pose=Pose2D(2.0, 3.0, 0.0))
    body.send(VelocityCommand(5.0, 0.0))
    speeds = []
    for _ in range(80):
        body.read()
        speeds.append(body.v)
    dv = np.diff([0.0] + speeds)
    assert np.all(dv <= 0.8 / 40 + 1e-12)  # acceleration limit 0.8 m/s²
    assert max(speeds) <= 1.0 + 1e-12 and math.isclose(speeds[-1], 1.0)
    body.send(VelocityCommand(0.0, -9.0))
    speeds = []
    for _ in range(80):
        body.read()
        speeds.append(body.v)
    assert math.isclose(body.w, -1.0)
    # braking is max_dec_v (2.0 m/s²): from 1.0 m/s to rest in 0.5 s (20 steps)
    dv = np.diff([1.0] + speeds)
    assert np.all(dv >= -2.0 / 40 - 1e-12) and dv[0] < -0.8 / 40
    assert speeds[19] == 0.0 and speeds[18] > 0.0


def test_arc_integration_is_exact(box_world):
    s = noiseless(max_acc_v=1e9, max_acc_w=1e9)
    body = SimBody(box_world, np.random.default_rng(0), s, pose=Pose2D(5.0, 2.0, 0.0))
    body.send(VelocityCommand(0.5, 0.5))  # a circle of radius 1 m around (5, 3)
    for _ in range(int(round(math.pi / 0.5 * 40))):  # half a turn
        frame = body.read()
    th = 251 * 0.5 / 40  # heading after 251 steps
    assert abs(body.pose.theta - th) < 1e-9
    assert abs(body.pose.x - (5.0 + math.sin(th))) < 1e-9
    assert abs(body.pose.y - (3.0 - math.cos(th))) < 1e-9
    # noiseless odometry integrates the same motion from the origin
    rel = Pose2D(5.0, 2.0, 0.0).between(body.pose)
    assert abs(frame.odometry.pose.x - rel.x) < 1e-9 and abs(frame.odometry.pose.y - rel.y) < 1e-9


def test_odometry_noise_is_seeded_and_of_the_configured_size(box_world):
    errors, headings = [], []
    for seed in range(12):
        s = noiseless(odom_scale_sigma=0.02, odom_drift_deg_per_m=1.0, odom_noise_dist=0.01,
                      odom_noise_heading_deg=0.5)  # fmt: skip
        body = SimBody(box_world, np.random.default_rng(seed), s, pose=Pose2D(1.0, 3.0, 0.0))
        body.send(VelocityCommand(1.0, 0.0))
        for _ in range(8 * 40):
            frame = body.read()
        true = body.distance_travelled
        errors.append(math.hypot(frame.odometry.pose.x, frame.odometry.pose.y) / true - 1)
        headings.append(math.degrees(frame.odometry.pose.theta) / true)
    errors, headings = np.array(errors), np.array(headings)
    assert 0.005 < np.std(errors) < 0.05  # of the order of 2 % in distance
    assert 0.3 < np.std(headings) < 2.5  # of the order of 1 degree per metre
    # the same seed gives the same odometry
    a = SimBody(box_world, np.random.default_rng(3), SimSettings())
    b = SimBody(box_world, np.random.default_rng(3), SimSettings())
    for body in (a, b):
        body.send(VelocityCommand(0.5, 0.2))
    fa = [a.read() for _ in range(50)][-1]
    fb = [b.read() for _ in range(50)][-1]
    assert fa.odometry.pose == fb.odometry.pose
    assert np.array_equal(fa.scan("front").ranges, fb.scan("front").ranges)


def test_driving_into_a_wall_is_counted_and_never_passed_through(box_world):
    body = SimBody(box_world, np.random.default_rng(0), noiseless(), pose=Pose2D(8.0, 3.0, 0.0))
    body.send(VelocityCommand(1.0, 0.0))
    for _ in range(200):
        body.read()
    front_edge = body.pose.x + body.footprint.center_x + body.footprint.length / 2
    assert front_edge < 10.0  # the wall face is at x = 10
    assert len(body.collisions) == 1 and body.collisions[0].what == "wall"
    assert body.v == 0.0
    # backing off and bumping again is a second collision
    body.send(VelocityCommand(-0.5, 0.0))
    for _ in range(40):
        body.read()
    body.send(VelocityCommand(1.0, 0.0))
    for _ in range(200):
        body.read()
    assert len(body.collisions) == 2


def test_bumping_into_a_person_is_counted(box_world):
    person = StandingPerson("bob", 6.5, 3.0, math.pi, gait=Gait(leg_radius=0.06, hip=0.1))
    body = SimBody(
        box_world,
        np.random.default_rng(0),
        noiseless(),
        agents=[person],
        pose=Pose2D(4.0, 3.0, 0.0),
    )
    body.send(VelocityCommand(0.6, 0.0))
    for _ in range(200):
        body.read()
    assert [c.what for c in body.collisions] == ["bob"]
    assert body.pose.x + 0.8 < 6.5  # stopped at the legs, not through them
