"""Unit tests of the follower: bucket scores, zones, velocities and each safety stop."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from tourguide.plugins.following import Follower, FollowingParams, bucket_scores
from tourguide.robot.body import Footprint
from tourguide.robot.messages import (
    ControlOutput,
    EventKind,
    LaserScan,
    Odometry,
    PersonEstimate,
    Pose2D,
    SensorFrame,
    TrackingResult,
    VelocityCommand,
)


def scan_of_points(points, time=0.0) -> LaserScan:
    """A 360° scan (1440 beams) whose returns are the given robot-frame points."""
    n = 1440
    inc = 2 * math.pi / n
    r = np.full(n, 30.0)
    for x, y in np.asarray(points, float).reshape(-1, 2):
        i = int(round((math.atan2(y, x) + math.pi) / inc)) % n
        r[i] = min(r[i], math.hypot(x, y))
    return LaserScan(time, r, -math.pi, inc, 0.02, 30.0, Pose2D(), "front")


def wall(p1, p2, step=0.02):
    p1, p2 = np.asarray(p1, float), np.asarray(p2, float)
    k = max(2, int(np.linalg.norm(p2 - p1) / step))
    return p1 + (p2 - p1) * np.linspace(0, 1, k)[:, None]


def guide_at(distance, bearing_deg, t=0.0, pid=1):
    b = math.radians(bearing_deg)
    return PersonEstimate(pid, t, distance * math.cos(b), distance * math.sin(b), is_guide=True)


def step(f: Follower, guide, points=(), people=(), t=0.0, scans=True):
    scan = scan_of_points(points, t) if len(points) else scan_of_points(np.zeros((0, 2)), t)
    frame = SensorFrame(t, Odometry(t, Pose2D()), (scan,) if scans else ())
    all_people = tuple(people) + ((guide,) if guide else ())
    tr = TrackingResult(t, all_people, guide, (scan,) if scans else ())
    return f.command(frame, tr)


@pytest.fixture
def follower():
    """The thesis' controller: steer for the guide itself (the trail goal is tested below)."""
    return Follower(FollowingParams(goal="guide"), Footprint())


# --------------------------------------------------------------------------- buckets


def test_free_space_bucket_points_at_goal():
    angles = np.radians(np.arange(-180, 180, 2.5))
    goal = 2.0 * np.array([math.cos(0.5), math.sin(0.5)])
    dcf, score, avg = bucket_scores(np.zeros((0, 2)), goal, angles, 0.4, 2.0, 5)
    assert np.all(dcf == 2.0)
    best = angles[np.argmax(avg)]
    assert abs(best - 0.5) <= math.radians(2.5)
    i = np.argmax(score)
    assert score[i] == pytest.approx(
        2.0
        / (1 + np.hypot(*(2 * np.array([math.cos(angles[i]), math.sin(angles[i])]) - goal)) ** 2)
    )


def test_collision_free_distance_with_expansion():
    angles = np.array([0.0, math.pi / 2])
    pts = np.array([[1.5, 0.0]])
    dcf, _, _ = bucket_scores(pts, np.array([2.0, 0.0]), angles, 0.4, 2.0, 0)
    assert dcf[0] == pytest.approx(1.1)
    assert dcf[1] == pytest.approx(2.0)
    # a point beside the ray within the expansion radius blocks it earlier
    dcf, _, _ = bucket_scores(np.array([[1.5, 0.3]]), np.array([2.0, 0.0]), angles[:1], 0.4, 2.0, 0)
    assert dcf[0] == pytest.approx(1.5 - math.sqrt(0.4**2 - 0.3**2))


def test_moving_average_is_circular_over_five_each_side():
    angles = np.radians(np.arange(-180, 180, 2.5))
    rng = np.random.default_rng(0)
    pts = rng.uniform(-3, 3, (40, 2))
    _, score, avg = bucket_scores(pts, np.array([2.0, 0.0]), angles, 0.4, 2.0, 5)
    n = len(angles)
    for i in (0, 3, n // 2, n - 1):
        window = [score[(i + k) % n] for k in range(-5, 6)]
        assert avg[i] == pytest.approx(np.mean(window))


def test_wall_ahead_turns_heading_to_the_opening():
    f = Follower(FollowingParams(), Footprint())
    # wall straight ahead from y=-2 to y=0.5; the guide is beyond it, the opening is left
    pts = wall((1.6, -2.0), (1.6, 0.5))
    out = step(f, guide_at(3.5, 0.0), pts)
    assert f.last_debug["heading"] > math.radians(10)
    assert out.command.w > 0


# --------------------------------------------------------------------------- zones


def test_personal_zone_no_motion(follower):
    out = step(follower, guide_at(0.8, 40))
    assert out.command.is_stop and out.command.reason == "personal zone"


def test_intermediate_zone_rotates_in_place(follower):
    out = step(follower, guide_at(1.5, 30))
    assert out.command.v == 0.0
    expected = math.radians(30) / (math.pi / 2) * FollowingParams().max_rot_vel
    assert out.command.w == pytest.approx(expected)
    out = step(follower, guide_at(1.5, 5))
    assert out.command.is_stop  # within the dead band: already facing the guide


def test_intermediate_zone_radius_check_blocks_rotation(follower):
    # an obstacle beside the chair within the footprint radius, outside the footprint
    out = step(follower, guide_at(1.5, 60), [(0.0, 0.7)])
    assert out.command.is_stop and out.command.reason == "no room to turn"


def test_followable_zone_drives_toward_guide(follower):
    out = step(follower, guide_at(3.5, 0))
    assert out.command.v == pytest.approx(FollowingParams().max_trans_vel)
    assert abs(out.command.w) < 0.05
    near = step(follower, guide_at(2.2, 0)).command.v
    assert 0 < near < out.command.v  # slower close to the 2 m standoff


def test_rotational_velocity_clamp(follower):
    p = FollowingParams()
    out = step(follower, guide_at(3.5, 20))
    heading = follower.last_debug["heading"]
    assert abs(heading - math.radians(20)) <= math.radians(2.5)
    assert out.command.w == pytest.approx(heading / (math.pi / 2) * p.max_rot_vel)
    out = step(follower, guide_at(3.5, 70))
    assert out.command.w == pytest.approx((math.pi / 4) / (math.pi / 2) * p.max_rot_vel)


def test_turn_in_place_when_guide_behind(follower):
    out = step(follower, guide_at(3.0, 150))
    assert out.command.v == 0.0 and out.command.w > 0
    assert out.command.reason == "turn in place"


def test_never_more_than_90_degrees_from_guide():
    f = Follower(FollowingParams(), Footprint())
    # open space only to the right; the guide is to the left, behind a wall
    pts = np.concatenate([wall((-2, 1.0), (2.5, 1.0)), wall((2.0, -0.8), (2.0, 1.0))])
    step(f, guide_at(3.0, 60), pts)
    assert abs(f.last_debug["heading"] - math.radians(60)) <= math.radians(90)


# --------------------------------------------------------------------------- safety


def test_footprint_check_stops_and_says_so_once(follower):
    # boxed in: 2 cm ahead of the front and 2 cm beside both sides; nothing may move
    boxed = [(0.82, 0.0), (0.3, 0.37), (0.3, -0.37)]
    out = step(follower, guide_at(3.0, 0), boxed)
    assert out.command.is_stop
    # (here R_SO = 0 already asks for no motion, so there is nothing to announce)
    assert not follower.swept_clearance(np.array(boxed), 0.0, 0.5, 0.5) >= 0.5
    clear = step(follower, guide_at(3.0, 0), t=0.05)
    assert clear.command.v > 0
    back = step(follower, guide_at(3.0, 0), [(0.5, 0.3)], t=0.075)  # inside the footprint
    assert back.command.is_stop
    assert [e.kind for e in back.events] == [EventKind.COLLISION_STOP]
    again = step(follower, guide_at(3.0, 0), [(0.5, 0.3)], t=0.1)
    assert again.command.is_stop and not again.events  # said once per episode


def test_footprint_check_no_forward_motion_but_turning_away(follower):
    out = step(follower, guide_at(3.0, 0), [(0.82, 0.0)])  # 2 cm ahead of the front
    assert out.command.v == 0.0  # never drives into it; turning in place stays allowed


def test_person_in_path_pauses(follower):
    other = PersonEstimate(5, 0.0, 1.2, 0.1)
    out = step(follower, guide_at(3.5, 0), people=[other])
    assert out.command.is_stop and out.command.reason == "person in path"
    aside = PersonEstimate(5, 0.0, 1.2, 1.5)
    assert step(follower, guide_at(3.5, 0), people=[aside]).command.v > 0


def test_guide_too_far_event(follower):
    out = step(follower, guide_at(5.5, 0))
    assert EventKind.GUIDE_TOO_FAR in [e.kind for e in out.events]
    assert out.command.v > 0  # keeps following
    assert not step(follower, guide_at(5.6, 0), t=0.025).events


def test_guide_hidden_event_asks_once_per_unseen_spell():
    """``hidden_prompt_s``: GUIDE_HIDDEN once the guide's estimate has gone unseen that long,
    once per spell (again only after the guide was seen); never with the option off."""
    f = Follower(FollowingParams(goal="guide", hidden_prompt_s=2.0), Footprint())
    kinds = []
    for k, unseen in enumerate((0.0, 1.0, 1.9, 2.0, 2.5, 3.0, 0.0, 2.1)):
        g = replace(guide_at(2.5, 0, t=0.025 * k), unseen_s=unseen)
        out = step(f, g, t=0.025 * k)
        kinds.append(EventKind.GUIDE_HIDDEN in [e.kind for e in out.events])
    assert kinds == [False, False, False, True, False, False, False, True]
    off = Follower(FollowingParams(goal="guide"), Footprint())
    assert not step(off, replace(guide_at(2.5, 0), unseen_s=5.0)).events


def test_no_path_event():
    f = Follower(FollowingParams(expansion="radius"), Footprint())
    box = np.concatenate(
        [
            wall((0.9, -0.9), (0.9, 0.9)),
            wall((-0.9, 0.9), (0.9, 0.9)),
            wall((-0.9, -0.9), (0.9, -0.9)),
        ]
    )
    out = step(f, guide_at(3.0, 0), box)
    assert out.command.is_stop
    assert [e.kind for e in out.events] == [EventKind.NO_PATH]


def test_scan_timeout_stops(follower):
    assert step(follower, guide_at(3.0, 0), t=0.0).command.v > 0
    assert step(follower, guide_at(3.0, 0), t=0.1, scans=False).command.v > 0
    out = step(follower, guide_at(3.0, 0), t=0.25, scans=False)
    assert out.command.is_stop and out.command.reason == "scan timeout"
    assert [e.kind for e in out.events] == [EventKind.SCAN_TIMEOUT]
    assert step(follower, guide_at(3.0, 0), t=0.3).command.v > 0


def test_no_guide_stops(follower):
    assert step(follower, None).command.is_stop


def test_bad_config_is_clear():
    with pytest.raises(ValueError, match="expansion"):
        FollowingParams.from_config({"following": {"expansion": "huge"}})
    with pytest.raises(ValueError, match="unknown"):
        FollowingParams.from_config({"following": {"speed": 1.0}})


# --------------------------------------------------------------------------- closed loop


def test_closed_loop_corridor_follow():
    """Tracker + follower drive a simulated chair behind a walking guide around an L-shaped
    corridor with a pedestrian (self-contained ray caster; see plugins/tracking/bench.py)."""
    from tourguide.plugins.tracking.bench import corridor_follow

    m = corridor_follow(quick=True, method="thesis")
    assert m["collisions"] == 0
    assert m["guide_losses_per_km"] == 0
    assert m["tour_time_ratio"] < 1.1
    assert 1.5 <= m["follow_distance_mean_m"] <= 3.2
    assert m["travelled_m"] > 15


# --------------------------------------------------------------------------- keeping pace


def walking_guide(x, y, vx, vy, t=0.0):
    return PersonEstimate(1, t, x, y, vx, vy, is_guide=True)


def test_speed_match_keeps_the_guides_pace_at_the_standoff():
    base = Follower(FollowingParams(goal="guide"), Footprint())
    match = Follower(FollowingParams(goal="guide", speed_match=True, speed_gain=1.0), Footprint())
    g = walking_guide(2.1, 0.0, 0.8, 0.0)
    v_base = step(base, g).command.v
    v_match = step(match, g).command.v
    # thesis ratios: R_GAP = 0.1 / 0.5 of TV_max; matched: the guide's 0.8 m/s + 1.0 * 0.1 m
    assert v_base == pytest.approx(0.2 * FollowingParams().max_trans_vel, abs=1e-6)
    assert v_match == pytest.approx(0.9, abs=1e-6)
    # a guide walking toward the chair is not chased, and the gap term still closes in
    toward = step(match, walking_guide(2.4, 0.0, -0.8, 0.0)).command.v
    assert toward == pytest.approx(0.4, abs=1e-6)
    # standing guide at the standoff: no motion
    assert step(match, walking_guide(2.0, 0.0, 0.0, 0.0)).command.v == pytest.approx(0.0)


def test_ratio_cap_does_not_slow_a_chair_already_at_the_guides_pace():
    """Seed 001's ratios scale TV_max (a limit); ``ratio_cap`` takes the matched speed below
    that limit instead of scaling the matched speed by them (sixth pass: a chair following a
    guide at 30° to the side drove at 0.83 of its pace and never caught up)."""
    params = FollowingParams(goal="guide", speed_match=True, speed_gain=1.0, bias_deg=180.0)
    g = walking_guide(2.1 * math.cos(math.radians(30)), 2.1 * math.sin(math.radians(30)), 0.8, 0)
    v_guide = 0.8 * math.cos(math.radians(30))  # its speed away from the chair
    r_ad = 1.0 - 30.0 / 180.0
    scaled = step(Follower(params, Footprint()), g).command.v
    capped = step(Follower(replace(params, ratio_cap=True), Footprint()), g).command.v
    assert scaled == pytest.approx(r_ad * (v_guide + 0.1), abs=0.02)
    assert capped == pytest.approx(v_guide + 0.1, abs=0.02)
    # the limit still binds: far behind, the ratios scale TV_max
    far = walking_guide(4.0 * math.cos(math.radians(30)), 4.0 * math.sin(math.radians(30)), 0.8, 0)
    v_far = step(Follower(replace(params, ratio_cap=True), Footprint()), far).command.v
    assert v_far == pytest.approx(r_ad * params.max_trans_vel, abs=0.02)


def test_an_unseen_guides_prediction_is_a_place_to_go_not_a_person_to_face():
    """Seventh pass (procedural 1): the guide turned through a door and walked on hidden;
    its coasted estimate stood 1.5 m from the chair, the chair only turned to face it (the
    intermediate zone) and lost the guide. With ``unseen_sigma`` an uncertain estimate
    (particles spread, no observation) is approached to ``unseen_standoff``."""
    params = FollowingParams(goal="guide", speed_match=True, unseen_sigma=0.12)
    b = math.radians(-30)
    seen = PersonEstimate(1, 0.0, 1.5 * math.cos(b), 1.5 * math.sin(b), sigma=0.05, is_guide=True)
    hidden = replace(seen, sigma=0.4)
    c_seen = step(Follower(params, Footprint()), seen).command
    assert c_seen.v == 0.0 and c_seen.reason == "rotate"
    c_hidden = step(Follower(params, Footprint()), hidden).command
    assert c_hidden.v > 0.2 and c_hidden.reason.startswith("follow")
    # off by default (thesis zones), and the personal zone still holds
    assert step(Follower(replace(params, unseen_sigma=0.0), Footprint()), hidden).command.v == 0.0
    close = replace(hidden, x=0.9, y=0.0)
    assert step(Follower(params, Footprint()), close).command.reason == "personal zone"


def test_a_guide_unseen_in_the_intermediate_zone_is_looked_for_where_it_was_last_seen():
    """Tenth pass (door hairpins): the guide went through a door and turned behind the
    wall; its estimate stood at the jamb 1.5 m from the chair and the chair only turned to
    face it until the guide was lost. With ``look_after_s`` the chair drives (reason
    "look") to where the guide was last seen once it has been unseen that long; seen, or
    unseen briefly, the thesis zones hold."""
    params = FollowingParams(goal="guide", speed_match=True, look_after_s=1.0)
    f = Follower(params, Footprint())
    b = math.radians(25)
    seen = PersonEstimate(1, 0.0, 1.6 * math.cos(b), 1.6 * math.sin(b), is_guide=True)
    assert step(f, seen).command.reason == "rotate"  # seen in the intermediate zone
    stale = replace(seen, time=0.5, x=1.2, y=0.9, unseen_s=0.5)
    assert step(f, stale, t=0.5).command.reason == "rotate"  # not unseen long enough
    long_ = replace(stale, time=1.5, unseen_s=1.5)
    c = step(f, long_, t=1.5).command
    assert c.reason == "look" and c.v > 0.05
    assert c.w * b >= 0.0  # turning toward the last-seen place (ahead-left), not away
    # the personal zone does not apply to a place where nobody is seen
    near = replace(long_, x=0.6, y=0.3)
    assert step(f, near, t=1.6).command.reason == "look"
    # another guide's id: nothing known of where it was seen
    other = replace(long_, id=2)
    assert step(Follower(params, Footprint()), other, t=1.5).command.reason == "rotate"
    # off (the default): only faced
    off = Follower(replace(params, look_after_s=0.0), Footprint())
    step(off, seen)
    assert step(off, long_, t=1.5).command.reason == "rotate"
    assert FollowingParams().look_after_s == 0.0


def test_sight_clearance_measures_the_line_to_the_guide():
    f = Follower(FollowingParams(), Footprint())
    frame_pts = np.array([[1.2, 0.3], [1.2, -0.45]])  # a door frame 1.2 m ahead
    assert f.sight_clearance(frame_pts, 3.0, 0.0) == pytest.approx(0.3)
    # points near the guide (its legs, what it walks past) and behind the chair don't count
    assert f.sight_clearance(np.array([[2.8, 0.1], [-1.0, 0.0]]), 3.0, 0.0) == math.inf


def test_narrow_standoff_closes_up_at_a_door():
    params = FollowingParams(goal="guide", standoff_narrow=1.5, narrow_clearance=0.5)
    door = np.concatenate([wall((1.2, 0.45), (1.2, 2.0)), wall((1.2, -0.45), (1.2, -2.0))])
    g = walking_guide(1.8, 0.0, 1.0, 0.0)
    near_door = step(Follower(params, Footprint()), g, door).command
    assert near_door.v > 0.0 and near_door.reason.startswith("follow")
    # in the open the 1.8 m guide is inside the thesis' rotate zone... but it walks, so the
    # follow zone starts at the narrow standoff; the standoff itself stays 2 m: no speed
    open_space = step(Follower(params, Footprint()), g).command
    assert open_space.v == pytest.approx(0.0)
    # a guide standing at 1.8 m: the thesis zones (face the guide, no translation)
    standing = step(Follower(params, Footprint()), walking_guide(1.8, 0.0, 0.0, 0.0), door)
    assert standing.command.v == 0.0 and standing.command.reason == "facing guide"


def test_side_gap_counts_only_points_beside_the_chair():
    f = Follower(FollowingParams(), Footprint())
    fp = Footprint()
    assert f.side_gap(np.array([[0.3, fp.width / 2 + 0.15]])) == pytest.approx(0.15)
    # a door jamb straight ahead of the front is not a side gap (it used to read 0 and stop
    # the chair for good); R_DO and the footprint check deal with it
    ahead = fp.center_x + fp.length / 2 + 0.3
    assert f.side_gap(np.array([[ahead, 0.1]])) == math.inf


def test_wedged_chair_backs_out_when_the_rear_is_clear():
    params = FollowingParams(goal="guide", escape_speed=0.15, escape_distance=0.3)
    fp = Footprint()
    front = fp.center_x + fp.length / 2
    # a wall 3 cm in front of the chair and one 3 cm beside it: no forward motion, and a
    # turn in place would swing a corner into them; the guide is ahead to the right
    wedge = np.concatenate(
        [wall((front + 0.03, -1.0), (front + 0.03, 1.0)), wall((-0.2, 0.38), (front, 0.38))]
    )
    out = step(Follower(params, fp), guide_at(3.0, -40), wedge)
    assert out.command.v == pytest.approx(-0.15) and out.command.reason == "backing out"
    # with something right behind the chair too it stays put and says so
    back = fp.center_x - fp.length / 2
    boxed = np.concatenate([wedge, wall((back - 0.1, -1.0), (back - 0.1, 1.0))])
    stuck = step(Follower(params, fp), guide_at(3.0, -40), boxed)
    # (the rays toward the guide pass the wall beside the chair, so the swept check stops it)
    assert stuck.command.is_stop and stuck.command.reason in ("no path", "collision stop")
    assert stuck.events
    # off (the thesis): a plain stop
    plain = step(Follower(FollowingParams(goal="guide"), fp), guide_at(3.0, -40), wedge)
    assert plain.command.is_stop


def test_backing_out_is_held_for_escape_hold_before_driving_at_the_wall_again():
    """Procedural 16 (docs/tracking.md, "Eighth pass, follow-up"): a chair that overshot a
    door, nose near the wall, alternated every few cycles between backing out and driving
    at the wall again, backing 0.6 m in 8 s. Once it backs out it keeps backing for
    ``escape_hold`` m (at ``escape_speed``) while the rear stays clear."""
    fp = Footprint()
    front = fp.center_x + fp.length / 2
    back = fp.center_x - fp.length / 2
    side = wall((-0.2, 0.38), (front, 0.38))

    def wedge(gap):
        return np.concatenate([wall((front + gap, -1.0), (front + gap, 1.0)), side])

    def run(hold):
        f = Follower(FollowingParams(goal="guide", escape_speed=0.15, escape_hold=hold), fp)
        first = step(f, guide_at(3.0, -40), wedge(0.03), t=0.0)
        assert first.command.v == pytest.approx(-0.15)
        # a later cycle sees the way open (in procedural 16 the swept check let a forward
        # creep through for a cycle or two, then blocked it again)
        return f, step(f, guide_at(3.0, -40), (), t=1.0)

    _, retry = run(0.0)  # off: the next cycle drives on at once
    assert retry.command.v > 0.0
    f, held = run(0.3)
    assert held.command.v == pytest.approx(-0.15) and held.command.reason == "backing out (held)"
    # something right behind the chair ends the hold at once
    boxed = wall((back - 0.1, -1.0), (back - 0.1, 1.0))
    assert step(f, guide_at(3.0, -40), boxed, t=1.2).command.v >= 0.0
    # and the hold ends after escape_hold / escape_speed = 2 s
    f, _ = run(0.3)
    assert step(f, guide_at(3.0, -40), (), t=1.9).command.v == pytest.approx(-0.15)
    assert step(f, guide_at(3.0, -40), (), t=2.1).command.v > 0.0


# ------------------------------------------------ backing-out hold (escape_until_clear)


def _until_clear(hold: float = 0.3, **kw) -> FollowingParams:
    return FollowingParams(
        goal="guide", escape_speed=0.15, escape_hold=hold, escape_until_clear=True, **kw
    )


def _nose_at_wall(gap: float, behind: bool = False) -> np.ndarray:
    """A wall across ``gap`` m in front of the chair's front (the chair backs by moving it
    away), a post behind-left within the footprint radius (so the thesis' radius check
    refuses a turn in place, but a right turn's swept footprint misses it) and, with
    ``behind``, a wall 10 cm behind the chair."""
    fp = Footprint()
    front = fp.center_x + fp.length / 2
    parts = [wall((front + gap, -1.0), (front + gap, 1.0)), np.array([[-0.4, 0.6]])]
    if behind:
        back = fp.center_x - fp.length / 2
        parts.append(wall((back - 0.1, -1.0), (back - 0.1, 1.0)))
    return np.concatenate(parts)


def step_at(f: Follower, guide, points, t=0.0, theta=0.0, w_odo=0.0):
    """:func:`step` with the chair's odometry heading ``theta`` (rad) and turn rate
    ``w_odo`` (rad/s); ``points`` and ``guide`` are in the robot frame."""
    scan = scan_of_points(points, t)
    frame = SensorFrame(t, Odometry(t, Pose2D(0.0, 0.0, theta), 0.0, w_odo), (scan,))
    return f.command(frame, TrackingResult(t, (guide,), guide, (scan,)))


def test_escape_until_clear_backs_while_the_turn_is_blocked_then_turns():
    """Nose 3 cm from a wall, the guide ahead-right: the chair backs out and keeps backing
    while the footprint swept over the turn toward the heading would touch the wall
    (the front-left corner swings 7 cm forward), then turns in place toward it."""
    f = Follower(_until_clear(), Footprint())
    g = guide_at(3.0, -40)
    for t, gap in [(0.0, 0.03), (0.3, 0.06), (0.6, 0.10)]:
        c = step(f, g, _nose_at_wall(gap), t=t).command
        assert c.v == pytest.approx(-0.15) and c.w == 0.0 and c.reason == "backing out (held)"
    turn = step(f, g, _nose_at_wall(0.13), t=0.9).command
    assert turn.reason == "turn (after backing out)"
    assert turn.v == 0.0 and turn.w < 0.0  # toward the heading, on the right
    # the same frames without the hold: every cycle re-decides (here: backs out again)
    plain = Follower(FollowingParams(goal="guide", escape_speed=0.15), Footprint())
    assert step(plain, g, _nose_at_wall(0.13), t=0.9).command.reason == "backing out"


def test_escape_until_clear_ends_at_its_time_limits():
    """The backing ends after escape_hold / escape_speed (0.3 / 0.15 = 2 s) even while the
    turn stays blocked; the held turn ends after its own time (here the odometry never
    turns, so the turn is never done)."""
    g = guide_at(3.0, -40)
    f = Follower(_until_clear(), Footprint())
    step(f, g, _nose_at_wall(0.03), t=0.0)
    assert step(f, g, _nose_at_wall(0.06), t=1.9).command.reason == "backing out (held)"
    ended = step(f, g, _nose_at_wall(0.06), t=2.0).command
    assert ended.reason == "backing out"  # this cycle's own decision, not the hold's
    # a longer hold (0.6 m: 4 s) is still backing at 2 s
    f = Follower(_until_clear(0.6), Footprint())
    step(f, g, _nose_at_wall(0.03), t=0.0)
    assert step(f, g, _nose_at_wall(0.06), t=2.0).command.reason == "backing out (held)"
    # the turn: a quarter turn at most (about 1.35 rad at 0.6 rad/s) plus 1 s
    f = Follower(_until_clear(), Footprint())
    step(f, g, _nose_at_wall(0.03), t=0.0)
    assert step(f, g, _nose_at_wall(0.13), t=0.9).command.reason == "turn (after backing out)"
    assert step(f, g, _nose_at_wall(0.13), t=3.9).command.reason == "turn (after backing out)"
    assert step(f, g, _nose_at_wall(0.13), t=4.3).command.reason != "turn (after backing out)"


def test_escape_until_clear_ends_when_the_rear_is_blocked():
    g = guide_at(3.0, -40)
    f = Follower(_until_clear(), Footprint())
    assert step(f, g, _nose_at_wall(0.03), t=0.0).command.v < 0.0
    boxed = step(f, g, _nose_at_wall(0.06, behind=True), t=0.3).command
    assert boxed.v >= 0.0 and "held" not in boxed.reason
    # and the way behind opening again is a new decision of the cycle, not the old hold
    assert step(f, g, _nose_at_wall(0.06), t=0.4).command.reason == "backing out (held)"


def test_escape_until_clear_is_inert_when_off():
    """Off (the default) the time hold of escape_hold is unchanged: a later cycle that sees
    the way open still backs (escape_hold m). On, the open forward way ends the hold. Without
    escape_hold the option does nothing."""
    fp = Footprint()
    front = fp.center_x + fp.length / 2
    wedge = np.concatenate(
        [wall((front + 0.03, -1.0), (front + 0.03, 1.0)), wall((-0.2, 0.38), (front, 0.38))]
    )
    g = guide_at(3.0, -40)

    def run(params):
        f = Follower(params, fp)
        return [step(f, g, pts, t=t).command for t, pts in [(0.0, wedge), (1.0, ())]]

    off = run(replace(_until_clear(), escape_until_clear=False))
    assert [c.reason for c in off] == ["backing out", "backing out (held)"]
    on = run(_until_clear())
    assert on[1].v > 0.0 and on[1].reason == "follow"
    no_hold = FollowingParams(goal="guide", escape_speed=0.15)
    assert run(replace(no_hold, escape_until_clear=True)) == run(no_hold)


def test_forward_clear_needs_room_beyond_the_stopping_distance():
    """A slow uncut creep is no clear way when the wall lies within escape_distance beyond
    its stopping distance (procedural 16: such creeps ended the hold and the dither went
    on); nor is a slowed command, a turn, or the other of two alternating headings."""
    fp = Footprint()
    front = fp.center_x + fp.length / 2
    f = Follower(_until_clear(), fp)
    creep = ControlOutput(VelocityCommand(0.05, 0.0, "follow"))
    near = wall((front + 0.2, -1.0), (front + 0.2, 1.0))
    far = wall((front + 0.6, -1.0), (front + 0.6, 1.0))
    h = f.stop_horizon(0.05, 0.0)
    assert f.swept_clearance(near, 0.05, 0.0, h) == h  # the creep's own check: uncut
    assert not f.forward_clear(near, creep, 0.0, 0.0)
    assert f.forward_clear(far, creep, 0.0, 0.0)
    slowed = ControlOutput(VelocityCommand(0.05, 0.0, "follow (slowed)"))
    assert not f.forward_clear(far, slowed, 0.0, 0.0)
    assert not f.forward_clear(far, ControlOutput(VelocityCommand(0.0, 0.5, "follow")), 0.0, 0.0)
    assert not f.forward_clear(far, creep, 0.0, -2.5)  # the hold faces 143° to the right


def test_escape_until_clear_a_cut_turn_does_not_renew_the_time_limit():
    """Back, turn, turn cut (the wall is close again), back: within the first 2 s, so the
    hold always ends (it used to restart its limit at every cut turn)."""
    g = guide_at(3.0, -40)
    f = Follower(_until_clear(), Footprint())
    step(f, g, _nose_at_wall(0.03), t=0.0)
    assert step(f, g, _nose_at_wall(0.13), t=0.9).command.reason == "turn (after backing out)"
    cut = step(f, g, _nose_at_wall(0.06), t=1.5).command
    assert cut.v == pytest.approx(-0.15)
    assert step(f, g, _nose_at_wall(0.06), t=2.1).command.reason == "backing out"


def test_escape_until_clear_held_turn_keeps_its_direction_and_extent():
    """The held turn goes the way that was checked clear, through that part of the turn
    only (odometry frame), even when the buckets' heading flips to the other side."""
    f = Follower(_until_clear(), Footprint())
    right = guide_at(3.0, -40)
    step_at(f, right, _nose_at_wall(0.03), t=0.0)
    first = step_at(f, right, _nose_at_wall(0.13), t=0.9).command
    assert first.reason == "turn (after backing out)" and first.w < 0.0
    # the guide now left of the chair: the cycle's heading is on the left, the turn goes on
    left = guide_at(3.0, 60)
    on = step_at(f, left, _nose_at_wall(0.13), t=1.2, theta=-0.3).command
    assert on.reason == "turn (after backing out)" and on.w < 0.0
    # turned through the checked part (to within the dead band): the hold ends
    done = step_at(f, right, _nose_at_wall(0.13), t=1.5, theta=-1.3).command
    assert done.reason != "turn (after backing out)"


def test_escape_until_clear_backing_survives_odometry_turn_noise():
    """Procedural 16: the odometry's turn rate read 0.05-0.1 rad/s now and then while the
    chair backed straight, and each such cycle ended the hold ("still turning"). The held
    back-out now sweeps that arc as well; a real obstacle on it still ends the hold."""
    g = guide_at(3.0, -40)
    f = Follower(_until_clear(), Footprint())
    step_at(f, g, _nose_at_wall(0.03), t=0.0)
    noisy = step_at(f, g, _nose_at_wall(0.06), t=0.3, w_odo=0.08).command
    assert noisy.reason == "backing out (held)"
    # not a held back-out: the plain escape still refuses to back out while turning
    plain = Follower(FollowingParams(goal="guide", escape_speed=0.15), Footprint())
    assert step_at(plain, g, _nose_at_wall(0.03), w_odo=0.08).command.reason != "backing out"
    # an obstacle the arc (turning left while backing) would sweep into ends the hold
    fp = Footprint()
    back = fp.center_x - fp.length / 2
    post = np.array([[back - 0.3, -0.42]])  # behind-right, clear of the straight sweep
    assert f.swept_clearance(post, -0.15, 0.0, 0.33) >= 0.33
    arc = step_at(f, g, np.concatenate([_nose_at_wall(0.06), post]), t=0.6, w_odo=0.6)
    assert "held" not in arc.command.reason


def test_something_wedged_beside_the_chair_does_not_block_every_ray():
    """Another wheelchair's castor 8 cm beside the chair's right side (0.45 m from the axle,
    inside the 0.4 m expansion + thinning), a wall diagonal ahead-left, the guide down the
    hallway 22° to the right: every ray started inside the castor's expanded disc, so every
    D_CF was 0, "no path" for 1000 s (whole-program office tour, seed 2, both chairs stuck).
    Now the castor blocks only the rays that come closer to it."""
    fp = Footprint()
    castor = [
        (-0.06 + 0.05 * math.cos(a), -0.48 + 0.05 * math.sin(a)) for a in np.linspace(0, 6.2, 40)
    ]
    pts = np.concatenate([wall((-1.2, 1.4), (3.0, -0.45)), np.array(castor)])
    from tourguide.config import default_config

    shipped = FollowingParams.from_config(default_config())
    out = step(Follower(shipped, fp), guide_at(3.3, -22), pts)
    assert out.command.v > 0 and out.command.reason.startswith("follow")
    rays = np.radians([-5.0, -97.0])
    dcf, _s, _a = bucket_scores(pts, np.array([2.0, 0.0]), rays, 0.4, 2.0, 0)
    assert dcf[0] > 1.0 and dcf[1] < 0.05  # along the hallway free, into the castor not


def test_swept_check_samples_a_slow_creep_with_a_fast_turn():
    # a post 10 cm ahead of the front-right corner: turning left swings that corner into it
    f = Follower(FollowingParams(), Footprint())
    post = np.array([[0.90, -0.30], [0.90, -0.25], [0.90, -0.20]])
    turn_free = f.swept_clearance(post, 0.0, 1.0, 1.0)  # rad of pure turn
    assert 0.1 < turn_free < 0.2
    # creeping at v while turning at 1 rad/s: 5 cm of travel is a full turn; the corner
    # sweeps through the post on the way (a check sampling every 5 cm of travel saw the start
    # pose again and let the chair wedge its corner into a wall at RV_max 2.0)
    v = 0.05 / (2 * math.pi)
    assert f.swept_clearance(post, v, 1.0, 0.05) == pytest.approx(turn_free * v, abs=1e-3)
    frame = SensorFrame(0.0, Odometry(0.0, Pose2D(), v, 1.0), ())
    out = f._safe(frame, post, v, 1.0, "follow", [])
    assert out.command.is_stop  # cannot stop a 1 rad/s turn within 0.15 rad


def test_collision_stop_notice_is_debounced():
    f = Follower(FollowingParams(stop_notice_s=0.5, stop_rearm_s=3.0), Footprint())
    said = []

    def run(k0, k1, held):
        for k in range(k0, k1):
            f._stop_notice(held(k), k * 0.025, said)

    run(0, 36, lambda k: k < 16)  # held 0.4 s, then free 0.5 s: short holds are silent
    assert said == []
    run(36, 60, lambda k: True)  # held from 0.9 s: said once, 0.5 s into the hold
    assert len(said) == 1 and said[0].kind == EventKind.COLLISION_STOP
    assert said[0].time == pytest.approx(1.4, abs=0.03)
    run(60, 200, lambda k: k >= 140)  # free 2 s, held 3.5 s: not again (re-arm needs 3 s)
    assert len(said) == 1
    run(200, 520, lambda k: k >= 340)  # free 3.5 s, held again: said again
    assert len(said) == 2
    contact = Follower(FollowingParams(stop_notice_s=0.5, stop_rearm_s=3.0), Footprint())
    now = []
    contact._stop_notice(True, 0.0, now, now=True)  # a contact is said at once
    assert len(now) == 1


def test_prefer_open_takes_an_open_ray_when_the_average_peaks_on_a_jamb():
    # a door seen at an angle (procedural tour 2): wall ends ahead-left and behind-right, the
    # opening toward the guide only ~3 buckets wide; the ±5-bucket average peaks at 0°,
    # whose own ray hits the left wall 0.9 m ahead (the chair drove at it and stuck)
    pts = np.concatenate([wall((1.25, 0.3), (1.75, 0.95)), wall((0.35, -1.1), (0.9, -0.6))])
    guide = PersonEstimate(2, 0.0, 4.14, -0.81, is_guide=True)
    plain = Follower(FollowingParams(goal="guide"), Footprint())
    step(plain, guide, pts)
    assert abs(plain.last_debug["heading"]) < math.radians(3)  # between the openings
    f = Follower(FollowingParams(goal="guide", prefer_open=True, side_gap_floor=0.2), Footprint())
    out = step(f, guide, pts)
    h = f.last_debug["heading"]
    assert math.radians(-14) < h < math.radians(-5)  # through the opening
    assert f.swept_clearance(pts, 0.5, 0.0, 1.0) < 1.0  # straight ahead is blocked ...
    assert out.command.v > 0.05  # ... but the chair drives through the opening


def test_turn_in_place_when_the_front_is_blocked_but_the_turn_is_clear():
    # procedural tour 5: a wall end 7 cm ahead of the front-right corner (just outside the
    # turning circle), the target heading 70° right (below the 80° turn-in-place threshold):
    # every forward arc is blocked, turning right in place is clear (the chair backed out and
    # drove at the wall again, for 100 s)
    pts = wall((0.80, -0.5), (1.70, 0.9))
    frame = SensorFrame(0.0, Odometry(0.0, Pose2D(), -0.04, 0.0), ())
    plain = Follower(FollowingParams(max_rot_vel=2.0))
    assert plain.swept_clearance(pts, 0.0, -1.0, 1.0) >= 1.0
    assert plain._safe(frame, pts, 0.3, -0.5, "follow", []).command.is_stop
    f = Follower(FollowingParams(max_rot_vel=2.0, turn_when_blocked=True))
    out = f._safe(frame, pts, 0.3, -0.5, "follow", [])
    assert out.command.v == 0.0 and out.command.w == -0.5


def test_obstacle_memory_keeps_a_jamb_that_left_the_lidars_view():
    # a jamb 6 cm beside the front-left of the chair, seen once, then out of view (beside
    # the axle neither lidar sees it): turning left in place would swing the corner into it
    jamb = [(0.7, 0.42), (0.75, 0.42)]
    guide = guide_at(1.5, 60)  # intermediate zone, to the left: rotate in place

    def run(memory_s):
        f = Follower(FollowingParams(goal="guide", memory_s=memory_s), Footprint())
        step(f, guide, jamb, t=0.0)
        return step(f, guide, (), t=0.025), step(f, guide, (), t=1.0)

    seen_then_gone, much_later = run(0.5)
    assert seen_then_gone.command.w == 0.0  # still remembered: no turn into it
    assert much_later.command.w > 0  # forgotten after memory_s
    forgetful, _ = run(0.0)
    assert forgetful.command.w > 0  # without memory the chair turns into the jamb
