"""Speech activity detection: a frame classifier plus smoothing with onset and offset
hangover (thesis §5.3.1), run continuously on the audio stream.

Frames are 30 ms (480 samples at 16 kHz). The classifier is either

- ``energy``: frame log-energy (numpy, vectorized per chunk) against the noise floor, the
  minimum frame energy of the last ``floor_window_s`` (minimum statistics: speech always has
  pauses, so the minimum is the room's noise; a change of noise level is learnt within the
  window), or
- ``webrtc``: the webrtcvad GMM classifier (aggressiveness ``webrtc_mode`` 0-3), gated by the
  energy test so faint steady noise never opens an utterance,

and the smoother opens an utterance when ``onset_frames`` of the last ``onset_window`` frames
are speech, and closes it after ``hangover_frames`` consecutive non-speech frames (or at
``max_utterance_s``). Each :class:`SpeechSegment` carries the samples (with ``pad_s`` of audio
either side, which the recognizer needs as context), the start and end of the speech itself
(s, stream clock: the start decides where a tag is placed) and the time the end was detected.
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass
from typing import Protocol

import numpy as np

from .audio import SAMPLE_RATE
from .base import SpeechError

__all__ = [
    "FRAME_SAMPLES",
    "SegmentListener",
    "SpeechSegment",
    "SpeechDetector",
    "frame_energy_db",
]

#: Samples per SAD frame (30 ms at 16 kHz).
FRAME_SAMPLES = 480
FRAME_S = FRAME_SAMPLES / SAMPLE_RATE


def frame_energy_db(frames: np.ndarray) -> np.ndarray:
    """Mean-square energy (dB re 1 int16 unit²) of each row of ``frames`` (N×480)."""
    f = np.asarray(frames, dtype=float)
    f = f - f.mean(axis=1, keepdims=True)
    return 10.0 * np.log10(np.mean(f * f, axis=1) + 1e-3)


class SegmentListener(Protocol):
    """Told of an utterance while it is spoken (streaming recognition): ``start`` at the
    onset with the audio so far (pre-roll padding included), ``audio`` with each later 30 ms
    frame, ``end`` with the finished :class:`SpeechSegment` — or ``None`` when the burst was
    too short to be speech or the detector was reset (half duplex)."""

    def start(self, samples: np.ndarray) -> None: ...

    def audio(self, samples: np.ndarray) -> None: ...

    def end(self, segment: SpeechSegment | None) -> None: ...


@dataclass(frozen=True)
class SpeechSegment:
    """One detected utterance: ``samples`` (int16, 16 kHz, including padding), the speech's
    ``start_time``/``end_time`` (s), ``detected_time`` (s, when the offset hangover expired:
    the earliest moment a recognizer can start) and the fraction of ``clipped`` samples."""

    samples: np.ndarray
    start_time: float
    end_time: float
    detected_time: float
    clipped: float = 0.0

    @property
    def duration(self) -> float:
        return self.end_time - self.start_time


class SpeechDetector:
    """Streaming SAD. Feed samples with :meth:`process`; it returns the segments completed.

    ``t0`` is the stream time (s) of the first sample. Parameters (see defaults.toml
    ``[speech]``): ``classifier`` "energy" | "webrtc"; ``threshold_db`` above the noise floor;
    ``min_energy_db`` an absolute floor below which a frame is never speech; ``onset_frames``
    of ``onset_window``; ``hangover_frames``; ``pad_s``; ``min_speech_s``; ``max_utterance_s``;
    ``floor_window_s``.
    """

    def __init__(
        self,
        *,
        classifier: str = "energy",
        webrtc_mode: int = 2,
        threshold_db: float = 9.0,
        min_energy_db: float = 40.0,
        onset_frames: int = 3,
        onset_window: int = 5,
        hangover_frames: int = 10,
        pad_s: float = 0.3,
        min_speech_s: float = 0.25,
        max_utterance_s: float = 10.0,
        floor_window_s: float = 2.0,
        t0: float = 0.0,
    ) -> None:
        if classifier not in ("energy", "webrtc"):
            raise SpeechError(f"speech.sad: unknown classifier {classifier!r} (energy or webrtc)")
        if not 1 <= onset_frames <= onset_window:
            raise SpeechError("speech.sad: need 1 <= onset_frames <= onset_window")
        self.classifier = classifier
        self._vad = None
        if classifier == "webrtc":
            import webrtcvad

            if webrtc_mode not in (0, 1, 2, 3):
                raise SpeechError(f"speech.webrtc_mode must be 0-3, got {webrtc_mode}")
            self._vad = webrtcvad.Vad(webrtc_mode)
        self.threshold_db = threshold_db
        self.min_energy_db = min_energy_db
        self.onset_frames = onset_frames
        self.onset_window = onset_window
        self.hangover_frames = hangover_frames
        self.pad_frames = int(round(pad_s / FRAME_S))
        self.min_speech_frames = int(round(min_speech_s / FRAME_S))
        self.max_frames = int(round(max_utterance_s / FRAME_S))
        self.floor_frames = max(1, int(round(floor_window_s / FRAME_S)))
        #: optional :class:`SegmentListener`: told of each utterance while it is spoken.
        self.listener: SegmentListener | None = None
        self.reset(t0)

    # ------------------------------------------------------------------ state

    def reset(self, t: float) -> None:
        """Forget any utterance in progress; the next sample fed is at stream time ``t`` (s).
        The noise floor is kept (it describes the room, not the utterance)."""
        if getattr(self, "_in_speech", False) and self.listener is not None:
            self.listener.end(None)
        self._t0 = t
        self._frame_index = 0  # frames consumed since t0
        self._rest = np.zeros(0, dtype=np.int16)
        self._history: deque[tuple[np.ndarray, bool]] = deque(
            maxlen=max(self.pad_frames, self.onset_window) + 1
        )
        self._in_speech = False
        self._utt_frames: list[np.ndarray] = []
        self._utt_start = 0  # frame index of the first speech frame
        self._last_speech = 0  # frame index of the last speech frame
        self._silence_run = 0
        if not hasattr(self, "_floor_db"):
            self._floor_db: float | None = None
            self._recent_energy: deque[float] = deque(maxlen=self.floor_frames)

    @property
    def in_speech(self) -> bool:
        return self._in_speech

    @property
    def noise_floor_db(self) -> float | None:
        """The current noise-floor estimate (dB re 1 int16 unit²), None before any audio."""
        return self._floor_db

    def _time(self, frame_index: int) -> float:
        return self._t0 + frame_index * FRAME_S

    # ------------------------------------------------------------------ classifier

    def _classify(self, frames: np.ndarray) -> np.ndarray:
        """Speech/non-speech per frame; updates the noise floor (vectorized over frames
        except for the floor's recursion, which is a cheap scalar loop)."""
        energy = frame_energy_db(frames)
        flags = np.zeros(len(frames), dtype=bool)
        window = self._recent_energy
        for i, e in enumerate(energy):
            window.append(float(e))
            floor = min(window)  # minimum statistics: speech always has pauses
            flags[i] = e > floor + self.threshold_db and e > self.min_energy_db
        self._floor_db = min(window) if window else None
        if self._vad is not None:
            vad = np.array(
                [self._vad.is_speech(f.astype("<i2").tobytes(), SAMPLE_RATE) for f in frames],
                dtype=bool,
            )
            flags &= vad
        return flags

    # ------------------------------------------------------------------ streaming

    def process(self, samples: np.ndarray) -> list[SpeechSegment]:
        """Consume ``samples`` (int16, 16 kHz); return the utterances that ended in them."""
        x = np.concatenate([self._rest, np.asarray(samples, dtype=np.int16)])
        n = len(x) // FRAME_SAMPLES
        self._rest = x[n * FRAME_SAMPLES :]
        if n == 0:
            return []
        frames = x[: n * FRAME_SAMPLES].reshape(n, FRAME_SAMPLES)
        flags = self._classify(frames)
        out: list[SpeechSegment] = []
        for frame, is_speech in zip(frames, flags, strict=True):
            seg = self._step(frame, bool(is_speech))
            if seg is not None:
                out.append(seg)
        return out

    def flush(self) -> list[SpeechSegment]:
        """End of stream: close an utterance in progress."""
        if self._in_speech:
            seg = self._close(self._frame_index)
            return [seg] if seg is not None else []
        return []

    def _step(self, frame: np.ndarray, is_speech: bool) -> SpeechSegment | None:
        i = self._frame_index
        self._frame_index += 1
        if not self._in_speech:
            self._history.append((frame, is_speech))
            recent = list(self._history)[-self.onset_window :]
            if is_speech and sum(s for _, s in recent) >= self.onset_frames:
                # Onset: the utterance began at the first speech frame of the window.
                first = next(k for k, (_, s) in enumerate(recent) if s)
                self._utt_start = i - (len(recent) - 1 - first)
                hist = list(self._history)
                keep = min(len(hist), (i - self._utt_start) + 1 + self.pad_frames)
                self._utt_frames = [f for f, _ in hist[-keep:]]
                if self.listener is not None:
                    self.listener.start(np.concatenate(self._utt_frames))
                self._in_speech = True
                self._last_speech = i
                self._silence_run = 0
            return None
        self._utt_frames.append(frame)
        if self.listener is not None:
            self.listener.audio(frame)
        if is_speech:
            self._last_speech = i
            self._silence_run = 0
        else:
            self._silence_run += 1
        too_long = i - self._utt_start + 1 >= self.max_frames
        if self._silence_run >= self.hangover_frames or too_long:
            return self._close(i + 1)
        return None

    def _close(self, detected_frame: int) -> SpeechSegment | None:
        self._in_speech = False
        frames = self._utt_frames
        self._utt_frames = []
        self._history.clear()
        self._silence_run = 0
        n_speech = self._last_speech - self._utt_start + 1
        if n_speech < self.min_speech_frames:
            if self.listener is not None:
                self.listener.end(None)
            return None
        # Keep pad_frames of audio after the last speech frame (the hangover supplies it).
        tail = max(0, (detected_frame - 1 - self._last_speech) - self.pad_frames)
        if tail:
            frames = frames[:-tail]
        samples = np.concatenate(frames)
        clipped = float(np.mean(np.abs(samples.astype(np.int32)) >= 32767))
        seg = SpeechSegment(
            samples=samples,
            start_time=self._time(self._utt_start),
            end_time=self._time(self._last_speech + 1),
            detected_time=self._time(detected_frame),
            clipped=clipped,
        )
        if self.listener is not None:
            self.listener.end(seg)
        return seg
