"""The offline runner's dialog model (``tourguide track --guide``, the bag benchmark): when
the guide says "I am in front of you", on constructed 10 Hz scans like the annotated bag's."""

from __future__ import annotations

import math

import numpy as np
import pytest

from tourguide.config import default_config
from tourguide.plugins.tracking.logs import LogFrame
from tourguide.plugins.tracking.offline import DialogModel, track_frames
from tourguide.plugins.tracking.tracker import TrackingParams
from tourguide.robot.messages import LaserScan

LEG_R = 0.06


def scan(circles, t: float, beams: int = 361, fov: float = math.radians(180)) -> LaserScan:
    """A scan of leg circles (x, y, r; laser frame) and nothing else (range_max elsewhere)."""
    a = -fov / 2 + fov / (beams - 1) * np.arange(beams)
    d = np.column_stack([np.cos(a), np.sin(a)])
    r = np.full(beams, np.inf)
    for cx, cy, cr in circles:
        c = -np.array([cx, cy])
        b = d @ c
        disc = b**2 - (c @ c - cr**2)
        hit = -b - np.sqrt(np.maximum(disc, 0))
        r = np.where((disc > 0) & (hit > 0), np.minimum(r, hit), r)
    r = np.where(np.isfinite(r), r, 10.0)
    return LaserScan(t, r, -fov / 2, fov / (beams - 1), 0.05, 10.0, frame="laser")


def legs(x: float, y: float, t: float) -> list[tuple[float, float, float]]:
    """A person stepping in place at (x, y): two legs 0.24 m apart, swinging 0.1 m."""
    s = 0.1 * math.sin(2 * math.pi * 1.5 * t)
    return [(x + s, y + 0.12, LEG_R), (x - s, y - 0.12, LEG_R)]


def tour(annotated: bool = True) -> list[LogFrame]:
    """10 s at 10 Hz: the guide (annotated id 2) stands 1.5 m ahead, walks off out of sight
    at 3 s (the tracker loses it about 1 s later) and is back 1.5 m ahead at 6 s; a bystander
    steps in place 1.6 m away at 50° (outside the thesis' ±35° front region, inside the
    60° wide lock region) the whole time and is not annotated; scans without the guide are
    not annotated either (as in the bag)."""
    frames = []
    for k in range(100):
        t = 0.1 * k
        guide_here = not 3.0 <= t < 6.0
        circles = legs(1.0, 1.2, t) + (legs(1.5, 0.0, t) if guide_here else [])
        truth = {2: (1.5, 0.0)} if annotated and guide_here else None
        frames.append(LogFrame(scan(circles, t), None, truth))
    return frames


def relock_time(rows) -> float:
    """The time of the first guide row after the first scan without one."""
    times = sorted({round(t, 3) for t, *_ in rows})
    gaps = [b for a, b in zip(times, times[1:], strict=False) if b - a > 0.15]
    assert gaps, "the guide was never unlocked"
    return gaps[0]


def shipped() -> TrackingParams:
    params = TrackingParams.from_config(default_config())
    assert params.lock_person_like and params.lock_wide_half_angle > math.radians(50)
    return params


def test_after_a_loss_the_lock_waits_for_the_guide_in_front_not_the_bystander_beside():
    run = track_frames(tour(), shipped(), mode="guide")
    assert run.guide_losses == 1
    assert run.relocks == 1
    assert run.score is not None
    # relocking on the next scan after the loss took the bystander in the wide region, who
    # then stood in for the guide on every annotated scan after 6 s
    assert run.score.false_positives == 0
    assert run.score.id_switches <= 1
    # the relock happens once the guide is back in front and the prompt has been spoken
    relock = relock_time(run.rows)
    assert run.locked_at == pytest.approx([0.0, relock])
    due = max(6.0, run.lost_at[0] + 2.0)
    assert due - 1e-6 <= relock <= due + 0.15
    after = [(x, y) for t, _, x, y in run.rows if t >= 6.0]
    assert after and all(math.hypot(x - 1.5, y) < 0.3 for x, y in after)


def test_reply_time_delays_the_relock():
    # with a 3.5 s prompt the guide may not answer before the loss + 3.5 s (> 7 s) although
    # it stands in front from 6 s
    run = track_frames(tour(), shipped(), mode="guide", dialog=DialogModel(reply_s=3.5))
    relock = relock_time(run.rows)
    assert run.lost_at and run.lost_at[0] >= 3.9
    assert run.lost_at[0] + 3.5 - 1e-6 <= relock <= run.lost_at[0] + 3.65
    assert run.score is not None and run.score.false_positives == 0


def test_log_without_ground_truth_locks_at_once_and_reply_s_after_a_loss():
    run = track_frames(tour(annotated=False), shipped(), mode="guide")
    assert run.score is None
    assert run.rows[0][0] == 0.0  # the first scan
    # the guide "answers" 2 s after the loss: whatever the lock takes then (here the
    # bystander: nobody in front), nothing before
    assert run.lost_at
    assert run.lost_at[0] + 2.0 - 1e-6 <= relock_time(run.rows) <= run.lost_at[0] + 2.15
    assert run.lock_requests >= 2


def test_negative_reply_time_is_an_error():
    with pytest.raises(ValueError, match="reply_s"):
        track_frames(tour(), shipped(), mode="guide", dialog=DialogModel(reply_s=-1.0))
