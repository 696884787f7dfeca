"""Log readers and the log replay body: CARMEN lines, ROS 1 bags written here, bad input."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from tourguide.robot.body import BodyError
from tourguide.robot.log_body import LogBody, interpolate_odometry
from tourguide.robot.logs import (
    OdomRecord,
    ScanRecord,
    bag_messages,
    bag_scans,
    parse_carmen_line,
    read_bag,
    read_carmen,
)
from tourguide.robot.messages import Odometry, Pose2D, VelocityCommand

REPO = next(p for p in Path(__file__).resolve().parents if (p / "pyproject.toml").exists())
DATA = REPO.parent / "shared" / "data"


def flaser(t: float, ranges: list[float], x=1.0, y=2.0, th=0.5) -> str:
    r = " ".join(f"{v:.2f}" for v in ranges)
    return f"FLASER {len(ranges)} {r} {x} {y} {th} {x} {y} {th} {t:.6f} host {t - 100:.6f}"


def test_flaser_line_parses_geometry_and_no_return():
    rec = parse_carmen_line(flaser(5.0, [1.0, 81.91, 2.0]), 7)
    assert isinstance(rec, ScanRecord)
    s = rec.scan
    assert s.time == 5.0 and rec.line == 7
    assert s.angle_min == pytest.approx(-math.pi / 2)
    assert s.angle_increment == pytest.approx(math.pi / 2)
    assert not np.isfinite(s.ranges[1])
    assert s.valid.tolist() == [True, False, True]
    assert rec.odometry.pose == Pose2D(1.0, 2.0, 0.5)
    assert s.mount.distance_to(Pose2D()) < 1e-9


def test_odom_and_robotlaser_lines():
    odom = parse_carmen_line("ODOM 1.5 -2 0.3 0.4 0.1 0 12.5 host 0.1")
    assert isinstance(odom, OdomRecord)
    assert odom.odometry == Odometry(12.5, Pose2D(1.5, -2.0, 0.3), 0.4, 0.1)
    # laser 0.2 m ahead of a robot at (1, 0) heading 90°: laser pose (1, 0.2)
    line = (
        "ROBOTLASER1 0 -1.0 2.0 1.0 20.0 0.01 0 3 1.0 25.0 3.0 0 "
        f"1.0 0.2 {math.pi / 2} 1.0 0.0 {math.pi / 2} 0.1 0.0 0.5 0.5 0.0 42.0 host 1.0"
    )
    rec = parse_carmen_line(line)
    assert isinstance(rec, ScanRecord)
    assert rec.scan.time == 42.0
    assert rec.scan.angle_min == -1.0 and rec.scan.angle_increment == 1.0
    assert rec.scan.mount.x == pytest.approx(0.2) and abs(rec.scan.mount.y) < 1e-9
    assert rec.scan.valid.tolist() == [True, False, True]  # 25 m >= max range 20 m
    assert parse_carmen_line("PARAM robot_length 0.5") is None
    assert parse_carmen_line("# comment") is None


def test_corrupt_lines_are_reported_by_number_and_skipped(tmp_path):
    log = tmp_path / "bad.clf"
    log.write_text(
        "\n".join(
            [
                "# a comment",
                flaser(1.0, [1.0, 2.0, 3.0]),
                "FLASER 3 1.0 2.0",  # truncated
                "FLASER 3 1.0 x 3.0 0 0 0 0 0 0 2.0 host 0",  # not a number
                flaser(2.0, [1.0, float("nan"), 3.0]),
                "ODOM 1 2",  # truncated
                flaser(1.5, [1.0, 2.0, 3.0]),  # time goes backwards
            ]
        )
        + "\n"
    )
    issues = []
    records = list(read_carmen(log, issues.append))
    assert [r.line for r in records] == [2, 5, 7]
    assert [i.line for i in issues] == [3, 4, 6]
    assert "range_readings" in issues[0].message and str(log) in str(issues[0])
    body = LogBody(log)
    frames = []
    while (f := body.read()) is not None:
        frames.append(f)
    assert [f.time for f in frames] == [1.0, 2.0, 1.5]
    assert frames[1].scans[0].valid.tolist() == [True, False, True]  # NaN dropped
    lines = [i.line for i in body.issues]
    assert lines == [3, 4, 6, 7] and "backwards" in body.issues[-1].message
    body.send(VelocityCommand(0.5, 0.1, "follow"))
    assert body.commands == [(1.5, VelocityCommand(0.5, 0.1, "follow"))]
    assert body.lidars and body.lidars[0].beams == 3


def test_missing_or_wrong_files(tmp_path):
    with pytest.raises(BodyError, match="cannot read"):
        LogBody(tmp_path / "none.clf")
    fake = tmp_path / "x.bag"
    fake.write_text("hello")
    with pytest.raises(BodyError, match="not a ROS 1 bag"):
        LogBody(fake)


def test_interpolate_odometry_wraps_heading():
    a = Odometry(0.0, Pose2D(0, 0, 3.0), 1.0, 0.0)
    b = Odometry(1.0, Pose2D(2, 0, -3.0), 3.0, 0.0)
    m = interpolate_odometry(a, b, 0.5)
    assert m.pose.x == pytest.approx(1.0) and m.v == pytest.approx(2.0)
    assert abs(abs(m.pose.theta) - math.pi) < 1e-9  # through pi, not through 0


# --------------------------------------------------------------------------- bags


def _write_bag(path: Path) -> None:
    from rosbags.rosbag1 import Writer
    from rosbags.typesys import Stores, get_types_from_msg, get_typestore

    ts = get_typestore(Stores.ROS1_NOETIC)
    if "tf2_msgs/msg/TFMessage" not in ts.types:
        text = "geometry_msgs/TransformStamped[] transforms\n"
        ts.register(get_types_from_msg(text, "tf2_msgs/msg/TFMessage"))
    T = ts.types
    Time = T["builtin_interfaces/msg/Time"]
    Header = T["std_msgs/msg/Header"]

    def header(t: float, frame: str):
        return Header(
            seq=0, stamp=Time(sec=int(t), nanosec=int(round((t % 1) * 1e9))), frame_id=frame
        )

    def quat(yaw: float):
        return T["geometry_msgs/msg/Quaternion"](
            x=0.0, y=0.0, z=math.sin(yaw / 2), w=math.cos(yaw / 2)
        )

    vec = T["geometry_msgs/msg/Vector3"]
    with Writer(path) as w:
        c_static = w.add_connection("/tf_static", "tf2_msgs/msg/TFMessage", typestore=ts)
        c_odom = w.add_connection("/odom", "nav_msgs/msg/Odometry", typestore=ts)
        c_scan = w.add_connection("/scan", "sensor_msgs/msg/LaserScan", typestore=ts)
        tf = T["geometry_msgs/msg/TransformStamped"](
            header=header(1.0, "base_link"),
            child_frame_id="laser",
            transform=T["geometry_msgs/msg/Transform"](
                translation=vec(x=0.3, y=0.0, z=0.2), rotation=quat(math.pi)
            ),
        )
        msg = T["tf2_msgs/msg/TFMessage"](transforms=[tf])
        w.write(c_static, int(1e9), ts.serialize_ros1(msg, "tf2_msgs/msg/TFMessage"))
        cov = np.zeros(36)
        for i in range(5):  # odometry at t = 1, 2, 3, 4, 5: x = t - 1, yaw = 0.1 t
            t = 1.0 + i
            odom = T["nav_msgs/msg/Odometry"](
                header=header(t, "odom"),
                child_frame_id="base_link",
                pose=T["geometry_msgs/msg/PoseWithCovariance"](
                    pose=T["geometry_msgs/msg/Pose"](
                        position=T["geometry_msgs/msg/Point"](x=t - 1, y=0.0, z=0.0),
                        orientation=quat(0.1 * t),
                    ),
                    covariance=cov,
                ),
                twist=T["geometry_msgs/msg/TwistWithCovariance"](
                    twist=T["geometry_msgs/msg/Twist"](
                        linear=vec(x=1.0, y=0.0, z=0.0), angular=vec(x=0.0, y=0.0, z=0.1)
                    ),
                    covariance=cov,
                ),
            )
            w.write(c_odom, int(t * 1e9), ts.serialize_ros1(odom, "nav_msgs/msg/Odometry"))
            st = t + 0.5
            scan = T["sensor_msgs/msg/LaserScan"](
                header=header(st, "laser"),
                angle_min=-1.0,
                angle_max=1.0,
                angle_increment=1.0,
                time_increment=0.0,
                scan_time=0.1,
                range_min=0.1,
                range_max=10.0,
                ranges=np.array([1.0, float("inf"), 12.0], dtype=np.float32),
                intensities=np.zeros(3, dtype=np.float32),
            )
            w.write(c_scan, int(st * 1e9), ts.serialize_ros1(scan, "sensor_msgs/msg/LaserScan"))


@pytest.fixture(scope="module")
def small_bag(tmp_path_factory) -> Path:
    path = tmp_path_factory.mktemp("bag") / "small.bag"
    _write_bag(path)
    return path


def test_bag_scans_and_messages(small_bag):
    scans = list(bag_scans(small_bag, "/scan"))
    assert [s.time for s in scans] == pytest.approx([1.5, 2.5, 3.5, 4.5, 5.5])
    assert scans[0].valid.tolist() == [True, False, False]  # inf and >= range_max: no return
    topics = {t for t, _time, _m in bag_messages(small_bag)}
    assert topics == {"/tf_static", "/odom", "/scan"}
    with pytest.raises(ValueError, match="no topic /nothing"):
        list(bag_messages(small_bag, ["/nothing"]))


def test_bag_extra_types_register():
    from tourguide.robot.logs import _typestore

    store = _typestore({"leg_tracker/msg/Person": "geometry_msgs/Pose pose\nuint32 id\n"})
    assert "leg_tracker/msg/Person" in store.types


def test_read_bag_mount_and_log_body_interpolation(small_bag):
    recs = list(read_bag(small_bag))
    scan = next(r for r in recs if isinstance(r, ScanRecord)).scan
    assert scan.mount.x == pytest.approx(0.3) and abs(abs(scan.mount.theta) - math.pi) < 1e-6
    assert scan.frame == "scan"
    body = LogBody(small_bag)
    frames = []
    while (f := body.read()) is not None:
        frames.append(f)
    assert len(frames) == 5 and not body.issues
    # scan at 2.5 s: odometry halfway between t=2 (x=1) and t=3 (x=2)
    assert frames[1].odometry.pose.x == pytest.approx(1.5)
    assert frames[1].odometry.pose.theta == pytest.approx(0.25)
    # last scan (5.5 s) after the last odometry (5 s): held
    assert frames[-1].odometry.pose.x == pytest.approx(4.0)
    pts = frames[0].scans[0].points_robot()
    assert pts[0] == pytest.approx([0.3 - math.cos(-1.0), -math.sin(-1.0)], abs=1e-6)


@pytest.mark.skipif(not (DATA / "slam").is_dir(), reason="../shared/data/slam is absent")
def test_public_logs_open():
    body = LogBody(DATA / "slam" / "mit-csail.clf", max_duration=20.0)
    n = 0
    while body.read() is not None:
        n += 1
    assert 80 < n < 120 and not body.issues
