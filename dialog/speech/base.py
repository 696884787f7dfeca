"""Interfaces of the speech front end: utterance sources and speakers, and their factories.

An **utterance source** turns some input (a microphone, a WAV file, typed or scripted text, the
simulated guide) into :class:`~tourguide.robot.messages.Utterance` objects. The loop calls
``poll(now)`` once per step; it never blocks and returns the utterances completed since the last
call. Text sources return ``Utterance(text, intent="")`` and leave parsing to the dialog (the
Session parses an utterance whose intent is "" with the grammar of the current mode); audio
sources fill ``intent``, ``slots``, ``confidence`` and ``alternatives`` themselves from the
recognizer's grammar-checked hypotheses.

A **speaker** says the chair's lines: ``say(text, time)`` returns the time (s, loop clock) the
speech ends, which the Session hands to ``source.pause(until)`` so the chair does not recognize
its own voice (half duplex).

Times are seconds on the loop clock (virtual in simulation, wall time on a real chair).
"""

from __future__ import annotations

import queue
import re
import sys
import threading
from abc import ABC, abstractmethod
from collections.abc import Iterable, Sequence
from typing import TYPE_CHECKING, Any, TextIO

from ...robot.messages import Utterance

if TYPE_CHECKING:
    from ...robot.clock import Clock

__all__ = [
    "SpeechError",
    "NoAudioDeviceError",
    "MODES",
    "UtteranceSource",
    "ScriptedTextSource",
    "TypedLineSource",
    "Speaker",
    "TextSpeaker",
    "SilentSpeaker",
    "speech_duration",
    "speech_config",
    "make_source",
    "make_speaker",
    "SOURCE_SPECS",
    "SPEAKER_SPECS",
]

#: The dialog modes a source can be switched to (each has its own grammar).
MODES = ("tour", "navigation")

#: Source specs ``make_source`` understands (FILE after "wav:" / "script:").
SOURCE_SPECS = ("mic", "wav:FILE", "text", "script:FILE", "sim", "sim-audio")
#: Speaker specs ``make_speaker`` understands.
SPEAKER_SPECS = ("text", "silent", "tts")


class SpeechError(ValueError):
    """A user-fixable problem in the speech front end (bad file, bad spec, missing model).

    The message names the file, line or setting; the CLI prints it as ``tourguide: error: ...``.
    """


class NoAudioDeviceError(SpeechError):
    """No usable audio input or output device; the message suggests the text alternatives."""


def speech_config(config: dict[str, Any] | None) -> dict[str, Any]:
    """The ``[speech]`` section of a merged configuration (empty dict when absent)."""
    if not config:
        return {}
    return dict(config.get("speech", {}))


def speech_duration(text: str, words_per_minute: float = 160.0) -> float:
    """Estimated time (s) to say ``text`` at ``words_per_minute`` (plus a 0.2 s lead-in)."""
    if words_per_minute <= 0:
        raise ValueError(f"words_per_minute must be positive, got {words_per_minute}")
    n = len(re.findall(r"[\w']+", text))
    return 0.2 + 60.0 * n / words_per_minute if n else 0.0


# --------------------------------------------------------------------------- sources


class UtteranceSource(ABC):
    """Where utterances come from. Subclasses implement :meth:`poll`; the rest has defaults.

    ``mode`` is the dialog mode whose grammar the recognizer uses ("tour" or "navigation");
    ``places``/``objects`` are labels learned on the tour (dynamic vocabulary); audio heard
    before ``paused_until`` (s) is discarded (the chair was speaking).
    """

    #: Short name put in ``Utterance.source`` ("text", "mic", "wav", "sim").
    name: str = "source"

    def __init__(self) -> None:
        self.mode: str = "tour"
        self.places: tuple[str, ...] = ()
        self.objects: tuple[str, ...] = ()
        self.paused_until: float = float("-inf")

    @abstractmethod
    def poll(self, now: float) -> list[Utterance]:
        """Utterances completed since the last call, oldest first. Never blocks.

        ``now`` is the loop time (s); sources that replay timed input (scripts, files) release
        what lies at or before ``now``.
        """

    def close(self) -> None:
        """Release devices, threads and files. Idempotent."""

    def set_mode(self, mode: str) -> None:
        """Switch the grammar to that of ``mode`` ("tour" or "navigation")."""
        if mode not in MODES:
            raise SpeechError(f"unknown dialog mode {mode!r} (expected one of {', '.join(MODES)})")
        self.mode = mode

    def set_labels(self, places: Iterable[str], objects: Iterable[str] = ()) -> None:
        """Add the labels learned on the tour to the vocabulary (navigation grammar)."""
        self.places = tuple(dict.fromkeys(p.strip().lower() for p in places if p.strip()))
        self.objects = tuple(dict.fromkeys(o.strip().lower() for o in objects if o.strip()))

    def pause(self, until: float) -> None:
        """Ignore audio heard before ``until`` (s, loop clock): the chair is speaking."""
        self.paused_until = max(self.paused_until, until)

    @property
    def exhausted(self) -> bool:
        """True when the source will never produce another utterance (end of a script/file)."""
        return False

    def __enter__(self) -> UtteranceSource:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


class ScriptedTextSource(UtteranceSource):
    """Timed lines of text: ``lines`` is a list of (time s, text), released when ``now`` passes
    their time. Text skips SAD and ASR: utterances carry ``intent=""`` for the dialog to parse,
    ``confidence=1`` and ``start_time == end_time == `` the line's time.

    Text is not audio, so :meth:`pause` does not drop lines (a typed line is never "overheard").
    """

    name = "text"

    def __init__(self, lines: Sequence[tuple[float, str]], source: str = "text") -> None:
        super().__init__()
        items = []
        for i, item in enumerate(lines):
            try:
                t, text = item
                t = float(t)
            except (TypeError, ValueError) as exc:
                raise SpeechError(
                    f"scripted line {i}: expected (time, text), got {item!r}"
                ) from exc
            if not isinstance(text, str):
                raise SpeechError(f"scripted line {i}: text must be a string, got {text!r}")
            items.append((t, text.strip()))
        self._lines = sorted(items, key=lambda x: x[0])  # stable: equal times keep their order
        self._next = 0
        self.name = source

    @classmethod
    def from_file(cls, path: str, source: str = "text") -> ScriptedTextSource:
        """Read a script: one line per utterance, ``TIME<whitespace>TEXT`` (TIME in s), blank
        lines and ``#`` comments skipped. Errors name the file and line."""
        lines: list[tuple[float, str]] = []
        try:
            with open(path, encoding="utf-8") as fh:
                for lineno, raw in enumerate(fh, 1):
                    s = raw.strip()
                    if not s or s.startswith("#"):
                        continue
                    head, _, text = s.partition(" ")
                    try:
                        t = float(head)
                    except ValueError:
                        raise SpeechError(
                            f"{path}:{lineno}: expected 'TIME TEXT' (TIME in seconds), got {s!r}"
                        ) from None
                    if not text.strip():
                        raise SpeechError(f"{path}:{lineno}: no text after the time {head}")
                    lines.append((t, text.strip()))
        except OSError as exc:
            raise SpeechError(f"{path}: cannot read script: {exc.strerror}") from exc
        return cls(lines, source=source)

    def poll(self, now: float) -> list[Utterance]:
        out = []
        while self._next < len(self._lines) and self._lines[self._next][0] <= now:
            t, text = self._lines[self._next]
            self._next += 1
            if text:
                out.append(Utterance(text, intent="", source=self.name, start_time=t, end_time=t))
        return out

    @property
    def exhausted(self) -> bool:
        return self._next >= len(self._lines)

    @property
    def pending(self) -> list[tuple[float, str]]:
        """The lines not yet released (time, text)."""
        return list(self._lines[self._next :])


class TypedLineSource(UtteranceSource):
    """Lines typed on ``stream`` (stdin by default), read on a daemon thread and handed to the
    loop through a queue, so :meth:`poll` never blocks. Each line is stamped with ``clock.now()``
    when read (or with the ``now`` of the poll that picks it up when no clock is given).
    End of input makes the source :attr:`exhausted`."""

    name = "text"

    def __init__(self, stream: TextIO | None = None, clock: Clock | None = None) -> None:
        super().__init__()
        self._stream = stream if stream is not None else sys.stdin
        self._clock = clock
        self._queue: queue.Queue[tuple[float | None, str] | None] = queue.Queue()
        self._eof = False
        self._closed = threading.Event()
        self._thread = threading.Thread(target=self._reader, name="typed-lines", daemon=True)
        self._thread.start()

    def _reader(self) -> None:
        try:
            for line in self._stream:
                if self._closed.is_set():
                    break
                t = self._clock.now() if self._clock is not None else None
                self._queue.put((t, line.rstrip("\n")))
        except (OSError, ValueError):  # stream closed under us
            pass
        self._queue.put(None)

    def poll(self, now: float) -> list[Utterance]:
        out = []
        while True:
            try:
                item = self._queue.get_nowait()
            except queue.Empty:
                break
            if item is None:
                self._eof = True
                continue
            t, text = item
            text = text.strip()
            if text:
                t = now if t is None else t
                out.append(Utterance(text, intent="", source=self.name, start_time=t, end_time=t))
        return out

    def close(self) -> None:
        self._closed.set()

    @property
    def exhausted(self) -> bool:
        return self._eof and self._queue.empty()


# --------------------------------------------------------------------------- speakers


class Speaker(ABC):
    """Says the chair's lines. :meth:`say` returns the time (s, loop clock) the speech ends."""

    @abstractmethod
    def say(self, text: str, time: float) -> float:
        """Say ``text`` starting at ``time`` (s); return when it ends (>= ``time``)."""

    def close(self) -> None:
        """Release the audio device or engine. Idempotent."""


class TextSpeaker(Speaker):
    """Prints ``robot: TEXT`` to ``stream`` (stdout by default); the speech is taken to last
    :func:`speech_duration` at ``words_per_minute``, as if it had been synthesized."""

    def __init__(self, stream: TextIO | None = None, words_per_minute: float = 160.0) -> None:
        self.stream = stream
        self.words_per_minute = words_per_minute

    def say(self, text: str, time: float) -> float:
        stream = self.stream if self.stream is not None else sys.stdout
        print(f"robot: {text}", file=stream, flush=True)
        return time + speech_duration(text, self.words_per_minute)


class SilentSpeaker(Speaker):
    """Says nothing, but keeps each (time, text) in :attr:`said` and returns the same end time
    as a text speaker would, so half-duplex timing is the same with and without output."""

    def __init__(self, words_per_minute: float = 160.0) -> None:
        self.words_per_minute = words_per_minute
        self.said: list[tuple[float, str]] = []

    def say(self, text: str, time: float) -> float:
        self.said.append((time, text))
        return time + speech_duration(text, self.words_per_minute)


# --------------------------------------------------------------------------- factories


def make_source(
    spec: str,
    config: dict[str, Any] | None = None,
    *,
    clock: Clock | None = None,
    inner: UtteranceSource | None = None,
) -> UtteranceSource:
    """Build an utterance source from a spec.

    - ``mic``: the default sounddevice input through SAD + ASR (16 kHz mono);
    - ``wav:FILE``: a WAV file through SAD + ASR (paced by the loop clock, or as fast as the
      loop polls when ``speech.wav_realtime`` is false);
    - ``text``: lines typed on stdin; ``script:FILE``: timed lines (``TIME TEXT``);
    - ``sim``: the simulated guide's lines as text (``inner``, built by the simulator);
    - ``sim-audio``: the same lines synthesized with espeak-ng and passed through SAD + ASR.

    Raises :class:`SpeechError` for an unknown spec or unreadable input and
    :class:`NoAudioDeviceError` when no microphone exists.
    """
    spec = spec.strip()
    kind, _, arg = spec.partition(":")
    if kind == "text" and not arg:
        return TypedLineSource(clock=clock)
    if kind == "script" and arg:
        return ScriptedTextSource.from_file(arg)
    if kind in ("sim", "sim-audio") and not arg:
        if inner is None:
            raise SpeechError(
                f"source {spec!r} needs the simulated guide: use it with `--body sim`"
            )
        if kind == "sim":
            return inner
        from .pipeline import SynthesizedSpeechSource

        return SynthesizedSpeechSource(inner, config)
    if kind == "mic" and not arg:
        from .pipeline import microphone_source

        return microphone_source(config, clock=clock)
    if kind == "wav" and arg:
        from .pipeline import wav_source

        return wav_source(arg, config, clock=clock)
    raise SpeechError(f"unknown speech source {spec!r} (expected one of {', '.join(SOURCE_SPECS)})")


def make_speaker(spec: str, config: dict[str, Any] | None = None) -> Speaker:
    """Build a speaker: ``text`` (prints ``robot: ...``), ``silent`` or ``tts`` (pyttsx3 /
    espeak-ng synthesized to a buffer and played through sounddevice).

    ``tts`` raises :class:`NoAudioDeviceError` naming the alternatives when no output device
    exists.
    """
    wpm = float(speech_config(config).get("words_per_minute", 160.0))
    spec = spec.strip()
    if spec == "text":
        return TextSpeaker(words_per_minute=wpm)
    if spec == "silent":
        return SilentSpeaker(words_per_minute=wpm)
    if spec == "tts":
        from .tts import TtsSpeaker

        return TtsSpeaker.from_config(config)
    raise SpeechError(f"unknown speaker {spec!r} (expected one of {', '.join(SPEAKER_SPECS)})")
