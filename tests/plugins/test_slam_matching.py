"""Scan matching, the relation scorer, TUM files and the eval-relations command (constructed)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from tourguide.dialog.cli import main
from tourguide.plugins.slam.evaluation import (
    TrajectoryFormatError,
    ate_rmse,
    read_relations,
    read_tum,
    score_relations,
    write_tum,
)
from tourguide.plugins.slam.grid import LogOddsGrid
from tourguide.plugins.slam.scanmatch import Reference, correlative_search, icp, voxel_filter
from tourguide.robot.messages import Pose2D


def _room_points(corridor: bool = False) -> np.ndarray:
    """Wall points (m) of a 10 × 6 m room with a pillar, or of two long parallel walls."""
    s = np.arange(0, 1, 0.005)
    if corridor:
        xs = -20 + 40 * s
        return np.vstack(
            [
                np.column_stack([xs, np.full_like(xs, 1.0)]),
                np.column_stack([xs, np.full_like(xs, -1.0)]),
            ]
        )
    walls = [
        np.column_stack([-5 + 10 * s, np.full_like(s, -3)]),
        np.column_stack([-5 + 10 * s, np.full_like(s, 3)]),
        np.column_stack([np.full_like(s, -5), -3 + 6 * s]),
        np.column_stack([np.full_like(s, 5), -3 + 6 * s]),
        np.column_stack([1.5 + 0.5 * s, np.full_like(s, 1.0)]),
        np.column_stack([np.full_like(s, 1.5), 1.0 + 0.5 * s]),
    ]
    return np.vstack(walls)


def test_correlative_search_and_icp_recover_a_known_offset():
    world = _room_points()
    true = Pose2D(0.4, -0.3, 0.12)
    scan = true.inverse_transform_points(world)[::3]  # what a robot at `true` sees
    ref = Reference(voxel_filter(world, 0.05))
    pose, score, amb = correlative_search(ref, scan, Pose2D(), 0.6, 0.2)
    assert pose.distance_to(true) < 0.08 and abs(pose.theta - true.theta) < 0.02
    assert score > 0.8 and amb < 0.9
    m = icp(ref, scan, pose)
    assert m.ok and m.inlier_fraction > 0.95
    assert m.pose.distance_to(true) < 0.01 and abs(m.pose.theta - true.theta) < 0.002
    assert m.covariance.shape == (3, 3) and np.all(np.linalg.eigvalsh(m.covariance) > 0)


def test_a_featureless_corridor_is_ambiguous():
    world = _room_points(corridor=True)
    scan = world[np.abs(world[:, 0]) < 8][::2]
    ref = Reference(voxel_filter(world, 0.05))
    _pose, _score, amb = correlative_search(ref, scan, Pose2D(), 1.5, 0.1)
    assert amb > 0.95
    room = Reference(voxel_filter(_room_points(), 0.05))
    _p, _s, amb_room = correlative_search(room, _room_points()[::3], Pose2D(), 1.5, 0.1)
    assert amb_room < amb


def test_log_odds_grid_marks_free_and_hit_cells_and_grows():
    g = LogOddsGrid(0.05, max_range=10.0)
    ends = np.array([[3.0, 0.0], [0.0, 2.0], [30.0, 0.0]])
    g.insert(Pose2D(1.0, 1.0, 0.0), np.zeros((3, 2)), ends)
    occ = g.to_occupancy()
    hit = occ.world_to_cell(np.array([[4.02, 1.02]]))[0]
    free = occ.world_to_cell(np.array([[2.5, 1.02]]))[0]
    far = occ.world_to_cell(np.array([[11.5, 1.02]]))[0]
    assert occ.data[hit[0], hit[1]] > 0.65
    assert 0 <= occ.data[free[0], free[1]] < 0.45  # one free update: p = 0.40
    assert occ.data[far[0], far[1]] == -1  # the 30 m beam is free up to 10 m, then unknown
    unseen = occ.world_to_cell(np.array([[3.0, 2.5]]))[0]
    assert occ.data[unseen[0], unseen[1]] == -1
    g.insert(Pose2D(-30.0, 1.0, 0.0), np.zeros((1, 2)), np.array([[1.0, 0.0]]))
    assert g.to_occupancy().extent[0] <= -30.0


def test_relation_scorer_on_a_constructed_case(tmp_path):
    # ground truth: a robot driving a circle; the estimate is rotated and shifted as a whole
    # (relations do not see that) and has one pose off by 0.1 m and 0.02 rad
    t = np.arange(20) * 0.5
    truth = [Pose2D(3 * math.cos(a), 3 * math.sin(a), a + math.pi / 2) for a in t * 0.2]
    frame = Pose2D(5.0, -2.0, 1.0)
    est = [frame.compose(p) for p in truth]
    est[10] = est[10].compose(Pose2D(0.1, 0.0, 0.02))
    traj = tmp_path / "traj.tum"
    write_tum(traj, list(zip(t, est, strict=True)))
    rel = tmp_path / "x.relations"
    rows = []
    for i in range(19):
        r = truth[i].between(truth[i + 1])
        rows.append(f"{t[i]:.6f} {t[i + 1]:.6f} {r.x:.6f} {r.y:.6f} 0 0 0 {r.theta:.6f}")
    rows.append(f"{t[0] + 0.25:.6f} {t[2]:.6f} 0 0 0 0 0 0")  # needs interpolation
    rows.append("100.0 101.0 0 0 0 0 0 0")  # outside the trajectory
    rel.write_text("\n".join(rows) + "\n")
    times, poses = read_tum(traj)
    assert poses[3] == pytest.approx(est[3].as_tuple(), abs=1e-6)
    s = score_relations(times, poses, read_relations(rel)[:19])
    # relations 9->10 and 10->11 see the perturbation: translational errors 0.1 and ~0.1
    assert s.matched == 19 and s.interpolated == 0
    e = np.zeros(19)
    for k in (9, 10):
        a = Pose2D(*poses[k]).between(Pose2D(*poses[k + 1]))
        b = truth[k].between(truth[k + 1])
        e[k] = math.hypot(a.x - b.x, a.y - b.y)
    assert s.trans_mean == pytest.approx(e.mean(), abs=1e-5)
    assert s.rot_mean == pytest.approx(2 * 0.02 / 19, abs=1e-5)
    full = score_relations(times, poses, read_relations(rel))
    assert full.matched == 20 and full.total == 21 and full.interpolated == 1
    strict = score_relations(times, poses, read_relations(rel), interpolate=False)
    assert strict.matched == 19


def test_eval_relations_command(tmp_path, capsys):
    t = np.arange(5, dtype=float)
    poses = [Pose2D(float(i), 0.0, 0.0) for i in range(5)]
    write_tum(tmp_path / "t.tum", list(zip(t, poses, strict=True)))
    (tmp_path / "r.relations").write_text("0 1 1.05 0 0 0 0 0.01\n1 2 1 0 0 0 0 0\n")
    assert main(["eval-relations", str(tmp_path / "t.tum"), str(tmp_path / "r.relations")]) == 0
    out = capsys.readouterr().out
    assert "matched: 2 of 2" in out and "mean 0.0250 m" in out
    (tmp_path / "bad.tum").write_text("0 1 2\n")
    assert main(["eval-relations", str(tmp_path / "bad.tum"), str(tmp_path / "r.relations")]) == 2
    assert "bad.tum:1" in capsys.readouterr().err
    with pytest.raises(TrajectoryFormatError):
        read_relations(tmp_path / "missing.relations")


def test_ate_rmse_aligns_rigidly():
    ref = np.random.default_rng(0).uniform(-5, 5, (50, 2))
    c, s = math.cos(0.7), math.sin(0.7)
    est = ref @ np.array([[c, -s], [s, c]]).T + [3.0, -1.0]
    assert ate_rmse(est, ref) < 1e-9
    assert ate_rmse(est, ref, align=False) > 1.0


def _flaser_log(path, mount_x: float = 0.3) -> None:
    """A CARMEN log of a chair standing in a 6 m round room, its laser ``mount_x`` m ahead."""
    x, y, th = 1.0, 2.0, 0.5
    lx, ly = x + mount_x * math.cos(th), y + mount_x * math.sin(th)
    lines = []
    for k in range(6):
        t = 0.1 * k
        ranges = " ".join(["3.0"] * 180)
        lines.append(
            f"FLASER 180 {ranges} {lx:.4f} {ly:.4f} {th:.4f} {x:.4f} {y:.4f} {th:.4f} "
            f"{t:.3f} host {t:.3f}"
        )
    path.write_text("\n".join(lines) + "\n")


def test_slam_trajectory_in_the_laser_frame_adds_the_logs_mount(tmp_path):
    from tourguide.config import default_config
    from tourguide.dialog.commands.slam import run_log

    log = tmp_path / "room.clf"
    _flaser_log(log)
    base = run_log(log, default_config())
    laser = run_log(log, default_config(), pose_frame="laser")
    assert base["lidar_mount"] == pytest.approx([0.3, 0.0, 0.0], abs=1e-3)
    assert len(base["trajectory"]) == len(laser["trajectory"]) == 6
    for (tb, pb), (tl, pl) in zip(base["trajectory"], laser["trajectory"], strict=True):
        assert tb == tl
        ahead = pb.compose(Pose2D(0.3, 0.0, 0.0))
        assert (pl.x, pl.y, pl.theta) == pytest.approx((ahead.x, ahead.y, ahead.theta), abs=1e-3)
    with pytest.raises(ValueError, match="pose_frame"):
        run_log(log, default_config(), pose_frame="lidar")
