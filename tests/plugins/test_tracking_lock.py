"""Guide lock ("I am in front of you") and re-acquisition of a hidden guide, on constructed
scans (fifth pass: whole-program tours stalled on a wrong lock or an "I can't see you" loop,
and the guide was lost turning through a door ahead of the chair)."""

from __future__ import annotations

import dataclasses
import importlib.util
import math
from pathlib import Path

import numpy as np
import pytest

from tourguide.config import default_config
from tourguide.plugins.tracking.tracker import PeopleTracker, TrackingParams
from tourguide.robot.messages import EventKind, Pose2D

# the constructed-scan helpers of test_tracking.py (ray-cast legs and walls)
_spec = importlib.util.spec_from_file_location(
    "_tracking_scans", Path(__file__).with_name("test_tracking.py")
)
_scans = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(_scans)
cast, person = _scans.cast, _scans.person

#: the lock options of the shipped defaults, the rest thesis
PERSON_LIKE = {"lock_person_like": True, "lock_wide_half_angle": math.radians(60.0)}


def _stand_and_lock(params: TrackingParams, circles, seconds: float = 1.0):
    tracker = PeopleTracker(params, np.random.default_rng(0))
    n = int(seconds / 0.025)
    for k in range(n):
        t = k * 0.025
        tracker.update(t, Pose2D(), (cast(circles, time=t),))
    return tracker.lock_guide(n * 0.025)


def test_lock_takes_the_standing_guide_not_a_closer_table_leg():
    """A guide standing still (no filter: its legs never moved) 2 m ahead and a table leg
    1.2 m ahead: the thesis lock starts the filter on the closest leg observation (the table
    leg, as in the stalled care-home run); the person-like lock on the two-leg one."""
    circles = person(2.0, 0.3) + [(1.2, -0.2, 0.03)]
    thesis = _stand_and_lock(TrackingParams(), circles)
    assert thesis is not None and abs(thesis.x - 1.2) < 0.15
    g = _stand_and_lock(TrackingParams(**PERSON_LIKE), circles)
    assert g is not None and math.hypot(g.x - 2.0, g.y - 0.3) < 0.2


def test_lock_takes_a_two_leg_person_over_a_one_leg_thing():
    """Two tracked movers in front: a one-leg thing (a wheelchair's castor) closer, a person
    (two legs) farther; the person-like lock takes the person."""

    def run(params):
        tracker = PeopleTracker(params, np.random.default_rng(2))
        for k in range(60):
            t = k * 0.025
            castor = (1.4, -1.6 + 1.4 * t, 0.05)  # fast enough to start a filter
            circles = person(2.2, 0.5 - 0.4 * t, phase=9 * t) + [castor]
            tracker.update(t, Pose2D(), (cast(circles, time=t),))
        return tracker.lock_guide(1.5)

    closest = run(TrackingParams(lock_recent_s=10.0))
    assert closest is not None and closest.x < 1.6  # the castor
    g = run(TrackingParams(lock_recent_s=10.0, **PERSON_LIKE))
    assert g is not None and abs(g.x - 2.2) < 0.25


def test_lock_finds_a_guide_standing_50_degrees_to_the_side():
    """The simulated guide stands where the chair can see it, up to 57° to the side; the
    thesis region (±35°) holds nobody and the chair says "I can't see you" for ever."""
    circles = person(1.2, 1.4)  # bearing 49°, 1.84 m
    assert _stand_and_lock(TrackingParams(), circles) is None
    g = _stand_and_lock(TrackingParams(**PERSON_LIKE), circles)
    assert g is not None and math.hypot(g.x - 1.2, g.y - 1.4) < 0.2
    # the wide region takes only person-like things: a lone leg there is not locked
    assert _stand_and_lock(TrackingParams(**PERSON_LIKE), [(1.2, 1.4, 0.05)]) is None


def test_lock_takes_a_guide_standing_long_to_the_side_on_static_evidence():
    """A guide who has stood (jittering 2 cm) for 6 s at 1.3 m, 46° to the side (it could
    not get to the front spot; whole-program care-home run, default seed, t = 678 s): its
    filter ended as static and its legs are static evidence; the wide tier still takes the
    two-leg observation."""
    params = TrackingParams(static_evidence=True, **PERSON_LIKE)
    tracker = PeopleTracker(params, np.random.default_rng(0))
    jit = np.random.default_rng(2)
    for k in range(240):
        t = k * 0.025
        c = person(0.9 + jit.normal(0, 0.02), 0.94 + jit.normal(0, 0.02))
        tracker.update(t, Pose2D(), (cast(c, time=t),))
    g = tracker.lock_guide(6.0)
    assert g is not None and math.hypot(g.x - 0.9, g.y - 0.94) < 0.2


def test_lock_still_takes_a_guide_whose_spot_became_static_evidence():
    """A guide standing still (no filter) for 4 s in front of a still chair with odometry:
    its returns become static evidence after 1.5 s; the person-like lock still takes the
    two-leg observation (last tier) rather than nobody."""
    params = TrackingParams(static_evidence=True, **PERSON_LIKE)
    g = _stand_and_lock(params, person(1.8, 0.0), seconds=4.0)
    assert g is not None and abs(g.x - 1.8) < 0.2


def _turn_behind_a_door_frame(params: TrackingParams):
    """The guide walks straight away from the still chair (+x, 1 m/s, locked at 1.6 m), turns
    90° left at x = 3 m and walks on (+y); a 0.95 m door frame at x = 2.6 m (y 0.35-1.3) hides
    it for about 0.9 s. The coast carries the estimate on along +x, so the guide reappears
    1.3 m from the prediction, beyond the growing gate, and the filter coasts on until the
    hidden guide's timeout (4 s). Returns the loss events and the last guide estimate with
    the true position then."""
    tracker = PeopleTracker(params, np.random.default_rng(4))
    wall = [((2.6, 0.35), (2.6, 1.3))]
    events, last = [], None
    for k in range(int(7.0 / 0.025)):
        t = k * 0.025
        x, y = (1.0 + t, 0.0) if t < 2.0 else (3.0, t - 2.0)
        r = tracker.update(t, Pose2D(), (cast(person(x, y, 11 * t), wall, time=t),))
        if k == 24:
            assert tracker.lock_guide(t) is not None
        events += [e for e in r.events if e.kind == EventKind.GUIDE_LOST]
        if r.guide is not None:
            last = (r.guide, (x, y))
    return events, last


def test_guide_turning_behind_a_door_frame_is_reacquired_within_reach():
    # the 4 s hidden limit the scenario was built for (the default is 7 s since the eighth pass)
    base = dict(
        guide_occlusion=True, guide_gate_growth=0.5, guide_max_gate=1.0,
        guide_occluded_timeout_s=4.0,
    )  # fmt: skip
    events, _ = _turn_behind_a_door_frame(TrackingParams(**base))
    assert len(events) == 1  # the coast overshoots: lost (the fourth pass' door-turn loss)
    events, last = _turn_behind_a_door_frame(TrackingParams(guide_reach_speed=1.5, **base))
    assert events == []
    g, (x, y) = last
    assert math.hypot(g.x - x, g.y - y) < 0.3 and y > 4.0  # on the guide, long after the frame


def test_reach_never_takes_another_persons_legs():
    """While the guide is hidden, a passer-by with its own filter walks through the reach
    disc: the guide's filter does not take its observations."""
    params = TrackingParams(
        guide_occlusion=True, guide_gate_growth=0.5, guide_max_gate=1.0, guide_reach_speed=1.5
    )
    tracker = PeopleTracker(params, np.random.default_rng(5))
    wall = [((1.5, 0.0), (1.5, 1.2))]
    taken = False
    for k in range(int(3.0 / 0.025)):
        t = k * 0.025
        guide = person(2.5, -1.0 + 1.0 * t, 11 * t) if t < 1.8 else []  # then gone
        other = person(2.2 - 0.8 * t, -1.6, 9 * t + 1)  # walking across, 1.2-2 m away
        r = tracker.update(t, Pose2D(), (cast(guide + other, wall, time=t),))
        if k == 12:
            assert tracker.lock_guide(t) is not None
        if t > 1.9 and r.guide is not None and abs(r.guide.y + 1.6) < 0.3:
            taken = True
    assert not taken


def _turn_back_behind_a_wall(params: TrackingParams):
    """The guide walks across the chair's view at x = 2.5 m (+y, 1 m/s), goes behind a 0.8 m
    wall at x = 1.5 m, stands there 1.5 s, turns back and comes out where it went in (hidden
    for about 3.3 s). The straight coast leaves the wall's shadow and sits in plain view.
    Returns the loss events and the last guide estimate with the true position then."""
    return _stand_behind_a_wall(params, 1.5)


def test_guide_turning_back_behind_a_wall_is_not_lost_while_it_could_be_there():
    base = dict(guide_occlusion=True, guide_gate_growth=0.5, guide_max_gate=1.0)
    events, _ = _turn_back_behind_a_wall(TrackingParams(**base))
    assert len(events) == 1  # the coast ran on in plain view: lost after 1 s there
    events, last = _turn_back_behind_a_wall(TrackingParams(guide_reach_speed=1.5, **base))
    assert events == []
    g, y = last
    assert math.hypot(g.x - 2.5, g.y - y) < 0.3 and y < -0.2  # out again, tracked


def test_guide_vanishing_in_plain_view_is_lost_with_reach_too():
    params = TrackingParams(
        guide_occlusion=True, guide_gate_growth=0.5, guide_max_gate=1.0, guide_reach_speed=1.5
    )
    tracker = PeopleTracker(params, np.random.default_rng(0))
    walls = [((4.5, -3.0), (4.5, 3.0))]  # a wall far behind: every reachable spot is in view
    for k in range(40):
        t = k * 0.025
        tracker.update(t, Pose2D(), (cast(person(1.5, 0.5 - 0.5 * t, 11 * t), walls, time=t),))
    assert tracker.lock_guide(1.0) is not None
    lost = []
    for k in range(60):
        t = 1.0 + k * 0.025
        r = tracker.update(t, Pose2D(), (cast(walls=walls, time=t),))
        lost += [t for e in r.events if e.kind == EventKind.GUIDE_LOST]
    assert len(lost) == 1 and lost[0] == pytest.approx(1.975, abs=0.06)


def test_reach_does_not_jump_to_a_lone_leg_sized_thing():
    """The guide walking across the view is hidden for about 0.5 s by a pillar; a
    leg-sized post (no filter: it never moved; no static evidence: the chair has no odometry
    here) stands near the coasted prediction. The guide's filter must not jump onto it (in
    a whole-program care-home run the first reach version took clutter 1 m away and
    followed it for 10 s)."""
    params = TrackingParams(
        guide_occlusion=True, guide_gate_growth=0.5, guide_max_gate=1.0, guide_reach_speed=1.5
    )
    tracker = PeopleTracker(params, np.random.default_rng(7))
    pillar = [((1.6, 0.1), (1.6, 0.7))]
    on_post = 0
    for k in range(int(3.0 / 0.025)):
        t = k * 0.025
        y = -1.0 + 0.8 * t
        post = (3.2, 0.7, 0.04)
        r = tracker.update(t, None, (cast(person(2.5, y, 11 * t) + [post], pillar, time=t),))
        if k == 12:
            assert tracker.lock_guide(t) is not None
        if r.guide is not None and math.hypot(r.guide.x - 3.2, r.guide.y - 0.7) < 0.25:
            on_post += 1
    assert on_post == 0
    assert r.guide is not None and math.hypot(r.guide.x - 2.5, r.guide.y - y) < 0.3


def test_lock_near_takes_a_guide_announcing_from_beside_the_chair():
    """The guide could not get round to the front and announces from behind the chair's
    left (1.1 m, bearing 129°; the whole-program care-home run said "I can't see you" for
    1000 s). Seen by the rear lidar."""
    rear_mount = Pose2D(-0.3, 0.0, math.pi)

    def run(params):
        tracker = PeopleTracker(params, np.random.default_rng(0))
        for k in range(20):
            t = k * 0.025
            c = person(-0.7, 0.9)
            scans = (cast(c, time=t), cast(c, mount=rear_mount, time=t, frame="rear"))
            tracker.update(t, Pose2D(), scans)
        return tracker.lock_guide(0.5)

    assert run(TrackingParams(**PERSON_LIKE)) is None
    g = run(TrackingParams(lock_near_distance=1.5, **PERSON_LIKE))
    assert g is not None and math.hypot(g.x + 0.7, g.y - 0.9) < 0.2


def test_defaults_enable_the_person_like_lock_and_the_baseline_does_not():
    p = TrackingParams.from_config(default_config())
    assert p.lock_person_like and p.lock_wide_half_angle == pytest.approx(math.radians(60))
    assert p.lock_near_distance > 0
    # sixth pass: reach with the decaying coast and new-only re-acquisition (fewer losses on
    # 20 procedural stretches and both whole-program tours, docs/tracking.md)
    assert p.guide_reach_speed > 0 and p.guide_coast_tau_s > 0 and p.guide_reacquire_new
    from tourguide.plugins.tracking.simbench import BASELINE, config_with

    b = TrackingParams.from_config(config_with(BASELINE))
    assert not b.lock_person_like and b.lock_wide_half_angle == 0.0
    assert b.lock_near_distance == 0.0 and b.guide_reach_speed == 0.0
    assert b.guide_coast_tau_s == 0.0 and not b.guide_reacquire_new


def _stop_behind_a_pillar(params: TrackingParams):
    """The guide walks across the chair's view at x = 2.5 m (+y, 1 m/s), stops behind a
    pillar (x = 1.6 m, y -0.3..0.4: hidden for y -0.47..0.62 at x = 2.5) at y = 0.2, stands
    there 1.5 s and walks back out (-y). Two posts 0.24 m apart (a person-like pair that
    never moves, so no filter of its own) stand at y = 1.7 on the guide's line. Returns the
    loss events and the last guide estimate with the true position then."""
    tracker = PeopleTracker(params, np.random.default_rng(6))
    pillar = [((1.6, -0.3), (1.6, 0.4))]  # 0.7 m: static structure, not a leg
    posts = [(2.5, 1.58, 0.04), (2.5, 1.82, 0.04)]
    events, last = [], None
    for k in range(int(5.0 / 0.025)):
        t = k * 0.025
        y = -1.5 + t if t < 1.7 else (0.2 if t < 3.2 else 0.2 - (t - 3.2))
        walking = t < 1.7 or t >= 3.2
        r = tracker.update(
            t, Pose2D(), (cast(person(2.5, y, 11 * t if walking else 0.0) + posts, pillar, time=t),)
        )
        if k == 12:
            assert tracker.lock_guide(t) is not None
        events += [e for e in r.events if e.kind == EventKind.GUIDE_LOST]
        if r.guide is not None:
            last = (r.guide, (2.5, y))
    return events, last


def test_a_decaying_coast_does_not_carry_a_stopped_guide_into_clutter():
    base = dict(guide_occlusion=True, guide_gate_growth=0.5, guide_max_gate=1.0)
    # constant-velocity coast: the estimate runs on 2 m past the pillar and the grown gate
    # takes the posts (the guide paused behind a passer-by; the chair followed clutter)
    events, last = _stop_behind_a_pillar(TrackingParams(**base))
    assert events or math.hypot(last[0].x - 2.5, last[0].y - 1.7) < 0.3
    events, last = _stop_behind_a_pillar(TrackingParams(guide_coast_tau_s=0.5, **base))
    assert events == []
    g, (x, y) = last
    assert y < -1.0 and math.hypot(g.x - x, g.y - y) < 0.3  # back out, on the guide


def test_reacquisition_takes_nothing_that_stood_there_while_the_guide_was_in_view():
    base = dict(guide_occlusion=True, guide_gate_growth=0.5, guide_max_gate=1.0)
    # re-acquisition within reach takes the posts (two legs, not static evidence: no
    # odometry motion here), as it took furniture and coasted phantoms in the simulator
    _, last = _stop_behind_a_pillar(TrackingParams(guide_reach_speed=1.5, **base))
    assert math.hypot(last[0].x - 2.5, last[0].y - 1.7) < 0.3
    # the posts were in view while the guide was: not the guide coming out of hiding
    params = TrackingParams(guide_reach_speed=1.5, guide_reacquire_new=True, **base)
    events, last = _stop_behind_a_pillar(params)
    assert events == []
    g, (x, y) = last
    assert y < -1.0 and math.hypot(g.x - x, g.y - y) < 0.3


def _standing_guide_with_a_twin(params: TrackingParams):
    """A guide walks in 2 m ahead, is locked and stands (legs 0.24 m apart: one merged
    observation); a second filter starts right on that observation while the guide's own
    estimate sits 0.12 m off it (procedural 15, seventh pass: a filter on one leg of a
    standing guide took the observation every frame). Returns the loss events and the last
    guide estimate."""
    tracker = PeopleTracker(params, np.random.default_rng(3))
    events, last = [], None
    for k in range(int(4.0 / 0.025)):
        t = k * 0.025
        y = min(0.0, -0.8 + t)
        r = tracker.update(t, Pose2D(), (cast(person(2.0, y, 11 * t if y < 0 else 0.0), time=t),))
        if k == 12:
            assert tracker.lock_guide(t) is not None
        if k == 50:
            z = r.guide
            gi = tracker._guide_index()
            tracker.particles[gi, :, 0] += 0.12  # the guide's cloud a little off the legs
            tracker._new_track(np.array([2.0, 0.0]), t, confirmed=True)
            assert z is not None
        events += [e for e in r.events if e.kind == EventKind.GUIDE_LOST]
        if r.guide is not None:
            last = r.guide
    return events, last


def test_a_second_filter_on_a_standing_guide_does_not_starve_the_guides_filter():
    events, _ = _standing_guide_with_a_twin(TrackingParams())
    assert events  # thesis: the twin takes the merged observation, the guide is "not seen"
    events, last = _standing_guide_with_a_twin(TrackingParams(guide_twin_radius=0.35))
    assert events == [] and last is not None
    assert math.hypot(last.x - 2.0, last.y) < 0.15


def _stand_behind_a_wall(params: TrackingParams, stand_s: float):
    """The guide walks across the chair's view at x = 2.5 m (+y, 1 m/s), goes behind a 0.8 m
    wall at x = 1.5 m, stands there ``stand_s`` s (a guide waiting round a door for the
    chair), turns back and comes out where it went in. Returns the loss events and the last
    guide estimate with the true position then."""
    tracker = PeopleTracker(params, np.random.default_rng(6))
    wall = [((1.5, 0.0), (1.5, 0.8))]
    events, last = [], None
    back = 2.0 + stand_s
    for k in range(int((back + 2.0) / 0.025)):
        t = k * 0.025
        y = min(-1.0 + t, 1.0) if t < back else 1.0 - (t - back)
        r = tracker.update(t, Pose2D(), (cast(person(2.5, y, 11 * t), wall, time=t),))
        if k == 12:
            assert tracker.lock_guide(t) is not None
        events += [e for e in r.events if e.kind == EventKind.GUIDE_LOST]
        if r.guide is not None:
            last = (r.guide, y)
    return events, last


def test_a_guide_waiting_hidden_round_a_wall_for_5_s_is_not_lost_with_the_defaults():
    """Care-home tour, eighth pass: three of six losses were a guide hidden behind a wall
    or door frame (a hairpin round it) for the whole 4 s the tracker allowed; the defaults
    allow 7 s (``guide_occluded_timeout_s``). The guide stands hidden 4.5 s (unseen about
    6 s) and comes out where it went in."""
    params = TrackingParams.from_config(default_config())
    events, last = _stand_behind_a_wall(params, 4.5)
    assert events == []
    g, y = last
    assert math.hypot(g.x - 2.5, g.y - y) < 0.3 and y < 0.0  # out again, tracked
    # the old 4 s limit loses it
    events, _ = _stand_behind_a_wall(dataclasses.replace(params, guide_occluded_timeout_s=4.0), 4.5)
    assert len(events) == 1
