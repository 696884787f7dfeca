"""Unit tests of the person tracker on constructed scans (circles for legs, segments for walls)."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from tourguide.config import default_config
from tourguide.plugins.manager import make_plugin_manager
from tourguide.plugins.tracking.tracker import (
    PeopleTracker,
    StaticEvidence,
    TrackingParams,
    _systematic_resample,
    extract_legs,
    merge_legs,
    scan_points,
)
from tourguide.robot.messages import EventKind, LaserScan, Odometry, Pose2D, SensorFrame

LEG_R = 0.06


def cast(
    circles=(),
    walls=(),
    beams: int = 1081,
    fov: float = math.radians(270),
    range_max: float = 30.0,
    mount: Pose2D = Pose2D(),  # noqa: B008 (frozen dataclass)
    time: float = 0.0,
    frame: str = "front",
) -> LaserScan:
    """Ray-cast a scan: ``circles`` (x, y, r) and ``walls`` ((x1, y1), (x2, y2)) given in the
    robot frame; the sensor sits at ``mount``."""
    a = -fov / 2 + fov / (beams - 1) * np.arange(beams)
    d = np.column_stack([np.cos(a + mount.theta), np.sin(a + mount.theta)])
    o = np.array([mount.x, mount.y])
    r = np.full(beams, np.inf)
    for cx, cy, cr in circles:
        oc = o - np.array([cx, cy])
        b = d @ oc
        disc = b**2 - (oc @ oc - cr**2)
        t = -b - np.sqrt(np.maximum(disc, 0))
        r = np.where((disc > 0) & (t > 0), np.minimum(r, t), r)
    for p1, p2 in walls:
        p1, p2 = np.asarray(p1, float), np.asarray(p2, float)
        e = p2 - p1
        denom = d[:, 0] * (-e[1]) - d[:, 1] * (-e[0])
        w = p1 - o
        with np.errstate(divide="ignore", invalid="ignore"):
            t = (w[0] * (-e[1]) - w[1] * (-e[0])) / denom
            s = (d[:, 0] * w[1] - d[:, 1] * w[0]) / denom
        ok = (np.abs(denom) > 1e-12) & (t > 0) & (s >= 0) & (s <= 1)
        r = np.where(ok, np.minimum(r, t), r)
    r = np.where(np.isfinite(r) & (r < range_max), r, range_max)
    return LaserScan(time, r, -fov / 2, fov / (beams - 1), 0.02, range_max, mount, frame)


def person(x: float, y: float, phase: float = 0.0, spread: float = 0.12):
    """Two leg circles around (x, y), side by side across the robot's x axis, swinging."""
    s = spread * math.sin(phase)
    return [(x + s, y + 0.12, LEG_R), (x - s, y - 0.12, LEG_R)]


def frame_at(t: float, circles=(), walls=(), pose: Pose2D | None = None) -> SensorFrame:
    pose = pose or Pose2D()
    return SensorFrame(t, Odometry(t, pose), (cast(circles, walls, time=t),))


# --------------------------------------------------------------------------- observations


def test_extract_legs_finds_legs_and_rejects_walls():
    scan = cast(person(2.0, 0.0), walls=[((4.0, -3.0), (4.0, 3.0))])
    obs = extract_legs(*scan_points([scan]))
    # the wall seen between the legs is a short segment too (a false leg the initiation
    # checks must reject); near the person there are exactly the two legs
    near = obs.legs[np.hypot(obs.legs[:, 0] - 2.0, obs.legs[:, 1]) < 0.5]
    assert len(near) == 2
    for cy in (0.12, -0.12):
        d = np.hypot(obs.legs[:, 0] - 2.0, obs.legs[:, 1] - cy).min()
        assert d < LEG_R
    # the wall is one long segment: structure, not a leg
    assert len(obs.structure) > 100
    assert np.all(obs.structure[:, 0] > 3.9)


def test_extract_legs_size_limits():
    tiny = cast([(1.5, 0.0, 0.01)])  # 2 cm: too small to be a leg
    assert len(extract_legs(*scan_points([tiny])).legs) == 0
    big = cast([(1.5, 0.0, 0.5)])  # 1 m wide: too large
    assert len(extract_legs(*scan_points([big])).legs) == 0
    leg = cast([(1.5, 0.0, 0.08)])
    assert len(extract_legs(*scan_points([leg])).legs) == 1


def test_segments_never_span_two_scans():
    front = cast([(1.0, 0.0, LEG_R)], frame="front")
    rear = cast([(1.0, 0.0, LEG_R)], frame="rear")
    pts, sidx, bidx = scan_points([front, rear])
    obs = extract_legs(pts, sidx, bidx)
    assert len(obs.legs) == 2
    assert len(set(obs.segment[sidx == 0]) & set(obs.segment[sidx == 1])) == 0


def test_rear_mount_puts_points_behind():
    rear = cast([(-1.5, 0.0, LEG_R)], mount=Pose2D(-0.3, 0.0, math.pi), frame="rear")
    obs = extract_legs(*scan_points([rear]))
    assert len(obs.legs) == 1
    assert obs.legs[0, 0] == pytest.approx(-1.5 + LEG_R / 2, abs=0.05)


def test_merge_legs_is_conservative():
    legs = np.array([[1.0, 0.0], [1.0, 0.1], [3.0, 0.0], [3.0, 0.5]])
    merged = merge_legs(legs, 0.25)
    assert len(merged) == 3
    assert np.any(np.all(np.isclose(merged, [1.0, 0.05]), axis=1))
    # three in a row: only the mutual nearest pair merges
    row = np.array([[0.0, 0.0], [0.0, 0.2], [0.0, 0.45]])
    assert len(merge_legs(row, 0.25)) == 2


def test_bad_ranges_are_filtered():
    scan = cast(person(1.5, 0.0))
    r = scan.ranges.copy()
    r[::7] = np.nan
    r[3::11] = np.inf
    r[5::13] = -1.0
    pts, _, _ = scan_points([scan.with_ranges(r)])
    assert np.all(np.isfinite(pts))
    bad2d = LaserScan(0.0, np.ones((3, 3)), 0.0, 0.1)
    assert len(scan_points([bad2d])[0]) == 0
    tracker = PeopleTracker(TrackingParams())
    tracker.update(0.0, Pose2D(), (scan.with_ranges(r), bad2d))  # must not raise


def test_systematic_resample_vectorized():
    rng = np.random.default_rng(1)
    w = np.zeros((3, 50))
    w[0, 7] = 1.0
    w[1, :] = 1.0
    w[2, 49] = 1.0
    idx = _systematic_resample(w, rng)
    assert np.all(idx[0] == 7)
    assert np.all(idx[2] == 49)
    assert sorted(idx[1].tolist()) == list(range(50))


# --------------------------------------------------------------------------- filters


def walk(
    tracker: PeopleTracker,
    n: int,
    start=(1.0, 2.0),
    vel=(0.0, -1.0),
    dt=0.025,
    t0=0.0,
    walls=(),
    extra=(),
):
    """A person walking from ``start`` with ``vel`` (m/s), robot still; returns results."""
    out = []
    for k in range(n):
        t = t0 + k * dt
        x, y = start[0] + vel[0] * t, start[1] + vel[1] * t
        circles = person(x, y, phase=2 * math.pi * 1.8 * t) + list(extra)
        out.append(tracker.update(t, Pose2D(), (cast(circles, walls, time=t),)))
    return out


@pytest.mark.parametrize("method", ["thesis", "cv"])
def test_moving_person_gets_a_filter(method):
    tracker = PeopleTracker(TrackingParams(method=method), np.random.default_rng(0))
    table_leg = (1.5, -1.0, 0.03)
    res = walk(tracker, 60, start=(1.5, 1.2), vel=(0.0, -0.8), extra=[table_leg])
    last = res[-1]
    truth = np.array([1.5, 1.2 - 0.8 * 59 * 0.025])
    assert len(last.people) >= 1
    d = [math.hypot(p.x - truth[0], p.y - truth[1]) for p in last.people]
    assert min(d) < 0.2
    # the static table leg never became a person
    assert all(math.hypot(p.x - 1.5, p.y + 1.0) > 0.3 for r in res for p in r.people)


def test_static_leg_like_objects_do_not_start_filters():
    tracker = PeopleTracker(TrackingParams(), np.random.default_rng(0))
    for k in range(80):
        t = k * 0.025
        circles = [(1.0, 0.5, 0.04), (2.0, -0.5, 0.05), (1.5, 1.0, 0.06)]
        r = tracker.update(t, Pose2D(), (cast(circles, time=t),))
        assert not r.people


def test_no_filter_next_to_static_structure():
    # a leg-sized bump sliding along right in front of a wall: the previous scan had wall
    # points next to it, so it is not a person (§5.1.3, first check)
    tracker = PeopleTracker(TrackingParams(), np.random.default_rng(0))
    wall = [((2.0, -2.0), (2.0, 2.0))]
    for k in range(60):
        t = k * 0.025
        y = -1.0 + 1.0 * t
        r = tracker.update(t, Pose2D(), (cast([(1.9, y, 0.05)], wall, time=t),))
        assert not r.people


def test_no_second_filter_near_an_estimate():
    tracker = PeopleTracker(TrackingParams(), np.random.default_rng(0))
    res = walk(tracker, 80, start=(1.5, 1.2), vel=(0.0, -0.8))
    ids = {p.id for r in res for p in r.people}
    assert len(ids) == 1


@pytest.mark.parametrize("method", ["thesis", "cv"])
def test_two_people_keep_their_ids(method):
    tracker = PeopleTracker(TrackingParams(method=method), np.random.default_rng(2))
    seen: dict[int, list[float]] = {}
    for k in range(120):
        t = k * 0.025
        a = person(1.2 + 0.6 * t, 0.8, phase=11 * t)
        b = person(1.2 + 0.6 * t, -0.8, phase=11 * t + 1)
        r = tracker.update(t, Pose2D(), (cast(a + b, time=t),))
        for p in r.people:
            seen.setdefault(p.id, []).append(p.y)
    long_tracks = {i: ys for i, ys in seen.items() if len(ys) > 40}
    assert len(long_tracks) == 2
    sides = sorted(np.sign(np.mean(ys)) for ys in long_tracks.values())
    assert sides == [-1.0, 1.0]
    for ys in long_tracks.values():  # each id stayed on its own side: no switch
        assert np.all(np.sign(ys) == np.sign(ys[0]))


def test_odometry_compensation_for_rotation():
    tracker = PeopleTracker(TrackingParams(), np.random.default_rng(0))
    walk(tracker, 40, start=(2.0, 0.6), vel=(0.0, -0.5))
    # the person stops at world (2.0, 0.1); the chair now rotates in place at 0.5 rad/s
    world = np.array([2.0, 0.6 - 0.5 * 39 * 0.025])
    t0 = 40 * 0.025
    for k in range(40):
        t = t0 + k * 0.025
        pose = Pose2D(0.0, 0.0, 0.5 * (k + 1) * 0.025)
        local = pose.inverse_transform_points(world[None, :])[0]
        circles = person(local[0], local[1])
        r = tracker.update(t, pose, (cast(circles, time=t),))
    est = r.people[0]
    assert math.hypot(est.x - local[0], est.y - local[1]) < 0.1


def test_filter_ends_after_one_second_and_guide_lost_is_reported():
    params = TrackingParams()
    tracker = PeopleTracker(params, np.random.default_rng(0))
    walk(tracker, 40, start=(1.5, 0.5), vel=(0.0, -0.5))
    locked = tracker.lock_guide(1.0)
    assert locked is not None and locked.is_guide
    assert locked.unseen_s == 0.0  # seen in the frame it was locked on
    lost_events = []
    empty_scan_time = None
    unseen = []
    for k in range(60):  # the person vanishes
        t = 1.0 + k * 0.025
        r = tracker.update(t, Pose2D(), (cast(time=t),))
        lost_events += [e for e in r.events if e.kind == EventKind.GUIDE_LOST]
        if r.people:
            unseen.append((t, r.people[0].unseen_s))
        if not r.people and empty_scan_time is None:
            empty_scan_time = t
    assert len(lost_events) == 1
    # the estimate reports the time since its last observation (t ~ 0.975 s)
    assert unseen and all(u == pytest.approx(t - 0.975, abs=0.03) for t, u in unseen)
    # the last observation was at t ~ 0.975 s: the filter ends after 1 s (40 scans)
    assert empty_scan_time == pytest.approx(0.975 + 1.0, abs=0.06)
    assert tracker.guide() is None


def test_lock_guide_picks_closest_in_front():
    tracker = PeopleTracker(TrackingParams(), np.random.default_rng(0))
    for k in range(60):
        t = k * 0.025
        circles = (
            person(2.5, 0.8 - 0.6 * t, phase=9 * t)
            + person(1.4, -0.9 + 0.6 * t, phase=9 * t + 2)
            + person(-1.5, 0.5 - 0.5 * t, phase=9 * t + 1)
        )
        front = cast(circles, time=t)
        rear = cast(circles, mount=Pose2D(-0.3, 0.0, math.pi), time=t, frame="rear")
        tracker.update(t, Pose2D(), (front, rear))
    g = tracker.lock_guide(1.5)
    assert g is not None
    assert g.x == pytest.approx(1.4, abs=0.2)
    assert g.distance < 2.0


def test_lock_guide_none_when_nobody_in_front():
    tracker = PeopleTracker(TrackingParams(), np.random.default_rng(0))
    for k in range(40):
        t = k * 0.025
        rear = cast(
            person(-1.5, 0.5 - 0.5 * t, phase=9 * t),
            mount=Pose2D(-0.3, 0.0, math.pi),
            time=t,
            frame="rear",
        )
        tracker.update(t, Pose2D(), (rear,))
    assert tracker.lock_guide(1.0) is None


def test_lock_from_observation_of_a_standing_guide():
    tracker = PeopleTracker(TrackingParams(), np.random.default_rng(0))
    for k in range(10):
        tracker.update(k * 0.025, Pose2D(), (cast(person(1.6, 0.1), time=k * 0.025),))
    assert tracker.lock_guide(0.25) is not None
    off = PeopleTracker(TrackingParams(lock_from_observation=False), np.random.default_rng(0))
    for k in range(10):
        off.update(k * 0.025, Pose2D(), (cast(person(1.6, 0.1), time=k * 0.025),))
    assert off.lock_guide(0.25) is None


def test_guide_legs_removed_from_slam_scans():
    tracker = PeopleTracker(TrackingParams(), np.random.default_rng(0))
    wall = [((3.5, -3.0), (3.5, 3.0))]
    other = (1.0, -1.5, 0.05)
    for k in range(20):
        t = k * 0.025
        tracker.update(t, Pose2D(), (cast(person(1.6, 0.1) + [other], wall, time=t),))
    assert tracker.lock_guide(0.5) is not None
    scan = cast(person(1.6, 0.1) + [other], wall, time=0.525)
    r = tracker.update(0.525, Pose2D(), (scan,))
    out = r.scans_without_guide[0]
    changed = np.flatnonzero(out.ranges != scan.ranges)
    assert changed.size > 4
    assert np.all(out.ranges[changed] == scan.range_max)
    pts = scan.points_sensor(only_valid=False)[changed]
    assert np.all(np.hypot(pts[:, 0] - 1.6, pts[:, 1] - 0.1) < 0.3)  # only the guide's legs
    remaining = out.points_robot()
    assert np.hypot(remaining[:, 0] - 1.0, remaining[:, 1] + 1.5).min() < 0.1  # other kept
    legs = extract_legs(*scan_points([out])).legs
    assert np.hypot(legs[:, 0] - 1.6, legs[:, 1] - 0.1).min() > 0.5


def test_plugin_through_the_hooks():
    config = default_config()
    pm = make_plugin_manager(
        config, defaults={"tourguide.tracking": "tourguide.plugins.tracking:make_plugin"}
    )
    pm.hook.tourguide_session_start(
        config=config, clock=None, rng=np.random.default_rng(0), body=None
    )
    for k in range(30):
        t = k * 0.025
        r = pm.hook.tourguide_tracking_update(frame=frame_at(t, person(1.5, 0.6 - 0.8 * t, 9 * t)))
    assert r.people
    g = pm.hook.tourguide_tracking_lock_guide(time=0.75)
    assert g is not None
    r = pm.hook.tourguide_tracking_update(frame=frame_at(0.775, person(1.5, 0.0)))
    assert pm.hook.tourguide_tracking_guide().id == g.id
    assert r.guide is not None and r.guide.is_guide


def test_bad_method_is_a_clear_error():
    with pytest.raises(ValueError, match="method"):
        TrackingParams.from_config({"tracking": {"method": "kalman"}})


# --------------------------------------------------------------------------- real data

DATA = Path(__file__).resolve().parents[2].parent / "shared" / "data"


@pytest.mark.data
def test_annotated_bag_first_minute():
    if not (DATA / "tracking").exists():
        pytest.skip(f"{DATA} is absent: the annotated leg-tracking bag is not available")
    from tourguide.plugins.tracking.offline import default_bag_path, track_log

    bag = default_bag_path()
    run = track_log(bag, "/scan_base2", TrackingParams(), mode="guide", max_scans=600)
    assert run.score is not None and run.score.objects > 400
    assert run.score.mota > 0.9
    assert run.score.motp < 0.2
    # the shipped (person-like, wide/near) lock: the dialog model relocks only once the
    # followed person is back in front, not on a bystander beside the chair
    shipped = TrackingParams.from_config(default_config())
    run = track_log(bag, "/scan_base2", shipped, mode="guide", max_scans=600)
    assert run.score is not None and run.score.mota > 0.9
    assert run.score.false_positives <= 5


# --------------------------------------------------------------------------- occlusion


def test_line_of_sight_through_scans():
    from tourguide.plugins.tracking.tracker import line_of_sight

    wall = [((1.5, -0.5), (1.5, 0.5))]
    scan = cast(walls=wall)
    assert line_of_sight((scan,), np.array([3.0, 0.0]), 0.35) is False  # behind the wall
    assert line_of_sight((scan,), np.array([3.0, 2.0]), 0.35) is True  # beside it
    assert line_of_sight((scan,), np.array([1.4, 0.0]), 0.35) is True  # in front of it
    assert line_of_sight((scan,), np.array([-2.0, 0.0]), 0.35) is None  # outside the 270°
    rear = cast(mount=Pose2D(-0.3, 0.0, math.pi), frame="rear")
    assert line_of_sight((scan, rear), np.array([-2.0, 0.0]), 0.35) is True


def _walk_behind_a_door_frame(params: TrackingParams):
    """The guide walks across the chair's view at x = 2.5 m (1 m/s along +y) and is hidden
    by a 1.2 m wall at x = 1.5 m for about 1.6 s; locked before it goes behind."""
    tracker = PeopleTracker(params, np.random.default_rng(3))
    wall = [((1.5, 0.0), (1.5, 1.2))]
    events, ids, last, hidden = [], set(), None, None
    for k in range(141):
        t = k * 0.025
        y = -1.0 + 1.0 * t
        r = tracker.update(t, Pose2D(), (cast(person(2.5, y, 11 * t), wall, time=t),))
        events += [e for e in r.events if e.kind == EventKind.GUIDE_LOST]
        if k == 12:
            assert tracker.lock_guide(t) is not None
        if r.guide is not None:
            ids.add(r.guide.id)
            last = (r.guide, y)
            if k == 80:  # y = 1.0: behind the wall
                hidden = r.guide
    return events, ids, last, hidden


def test_guide_hidden_by_a_door_frame_is_lost_by_the_thesis_method():
    events, _ids, _last, _hidden = _walk_behind_a_door_frame(TrackingParams())
    assert len(events) == 1


def test_occlusion_aware_guide_track_coasts_and_reacquires():
    params = TrackingParams(guide_occlusion=True, guide_gate_growth=0.5, guide_max_gate=1.0)
    events, ids, last, hidden = _walk_behind_a_door_frame(params)
    assert events == [] and len(ids) == 1
    guide, y = last
    assert math.hypot(guide.x - 2.5, guide.y - y) < 0.2  # re-acquired, on the person
    # while hidden the estimate moved on with the fitted velocity (1 m/s along +y)
    assert hidden is not None and math.hypot(hidden.x - 2.5, hidden.y - 1.0) < 0.35
    assert hidden.vy == pytest.approx(1.0, abs=0.3) and abs(hidden.vx) < 0.3


def test_occlusion_aware_guide_vanishing_in_plain_view_is_still_lost():
    params = TrackingParams(guide_occlusion=True, guide_gate_growth=0.5, guide_max_gate=1.0)
    tracker = PeopleTracker(params, np.random.default_rng(0))
    walk(tracker, 40, start=(1.5, 0.5), vel=(0.0, -0.5))
    assert tracker.lock_guide(1.0) is not None
    lost = []
    for k in range(60):
        t = 1.0 + k * 0.025
        r = tracker.update(t, Pose2D(), (cast(time=t),))
        lost += [(t, e) for e in r.events if e.kind == EventKind.GUIDE_LOST]
    assert len(lost) == 1 and lost[0][0] == pytest.approx(1.975, abs=0.06)


def test_lock_prefers_a_person_who_just_walked_up_over_a_static_estimate():
    def run(params):
        tracker = PeopleTracker(params, np.random.default_rng(1))
        for k in range(161):
            t = k * 0.025
            # A walks in and has stood still at (1.4, -0.4) since t = 1 s (like a track that
            # latched onto a static thing); B walks up to (2.2, 0.4) and stops at t = 3.5 s
            ya = -0.4 + max(0.0, 1.0 - t) * 1.0
            xb = 2.2 + max(0.0, 3.5 - t) * 0.8
            circles = person(1.4, ya, 11 * min(t, 1.0)) + person(xb, 0.4, 11 * min(t, 3.5))
            tracker.update(t, Pose2D(), (cast(circles, time=t),))
        return tracker.lock_guide(4.0)

    closest = run(TrackingParams())
    assert closest is not None and abs(closest.x - 1.4) < 0.25  # person A (on one leg)
    recent = run(TrackingParams(lock_recent_s=2.0))
    assert recent is not None and abs(recent.x - 2.2) < 0.25  # person B


# --------------------------------------------------------------------------- static evidence


def test_static_evidence_builds_decays_and_survives_recentring():
    ev = StaticEvidence(cell=0.1, tau_s=10.0, size=64, radius=4.0)
    post = np.array([[1.05, 0.55]])
    for k in range(80):  # 2 s of a post seen at 40 Hz from a still chair
        ev.add(post, np.zeros(2), k * 0.025, 0.025)
    e = ev.evidence(post, 2.0)[0]
    assert 1.7 < e <= 2.0  # ~2 s of being occupied, a little decayed
    assert ev.evidence(post + [0.2, 0.0], 2.0)[0] == 0.0  # two cells away: nothing
    assert ev.evidence(post + [0.1, 0.0], 2.0, reach=1)[0] == pytest.approx(e)
    assert ev.evidence(post, 12.0)[0] == pytest.approx(e * math.exp(-1.0), rel=1e-3)
    # the chair drives 3 m away (beyond a quarter of the 6.4 m grid): the grid re-centres
    # and the post's evidence stays at the same odometry-frame place
    ev.add(np.zeros((0, 2)), np.array([3.0, 0.0]), 2.0, 0.025)
    assert ev.evidence(post, 2.0)[0] == pytest.approx(e)


def _table_and_walker(static: bool) -> tuple[int, float]:
    """A table's four legs (returns jittering 3 cm, as at grazing angles and with a moving
    chair) in front of a still chair for 8 s; from t = 5 s someone walks past. Returns the
    number of frames after t = 5.5 s with a track on a table leg, and the distance (m) of
    the closest track to the walker at the end."""
    tracker = PeopleTracker(TrackingParams(static_evidence=static), np.random.default_rng(0))
    jit = np.random.default_rng(3)
    legs = [(1.5, -1.0), (1.5, -1.6), (2.3, -1.0), (2.3, -1.6)]
    on_table = 0
    res = None
    for k in range(320):
        t = k * 0.025
        circles = [(x + jit.normal(0, 0.03), y + jit.normal(0, 0.03), 0.03) for x, y in legs]
        if t >= 5.0:
            circles += person(0.9, 1.5 - 0.8 * (t - 5.0), phase=2 * math.pi * 1.8 * t)
        res = tracker.update(t, Pose2D(), (cast(circles, time=t),))
        if t > 5.5 and any(
            min(math.hypot(p.x - x, p.y - y) for x, y in legs) < 0.3 for p in res.people
        ):
            on_table += 1
    assert res is not None
    walker = np.array([0.9, 1.5 - 0.8 * 2.975])
    near = min((math.hypot(p.x - walker[0], p.y - walker[1]) for p in res.people), default=9.0)
    return on_table, near


def test_static_evidence_rejects_furniture_legs_but_tracks_a_walker():
    thesis_on_table, thesis_walker = _table_and_walker(False)
    on_table, walker = _table_and_walker(True)
    assert thesis_on_table > 50  # the thesis checks let jittering table legs become people
    assert on_table == 0
    assert walker < 0.25 and thesis_walker < 0.25


def _guide_returns_to_where_it_stood(clear: float) -> float:
    """The guide walks up to (1.8, 0.2) and stands there, locked, until t = 7 s; steps out of
    view for 3 s (lost); walks back to the same spot (1 m/s from 1.3 m to its left) and
    stands there until t = 15 s. Returns the distance (m) from that spot to the nearest track
    at the end (9 when there is none)."""
    params = TrackingParams(static_evidence=True, static_person_clear=clear)
    tracker = PeopleTracker(params, np.random.default_rng(0))
    res = None
    for k in range(int(15.0 / 0.025)):
        t = k * 0.025
        if 7.0 <= t < 10.0:
            circles = []
        else:
            walk = max(0.0, 1.3 - (t - (0.0 if t < 7.0 else 10.0)))  # m still to go
            circles = person(1.8, 0.2 + walk, 11.0 * min(t, 1.3) if t < 7 else 11.0 * t)
            if walk == 0.0:
                circles = person(1.8, 0.2, 0.0)
        res = tracker.update(t, Pose2D(), (cast(circles, time=t),))
        if k == 80:
            assert tracker.lock_guide(t) is not None
    assert res is not None
    return min((math.hypot(p.x - 1.8, p.y - 0.2) for p in res.people), default=9.0)


def test_a_guide_standing_still_builds_no_static_evidence():
    assert _guide_returns_to_where_it_stood(0.4) < 0.25
    # without the clearance the spot became "static" and the returning guide is no track
    assert _guide_returns_to_where_it_stood(0.0) > 1.0
