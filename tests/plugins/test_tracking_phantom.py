"""The phantom guide (``[tracking] guide_phantom_s``), on constructed scans: an unseen guide
estimate that stands still where a lidar can see the spot is no person hidden round a door
(the care-home tour's "phantom" losses: the guide walked on behind a door jamb while its
estimate stayed at the jamb, and the occlusion grace kept the stale estimate 7 s)."""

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

#: a wall 3 m ahead of the still chair with a 1 m door in it (y -0.5..0.5)
DOOR = [((3.0, 0.5), (3.0, 3.0)), ((3.0, -0.5), (3.0, -3.0))]
#: occlusion handling, reach, decaying coast and new-only re-acquisition as shipped
BASE = dict(
    guide_occlusion=True,
    guide_gate_growth=0.5,
    guide_max_gate=1.0,
    guide_reach_speed=1.5,
    guide_coast_tau_s=0.5,
    guide_reacquire_new=True,
)
DT = 0.025


def _pacer(t: float) -> list:
    """A second person pacing 1.8 <-> 2.6 m ahead, 1.2 m to the right, at 0.8 m/s."""
    x = 1.8 + 0.8 * (t % 1.0) if (t % 2.0) < 1.0 else 2.6 - 0.8 * (t % 1.0)
    return person(x, -1.2, 11 * t + 1)


def _vanish_at_the_door(
    params: TrackingParams,
    seconds: float,
    pacer: bool = False,
    waits_in_view: bool = False,
):
    """The guide walks up to the door (+x, 1.4 m/s; locked at 2 m), stands 1 s at
    (2.9, 0), then is gone (it stepped round the jamb: nothing of it is seen from t = 2 s on).
    Its estimate stays at the door, where the lidar sees nothing; places the guide could
    have walked to since (behind the wall) are hidden, so the occlusion grace applies.
    ``waits_in_view``: from t = 3.5 s a person stands still in plain view at (1.4, 2.6),
    3.0 m from where the guide was last seen (beyond ``guide_reach_max``): the guide walked
    on out of sight and waits for the chair.
    Returns the tracker, the times (s) of the loss events and the guide's id per frame."""
    tracker = PeopleTracker(params, np.random.default_rng(0))
    lost, ids = [], []
    for k in range(int(seconds / DT)):
        t = k * DT
        if t < 1.0:
            c = person(1.5 + 1.4 * t, 0.0, 11 * t)
        elif t < 2.0:
            c = person(2.9, 0.0)
        elif waits_in_view and t >= 3.5:
            c = person(1.4, 2.6)
        else:
            c = []
        if pacer:
            c = c + _pacer(t)
        r = tracker.update(t, Pose2D(), (cast(c, DOOR, time=t),))
        if k == 20:
            g = tracker.lock_guide(t)
            assert g is not None and abs(g.y) < 0.2  # the guide, not the pacer
        lost += [t for e in r.events if e.kind == EventKind.GUIDE_LOST]
        ids.append(tracker.guide_id)
    return tracker, lost, ids


def test_phantom_is_off_by_default_and_in_the_defaults_file():
    p = TrackingParams.from_config(default_config())
    assert p.guide_phantom_s == 0.0 and p.guide_phantom_radius == pytest.approx(0.1)
    assert TrackingParams().guide_phantom_s == 0.0


def test_a_still_estimate_in_plain_view_loses_its_grace():
    # off: the hidden places within reach keep the stale estimate until the 7 s limit
    _, lost, _ = _vanish_at_the_door(TrackingParams(**BASE), 6.0)
    assert lost == []
    _, lost, _ = _vanish_at_the_door(TrackingParams(**BASE), 9.5)
    assert len(lost) == 1 and lost[0] - 2.0 == pytest.approx(7.0, abs=0.1)
    # on: after guide_phantom_s standing still the unseen time counts again; about 0.5 s
    # counted before the reach disc reached behind the wall, so the 1 s loss comes ~0.5 s on
    for still in (0.5, 1.0):
        tracker, lost, _ = _vanish_at_the_door(TrackingParams(guide_phantom_s=still, **BASE), 6.0)
        assert len(lost) == 1
        unseen = lost[0] - 2.0
        assert still + 0.3 <= unseen <= still + 1.1
        assert tracker.guide_id is None and not tracker.guide_phantom  # reset with the loss


def test_an_estimate_that_moves_is_no_phantom():
    """The same vanishing guide with a phantom radius smaller than the estimate's drift:
    the mean never stays within the radius long enough, the grace stays."""
    params = TrackingParams(guide_phantom_s=1.0, guide_phantom_radius=0.0, **BASE)
    _, lost, _ = _vanish_at_the_door(params, 6.0)
    assert lost == []


def _stand_behind_a_wall(params: TrackingParams, stand_s: float):
    """The guide walks across the chair's view at x = 2.5 m (+y, 1 m/s), goes behind a 0.8 m
    wall at x = 1.5 m, stands there ``stand_s`` s and comes back out where it went in
    (test_tracking_lock's scenario). Returns the tracker, the loss events, the last guide
    estimate with the true y then, and whether the estimate ever stood still
    ``guide_phantom_s`` unseen."""
    tracker = PeopleTracker(params, np.random.default_rng(6))
    wall = [((1.5, 0.0), (1.5, 0.8))]
    events, last, still = [], None, False
    back = 2.0 + stand_s
    for k in range(int((back + 2.0) / DT)):
        t = k * DT
        y = min(-1.0 + t, 1.0) if t < back else 1.0 - (t - back)
        r = tracker.update(t, Pose2D(), (cast(person(2.5, y, 11 * t), wall, time=t),))
        if k == 12:
            assert tracker.lock_guide(t) is not None
        gi = tracker._guide_index()
        if gi is not None:
            g = tracker.tracks[gi]
            still |= t - max(g.still_since, g.last_seen) >= params.guide_phantom_s
        events += [e for e in r.events if e.kind == EventKind.GUIDE_LOST]
        if r.guide is not None:
            last = (r.guide, y)
    return tracker, events, last, still


def test_a_guide_waiting_hidden_behind_a_wall_keeps_its_grace():
    """The estimate stands still behind the wall for seconds (the coast is over), but no
    lidar can see that spot: not a phantom, the guide is re-acquired when it comes out."""
    params = dataclasses.replace(TrackingParams.from_config(default_config()), guide_phantom_s=0.5)
    _, events, last, still = _stand_behind_a_wall(params, 4.5)
    assert still  # the still condition alone would have called it a phantom
    assert events == []
    g, y = last
    assert math.hypot(g.x - 2.5, g.y - y) < 0.3 and y < 0.0  # out again, tracked


def test_a_phantom_hands_the_guide_to_a_recently_moving_track_within_reach():
    """While the stale estimate stands at the door, a confirmed track that moved within
    static_track_s (started long before the guide was last seen, so no "young" track) walks
    within reach: with the option it takes over as the guide without a loss; without it the
    stale estimate keeps the id."""
    _, lost, ids = _vanish_at_the_door(TrackingParams(**BASE), 6.0, pacer=True)
    first = ids[int(1.5 / DT)]
    assert lost == [] and ids[-1] == first  # still the stale filter
    tracker, lost, ids = _vanish_at_the_door(
        TrackingParams(guide_phantom_s=1.0, **BASE), 6.0, pacer=True
    )
    assert ids[int(1.5 / DT)] == first
    assert lost == []
    k = next(i for i in range(int(1.5 / DT), len(ids)) if ids[i] != first)
    assert 2.9 <= k * DT <= 3.4  # about guide_phantom_s after the guide was last seen
    assert ids[-1] == ids[k] and ids[-1] is not None
    g = next(e for e in tracker.last_result.people if e.is_guide)
    assert abs(g.y + 1.2) < 0.3 and 1.6 <= g.x <= 2.8  # the pacer
    # the old filter ended quietly
    assert all(t.id != first for t in tracker.tracks)


def test_a_phantom_widens_the_reach_to_a_guide_waiting_in_view():
    """``guide_phantom_reach`` (tenth pass): while the stale estimate stands at the door, a
    two-legged observation no filter took up to this far from the last-seen position
    re-acquires the guide (same id, no loss); with the reach of ``guide_reach_max`` the
    waiting guide 3 m away is never taken and the estimate stays at the door."""
    on = TrackingParams(
        guide_phantom_s=0.5, guide_phantom_ends_grace=False, guide_phantom_reach=4.0, **BASE
    )
    tracker, lost, ids = _vanish_at_the_door(on, 6.0, waits_in_view=True)
    first = ids[int(1.5 / DT)]
    assert lost == [] and ids[-1] == first
    g = tracker.last_result.guide
    assert g is not None and math.hypot(g.x - 1.4, g.y - 2.6) < 0.3
    off = dataclasses.replace(on, guide_phantom_reach=0.0)
    tracker, lost, ids = _vanish_at_the_door(off, 6.0, waits_in_view=True)
    assert lost == [] and ids[-1] == first  # the grace holds (ends_grace off) ...
    g = next(e for e in tracker.last_result.people if e.is_guide)
    assert math.hypot(g.x - 2.9, g.y) < 0.5  # ... on the stale estimate at the door
    # the defaults: both off
    d = TrackingParams.from_config(default_config())
    assert d.guide_phantom_reach == 0.0 and d.guide_phantom_ends_grace is True
