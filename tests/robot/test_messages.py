"""Pose algebra and scan geometry of the message types."""

from __future__ import annotations

import math

import numpy as np
import pytest

from tourguide.robot.messages import LaserScan, Pose2D, wrap_angle


def test_wrap_angle_range():
    for a in np.linspace(-10, 10, 101):
        w = wrap_angle(a)
        assert -math.pi < w <= math.pi
        assert math.isclose(math.cos(w), math.cos(a), abs_tol=1e-12)
    assert wrap_angle(-math.pi) == math.pi


def test_compose_between_inverse_are_consistent():
    a = Pose2D(1.0, 2.0, 0.5)
    b = Pose2D(-0.3, 0.7, -2.0)
    c = a.compose(b)
    back = a.between(c)
    assert back.x == pytest.approx(b.x) and back.y == pytest.approx(b.y)
    assert back.theta == pytest.approx(b.theta)
    ident = a.compose(a.inverse())
    assert ident.as_tuple() == pytest.approx((0.0, 0.0, 0.0), abs=1e-12)


def test_transform_points_round_trip():
    pose = Pose2D(3.0, -1.0, math.pi / 2)
    pts = np.array([[1.0, 0.0], [0.0, 2.0]])
    world = pose.transform_points(pts)
    assert world == pytest.approx(np.array([[3.0, 0.0], [1.0, -1.0]]))
    assert pose.inverse_transform_points(world) == pytest.approx(pts)


def test_scan_points_use_angles_mount_and_validity():
    ranges = np.array([1.0, np.nan, 2.0, 40.0, np.inf])
    scan = LaserScan(0.0, ranges, -math.pi / 2, math.pi / 4, 0.02, 30.0, Pose2D(0.5, 0.0, math.pi))
    assert scan.valid.tolist() == [True, False, True, False, False]
    pts = scan.points_sensor()
    assert pts == pytest.approx(np.array([[0.0, -1.0], [2.0, 0.0]]), abs=1e-12)
    # mounted backwards 0.5 m ahead of the axle
    assert scan.points_robot() == pytest.approx(np.array([[0.5, 1.0], [-1.5, 0.0]]), abs=1e-12)
