"""The Session: one deterministic loop that wires a body, the plug-ins, speech and the dialog.

Per step (one sensor frame, 40 Hz):

    frame = body.read()
    tracking = tourguide_tracking_update(frame)      (raw scans when no tracker answers)
    slam     = tourguide_slam_update(frame, tracking)
    dialog.on_frame(...); stage events → dialog notices
    utterances from the source (and from hear()) → grammar parse → dialog.hear
    command  = following / navigation / stop, per dialog.control_state → body.send

The loop's time is the frame's time: virtual for the simulator, the log's for a replay and
wall time for a real chair, so the same scenario and seed give the same transcript.
"""

from __future__ import annotations

import json
import logging
import time as _time
from collections.abc import Iterable
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np

from ..plugins.manager import make_plugin_manager
from ..robot.body import RobotBody
from ..robot.clock import VirtualClock
from ..robot.messages import (
    Event,
    EventKind,
    TrackingResult,
    Utterance,
    VelocityCommand,
)
from .manager import DialogManager

__all__ = ["Session", "TranscriptLine", "RecordingSpeaker"]

log = logging.getLogger(__name__)


@dataclass(frozen=True)
class TranscriptLine:
    """One line of the dialog: ``who`` is "guide", "robot" or "event"."""

    time: float
    who: str
    text: str

    def format(self) -> str:
        return f"[{self.time:8.2f}] {self.who:>5}: {self.text}"


def _single_threaded_blas() -> None:
    """Limit BLAS to one thread for the process (see tourguide/__init__.py for why), unless the
    user asked for more through OPENBLAS_NUM_THREADS/OMP_NUM_THREADS."""
    import os

    if (
        os.environ.get("OPENBLAS_NUM_THREADS", "1") != "1"
        or os.environ.get("OMP_NUM_THREADS", "1") != "1"
    ):
        return
    try:
        from threadpoolctl import threadpool_limits
    except ImportError:  # scikit-learn brings threadpoolctl; without it keep the default
        return
    threadpool_limits(limits=1, user_api="blas")


class RecordingSpeaker:
    """A silent speaker: speech takes 0.08 s per character of loop time, nothing is played."""

    seconds_per_char = 0.06

    def say(self, text: str, time: float) -> float:
        return time + self.seconds_per_char * len(text)


class Session:
    """Wires ``body``, the plug-ins, an utterance ``source`` and a ``speaker`` (see module doc).

    ``extra_plugins`` (name, object) are registered after the defaults, so they answer
    firstresult hooks first. ``realtime`` paces the loop to wall time (console, real chair).
    """

    def __init__(
        self,
        config: dict[str, Any],
        body: RobotBody,
        source: Any = None,
        speaker: Any = None,
        clock: Any = None,
        rng: np.random.Generator | None = None,
        extra_plugins: Iterable[tuple[str, object]] = (),
        realtime: bool = False,
    ) -> None:
        _single_threaded_blas()
        self.config = config
        self.body = body
        self.source = source
        self.speaker = speaker if speaker is not None else RecordingSpeaker()
        self.clock = clock if clock is not None else VirtualClock()
        seed = int(config.get("loop", {}).get("seed", 0))
        self.rng = rng if rng is not None else np.random.default_rng(seed)
        self.realtime = realtime
        self.pm = make_plugin_manager(config, extra=list(extra_plugins))
        self.hook = self.pm.hook
        self.transcript: list[TranscriptLine] = []
        self.events: list[Event] = []
        self.now = 0.0
        self.speaking_until = 0.0
        self.last_command = VelocityCommand.stop("start")
        self.last_tracking: TrackingResult | None = None
        self.last_slam = None
        self._queued: list[Utterance] = []
        self._last_scan_time: float | None = None
        self._scan_timeout = float(config.get("loop", {}).get("scan_timeout_s", 0.2))
        self._timed_out = False
        self._next_question_check = 0.0
        self._wall_start = _time.monotonic()
        self._sim_start: float | None = None
        self._grammar_cache: dict[tuple, Any] = {}
        self.learned_places: list[str] = []
        self.learned_objects: list[str] = []
        self.dialog = DialogManager(self.hook, self._say, config, on_mode_change=self._mode_changed)
        self.hook.tourguide_session_start(config=config, clock=self.clock, rng=self.rng, body=body)
        self._closed = False

    # ------------------------------------------------------------------ grammar
    def grammar(self, mode: str | None = None):
        """The grammar of ``mode`` (default: the dialog's), with the labels learned so far."""
        from ..grammars import load_grammar

        mode = mode or self.dialog.mode
        key = (mode, tuple(self.learned_places), tuple(self.learned_objects))
        if key not in self._grammar_cache:
            self._grammar_cache[key] = load_grammar(
                mode, places=self.learned_places, objects=self.learned_objects
            )
        return self._grammar_cache[key]

    def parse(self, utt: Utterance) -> Utterance:
        """Fill intent and slots of a text utterance (intent "") from the current grammar."""
        if utt.intent:
            return utt
        result = self.grammar().parse(utt.text)
        return replace(utt, intent=result.intent, slots=dict(result.slots))

    def _mode_changed(self, mode: str, places: list[str], objects: list[str]) -> None:
        self.learned_places, self.learned_objects = list(places), list(objects)
        if self.source is not None and hasattr(self.source, "set_labels"):
            self.source.set_labels(places, objects)
        if self.source is not None and hasattr(self.source, "set_mode"):
            self.source.set_mode(mode)
        if mode == "navigation" and self.dialog.pose is not None:
            # the tour's last pose seeds localization on the map the tour built
            self.hook.tourguide_navigation_set_pose(
                pose=self.dialog.pose, floor=self.dialog.floor, time=self.now
            )
        self._event(Event(self.now, EventKind.MODE_CHANGED, mode, {"mode": mode}))

    # ------------------------------------------------------------------ speech
    def _say(self, text: str) -> float:
        """Speak ``text`` after anything still being said; returns when the speech ends (s)."""
        start = max(self.now, self.speaking_until)
        end = float(self.speaker.say(text, start))
        self.speaking_until = max(self.speaking_until, end)
        if self.source is not None and hasattr(self.source, "pause"):
            self.source.pause(self.speaking_until)  # half-duplex: do not hear ourselves
        self.transcript.append(TranscriptLine(self.now, "robot", text))
        self.hook.tourguide_robot_said(text=text, time=start, end_time=end)
        return end

    def hear(self, item: str | Utterance) -> None:
        """Queue a typed line or an utterance; it is handled in the next step."""
        if isinstance(item, str):
            item = Utterance(item, intent="", source="text", start_time=self.now, end_time=self.now)
        self._queued.append(item)

    def _handle_utterance(self, utt: Utterance) -> None:
        utt = self.parse(utt)
        self.transcript.append(TranscriptLine(self.now, "guide", utt.text))
        self.hook.tourguide_utterance_heard(utterance=utt)
        node = None
        if utt.intent != "none" and self.dialog.listening:
            # A pose-graph node at the start of every utterance, so a tag confirmed later
            # attaches to where it was said (thesis §6.1.2).
            _, guide = self.dialog.pose_at(utt.start_time)
            node = self.hook.tourguide_slam_mark(time=utt.start_time, guide=guide)
        self.dialog.hear(utt, node=node)

    # ------------------------------------------------------------------ events
    def _event(self, event: Event) -> None:
        self.events.append(event)
        if event.kind not in (EventKind.MODE_CHANGED, EventKind.TAG_RECORDED):
            self.transcript.append(
                TranscriptLine(event.time, "event", f"{event.kind.value} {event.message}".strip())
            )
        self.hook.tourguide_event_raised(event=event)
        self.dialog.handle_event(event)

    # ------------------------------------------------------------------ loop
    def step(self) -> bool:
        """One loop iteration; False when the body has no more data."""
        frame = self.body.read()
        if frame is None:
            return False
        self.now = frame.time
        if self._sim_start is None:
            self._sim_start = frame.time
        self.clock.sleep_until(frame.time) if hasattr(self.clock, "sleep_until") else None
        if self.realtime:
            wall_target = self._wall_start + (frame.time - self._sim_start)
            delay = wall_target - _time.monotonic()
            if delay > 0:
                _time.sleep(delay)

        has_lidars = bool(self.body.lidars)
        if frame.scans:
            self._last_scan_time = frame.time
            self._timed_out = False
        scan_missing = (
            has_lidars
            and self._last_scan_time is not None
            and frame.time - self._last_scan_time > self._scan_timeout
        )

        tracking = self.hook.tourguide_tracking_update(frame=frame)
        if tracking is None:
            tracking = TrackingResult(frame.time, scans_without_guide=frame.scans)
        slam = self.hook.tourguide_slam_update(frame=frame, tracking=tracking)
        self.last_tracking, self.last_slam = tracking, slam
        self.hook.tourguide_frame_processed(frame=frame, tracking=tracking, slam=slam)  # grounding
        self.dialog.on_frame(frame.time, tracking, slam, frame.odometry.pose)
        for event in tracking.events:
            self._event(event)
        if slam is not None:
            for event in slam.events:
                self._event(event)

        heard: list[Utterance] = []
        if self.source is not None:
            heard.extend(self.source.poll(frame.time))
        heard.extend(self._queued)
        self._queued.clear()
        for utt in heard:
            self._handle_utterance(utt)

        cmd = VelocityCommand.stop("still")
        state = self.dialog.control_state
        if scan_missing and state != "still":
            if not self._timed_out:
                self._timed_out = True
                self._event(
                    Event(
                        frame.time,
                        EventKind.SCAN_TIMEOUT,
                        "no scan for %.2f s" % (frame.time - self._last_scan_time),
                    )
                )
            cmd = VelocityCommand.stop("scan timeout")
        elif state == "follow":
            out = self.hook.tourguide_following_command(frame=frame, tracking=tracking)
            if out is not None:
                cmd = out.command
                for event in out.events:
                    self._event(event)
        elif state == "navigate":
            out = self.hook.tourguide_navigation_command(frame=frame, tracking=tracking)
            if out is not None:
                cmd = out.command
                for event in out.events:
                    self._event(event)
        if self.dialog.control_state == "still" and state != "still":
            cmd = VelocityCommand.stop("dialog stop")
        self.body.send(cmd)
        self.last_command = cmd

        if frame.time >= self.speaking_until:
            self.dialog.check_pending(frame.time)
        if frame.time >= self._next_question_check and frame.time >= self.speaking_until:
            self._next_question_check = frame.time + 1.0
            self.dialog.maybe_ask()
        return True

    def run(self, max_time: float | None = None, until=None) -> None:
        """Step until the body ends, ``max_time`` (s of loop time) passes or ``until(self)``."""
        while self.step():
            if max_time is not None and self.now >= max_time:
                break
            if until is not None and until(self):
                break

    def advance(self, seconds: float) -> None:
        """Step for ``seconds`` of loop time (at least one step)."""
        end = self.now + seconds
        while self.step() and self.now < end:
            pass

    def close(self) -> None:
        if self._closed:
            return
        self._closed = True
        self.hook.tourguide_session_end()
        if self.source is not None and hasattr(self.source, "close"):
            self.source.close()
        self.body.close()

    # ------------------------------------------------------------------ output
    def robot_lines(self, since: int = 0) -> list[str]:
        return [line.text for line in self.transcript[since:] if line.who == "robot"]

    def write_transcript(self, path: str | Path) -> None:
        """Write the transcript as text (``.txt``) or JSON lines (``.jsonl``/``.json``)."""
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        if path.suffix in (".json", ".jsonl"):
            path.write_text(
                "".join(
                    json.dumps({"time": ln.time, "who": ln.who, "text": ln.text}) + "\n"
                    for ln in self.transcript
                ),
                encoding="utf-8",
            )
        else:
            path.write_text("".join(ln.format() + "\n" for ln in self.transcript), encoding="utf-8")
