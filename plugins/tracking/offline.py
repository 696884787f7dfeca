"""Run the tracker offline over a recorded log and score it (``tourguide track``, the bench).

Output rows are ``(t, id, x, y)``: the scan's time stamp (s, as recorded), the track id and
the estimate (m) in the recording's laser frame (the tracker's robot frame is the laser frame
here, see ``logs``).

Two output modes:

- ``all``: every reported track (what the tracker knows about all people);
- ``guide``: only the locked guide, as the chair uses it. *When* the tracker is asked to lock
  models the dialog (:class:`DialogModel`), *whom* it locks is the tracker's own decision
  (``lock_guide``, no ground truth). The guide says "I am in front of you" at the first
  annotated scan of the followed person and whenever the dialog has asked it to (after a
  ``GUIDE_LOST``: "I lost you. Please come back and stand in front of me."; after a lock that
  found nobody: "I can't see you. Please stand in front of me ...") once the prompt has been
  spoken (``reply_s``) and the annotation puts the person back in the thesis' front region
  (|bearing| <= ``lock_half_angle``, distance <= ``lock_max_distance``: where the prompt
  asks it to stand). A log without ground truth has nobody to ask: the guide "answers" on
  the first scan and ``reply_s`` after each loss or failed lock. ``relocks`` counts the
  locks after the first one, ``lock_requests`` every "I am in front of you".
"""

from __future__ import annotations

import math
import time as _time
from collections.abc import Iterable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .clearmot import ClearMot, ClearMotResult
from .logs import LogFrame, read_log
from .tracker import PeopleTracker, TrackingParams

__all__ = ["OfflineRun", "DialogModel", "track_frames", "track_log", "default_bag_path"]


@dataclass
class OfflineRun:
    """The result of one offline run."""

    rows: list[tuple[float, int, float, float]] = field(default_factory=list)
    scans: int = 0
    relocks: int = 0
    lock_requests: int = 0
    guide_losses: int = 0
    #: scan times (s) of the GUIDE_LOST events and of the successful locks
    lost_at: list[float] = field(default_factory=list)
    locked_at: list[float] = field(default_factory=list)
    scan_ms: list[float] = field(default_factory=list)
    score: ClearMotResult | None = None


@dataclass
class DialogModel:
    """When the guide says "I am in front of you" in an offline ``guide`` run.

    ``reply_s`` (s): from the chair's prompt (a loss, or a lock that found nobody) to the
    guide's answer: the prompt is spoken (about 2.5 s for "I lost you. Please come back and
    stand in front of me.") and the guide steps in front while it is. ``guide_id``: the
    annotated person who is the guide (None: the first one annotated). ``half_angle`` (rad)
    and ``max_distance`` (m): the front region the prompt asks the guide to stand in (the
    tracker's ``lock_half_angle``/``lock_max_distance`` by default). ``annotated``: whether
    the log has ground truth (None: look at the frames); without it the guide answers at the
    first scan and ``reply_s`` after every prompt."""

    reply_s: float = 2.0
    guide_id: int | None = None
    annotated: bool | None = None
    half_angle: float | None = None
    max_distance: float | None = None

    def in_front(self, xy: tuple[float, float], params: TrackingParams) -> bool:
        """Whether the annotated position ``xy`` (laser frame, m) is in the front region."""
        half = params.lock_half_angle if self.half_angle is None else self.half_angle
        reach = params.lock_max_distance if self.max_distance is None else self.max_distance
        x, y = xy
        return math.hypot(x, y) <= reach and abs(math.atan2(y, x)) <= half


def track_frames(
    frames: Iterable[LogFrame],
    params: TrackingParams,
    mode: str = "all",
    seed: int = 0,
    max_scans: int | None = None,
    dialog: DialogModel | None = None,
) -> OfflineRun:
    """Track ``frames`` with ``params``; score against ground truth where frames carry it.

    In ``guide`` mode ``dialog`` (default :class:`DialogModel`) decides when the lock is
    requested (see the module docstring)."""
    if mode not in ("all", "guide"):
        raise ValueError(f"mode must be 'all' or 'guide', got {mode!r}")
    dialog = dialog if dialog is not None else DialogModel()
    if dialog.reply_s < 0:
        raise ValueError(f"reply_s must be >= 0, got {dialog.reply_s}")
    annotated_log = dialog.annotated
    if mode == "guide" and annotated_log is None:
        frames = list(frames)
        annotated_log = any(f.truth is not None for f in frames)
    tracker = PeopleTracker(params, np.random.default_rng(seed))
    scorer = ClearMot()
    run = OfflineRun()
    annotated = False
    locked_once = False
    guide_gt = dialog.guide_id
    # the dialog's state: waiting for the first "I am in front of you", or the time the
    # chair's last prompt began (the guide answers reply_s later, once in front)
    asked_at: float | None = None
    for frame in frames:
        if max_scans is not None and run.scans >= max_scans:
            break
        t = frame.scan.time
        t0 = _time.perf_counter()
        result = tracker.update(t, frame.odom, (frame.scan,))
        lost = sum(1 for e in result.events if e.kind == "guide_lost")
        if mode == "guide":
            if lost and tracker.guide_id is None:
                asked_at = t  # "I lost you. Please come back and stand in front of me."
            if tracker.guide_id is None and _guide_answers(
                frame, params, dialog, bool(annotated_log), guide_gt, locked_once, asked_at
            ):
                if guide_gt is None and frame.truth:
                    guide_gt = min(frame.truth)
                run.lock_requests += 1
                if tracker.lock_guide(t) is not None:
                    run.locked_at.append(t)
                    run.relocks += int(locked_once)
                    locked_once = True
                    asked_at = None
                    result = tracker._result(
                        t, (frame.scan,), tracker.last_obs, list(result.events)
                    )
                else:
                    asked_at = t  # "I can't see you. Please stand in front of me ..."
        run.scan_ms.append(1e3 * (_time.perf_counter() - t0))
        run.guide_losses += lost
        run.lost_at += [t] * lost
        run.scans += 1
        people = result.people if mode == "all" else tuple(p for p in result.people if p.is_guide)
        for p in people:
            run.rows.append((t, p.id, p.x, p.y))
        if frame.truth is not None:
            annotated = True
            scorer.add(frame.truth, {p.id: (p.x, p.y) for p in people})
    if annotated:
        run.score = scorer.result()
    return run


def _guide_answers(
    frame: LogFrame,
    params: TrackingParams,
    dialog: DialogModel,
    annotated: bool,
    guide_gt: int | None,
    locked_once: bool,
    asked_at: float | None,
) -> bool:
    """Whether the guide says "I am in front of you" at ``frame`` (no guide is locked)."""
    first = not locked_once and asked_at is None
    if asked_at is not None and frame.scan.time - asked_at < dialog.reply_s:
        return False  # the chair is still speaking its prompt
    if not annotated:
        return True
    if not frame.truth:
        return False  # where the guide is is known only on annotated scans
    xy = frame.truth.get(guide_gt if guide_gt is not None else min(frame.truth))
    if xy is None:
        return False
    # the first announcement at the guide's first annotation, wherever it stands; later ones
    # once it stands where the prompt asked it to
    return first or dialog.in_front(xy, params)


def track_log(
    path: str | Path,
    topic: str,
    params: TrackingParams,
    mode: str = "all",
    seed: int = 0,
    max_scans: int | None = None,
    dialog: DialogModel | None = None,
) -> OfflineRun:
    """Read ``path`` (ROS 1 bag or CARMEN log) and track the scans of ``topic``."""
    return track_frames(read_log(path, topic), params, mode, seed, max_scans, dialog)


def default_bag_path() -> Path | None:
    """The unzipped annotated leg-tracking bag, unzipping it into ~/.cache/tourguide on first
    use; None when ../shared/data (next to the repository) is absent."""
    import zipfile

    repo = Path(__file__).resolve().parents[2]
    src = repo.parent / "shared" / "data" / "tracking" / "person_following_outdoor_1.bag.zip"
    if not src.exists():
        return None
    cache = Path.home() / ".cache" / "tourguide"
    bag = cache / "person_following_outdoor_1.bag"
    if not bag.exists() or bag.stat().st_size == 0:
        cache.mkdir(parents=True, exist_ok=True)
        with zipfile.ZipFile(src) as zf:
            name = next(n for n in zf.namelist() if n.endswith(".bag"))
            tmp = bag.with_suffix(".part")
            with zf.open(name) as fin, tmp.open("wb") as fout:
                while chunk := fin.read(1 << 20):
                    fout.write(chunk)
            tmp.replace(bag)
    return bag
