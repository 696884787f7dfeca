"""Scenario tests of tracking + following on the simulator, and the simulator metrics.

Each scenario plays a short stretch of a tour through the Session (dialog, tracking,
following; SLAM/segmentation/navigation do not steer the chair in tour mode and are off) and
checks against the simulator's ground truth that the guide was followed without a collision
and without a loss.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from tourguide.plugins.following import Follower, FollowingParams, moving_average
from tourguide.plugins.tracking.simbench import (
    _parse_sets,
    guide_alone_time,
    loss_diagnosis,
    record_stretch,
    run_stretch_metrics,
    tour_metrics,
)
from tourguide.robot.body import Footprint
from tourguide.robot.messages import (
    LaserScan,
    Odometry,
    PersonEstimate,
    Pose2D,
    SensorFrame,
    TrackingResult,
)


@pytest.fixture(scope="module")
def care_home_stretch():
    return record_stretch("care_home", 22.0)


def test_care_home_stretch_follows_without_collision_or_loss(care_home_stretch):
    st = care_home_stretch
    m = tour_metrics(st)
    assert m["collisions"] == 0
    assert m["guide_losses"] == 0
    assert st.session.dialog.state == "following"
    assert 1.5 <= m["follow_distance_mean_m"] <= 3.5
    assert st.body.distance_travelled > 5.0  # it really went along (6.5 m in 22 s)
    # the tracker held the guide: CLEAR-MOT of the guide on ground truth
    assert m["mota_guide"] >= 0.95 and m["motp_m_guide"] < 0.2
    assert m["scan_ms_p50"] > 0 and m["scan_ms_p99"] >= m["scan_ms_p50"]
    assert 0 < m["scan_cpu_ms_p50"] <= m["scan_cpu_ms_p99"]


def test_loss_diagnosis_reports_truth_estimate_and_trace(care_home_stretch):
    from tourguide.robot.messages import Event, EventKind

    st = care_home_stretch
    tp = st.session.pm.get_plugin("tourguide.tracking")
    # pretend the guide was lost at the last frame where it was tracked
    k = max(i for i, g in enumerate(tp.log.guide) if g is not None)
    t, gid = tp.log.times[k], tp.log.guide[k]
    x, y = next((px, py) for pid, px, py in tp.log.people[k] if pid == gid)
    fake = Event(t, EventKind.GUIDE_LOST, "test", {"id": gid, "x": x, "y": y})
    st.session.events.append(fake)
    try:
        rows = [r for r in loss_diagnosis(st) if r["kind"] == "guide_lost"]
    finally:
        st.session.events.remove(fake)
    assert len(rows) == 1
    r = rows[0]
    assert r["estimate"] == (x, y) and r["in_sight"] is True
    # the tracked estimate was on the true guide: small error, good just now
    assert r["estimate_error"] < 0.5 and r["last_good_s"] == 0.0
    assert abs(r["distance"] - math.hypot(*r["guide_local"])) < 0.02
    assert 10 <= len(r["trace"]) <= 13 and r["trace"][-1][5] is True


def test_parse_sets():
    assert _parse_sets(["following.max_rot_vel=2.0", "tracking.method=cv"]) == {
        "following": {"max_rot_vel": 2.0},
        "tracking": {"method": "cv"},
    }
    with pytest.raises(ValueError, match="SECTION.KEY=VALUE"):
        _parse_sets(["max_rot_vel=2"])


def test_tour_metrics_keys_and_guide_alone_time(care_home_stretch):
    m = tour_metrics(care_home_stretch)
    for key in (
        "collisions",
        "guide_losses_per_km",
        "tour_time_ratio",
        "follow_distance_mean_m",
        "scan_ms_p50",
        "scan_ms_p99",
        "mota",
        "motp_m",
    ):
        assert key in m and math.isfinite(m[key]), key
    total, alone = guide_alone_time(care_home_stretch)
    assert 0 < alone <= total <= 22.0
    assert m["tour_time_ratio"] == pytest.approx(total / alone)
    assert m["mota"] <= 1.0 and 0 < m["motp_m"] < 0.75


def test_follow_distance_is_averaged_over_every_following_frame_of_the_lead(care_home_stretch):
    """The mean follow distance counts every frame the follower ran while the guide led (the
    follower's raw frame times against the rounded ground-truth times matched only a few
    frames, so the figure was the distance at two or three instants)."""
    from tourguide.plugins.tracking.simbench import _following_times

    st = care_home_stretch
    m = tour_metrics(st)
    lead = [
        r
        for r in st.body.groundtruth
        if "guide" in r and r["guide"]["phase"] == "lead" and r["t"] >= 6.0
    ]
    assert len(_following_times(st)) > 400
    assert m["follow_distance_samples"] >= 0.8 * len(lead) > 300
    dists = [math.hypot(r["guide"]["x"] - r["x"], r["guide"]["y"] - r["y"]) for r in lead]
    assert m["follow_distance_mean_m"] == pytest.approx(float(np.mean(dists)), abs=0.15)


def test_sim_seed_replays_the_same_tour_under_other_noise():
    """simbench ``--sim-seeds``: seed offset 0 is the tour's own (deterministic) run; another
    offset plays the same tour and configuration with other sensor noise and particle draws,
    so one configuration can be measured over several realizations."""
    a = run_stretch_metrics("care_home", 12.0, {}, sim_seed=0)
    b = run_stretch_metrics("care_home", 12.0, {}, sim_seed=0)
    c = run_stretch_metrics("care_home", 12.0, {}, sim_seed=1)
    assert a["distance_m"] > 1.0
    assert a["distance_m"] == b["distance_m"] and a["tour_time_s"] == b["tour_time_s"]
    assert c["distance_m"] != a["distance_m"]


def test_procedural_tour_with_pedestrians_cv():
    from tourguide.plugins.tracking.simbench import config_with
    from tourguide.sim.procedural import procedural_tour

    tour = procedural_tour(1, n_rooms=6, pedestrians=3)
    # cv as in the second pass: with the static-evidence grid (fourth pass, tuned on the
    # thesis filter) cv lost the guide on this stretch; that combination is not validated
    cfg = config_with({"tracking": {"static_evidence": False}})
    st = record_stretch(tour, 20.0, "cv", config=cfg)
    m = tour_metrics(st)
    assert m["collisions"] == 0
    assert m["guide_losses"] == 0
    # the chair kept up: it drove most of the way (4.8 m; 5.1 m when the body braked at
    # 0.8 m/s² instead of sim.max_dec_v) and stayed close on average
    assert st.body.distance_travelled > 4.0
    assert m["follow_distance_mean_m"] <= 3.5


# --------------------------------------------------------------------------- follower units


def _scan(points, t=0.0) -> LaserScan:
    n = 1440
    inc = 2 * math.pi / n
    r = np.full(n, 30.0)
    for x, y in np.asarray(points, float).reshape(-1, 2):
        i = int(round((math.atan2(y, x) + math.pi) / inc)) % n
        r[i] = min(r[i], math.hypot(x, y))
    return LaserScan(t, r, -math.pi, inc, 0.02, 30.0, Pose2D(), "front")


def _wall(p1, p2, step=0.02):
    p1, p2 = np.asarray(p1, float), np.asarray(p2, float)
    k = max(2, int(np.linalg.norm(p2 - p1) / step))
    return p1 + (p2 - p1) * np.linspace(0, 1, k)[:, None]


def _step(f, gx, gy, points=(), t=0.0, v=0.0):
    scan = _scan(points if len(points) else np.zeros((0, 2)), t)
    guide = PersonEstimate(1, t, gx, gy, is_guide=True)
    frame = SensorFrame(t, Odometry(t, Pose2D(), v, 0.0), (scan,))
    return f.command(frame, TrackingResult(t, (guide,), guide, (scan,)))


def test_swept_clearance_wall_ahead_and_alongside():
    f = Follower(FollowingParams(), Footprint())
    ahead = _wall((1.2, -1.0), (1.2, 1.0))
    free = f.swept_clearance(ahead, 1.0, 0.0, 2.0)
    # the front is 0.8 m ahead of the axle: 0.4 m to the wall less the 5 cm margin
    assert 0.3 <= free <= 0.36
    beside = _wall((-0.5, 0.38), (3.0, 0.38))  # 3 cm beside the chair's left side
    assert f.swept_clearance(beside, 1.0, 0.0, 1.0) == pytest.approx(1.0)  # no lock-in
    assert f.swept_clearance(beside, 1.0, 0.5, 1.0) < 0.5  # but turning into it is not
    # turning in place swings the rear corner into the wall too (the radius check)
    assert f.swept_clearance(beside, 0.0, -0.5, 0.5) < 0.5
    assert f.swept_clearance(beside, -0.3, 0.0, 0.5) == pytest.approx(0.5)  # backing out


def test_speed_capped_to_stop_before_an_obstacle():
    f = Follower(FollowingParams(goal="guide"), Footprint())
    # a low obstacle 0.45 m in front of the chair, the guide far ahead behind it
    pts = _wall((1.25, -0.2), (1.25, 0.2))
    out = _step(f, 4.0, 0.0, pts, v=0.3)
    p = f.p
    if out.command.v > 0:  # capped so that v²/2a + v·latency fits in the free distance
        room = f.swept_clearance(pts, out.command.v, out.command.w, 2.0)
        stop = out.command.v**2 / (2 * p.max_decel) + out.command.v * p.latency_s
        assert stop <= room + 1e-9  # the cap solves the stopping distance exactly
        assert out.command.v < p.max_trans_vel
    blocked = _step(f, 4.0, 0.0, _wall((0.83, -0.3), (0.83, 0.3)), t=0.025)
    assert blocked.command.v == 0.0


def test_trail_goal_follows_the_guides_path():
    f = Follower(FollowingParams(goal="trail"), Footprint())
    # the guide walked straight ahead to (3, 0) and then turned left to (3, 2)
    for k, y in enumerate(np.arange(0.0, 2.01, 0.1)):
        _step(f, 3.0, float(y), t=0.025 * k)
    assert abs(f.last_debug["target"]) < math.radians(5)  # still aiming at (3, 0)
    g = Follower(FollowingParams(goal="guide"), Footprint())
    _step(g, 3.0, 2.0)
    assert "target" in g.last_debug
    assert g.last_debug["target"] == pytest.approx(math.atan2(2.0, 3.0))


def test_trail_restarts_when_the_estimate_jumps():
    f = Follower(FollowingParams(goal="trail"), Footprint())
    _step(f, 3.0, 0.0)
    _step(f, 3.0, 3.0, t=0.025)  # 3 m in one cycle: a new lock, not a walk
    assert len(f.trail) == 1 and f.trail[0] == pytest.approx((3.0, 3.0))


def test_window_moving_average_marks_incomplete_ends():
    v = np.arange(10.0)
    avg = moving_average(v, 2, circular=False)
    assert np.all(np.isneginf(avg[:2])) and np.all(np.isneginf(avg[-2:]))
    assert avg[2:-2] == pytest.approx(v[2:-2])
    assert moving_average(v, 2, circular=True)[0] == pytest.approx((8 + 9 + 0 + 1 + 2) / 5)
