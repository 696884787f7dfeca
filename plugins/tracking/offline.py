"""Run the tracker offline over a recorded log and score it (``tourguide track``, the bench).

Output rows are ``(t, id, x, y)``: the scan's time stamp (s, as recorded), the track id and
the estimate (m) in the recording's laser frame (the tracker's robot frame is the laser frame
here, see ``logs``).

Two output modes:

- ``all``: every reported track (what the tracker knows about all people);
- ``guide``: only the locked guide, as the chair uses it. The guide is locked the way the
  dialog does it (``lock_guide``: the closest person in front of the chair) at the first scan,
  and again on every later scan while no guide is locked (as if the guide said "I am in front
  of you" after each loss); ``relocks`` counts those later locks.
"""

from __future__ import annotations

import time as _time
from collections.abc import Iterable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .clearmot import ClearMot, ClearMotResult
from .logs import LogFrame, read_log
from .tracker import PeopleTracker, TrackingParams

__all__ = ["OfflineRun", "track_frames", "track_log", "default_bag_path"]


@dataclass
class OfflineRun:
    """The result of one offline run."""

    rows: list[tuple[float, int, float, float]] = field(default_factory=list)
    scans: int = 0
    relocks: int = 0
    guide_losses: int = 0
    scan_ms: list[float] = field(default_factory=list)
    score: ClearMotResult | None = None


def track_frames(
    frames: Iterable[LogFrame],
    params: TrackingParams,
    mode: str = "all",
    seed: int = 0,
    max_scans: int | None = None,
) -> OfflineRun:
    """Track ``frames`` with ``params``; score against ground truth where frames carry it."""
    if mode not in ("all", "guide"):
        raise ValueError(f"mode must be 'all' or 'guide', got {mode!r}")
    tracker = PeopleTracker(params, np.random.default_rng(seed))
    scorer = ClearMot()
    run = OfflineRun()
    annotated = False
    locked_once = False
    for frame in frames:
        if max_scans is not None and run.scans >= max_scans:
            break
        t0 = _time.perf_counter()
        result = tracker.update(frame.scan.time, frame.odom, (frame.scan,))
        if mode == "guide" and tracker.guide_id is None:
            if tracker.lock_guide(frame.scan.time) is not None:
                run.relocks += int(locked_once)
                locked_once = True
                result = tracker._result(
                    frame.scan.time, (frame.scan,), tracker.last_obs, list(result.events)
                )
        run.scan_ms.append(1e3 * (_time.perf_counter() - t0))
        run.guide_losses += sum(1 for e in result.events if e.kind == "guide_lost")
        run.scans += 1
        people = result.people if mode == "all" else tuple(p for p in result.people if p.is_guide)
        for p in people:
            run.rows.append((frame.scan.time, p.id, p.x, p.y))
        if frame.truth is not None:
            annotated = True
            scorer.add(frame.truth, {p.id: (p.x, p.y) for p in people})
    if annotated:
        run.score = scorer.result()
    return run


def track_log(
    path: str | Path,
    topic: str,
    params: TrackingParams,
    mode: str = "all",
    seed: int = 0,
    max_scans: int | None = None,
) -> OfflineRun:
    """Read ``path`` (ROS 1 bag or CARMEN log) and track the scans of ``topic``."""
    return track_frames(read_log(path, topic), params, mode, seed, max_scans)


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
