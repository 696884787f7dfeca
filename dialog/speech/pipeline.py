"""The audio pipeline: samples → speech activity detection → grammar ASR → NLU → Utterance.

:class:`AudioPipelineSource` is the :class:`~tourguide.dialog.speech.base.UtteranceSource` of
every audio input. It reads the samples that have arrived (a WAV file paced by the loop clock,
the microphone's queue, or a synthesized stream), runs the streaming SAD, decodes each detected
utterance with the active grammar (the dialog mode's, with the labels learned on the tour), and
parses the best grammar-checked hypothesis with the same grammar. Decoding runs on the loop's
thread for files and simulations (deterministic) and on a worker thread for the microphone, so
the loop never waits for audio.

Every detected segment, accepted or not, is recorded in :attr:`AudioPipelineSource.log`
(times, raw hypothesis, reason for a rejection, decode time) for ``tourguide listen`` and the
benchmarks.
"""

from __future__ import annotations

import functools
import queue
import threading
import time as _time
from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from ...robot.messages import Utterance
from .asr import GrammarLike, Recognition, Recognizer, make_recognizer
from .audio import SAMPLE_RATE, ArrayFrames, EspeakSynth, FrameSource, to_int16
from .base import SpeechError, UtteranceSource, speech_config
from .sad import SpeechDetector, SpeechSegment

if TYPE_CHECKING:
    from ...robot.clock import Clock

__all__ = [
    "SegmentRecord",
    "AudioPipelineSource",
    "SynthesizedStream",
    "SynthesizedSpeechSource",
    "wav_source",
    "microphone_source",
    "make_detector",
    "default_grammar_provider",
    "full_grammar_provider",
]

GrammarProvider = Callable[[str, tuple[str, ...], tuple[str, ...]], Any]


def full_grammar_provider(mode: str, places: tuple[str, ...], objects: tuple[str, ...]):
    """The whole parsing grammar of ``mode`` from :mod:`tourguide.grammars` (with the learned
    labels) as the recognition grammar: exact, but far too slow for pocketsphinx today."""
    try:
        from ...grammars import load_grammar
    except ImportError as exc:  # pragma: no cover - the grammars package is part of the spine
        raise SpeechError(f"the grammars are unavailable: {exc}") from exc
    g = load_grammar(mode)
    if places or objects:
        g = g.with_labels(places=list(places), objects=list(objects))
    return g


def default_grammar_provider(config: dict[str, Any] | None) -> GrammarProvider:
    """The provider ``speech.grammar`` names: "compact" (default) or "full"."""
    kind = str(speech_config(config).get("grammar", "compact"))
    if kind == "compact":
        from .speech_grammar import compact_grammar_provider, vocabulary_from_config

        vocabulary = vocabulary_from_config(config)
        if vocabulary is None:
            return compact_grammar_provider
        return functools.partial(compact_grammar_provider, vocabulary=vocabulary)
    if kind == "full":
        return full_grammar_provider
    raise SpeechError(f"speech.grammar: expected 'compact' or 'full', got {kind!r}")


def make_detector(config: dict[str, Any] | None, t0: float = 0.0) -> SpeechDetector:
    """A :class:`SpeechDetector` with the ``[speech]`` settings."""
    sc = speech_config(config)
    return SpeechDetector(
        classifier=str(sc.get("sad", "energy")),
        webrtc_mode=int(sc.get("webrtc_mode", 2)),
        threshold_db=float(sc.get("sad_threshold_db", 9.0)),
        min_energy_db=float(sc.get("sad_min_energy_db", 40.0)),
        onset_frames=int(sc.get("sad_onset_frames", 3)),
        onset_window=int(sc.get("sad_onset_window", 5)),
        hangover_frames=int(sc.get("sad_hangover_frames", 10)),
        pad_s=float(sc.get("sad_pad_s", 0.3)),
        min_speech_s=float(sc.get("sad_min_speech_s", 0.25)),
        max_utterance_s=float(sc.get("sad_max_utterance_s", 10.0)),
        floor_window_s=float(sc.get("sad_floor_window_s", 2.0)),
        t0=t0,
    )


@dataclass(frozen=True)
class SegmentRecord:
    """What happened to one detected segment: its times (s, loop clock), the decoder's raw
    best path, the accepted utterance (None when rejected, with ``rejected`` saying why) and
    the decode's wall time (s)."""

    start_time: float
    end_time: float
    detected_time: float
    raw: str
    utterance: Utterance | None
    rejected: str
    decode_s: float
    audio_s: float
    mode: str
    features: dict[str, float]
    #: wall/CPU time (s) from the arrival of the audio chunk that ended the utterance to the
    #: utterance being ready (the rest of the decode, then the parse): what the end of speech
    #: costs on top of the SAD's hangover. Without streaming: the whole decode and parse.
    tail_s: float = 0.0
    tail_cpu_s: float = 0.0
    #: stream time (s) at which that chunk had fully arrived (>= ``detected_time``).
    arrival_time: float = 0.0


class _Events:
    """A :class:`~tourguide.dialog.speech.sad.SegmentListener` that queues the detector's
    start/audio/end events in order, to be handed to the recognizer after each chunk."""

    def __init__(self) -> None:
        self.items: list[tuple[str, Any]] = []

    def start(self, samples: np.ndarray) -> None:
        self.items.append(("start", samples))

    def audio(self, samples: np.ndarray) -> None:
        self.items.append(("audio", samples))

    def end(self, segment: SpeechSegment | None) -> None:
        self.items.append(("end", segment))

    def take(self) -> list[tuple[str, Any]]:
        items, self.items = self.items, []
        return items


class AudioPipelineSource(UtteranceSource):
    """SAD + ASR + NLU over a :class:`FrameSource`.

    ``frames`` delivers samples; ``ArrayFrames`` are read up to the loop time ``now`` (in
    step with the clock), other sources (the microphone) give what has arrived. ``t0`` is the
    loop time of the first sample. ``threaded`` decodes on a worker thread (microphone).
    """

    def __init__(
        self,
        frames: FrameSource,
        config: dict[str, Any] | None = None,
        *,
        name: str = "wav",
        t0: float = 0.0,
        recognizer: Recognizer | None = None,
        grammar_provider: GrammarProvider | None = None,
        threaded: bool = False,
    ) -> None:
        super().__init__()
        sc = speech_config(config)
        self.config = config
        self.frames = frames
        self.name = name
        self.keyword = str(config.get("dialog", {}).get("keyword", "")) if config else ""
        self.require_keyword = bool(sc.get("require_keyword", True))
        self.keyword_free = tuple(sc.get("keyword_free_intents", ["stop"]))
        self.max_clipped = float(sc.get("max_clipped", 0.01))
        self.recognizer = recognizer if recognizer is not None else make_recognizer(config)
        self.grammar_provider = grammar_provider or default_grammar_provider(config)
        self.detector = make_detector(config, t0)
        #: streaming recognition: each utterance is fed to the decoder while it is spoken
        #: (``speech.streaming``); otherwise it is decoded whole after its end.
        self.streaming = bool(sc.get("streaming", False))
        self._events = _Events()
        if self.streaming:
            self.detector.listener = self._events
        self._stream_t = t0  # loop time of the next sample
        self._started = isinstance(frames, ArrayFrames)
        self.log: list[SegmentRecord] = []
        self._grammar: GrammarLike | None = None
        self._grammar_key: tuple | None = None
        self._lock = threading.Lock()
        self._threaded = threaded
        self._done: queue.Queue[Utterance] = queue.Queue()
        self._todo: queue.Queue[tuple[list, str, float, float] | None] = queue.Queue()
        self._worker: threading.Thread | None = None
        self._closed = False
        self._apply_grammar()
        if threaded:
            self._worker = threading.Thread(target=self._work, name="asr", daemon=True)
            self._worker.start()

    # ------------------------------------------------------------------ grammar / mode

    def _apply_grammar(self) -> None:
        key = (self.mode, self.places, self.objects)
        if key == self._grammar_key:
            return
        grammar = self.grammar_provider(self.mode, self.places, self.objects)
        with self._lock:
            label = f"{self.mode}|{'|'.join(self.places)}|{'|'.join(self.objects)}"
            self.recognizer.set_grammar(label, grammar)
            self._grammar = grammar
            self._grammar_key = key
            self._label = label

    def set_mode(self, mode: str) -> None:
        super().set_mode(mode)
        self._apply_grammar()

    def set_labels(self, places, objects=()) -> None:
        super().set_labels(places, objects)
        self._apply_grammar()

    # ------------------------------------------------------------------ loop side

    def _read(self, now: float) -> np.ndarray:
        if isinstance(self.frames, ArrayFrames):
            return self.frames.read_until(now)
        chunk = self.frames.read()
        if not self._started and len(chunk):
            # The microphone's first block ends now: stream time starts a block earlier.
            self._stream_t = now - len(chunk) / SAMPLE_RATE
            self.detector.reset(self._stream_t)
            self._started = True
        return chunk

    def poll(self, now: float) -> list[Utterance]:
        t_arrival = _time.perf_counter()
        chunk = self._read(now)
        segments: list[SpeechSegment] = []
        if len(chunk):
            t_chunk = self._stream_t
            self._stream_t += len(chunk) / SAMPLE_RATE
            if self.paused_until > t_chunk:
                # Half duplex: drop what was heard while the chair spoke.
                keep_from = int(np.ceil((self.paused_until - t_chunk) * SAMPLE_RATE))
                if keep_from >= len(chunk):
                    self.detector.reset(self._stream_t)
                    chunk = chunk[:0]
                else:
                    chunk = chunk[keep_from:]
                    self.detector.reset(t_chunk + keep_from / SAMPLE_RATE)
            if len(chunk):
                segments = self.detector.process(chunk)
        if self.frames.finished:
            segments += self.detector.flush()
        work = self._events.take() if self.streaming else [("end", g) for g in segments]
        if self._threaded:
            if work:
                self._todo.put((work, self.mode, self._stream_t, t_arrival))
            out = []
            while True:
                try:
                    out.append(self._done.get_nowait())
                except queue.Empty:
                    break
            return out
        return self._handle(work, self.mode, self._stream_t, t_arrival)

    def process_recording(
        self, samples: np.ndarray, t0: float = 0.0, chunk_s: float = 0.03
    ) -> list[Utterance]:
        """Run a whole recording (int16, 16 kHz; first sample at ``t0``) through SAD + ASR +
        NLU synchronously, independent of the frame source, in chunks of ``chunk_s`` (s) as a
        microphone would deliver them (a streaming decoder works during the speech, so each
        record's ``tail_s`` is what remains after the end); returns the utterances."""
        self.detector.reset(t0)
        self._events.take()
        x = np.asarray(samples, dtype=np.int16)
        step = max(1, int(round(chunk_s * SAMPLE_RATE)))
        out: list[Utterance] = []
        for i in range(0, len(x), step):
            t_arrival = _time.perf_counter()
            segments = self.detector.process(x[i : i + step])
            if i + step >= len(x):
                segments += self.detector.flush()
            t_end = t0 + min(len(x), i + step) / SAMPLE_RATE
            work = self._events.take() if self.streaming else [("end", g) for g in segments]
            out += self._handle(work, self.mode, t_end, t_arrival)
        return out

    def _work(self) -> None:
        while True:
            item = self._todo.get()
            if item is None:
                return
            for u in self._handle(*item):
                self._done.put(u)

    # ------------------------------------------------------------------ recognition

    def _handle(
        self, work: list[tuple[str, Any]], mode: str, arrival: float, t_arrival: float
    ) -> list[Utterance]:
        """Hand the detector's events of one chunk to the recognizer, in order: "start"
        begins a streamed utterance with the mode's grammar, "audio" frames are fed (one call
        per run of frames), "end" finishes it (a segment) or drops it (None). ``arrival`` is
        the stream time (s) the chunk ended at; ``t_arrival`` the wall clock when it was read."""
        out: list[Utterance] = []
        pending: list[np.ndarray] = []
        c_arrival = _time.thread_time()
        for kind, item in work:
            if kind == "audio":
                pending.append(item)
                continue
            with self._lock:
                if pending:
                    self.recognizer.feed(np.concatenate(pending))
                    pending = []
                if kind == "start":
                    # Re-activate our grammar: a recognizer may be shared between sources.
                    self.recognizer.set_grammar(self._label, self._grammar)
                    self.recognizer.start_stream()
                    self.recognizer.feed(item)
                    continue
                if item is None:
                    self.recognizer.abort()
                    continue
            u = self._recognize(item, mode, arrival, t_arrival, c_arrival)
            if u is not None:
                out.append(u)
        if pending:
            with self._lock:
                self.recognizer.feed(np.concatenate(pending))
        return out

    def _parse(self, text: str):
        parse = self._grammar.parse(text) if hasattr(self._grammar, "parse") else None
        if parse is None:
            return "none", {}
        return str(parse.intent), {k: str(v) for k, v in dict(parse.slots).items()}

    def _recognize(
        self,
        seg: SpeechSegment,
        mode: str,
        arrival: float | None = None,
        t_arrival: float | None = None,
        c_arrival: float | None = None,
    ) -> Utterance | None:
        t_start = _time.perf_counter() if t_arrival is None else t_arrival
        c_start = _time.thread_time() if c_arrival is None else c_arrival
        if seg.clipped > self.max_clipped:
            if self.streaming:
                with self._lock:
                    self.recognizer.abort()
            rec = Recognition((), f"clipped ({100 * seg.clipped:.1f}% of samples)")
        else:
            with self._lock:
                if self.streaming:
                    rec = self.recognizer.finish()
                else:
                    # Re-activate our grammar: a recognizer may be shared between sources.
                    self.recognizer.set_grammar(self._label, self._grammar)
                    rec = self.recognizer.recognize(seg.samples)
        utterance = None
        rejected = rec.rejected
        if rec.best is not None:
            intent, slots = self._parse(rec.best.text)
            if intent == "none":
                rejected = "no intent"
            elif (
                mode == "navigation"
                and self.require_keyword
                and self.keyword
                and not rec.best.text.startswith(self.keyword)
                and intent not in self.keyword_free
            ):
                rejected = f"no keyword {self.keyword!r}"
            else:
                alts = []
                for h in rec.hypotheses[1:]:
                    a_intent, a_slots = self._parse(h.text)
                    alts.append(
                        Utterance(
                            h.text,
                            a_intent,
                            a_slots,
                            h.confidence,
                            self.name,
                            seg.start_time,
                            seg.end_time,
                        )
                    )
                utterance = Utterance(
                    rec.best.text,
                    intent,
                    slots,
                    rec.best.confidence,
                    self.name,
                    seg.start_time,
                    seg.end_time,
                    tuple(alts),
                )
        self.log.append(
            SegmentRecord(
                seg.start_time,
                seg.end_time,
                seg.detected_time,
                rec.raw,
                utterance,
                rejected,
                rec.decode_s,
                rec.audio_s,
                mode,
                dict(rec.features),
                tail_s=_time.perf_counter() - t_start,
                tail_cpu_s=_time.thread_time() - c_start,
                arrival_time=seg.detected_time if arrival is None else arrival,
            )
        )
        return utterance

    # ------------------------------------------------------------------ end

    @property
    def exhausted(self) -> bool:
        return self.frames.finished and not self.detector.in_speech and self._todo.empty()

    def close(self) -> None:
        if self._closed:
            return
        self._closed = True
        if self._worker is not None:
            self._todo.put(None)
            self._worker.join(timeout=2.0)
        self.frames.close()
        self.recognizer.close()


# --------------------------------------------------------------------------- factories


def wav_source(path: str, config: dict[str, Any] | None = None, *, clock: Clock | None = None):
    """A WAV file through the pipeline. The file's first sample is at the clock's current
    time; ``speech.wav_realtime`` false releases the whole file at the first poll."""
    from .audio import read_wav

    sc = speech_config(config)
    samples = read_wav(path, convert=bool(sc.get("wav_convert", True)))
    t0 = clock.now() if clock is not None else 0.0
    frames = ArrayFrames(samples, t0=t0, realtime=bool(sc.get("wav_realtime", True)))
    return AudioPipelineSource(frames, config, name="wav", t0=t0)


def microphone_source(config: dict[str, Any] | None = None, *, clock: Clock | None = None):
    """The sounddevice microphone through the pipeline (decoding on a worker thread)."""
    from .audio import Microphone

    sc = speech_config(config)
    device = sc.get("input_device", "") or None
    mic = Microphone(device=device)
    return AudioPipelineSource(mic, config, name="mic", threaded=True)


class SynthesizedStream(ArrayFrames):
    """A continuous recording made on the fly: faint noise everywhere (``noise_level``,
    int16 standard deviation), with each scheduled line of speech added at its time.
    Speech is scheduled with :meth:`add` at loop time ``t`` (delayed to follow the previous
    line if they would overlap). Samples exist up to the latest time read (``read_until``)."""

    def __init__(
        self,
        rng: np.random.Generator,
        noise_level: float = 30.0,
        t0: float = 0.0,
    ) -> None:
        super().__init__(np.zeros(0, dtype=np.int16), t0=t0, realtime=True)
        self.rng = rng
        self.noise_level = noise_level
        self._buf = np.zeros(0)
        self._next_free = t0
        self.scheduled: list[tuple[float, float, str]] = []

    def add(self, t: float, speech: np.ndarray, text: str = "") -> float:
        """Schedule ``speech`` (float samples, 16 kHz) at loop time ``t``; return its start."""
        start = max(t, self._next_free, self.t0 + self.pos / SAMPLE_RATE)
        i0 = int(round((start - self.t0) * SAMPLE_RATE))
        self._grow(i0 + len(speech))
        self._buf[i0 : i0 + len(speech)] += speech
        end = start + len(speech) / SAMPLE_RATE
        self._next_free = end + 0.4  # a breath between lines
        self.scheduled.append((start, end, text))
        return start

    def _grow(self, n: int) -> None:
        if n > len(self._buf):
            extra = self.rng.normal(0.0, self.noise_level, n - len(self._buf))
            self._buf = np.concatenate([self._buf, extra])

    def read_until(self, t: float) -> np.ndarray:
        end = max(self.pos, int((t - self.t0) * SAMPLE_RATE))
        self._grow(end)
        out = to_int16(self._buf[self.pos : end])
        self.pos = end
        # Drop consumed samples now and then so long tours keep memory flat.
        if self.pos > 60 * SAMPLE_RATE:
            cut = self.pos - SAMPLE_RATE
            self._buf = self._buf[cut:]
            self.pos -= cut
            self.t0 += cut / SAMPLE_RATE
        return out

    @property
    def finished(self) -> bool:
        return False

    @property
    def pending_until(self) -> float:
        """Loop time (s) at which the last scheduled speech ends."""
        return self._next_free - 0.4


class SynthesizedSpeechSource(AudioPipelineSource):
    """The simulated guide's lines spoken by espeak-ng into the audio path: each text
    utterance from ``inner`` is synthesized (voices cycled from ``speech.sim_voices``, rate
    ``speech.sim_rate``), placed in a continuous noisy recording at its time, and recognized
    by SAD + ASR + NLU like a microphone's audio. ``speech.sim_snr_db`` (if set above 0)
    adds white noise at that SNR to each line. Randomness comes from ``rng`` (seeded)."""

    def __init__(
        self,
        inner: UtteranceSource,
        config: dict[str, Any] | None = None,
        *,
        rng: np.random.Generator | None = None,
        t0: float = 0.0,
        recognizer: Recognizer | None = None,
        grammar_provider: GrammarProvider | None = None,
    ) -> None:
        sc = speech_config(config)
        seed = int(config.get("loop", {}).get("seed", 0)) if config else 0
        self.rng = rng if rng is not None else np.random.default_rng(seed)
        stream = SynthesizedStream(self.rng, float(sc.get("sim_noise_level", 30.0)), t0)
        super().__init__(
            stream,
            config,
            name="sim",
            t0=t0,
            recognizer=recognizer,
            grammar_provider=grammar_provider,
        )
        self.inner = inner
        self.stream = stream
        voices = list(sc.get("sim_voices", ["en-us", "en-us+f2", "en-us+m3", "en+m1"]))
        if not voices:
            raise SpeechError("speech.sim_voices must name at least one espeak-ng voice")
        rate = int(sc.get("sim_rate", 160))
        self.synths = [EspeakSynth(v, rate) for v in voices]
        self.snr_db = float(sc.get("sim_snr_db", 0.0))
        self._n = 0
        self.spoken: list[tuple[float, str]] = []

    def poll(self, now: float) -> list[Utterance]:
        from .audio import add_noise

        for u in self.inner.poll(now):
            synth = self.synths[self._n % len(self.synths)]
            self._n += 1
            x = synth.synthesize(u.text)
            if self.snr_db > 0:
                x = add_noise(x, self.snr_db, self.rng)
            start = self.stream.add(u.start_time, x, u.text)
            self.spoken.append((start, u.text))
        return super().poll(now)

    def set_mode(self, mode: str) -> None:
        super().set_mode(mode)
        self.inner.set_mode(mode)

    def set_labels(self, places, objects=()) -> None:
        super().set_labels(places, objects)
        self.inner.set_labels(places, objects)

    @property
    def exhausted(self) -> bool:
        return (
            self.inner.exhausted
            and self.stream.t0 + self.stream.pos / SAMPLE_RATE > self.stream.pending_until + 1.0
            and not self.detector.in_speech
        )

    def close(self) -> None:
        super().close()
        self.inner.close()
