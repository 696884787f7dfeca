"""The SLAM plug-in on a synthetic loop corridor with drifting odometry (constructed data)."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from tourguide.plugins.slam import SlamPlugin
from tourguide.plugins.slam.evaluation import ate_rmse
from tourguide.robot.mapio import load_map
from tourguide.robot.messages import (
    EventKind,
    LaserScan,
    Odometry,
    PersonEstimate,
    Pose2D,
    SensorFrame,
    TrackingResult,
    wrap_angle,
)

# --------------------------------------------------------------------------- a synthetic world


def _box(x0, y0, x1, y1):
    return [((x0, y0), (x1, y0)), ((x1, y0), (x1, y1)), ((x1, y1), (x0, y1)), ((x0, y1), (x0, y0))]


def _world() -> np.ndarray:
    """Segments (M×4) of a 22 × 14 m loop corridor (2.5 m wide) with pillars and alcoves."""
    segs = _box(0, 0, 22, 14) + _box(2.5, 2.5, 19.5, 11.5)
    for x, y in [(5, 0.3), (9, 0.3), (14.5, 0.3), (18, 0.3), (21.7, 5), (21.7, 9.5)]:
        segs += _box(x - 0.3, y - 0.3, x + 0.3, y + 0.3)
    for x, y in [(4, 13.6), (8.5, 13.6), (15, 13.6), (0.35, 7), (0.35, 4)]:
        segs += _box(x - 0.25, y - 0.25, x + 0.25, y + 0.25)
    segs += [((6, 2.5), (6, 1.8)), ((12, 11.5), (12, 12.3)), ((19.5, 6), (20.3, 6))]
    return np.array([[a[0], a[1], b[0], b[1]] for a, b in segs], dtype=float)


SEGS = _world()
BEAMS = 271
FOV = math.radians(270)


def raycast(pose: Pose2D, rng: np.random.Generator, max_range: float = 20.0) -> np.ndarray:
    ang = pose.theta - FOV / 2 + FOV / (BEAMS - 1) * np.arange(BEAMS)
    d = np.column_stack([np.cos(ang), np.sin(ang)])  # B×2
    p = np.array([pose.x, pose.y])
    a, b = SEGS[:, :2], SEGS[:, 2:]
    e = b - a  # M×2
    denom = d[:, None, 0] * e[None, :, 1] - d[:, None, 1] * e[None, :, 0]
    ap = a[None, :, :] - p
    with np.errstate(divide="ignore", invalid="ignore"):
        t = (ap[..., 0] * e[None, :, 1] - ap[..., 1] * e[None, :, 0]) / denom
        u = (ap[..., 0] * d[:, None, 1] - ap[..., 1] * d[:, None, 0]) / denom
    ok = (np.abs(denom) > 1e-12) & (t > 0) & (u >= 0) & (u <= 1)
    r = np.where(ok, t, np.inf).min(axis=1)
    r = r + rng.normal(0, 0.01, BEAMS)
    r[r > max_range] = np.inf
    return r


def _path() -> list[Pose2D]:
    """True poses at 10 Hz: around the corridor once and 12 m more, 1 m/s, turning in place."""
    way = [(1.25, 1.25), (20.75, 1.25), (20.75, 12.75), (1.25, 12.75), (1.25, 1.25), (13.0, 1.25)]
    out: list[Pose2D] = []
    theta = 0.0
    for (x0, y0), (x1, y1) in zip(way[:-1], way[1:], strict=True):
        heading = math.atan2(y1 - y0, x1 - x0)
        while abs(math.remainder(heading - theta, 2 * math.pi)) > 1e-9:
            step = max(min(math.remainder(heading - theta, 2 * math.pi), 0.1), -0.1)
            theta += step
            out.append(Pose2D(x0, y0, theta))
        n = int(math.hypot(x1 - x0, y1 - y0) / 0.1)
        for k in range(1, n + 1):
            out.append(Pose2D(x0 + (x1 - x0) * k / n, y0 + (y1 - y0) * k / n, theta))
    return out


def make_frames(seed: int = 1, jump_at: int | None = None):
    """(true poses, frames) with odometry drifting 3% in scale and 0.02 rad per metre."""
    rng = np.random.default_rng(seed)
    truth = _path()
    odom = Pose2D(0.0, 0.0, 0.0)
    frames = []
    for i, pose in enumerate(truth):
        if i:
            d = truth[i - 1].between(pose)
            dist = math.hypot(d.x, d.y)
            noisy = Pose2D(d.x * 1.03, d.y, d.theta * 1.01 + 0.02 * dist + rng.normal(0, 0.002))
            odom = odom.compose(noisy)
        if jump_at is not None and i == jump_at:
            odom = odom.compose(Pose2D(4.0, 0.0, 0.0))
        t = 0.1 * i
        ranges = raycast(pose, rng)
        scan = LaserScan(t, ranges, -FOV / 2, FOV / (BEAMS - 1), 0.05, 20.0, Pose2D(), "front")
        frames.append(SensorFrame(t, Odometry(t, odom), (scan,)))
    return truth, frames


def run_slam(frames, config=None, on_frame=None):
    slam = SlamPlugin({"slam": config or {}})
    states = []
    for i, f in enumerate(frames):
        if on_frame is not None:
            on_frame(slam, i, f)
        tr = TrackingResult(f.time, scans_without_guide=f.scans)
        states.append(slam.tourguide_slam_update(f, tr))
    return slam, states


def _ate(slam, truth):
    traj = slam.final_trajectory()
    est = np.array([[p.x, p.y] for _t, p in traj])
    ref = np.array([[p.x, p.y] for p in truth])
    return ate_rmse(est, ref)


@pytest.fixture(scope="module")
def loop_run():
    truth, frames = make_frames()
    slam, states = run_slam(frames)
    return truth, frames, slam, states


# --------------------------------------------------------------------------- tests


def test_loop_closure_corrects_odometry_drift(loop_run):
    truth, frames, slam, _states = loop_run
    odo = np.array([[f.odometry.pose.x, f.odometry.pose.y] for f in frames])
    ref = np.array([[p.x, p.y] for p in truth])
    odom_ate = ate_rmse(odo, ref)
    slam_ate = _ate(slam, truth)
    assert odom_ate > 0.5, odom_ate
    assert slam_ate < 0.1, (slam_ate, odom_ate)
    assert slam.stats.loop_closures >= 1
    # nodes every metre or half radian: about 72 m of travel
    assert 60 <= slam.stats.nodes <= 110
    assert len(slam.trajectory) == len(frames)


def test_nodes_are_spaced_by_travel_and_turn(loop_run):
    _truth, _frames, slam, _states = loop_run
    poses = [slam.estimate(n.id) for n in slam.nodes if n.mark_of is None]
    steps = [a.between(b) for a, b in zip(poses[:-1], poses[1:], strict=True)]
    for s in steps:
        assert math.hypot(s.x, s.y) < 1.3 and abs(s.theta) < 0.65
        assert math.hypot(s.x, s.y) > 0.8 or abs(s.theta) > 0.4


def test_grid_and_finalize_write_map_server_files(loop_run, tmp_path):
    truth, _frames, slam, _states = loop_run
    grid = slam.tourguide_slam_grid(None)
    assert grid is not None and grid.resolution == 0.05
    out = slam.tourguide_slam_finalize(tmp_path)
    assert set(out) == {"1"}
    saved = load_map(tmp_path / "floor_1.yaml")
    assert saved.data.shape == out["1"].data.shape
    assert (tmp_path / "graph.json").exists()
    # occupied cells lie on the true walls once the SLAM frame is aligned with the world
    traj = slam.final_trajectory()
    est = np.array([[p.x, p.y] for _t, p in traj])
    ref = np.array([[p.x, p.y] for p in truth])
    from tourguide.plugins.slam.evaluation import align_rigid

    rot, off = align_rigid(est, ref)
    occ = out["1"].cell_to_world(np.argwhere(out["1"].occupied())) @ rot.T + off
    seg_a, seg_b = SEGS[:, :2], SEGS[:, 2:]
    e = seg_b - seg_a
    t = np.clip(
        np.einsum("nmk,mk->nm", occ[:, None, :] - seg_a[None], e) / np.einsum("mk,mk->m", e, e),
        0,
        1,
    )
    dist = np.linalg.norm(occ[:, None, :] - (seg_a[None] + t[..., None] * e[None]), axis=2).min(1)
    assert len(occ) > 500
    assert np.mean(dist < 0.1) > 0.9


def test_mark_attaches_to_the_past_pose_and_the_guide():
    truth, frames = make_frames()
    frames = frames[:150]
    marks = {}

    def hook(slam, i, f):
        if i == 120:
            guide = PersonEstimate(1, f.time, 2.0, 0.5, is_guide=True)
            marks["id"] = slam.tourguide_slam_mark(frames[100].time, guide)

    slam, _ = run_slam(frames, on_frame=hook)
    nid = marks["id"]
    assert nid is not None and slam.nodes[nid].mark_of is not None
    robot = slam.tourguide_slam_locate(nid, "robot")
    traj = dict(slam.final_trajectory())
    at100 = traj[frames[100].time]
    assert robot.distance_to(at100) < 0.02
    guide = slam.tourguide_slam_locate(nid, "guide")
    expected = robot.compose(Pose2D(2.0, 0.5, 0.0))
    assert guide.distance_to(expected) < 1e-6
    assert slam.tourguide_slam_locate(9999, "robot") is None


def test_floors_get_their_own_grids(tmp_path):
    _truth, frames = make_frames()
    frames = frames[:300]

    def hook(slam, i, f):
        if i == 150:
            slam.tourguide_slam_set_floor("2", f.time)

    slam, states = run_slam(frames, on_frame=hook)
    assert states[100].floor == "1" and states[-1].floor == "2"
    floors = {n.floor for n in slam.nodes}
    assert floors == {"1", "2"}
    out = slam.tourguide_slam_finalize(tmp_path)
    assert set(out) == {"1", "2"}
    assert (tmp_path / "floor_2.yaml").exists()
    assert slam.tourguide_slam_grid("2") is not None
    assert slam.tourguide_slam_grid("3") is None


def test_odometry_jump_is_reported_and_handled():
    truth, frames = make_frames(jump_at=200)
    slam, states = run_slam(frames[:400])
    errors = [e for s in states for e in s.events if e.kind == EventKind.ERROR]
    assert len(errors) == 1 and "jumped" in errors[0].message
    assert slam.stats.jumps == 1
    assert _ate(slam, truth[:400]) < 0.15


def test_time_going_backwards_is_reported():
    _truth, frames = make_frames()
    f = frames[50]
    frames = frames[:60]
    back = SensorFrame(f.time - 1.0, f.odometry, f.scans)
    frames.insert(55, back)
    _slam, states = run_slam(frames)
    errors = [e for s in states for e in s.events if e.kind == EventKind.ERROR]
    assert errors and "backwards" in errors[0].message


def test_non_finite_ranges_are_dropped():
    _truth, frames = make_frames()
    bad = []
    for f in frames[:80]:
        s = f.scans[0]
        r = s.ranges.copy()
        r[::7] = np.nan
        r[3::11] = -np.inf
        bad.append(SensorFrame(f.time, f.odometry, (s.with_ranges(r),)))
    slam, _ = run_slam(bad)
    assert all(np.isfinite(n.points).all() for n in slam.nodes)
    assert slam.stats.nodes >= 5


def test_one_false_loop_closure_does_not_break_the_map(loop_run):
    truth, frames, _slam, _states = loop_run
    cov = np.diag([0.03**2, 0.03**2, 0.01**2])
    slam, _ = run_slam(frames[:450], {"robust_kernel": "huber"})
    a, b = 3, slam.nodes[-1].id
    true_rel = slam.estimate(a).between(slam.estimate(b))
    # a lone closure 3 m / 0.5 rad away from the estimate waits for confirmation: map intact
    added = slam.add_loop_closure(a, b, true_rel.compose(Pose2D(0.5, 3.0, 0.5)), cov)
    slam.optimize(5)
    ate = _ate(slam, truth[:450])
    assert not added and ate < 0.1, ate
    # then a false closure small enough (0.3 m) to be added at once (the held one cannot
    # confirm it: their corrections differ by metres) bends the map only locally
    added = slam.add_loop_closure(a, b, true_rel.compose(Pose2D(0.2, 0.2, 0.05)), cov)
    slam.optimize(5)
    robust = _ate(slam, truth[:450])
    assert added and robust < 0.2, robust


def test_final_batch_drops_a_lone_false_closure(loop_run):
    truth, frames, _slam, _states = loop_run
    slam, _ = run_slam(frames[:450])
    a, b = 3, slam.nodes[-1].id
    true_rel = slam.estimate(a).between(slam.estimate(b))
    cov = np.diag([0.03**2, 0.03**2, 0.01**2])
    # verified but unconfirmed: held online, offered to the final batch solve
    assert not slam.add_loop_closure(a, b, true_rel.compose(Pose2D(0.5, 3.0, 0.5)), cov)
    assert len(slam._unconfirmed) >= 1
    good = sum(f.kind == "loop" for f in slam._factors)
    slam.finish()
    assert slam.stats.final["closures_dropped"] >= 1
    assert slam.stats.final["closures_used"] >= good - 1
    assert _ate(slam, truth[:450]) < 0.1


def test_final_batch_keeps_a_true_large_closure_and_the_search_finds_more(loop_run):
    """A drifted loop without online closures (no candidate radius) whose single closure
    arrives after the online hold expired: the batch solve takes it (it agrees with
    everything else) and removes most of the drift; then the final search on the converged
    graph finds the other overlaps of the loop's two passes."""
    truth, frames, _slam, _states = loop_run
    cfg = {"loop_radius_m": 0.0, "loop_sigma_scale": 0.0, "final_loop_search": True}
    slam, _ = run_slam(frames[:700], cfg)
    assert slam.stats.loop_attempts == 0
    before = _ate(slam, truth[:700])
    a, b = 1, slam.nodes[-1].id
    # the true relative pose of the two nodes' frames (node poses are chair poses)
    ta = truth[int(round(slam.nodes[a].time / 0.1))]
    tb = truth[int(round(slam.nodes[b].time / 0.1))]
    cov = np.diag([0.03**2, 0.03**2, 0.01**2])
    slam.add_loop_closure(a, b, ta.between(tb), cov)
    slam.batch_optimize()
    assert slam.stats.final["closures_used"] == 1
    batch = _ate(slam, truth[:700])
    assert batch < 0.6 * before, (before, batch)
    found = slam.final_loop_search()
    assert found >= 3
    accepted = [r for r in slam.stats.loop_log if r["phase"] == "final" and r["accepted"]]
    assert len(accepted) == found
    assert all(abs(r["node"] - r["candidate"]) >= 20 for r in accepted)
    slam.batch_optimize()
    assert slam.stats.final["closures_used"] >= found
    assert _ate(slam, truth[:700]) < min(batch, 0.1), (batch, _ate(slam, truth[:700]))


def test_per_frame_path_is_odometry_between_nodes(loop_run):
    frames = loop_run[1][:250]
    calls = {"scan": 0}
    slam = SlamPlugin({"slam": {"track_scans": False}})
    real = slam._scan_data

    def counting(frame, tracking):
        calls["scan"] += 1
        return real(frame, tracking)

    slam._scan_data = counting
    for f in frames:
        slam.tourguide_slam_update(f, TrackingResult(f.time, scans_without_guide=f.scans))
    # scan points are built only for the frames that make a node
    assert calls["scan"] == slam.stats.nodes
    # and, with tracking at most every 0.3 s of 10 Hz frames, about one frame in three
    slam = SlamPlugin({"slam": {"track_interval_s": 0.3}})
    calls["scan"] = 0
    real = slam._scan_data
    slam._scan_data = counting
    for f in frames:
        slam.tourguide_slam_update(f, TrackingResult(f.time, scans_without_guide=f.scans))
    assert len(frames) / 3 - 5 <= calls["scan"] - slam.stats.nodes <= len(frames) / 3 + 5


def test_final_trajectory_joins_up_at_nodes(loop_run):
    """Frames between two nodes get the second node's correction spread over them: no jump
    bigger than the true motion between frames (0.1 m, 0.1 rad) plus a few centimetres."""
    truth, _frames, slam, _states = loop_run
    traj = slam.final_trajectory()
    steps = [a.between(b) for (_t, a), (_u, b) in zip(traj[:-1], traj[1:], strict=True)]
    assert max(math.hypot(s.x, s.y) for s in steps) < 0.16
    assert max(abs(s.theta) for s in steps) < 0.13


def _leading_odometry_frames(start: int = 150, n: int = 230):
    """The loop's poses ``start`` to ``n`` (5 m before the first corner and past it), turning 0.3 rad per 0.1 s frame in place, with odometry
    one frame ahead of the scans (MIT CSAIL's odometry leads its scans by about that)."""
    full = _path()
    truth, turning = [full[0]], 0
    for a, b in zip(full[:-1], full[1:], strict=True):
        if b.x == a.x and b.y == a.y:
            turning += 1
            if turning % 3:
                continue  # every third in-place step: 0.3 rad per frame
        truth.append(b)
    truth = truth[start:n]
    rng = np.random.default_rng(3)
    frames = []
    for i, pose in enumerate(truth):
        t = 0.1 * i
        ranges = raycast(pose, rng)
        scan = LaserScan(t, ranges, -FOV / 2, FOV / (BEAMS - 1), 0.05, 20.0, Pose2D(), "front")
        lead = truth[min(i + 1, len(truth) - 1)]
        frames.append(SensorFrame(t, Odometry(t, lead), (scan,)))
    return truth, frames


def test_heading_search_follows_scans_when_odometry_leads_them():
    truth, frames = _leading_odometry_frames()

    def heading_errors(cfg):
        slam, states = run_slam(frames, cfg)
        return slam, [
            abs(wrap_angle(s.pose.theta - p.theta)) for s, p in zip(states, truth, strict=True)
        ]

    slam, err = heading_errors({})
    assert slam.stats.track_searches >= 3  # one per fast-turn frame
    assert max(err) < 0.04, max(err)
    # without the search the ICP alone cannot pull a 0.3 rad error back
    _slam, err_icp = heading_errors({"track_turn_factor": 0.0})
    assert max(err_icp) > 0.15, max(err_icp)


def test_odometry_sigma_grows_with_the_turn_when_asked():
    turn = Pose2D(0.0, 0.0, 0.5)
    assert SlamPlugin()._odom_cov(turn)[0, 0] == pytest.approx(0.01**2)  # the 1 cm floor
    wide = SlamPlugin({"slam": {"odom_sigma_xy_per_rad": 0.1}})._odom_cov(turn)
    assert wide[0, 0] == pytest.approx(0.05**2) and wide[1, 1] == pytest.approx(0.05**2)


def test_bad_config_is_rejected():
    with pytest.raises(ValueError, match="robust_kernel"):
        SlamPlugin({"slam": {"robust_kernel": "tukey"}})
    with pytest.raises(ValueError, match="unknown keys"):
        SlamPlugin({"slam": {"nodes_every": 2}})


def test_default_plugin_is_registered():
    from tourguide.config import default_config
    from tourguide.plugins.manager import make_plugin_manager

    pm = make_plugin_manager(
        default_config(), defaults={"tourguide.slam": "tourguide.plugins.slam:make_plugin"}
    )
    assert pm.get_plugin("tourguide.slam") is not None
    assert Path(__file__).exists()
