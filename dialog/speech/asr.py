"""Grammar speech recognition behind one interface: pocketsphinx (default) and vosk.

A :class:`Recognizer` is given grammars (objects with ``to_jsgf()``, ``phrases()`` and
``words()``, as :mod:`tourguide.grammars` builds them) under a key, one is active at a time, and
:meth:`Recognizer.recognize` decodes one utterance's samples (16 kHz int16) into a
:class:`Recognition`: the distinct **in-grammar** hypotheses, best first, each with a
confidence in [0, 1], or none with the reason for the rejection.

Confidence (pocketsphinx; docs/speech.md has the measurements):

1. every hypothesis is checked with the grammar's FSG (``get_fsg().accept``): the decoder
   returns partial paths ("we are in the") for audio that does not finish a sentence;
2. the same audio is decoded a second time with an unconstrained phone loop (the
   ``en-us-phone.lm.bin`` that ships with the wheel). In-grammar speech scores about as well
   under the grammar as under the free phone loop; out-of-grammar speech forced through the
   grammar scores much worse. The per-second log-likelihood ratio ``margin`` (grammar path
   minus phone loop, about nats per 10 ms frame) goes through a logistic
   ``1 / (1 + exp(-(margin - margin_mid) / margin_scale))``;
3. the n-best list (deduplicated, grammar-checked) gives each alternative a posterior by a
   softmax of its path score (scaled by ``nbest_scale``); the best hypothesis's confidence is
   the logistic times its posterior, so a near tie halves the confidence and the dialog asks;
4. the logistic's midpoint grows with the time the hypothesis's words cover
   (:func:`margin_midpoint`): chatter forced through a long sentence of the grammar scores per
   frame like a short command does; below 0.75 s it falls (``margin_mid_short_per_s``): a
   one-word command ("stop", "no") scores low per frame against the phone loop, and chatter
   forced into one leaves speech unmatched (5.), which rejects it;
5. a best path that leaves more than ``max_unmatched_s`` of speech to silence and fillers
   (between words, or beyond 0.5 s before the first word or after the last) is rejected:
   "let me think about it" forced to "yes" leaves most of the speech unmatched;
6. streamed (the default), a result rejected for low confidence near the midpoint
   (``stream_rescue_within``), or with no complete grammar path, is decoded again whole with
   the utterance's own cepstral mean (a wider-beam decoder for the latter) and kept if it
   reaches ``RESCUE_MIN_CONFIDENCE``; whole-utterance decodes of noisy utterances are
   denoised first (``denoise_below_db``, :mod:`.denoise`). With ``rescue_stream_after_s``
   the rescue is decoded *while the speech goes on* instead: a second pair of decoders
   (wide-beam grammar + phone loop) starts once that much of the utterance has been heard,
   its live cepstral mean set to the mean of that start, catches up and streams on, so
   after the end of speech only its last chunk and scoring remain.
"""

from __future__ import annotations

import json
import math
import os
import re
import time
from abc import ABC, abstractmethod
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Protocol

import numpy as np

from .base import SpeechError, speech_config

__all__ = [
    "GrammarLike",
    "Hypothesis",
    "Recognition",
    "Recognizer",
    "PocketsphinxRecognizer",
    "VoskRecognizer",
    "make_recognizer",
    "jsgf_words",
    "margin_midpoint",
]

#: hypotheses whose words last this long (s) keep the plain ``margin_mid``.
SHORT_WORDS_S = 0.75


def margin_midpoint(
    word_s: float, margin_mid: float, per_s: float, short_per_s: float = 0.0
) -> float:
    """The logistic's midpoint (nats per 10 ms frame) for a hypothesis whose words cover
    ``word_s`` seconds: ``margin_mid + per_s * (min(word_s, 2) - 0.75)`` above 0.75 s (a long
    sentence must fit better), ``margin_mid - short_per_s * (0.75 - word_s)`` below (a short
    command may fit worse). One formula for the recognizer and the calibration."""
    if word_s >= SHORT_WORDS_S:
        return margin_mid + per_s * (min(word_s, 2.0) - SHORT_WORDS_S)
    return margin_mid - short_per_s * (SHORT_WORDS_S - max(0.0, word_s))


class GrammarLike(Protocol):
    """What a recognizer needs of a grammar (``tourguide.grammars.Grammar`` provides it)."""

    def to_jsgf(self) -> str: ...

    def phrases(self) -> list[str]: ...

    def words(self) -> set[str]: ...


@dataclass(frozen=True)
class Hypothesis:
    """One in-grammar hypothesis: its words, path score (natural log, relative to the other
    hypotheses of the same utterance) and confidence in [0, 1]."""

    text: str
    score: float
    confidence: float


@dataclass(frozen=True)
class Recognition:
    """A decoded utterance. ``hypotheses`` is empty when nothing in-grammar was heard;
    ``rejected`` then says why ("partial path", "low confidence", "no hypothesis").
    ``raw`` is the decoder's best path, accepted or not; ``decode_s`` the wall time (s) of
    all decoding, streamed or not (``features["tail_s"]``: the part after the last sample);
    ``features`` the numbers the confidence came from."""

    hypotheses: tuple[Hypothesis, ...]
    rejected: str = ""
    raw: str = ""
    decode_s: float = 0.0
    audio_s: float = 0.0
    features: dict[str, float] = field(default_factory=dict)

    @property
    def best(self) -> Hypothesis | None:
        return self.hypotheses[0] if self.hypotheses else None


_TOKEN = re.compile(r"[a-z0-9][a-z0-9'_\-]*")


def jsgf_words(jsgf: str) -> set[str]:
    """The terminal words of a JSGF grammar (rule names, tags and keywords removed)."""
    body = re.sub(r"//[^\n]*|/\*.*?\*/", " ", jsgf, flags=re.S)
    body = re.sub(r"#JSGF[^;]*;|grammar\s+[^;]+;|import\s+[^;]+;", " ", body)
    body = re.sub(r"<[^>]*>", " ", body)  # rule references and definitions
    body = re.sub(r"\{[^}]*\}", " ", body)  # tags
    body = re.sub(r"\bpublic\b", " ", body)
    body = re.sub(r"/[0-9.]+/", " ", body)  # weights
    return set(_TOKEN.findall(body.lower()))


class Recognizer(ABC):
    """An ASR backend with named grammars; one grammar is active at a time."""

    name: str = "asr"

    @abstractmethod
    def set_grammar(self, key: str, grammar: GrammarLike) -> None:
        """Compile ``grammar`` under ``key`` (cached: a key seen before is not recompiled)
        and make it the active one."""

    @abstractmethod
    def recognize(self, samples: np.ndarray) -> Recognition:
        """Decode one utterance (int16, 16 kHz, with some context either side)."""

    # Streaming: the pipeline feeds an utterance while it is being spoken, so only its tail
    # is decoded after the end of speech. This default buffers and decodes at ``finish``.

    def start_stream(self) -> None:
        """Begin an utterance with the active grammar (an utterance in progress is dropped)."""
        self._stream_buf: list[np.ndarray] = []

    def feed(self, samples: np.ndarray) -> None:
        """Add samples (int16, 16 kHz) to the utterance begun by :meth:`start_stream`."""
        if not hasattr(self, "_stream_buf"):
            raise SpeechError("feed() before start_stream()")
        self._stream_buf.append(np.asarray(samples, dtype=np.int16))

    def finish(self) -> Recognition:
        """End the streamed utterance and return its recognition; ``features`` carry
        ``tail_s``/``tail_cpu_s``, the wall/CPU time (s) of this call."""
        t0, c0 = time.perf_counter(), time.thread_time()
        buf = getattr(self, "_stream_buf", [])
        self._stream_buf = []
        rec = self.recognize(np.concatenate(buf) if buf else np.zeros(0, np.int16))
        rec.features.update(tail_s=time.perf_counter() - t0, tail_cpu_s=time.thread_time() - c0)
        return rec

    def abort(self) -> None:
        """Drop the streamed utterance (half duplex, or a burst too short to be speech)."""
        self._stream_buf = []

    def close(self) -> None:
        """Free the decoder."""


def resolve_model_path(path: str) -> str:
    """A model file setting as a path: as given when it exists (absolute, or relative to the
    working directory), else relative to the tourguide package (files shipped with it, e.g.
    ``dialog/speech/adaptation/espeak6.mllr``); "" stays "" (not set)."""
    if not path or Path(path).is_absolute():
        return path
    if Path(path).exists():
        return str(Path(path).resolve())
    shipped = Path(__file__).resolve().parents[2] / path
    return str(shipped) if shipped.exists() else path


def _ln(x: float) -> float:
    return math.log(x) if x > 0 else -745.0  # exp underflow: as bad as a double can say


class PocketsphinxRecognizer(Recognizer):
    """pocketsphinx 5 with JSGF grammars, grammar-checked n-best and a phone-loop confidence.

    Settings (``[speech]``): ``nbest`` (hypotheses examined), ``margin_mid``/``margin_scale``
    (the logistic of the grammar-vs-phone-loop margin), ``nbest_scale`` (the softmax
    temperature of the n-best posteriors), ``reject_below`` (a best hypothesis under this
    confidence is rejected), ``pocketsphinx_hmm``/``pocketsphinx_dict`` (empty: the wheel's
    en-us model and cmudict), ``pronounce_voice`` (espeak-ng voice for new words),
    ``ps_beam``/``ps_pbeam``/``ps_wbeam``/``ps_topn`` (search; default pocketsphinx's own beam
    and pbeam 1e-48 with wbeam 1e-20, whose lattice stays cheap in noise, and topn 8),
    ``streaming``, ``stream_rescue_within``, ``cmn_prime_s``, ``denoise_below_db``
    (docs/speech.md).
    """

    name = "pocketsphinx"
    PHONE_SEARCH = "_phone_loop"
    SHORT_WORDS_S = SHORT_WORDS_S
    #: streamed utterances are decoded again whole until one this long (s) has been heard:
    #: the live cepstral mean is then the speaker's, not pocketsphinx's generic start value.
    WARM_AFTER_S = 1.0
    #: streamed results also decoded again whole whatever their margin (``stream_rescue_within``
    #: > 0): the search found no complete grammar path with the carried live mean.
    RESCUE_ALWAYS: frozenset[str] = frozenset(("no hypothesis", "partial path"))

    def __init__(self, config: dict[str, Any] | None = None) -> None:
        try:
            import pocketsphinx
        except ImportError as exc:  # pragma: no cover - a dependency of the speech extra
            raise SpeechError(
                "pocketsphinx is not installed: pip install 'tourguide[speech]'"
            ) from exc
        sc = speech_config(config)
        self.nbest = int(sc.get("nbest", 10))
        self.margin_mid = float(sc.get("margin_mid", -0.4))
        self.margin_mid_per_s = float(sc.get("margin_mid_per_s", 0.6))
        self.margin_mid_short_per_s = float(sc.get("margin_mid_short_per_s", 0.0))
        self.max_unmatched_s = float(sc.get("max_unmatched_s", 0.4))
        self.margin_scale = float(sc.get("margin_scale", 0.25))
        self.nbest_scale = float(sc.get("nbest_scale", 10.0))
        self.reject_below = float(sc.get("reject_below", 0.3))
        #: the margin the logistic reads: "span" (default; grammar words vs. the phone loop
        #: over the speech the words cover, first word's start to last word's end) or
        #: "utterance" (over the whole segment, silence and SAD padding included).
        self.margin_feature = str(sc.get("margin_feature", "utterance"))
        if self.margin_feature not in ("span", "utterance"):
            raise SpeechError(
                f"speech.margin_feature: expected 'span' or 'utterance', got {self.margin_feature!r}"
            )
        #: per-word check: each content word of the best path is scored against the phone
        #: loop over its own frames; the worst one's margin below ``min_word_margin`` rejects
        #: the utterance. ``word_check`` off skips the work (a phone-loop decode per word).
        self.min_word_margin = float(sc.get("min_word_margin", -99.0))
        #: the decoder's best path is the answer when it is in the grammar (the n-best list
        #: gives the alternatives); false: the n-best entry with the highest score.
        self.best_path_first = bool(sc.get("best_path_first", False))
        self.word_check = bool(sc.get("word_check", False))
        #: streamed utterances rejected for low confidence whose margin is at most this far
        #: (nats per 10 ms frame) below the midpoint are decoded again whole (batch CMN) and
        #: accepted if that passes; 0: never.
        self.stream_rescue_within = float(sc.get("stream_rescue_within", 0.0))
        #: seconds of each streamed utterance (from the SAD's pre-roll on) whose own cepstral
        #: mean starts the live CMN, instead of the mean carried from the previous utterance
        #: (0: carry it). The first utterance is decoded whole anyway (cold start).
        self.cmn_prime_s = float(sc.get("cmn_prime_s", 0.0))
        #: the streamed rescue (> 0): seconds of each warm streamed utterance (SAD pre-roll
        #: included) after which a second decoder pair (``WIDE_BEAM_FACTOR`` grammar + phone
        #: loop) starts from those seconds' own cepstral mean, catches up and decodes the rest
        #: as it arrives; a rescue then reads that pair instead of decoding again whole after
        #: the end of speech (shorter utterances still are). 0: whole re-decodes only.
        self.rescue_stream_after_s = float(sc.get("rescue_stream_after_s", 0.0))
        #: (grammar decoder, phone-loop decoder) of the streamed rescue (lazy)
        self._rs: tuple[Any, Any] | None = None
        self._rs_searches: set[str] = set()
        self._rs_words: set[str] = set()
        self._rs_wanted = False  # this utterance gets a streamed rescue once long enough
        self._rs_on = False  # ... and it has started
        self._rs_track: list[tuple[int, float]] = []
        #: the streamed rescue's input is denoised (spectral subtraction with the noise
        #: estimated from the first ``rescue_stream_after_s`` of the utterance) when that
        #: start's SNR estimate is below this (dB); 0: never (``denoise_below_db`` is the
        #: whole re-decodes' gate).
        self.rescue_denoise_below_db = float(sc.get("rescue_denoise_below_db", 0.0))
        self._rs_sub: Any = None  # this utterance's StreamingSubtractor, if denoised
        self._rs_pcm: list[bytes] = []  # what the rescue pair was fed
        self._rs_snr_db = 99.0
        #: slot check (``slot_check``): each slot value of an accepted best path is aligned to
        #: the other names of its slot (:mod:`.slotcheck`); the best hypothesis's confidence
        #: is multiplied by ``logistic((slot_margin - slot_margin_mid) / margin_scale)``
        #: (-99: recorded only), so a near tie goes to the dialog's question and a worse one
        #: below ``reject_below`` is rejected.
        self.slot_check = bool(sc.get("slot_check", False))
        self.slot_margin_mid = float(sc.get("slot_margin_mid", -99.0))
        #: when no nominated runner-up completes an alignment (the one-of-all-others search
        #: ended inside a longer name), nominate again without them, at most this many times
        self.slot_renominate = int(sc.get("slot_renominate", 0))
        self._slots: Any = None
        self._slot_words: set[str] = set()
        #: the worst slot of the last slot-checked result (a ``SlotMargin``), for inspection
        self.last_slot: Any = None
        #: real-time model of the stream: when the decoders would have finished the audio fed
        #: so far (s from the utterance's first sample), had it arrived in real time
        self._rt_done = 0.0
        self._estimator: Any = None
        #: whole-utterance decodes (streaming off, cold start, rescue) of utterances whose
        #: SNR estimate is below this (dB) are denoised first (:mod:`.denoise`); 0: never.
        self.denoise_below_db = float(sc.get("denoise_below_db", 0.0))
        self._snr_db = 99.0
        #: two regimes of the confidence's midpoint: an utterance whose own SNR estimate
        #: (:func:`.denoise.estimate_noise`) is below ``noisy_below_db`` dB uses the
        #: ``noisy_margin_mid*`` thresholds instead of ``margin_mid*`` (an adapted model
        #: fits clean in-grammar speech far better than noisy speech, so one midpoint either
        #: lets clean chatter through or rejects most noisy commands); 0: one regime.
        self.noisy_below_db = float(sc.get("noisy_below_db", 0.0))
        self.noisy_margin_mid = float(sc.get("noisy_margin_mid", self.margin_mid))
        self.noisy_margin_mid_per_s = float(sc.get("noisy_margin_mid_per_s", self.margin_mid_per_s))
        self.noisy_margin_mid_short_per_s = float(
            sc.get("noisy_margin_mid_short_per_s", self.margin_mid_short_per_s)
        )
        self.noisy_max_unmatched_s = float(sc.get("noisy_max_unmatched_s", self.max_unmatched_s))
        self._utt_snr_db = 99.0
        self._prime_buf = None
        self._worst_word = ""
        #: (frames decoded, phone loop's best partial score) after each streamed chunk.
        self._phone_track: list[tuple[int, float]] = []
        self.pronounce_voice = str(sc.get("pronounce_voice", "en-us"))
        model = Path(pocketsphinx.get_model_path()) / "en-us"
        from .adapt import resolve_generated

        hmm = resolve_model_path(
            resolve_generated(str(sc.get("pocketsphinx_hmm", "") or ""))
        ) or str(model / "en-us")
        dic = str(sc.get("pocketsphinx_dict", "") or model / "cmudict-en-us.dict")
        for label, path in (("speech.pocketsphinx_hmm", hmm), ("speech.pocketsphinx_dict", dic)):
            if not Path(path).exists():
                raise SpeechError(f"{label}: {path} does not exist")
        #: the acoustic model every decoder loads: ``hmm`` plus, when ``pocketsphinx_mllr``
        #: names one, an MLLR transform of its means (``tourguide adapt``; :mod:`.adapt`).
        self._model: dict[str, str] = {"hmm": hmm}
        mllr = resolve_model_path(str(sc.get("pocketsphinx_mllr", "") or ""))
        if mllr:
            if not Path(mllr).is_file():
                raise SpeechError(
                    f"speech.pocketsphinx_mllr: {mllr} does not exist (make it with "
                    "'tourguide adapt')"
                )
            self._model["mllr"] = mllr
        #: the confidence's phone loop loads the transform too (``mllr_phone_loop``, default)
        #: or keeps the unadapted model (the margin then compares the adapted grammar path
        #: with the unadapted free phone loop).
        self._phone_model = self._model if bool(sc.get("mllr_phone_loop", True)) else {"hmm": hmm}
        search = {
            "beam": float(sc.get("ps_beam", 1e-30)),
            "pbeam": float(sc.get("ps_pbeam", 1e-30)),
            "wbeam": float(sc.get("ps_wbeam", 1e-20)),
            "topn": int(sc.get("ps_topn", 4)),
        }
        if search["topn"] < 1:
            raise SpeechError(f"speech.ps_topn must be >= 1, got {search['topn']}")
        self._hmm, self._dict = hmm, dic
        self._allphone = str(model / "en-us-phone.lm.bin")
        self._search = search
        #: word-exit beam of the rescues' grammar decoders (the streamed rescue pair's and the
        #: whole re-decode's wide one); 0: ``ps_wbeam``. A tight ``ps_wbeam`` keeps the main
        #: lattice cheap but can prune every complete path of a noisy utterance; the rescue
        #: decoders' lattices are built only for the utterances they rescue.
        self.rescue_wbeam = float(sc.get("rescue_wbeam", 0.0))
        self._decoder = self._new_grammar_decoder(1.0)
        # The confidence's phone loop runs in a decoder of its own, fed the same audio at the
        # same time (pocketsphinx decodes one search per decoder and utterance), with the same
        # search settings (scores are only comparable between equal settings).
        self._phone = self._new_phone_decoder()
        self._searches: dict[str, str] = {}
        self._jsgf: dict[str, str] = {}
        #: the rescue's grammar decoder with beams ``WIDE_BEAM_FACTOR`` times wider (lazy)
        self._wide: Any = None
        self._wide_searches: set[str] = set()
        self._wide_words: set[str] = set()
        self._fsgs: dict[str, Any] = {}
        self._active: str | None = None
        self._stream_key: str | None = None  # grammar of the utterance being streamed
        self._cold_buf = []
        self._utt_pcm: list[bytes] = []
        #: False until the live CMN has seen a speaker (see ``WARM_AFTER_S``).
        self.warm = False
        self._stream_cpu = 0.0
        self._stream_wall = 0.0
        self._stream_n = 0
        self.added_words: dict[str, list[str]] = {}

    # ------------------------------------------------------------------ grammars

    def ensure_words(self, words: set[str]) -> dict[str, list[str]]:
        """Add every word missing from the dictionary, with a generated pronunciation.
        Returns the words added (word → phones)."""
        from .pronounce import generate_pronunciation

        added = {}
        for w in sorted(words):
            if self._decoder.lookup_word(w) is None:
                phones = generate_pronunciation(w, self.pronounce_voice)
                self._decoder.add_word(w, " ".join(phones), True)
                added[w] = phones
        self.added_words.update(added)
        return added

    def set_grammar(self, key: str, grammar: GrammarLike) -> None:
        if key not in self._searches:
            jsgf = grammar.to_jsgf()
            words = set(grammar.words()) if hasattr(grammar, "words") else jsgf_words(jsgf)
            self.ensure_words({w.lower() for w in words} | jsgf_words(jsgf))
            name = f"g{len(self._searches)}"
            try:
                self._decoder.add_jsgf_string(name, jsgf)
            except (ValueError, RuntimeError) as exc:
                raise SpeechError(f"pocketsphinx rejected grammar {key!r}: {exc}") from exc
            self._searches[key] = name
            self._jsgf[key] = jsgf
            self._fsgs[key] = self._decoder.get_fsg(name)
        self._active = key
        if self._stream_key is None:
            # (during a streamed utterance the new grammar is used from the next one on)
            self._decoder.activate_search(self._searches[key])

    @property
    def active(self) -> str | None:
        return self._active

    # ------------------------------------------------------------------ decoding

    def start_stream(self) -> None:
        if self._active is None:
            raise SpeechError("no grammar set: call set_grammar() first")
        if self._stream_key is not None:
            self.abort()
        self._decoder.activate_search(self._searches[self._active])
        self._decoder.start_utt()
        self._phone.start_utt()
        self._stream_key = self._active
        self._cold_buf: list[bytes] = []
        self._utt_pcm: list[bytes] = []
        self._phone_track = []
        self._stream_cpu = 0.0
        self._stream_wall = 0.0
        self._stream_n = 0
        self._prime_buf: list[bytes] | None = [] if self.cmn_prime_s > 0 and self.warm else None
        self._live = False  # fed in chunks (not one whole utterance)
        self._rs_wanted = (
            self.rescue_stream_after_s > 0 and self.stream_rescue_within > 0 and self.warm
        )
        self._rs_on = False
        self._rs_track = []
        self._rs_sub = None
        self._rs_pcm = []
        self._rs_snr_db = 99.0
        self._rt_done = 0.0

    def _cmn_estimate(self, pcm: bytes) -> str:
        """The cepstral mean (pocketsphinx's comma-separated form) of ``pcm`` alone, from a
        third decoder with pocketsphinx's own front end and a cheap phone-loop search (batch
        CMN over the samples)."""
        if self._estimator is None:
            import pocketsphinx

            self._estimator = pocketsphinx.Decoder(
                **self._model,
                dict=self._dict,
                lm=None,
                allphone=self._allphone,
                loglevel="FATAL",
                beam=1e-10,
                pbeam=1e-10,
                topn=1,
            )
        est = self._estimator
        est.reinit_feat()
        est.start_utt()
        est.process_raw(pcm, False, True)
        est.end_utt()
        return est.get_cmn(False)

    def _decode_chunk(self, pcm: bytes, full_utt: bool) -> None:
        self._decoder.process_raw(pcm, False, full_utt)
        self._phone.process_raw(pcm, False, full_utt)
        if not full_utt:
            # The phone loop's best partial path score as the utterance goes: the phone-loop
            # score of a stretch of frames is then a difference (``_span_margin``).
            h = self._phone.hyp()
            if h is not None:
                self._phone_track.append((self._phone.n_frames(), _ln(h.score) * 1000.0))

    def _flush_prime(self) -> None:
        """Set both decoders' live mean to that of the audio buffered so far (the start of
        this utterance) and decode it."""
        buf, self._prime_buf = self._prime_buf, None
        if buf:
            pcm = b"".join(buf)
            mean = self._cmn_estimate(pcm)
            self._decoder.set_cmn(mean)
            self._phone.set_cmn(mean)
            self._decode_chunk(pcm, False)

    def feed(self, samples: np.ndarray, full_utt: bool = False) -> None:
        """Decode ``samples`` with the grammar and the phone loop as they arrive (live
        cepstral mean normalisation; ``full_utt`` = the whole utterance at once, batch CMN)."""
        if self._stream_key is None:
            raise SpeechError("feed() before start_stream()")
        t0, c0 = time.perf_counter(), time.thread_time()
        pcm = np.asarray(samples, dtype=np.int16).astype("<i2").tobytes()
        if not self.warm and not full_utt:
            self._cold_buf.append(pcm)
        self._utt_pcm.append(pcm)
        self._stream_n += len(samples)
        self._live = self._live or not full_utt
        if self._prime_buf is not None and not full_utt:
            # CMN priming: hold the first cmn_prime_s of the utterance back, estimate its
            # cepstral mean, start both decoders' live CMN from it, then decode the lot.
            self._prime_buf.append(pcm)
            if self._stream_n >= self.cmn_prime_s * 16000:
                self._flush_prime()
        else:
            self._decode_chunk(pcm, full_utt)
        if self._rs_wanted and not full_utt:
            if self._rs_on:
                self._rs_chunk(pcm)
            elif self._stream_n >= self.rescue_stream_after_s * 16000:
                self._rs_start()
        cpu = time.thread_time() - c0
        self._stream_cpu += cpu
        self._stream_wall += time.perf_counter() - t0
        # (a chunk can be decoded once it has arrived and the previous ones are done)
        self._rt_done = max(self._rt_done, self._stream_n / 16000.0) + cpu

    def _new_grammar_decoder(self, beam_factor: float, rescue: bool = False) -> Any:
        """A grammar decoder (no search yet) on the model and dictionary, with the search
        settings' ``beam`` and ``pbeam`` times ``beam_factor`` (1: the main decoder's) and, for
        a rescue decoder (``rescue``), the word-exit beam ``rescue_wbeam`` when that is set."""
        import pocketsphinx

        search = dict(self._search)
        search["beam"] *= beam_factor
        search["pbeam"] *= beam_factor
        if rescue and self.rescue_wbeam > 0:
            search["wbeam"] = self.rescue_wbeam
        return pocketsphinx.Decoder(
            **self._model, dict=self._dict, lm=None, loglevel="FATAL", **search
        )

    def _new_phone_decoder(self) -> Any:
        """A free phone-loop decoder (the confidence's reference) with the main search
        settings, so its scores compare with the grammar decoder's."""
        import pocketsphinx

        return pocketsphinx.Decoder(
            **self._phone_model,
            dict=self._dict,
            lm=None,
            allphone=self._allphone,
            loglevel="FATAL",
            **self._search,
        )

    #: chunk (samples) in which the streamed rescue catches up on the utterance's start: the
    #: pipeline's 30 ms, so its phone loop's partial scores are as dense as the main one's.
    RS_CHUNK = 480

    def _rs_pair(self, key: str) -> tuple[Any, Any]:
        """The streamed rescue's decoders with ``key``'s grammar active (created on first use:
        a grammar decoder with ``WIDE_BEAM_FACTOR`` wider beams and a phone loop with the
        main search settings, so its margins compare with the main pair's)."""
        if self._rs is None:
            self._rs = (
                self._new_grammar_decoder(self.WIDE_BEAM_FACTOR, rescue=True),
                self._new_phone_decoder(),
            )
        g, ph = self._rs
        self._grammar_into(g, key, self._rs_words, self._rs_searches)
        return g, ph

    def _grammar_into(self, dec: Any, key: str, words: set[str], searches: set[str]) -> None:
        """Give decoder ``dec`` the learned words and ``key``'s grammar it lacks (``words``,
        ``searches``: what it has, updated) and activate that grammar."""
        for w, phones in self.added_words.items():
            if w not in words:
                dec.add_word(w, " ".join(phones), True)
                words.add(w)
        name = self._searches[key]
        if name not in searches:
            dec.add_jsgf_string(name, self._jsgf[key])
            searches.add(name)
        dec.activate_search(name)

    def _rs_start(self) -> None:
        """Start the streamed rescue: both its decoders' live mean set to the cepstral mean of
        the utterance heard so far (its own start, not the previous utterance's), then that
        audio decoded in 30 ms chunks (the phone loop's partial scores recorded)."""
        assert self._stream_key is not None
        g, ph = self._rs_pair(self._stream_key)
        pcm = b"".join(self._utt_pcm)
        self._rs_sub, self._rs_snr_db = None, 99.0
        if self.rescue_denoise_below_db > 0:
            from .denoise import StreamingSubtractor, estimate_noise

            x = np.frombuffer(pcm, dtype="<i2")
            est = estimate_noise(x)
            if est is not None:
                self._rs_snr_db = est.snr_db
                if est.snr_db < self.rescue_denoise_below_db:
                    # the noise of the utterance's start, subtracted from all of it
                    self._rs_sub = StreamingSubtractor(est)
                    pcm = self._rs_sub.feed(x).astype("<i2").tobytes()
        mean = self._cmn_estimate(pcm)
        for dec in (g, ph):
            dec.start_utt()
            dec.set_cmn(mean)
        self._rs_on = True
        self._rs_track = []
        self._rs_pcm = []
        step = 2 * self.RS_CHUNK
        for i in range(0, len(pcm), step):
            self._rs_feed(pcm[i : i + step])

    def _rs_chunk(self, pcm: bytes) -> None:
        """A chunk of the utterance for the streamed rescue (denoised first when its start
        was noisy: the subtractor returns the samples it has finished, up to 32 ms late)."""
        if self._rs_sub is not None:
            pcm = self._rs_sub.feed(np.frombuffer(pcm, dtype="<i2")).astype("<i2").tobytes()
        self._rs_feed(pcm)

    def _rs_feed(self, pcm: bytes) -> None:
        assert self._rs is not None
        if not pcm:
            return
        self._rs_pcm.append(pcm)
        g, ph = self._rs
        g.process_raw(pcm, False, False)
        ph.process_raw(pcm, False, False)
        h = ph.hyp()
        if h is not None:
            self._rs_track.append((ph.n_frames(), _ln(h.score) * 1000.0))

    def _rs_end(self, flush: bool = False) -> None:
        if self._rs_on and self._rs is not None:
            if flush and self._rs_sub is not None:
                self._rs_feed(self._rs_sub.flush().astype("<i2").tobytes())
            self._rs_sub = None
            for dec in self._rs:
                dec.end_utt()
        self._rs_on = False

    def abort(self) -> None:
        self._prime_buf = None
        self._rs_end()
        if self._stream_key is not None:
            self._decoder.end_utt()
            self._phone.end_utt()
            self._stream_key = None

    def recognize(self, samples: np.ndarray) -> Recognition:
        """The whole utterance at once (batch CMN): ``start_stream``, ``feed``, ``finish``."""
        self.start_stream()
        self.feed(self._denoise(samples), full_utt=True)
        return self.finish()

    @staticmethod
    def _coverage(d: Any) -> dict[str, float]:
        """How much of the best path is words (not silence or fillers): ``word_s`` (s of
        grammar words), ``filler_s`` (s of fillers/silence *between* the first and last word)
        and ``outside_s`` (s of fillers/silence longer than 0.5 s before the first word or after
        the last, beyond the SAD padding). Out-of-grammar speech forced through a short
        command ("let me think about it" → "yes") leaves most of the speech to fillers."""
        segs = [(s.word, s.start_frame, s.end_frame) for s in (d.seg() or ())]
        is_word = [
            not (w.startswith("<") or w.startswith("[") or w.startswith("++")) for w, *_ in segs
        ]
        word_f = sum(e - b + 1 for (w, b, e), k in zip(segs, is_word, strict=True) if k)
        idx = [i for i, k in enumerate(is_word) if k]
        inner_f = 0
        outer_f = 0
        if idx:
            first, last = idx[0], idx[-1]
            for i, (_w, b, e) in enumerate(segs):
                if is_word[i]:
                    continue
                if first < i < last:
                    inner_f += e - b + 1
            lead = segs[first][1]
            tail = (d.n_frames() - 1) - segs[last][2]
            outer_f = max(0, lead - 50) + max(0, tail - 50)
        return {"word_s": word_f / 100.0, "filler_s": inner_f / 100.0, "outside_s": outer_f / 100.0}

    #: words shorter than this (10 ms frames) are not scored on their own (too few frames
    #: for the phone loop to say anything).
    WORD_MIN_FRAMES = 12
    #: words whose own margin is not used for ``word_margin_content_min``: short function
    #: words, whose few frames the phone loop fits loosely.
    FUNCTION_WORDS = frozenset(
        "a an the my our your i i'm am we we're are you you're is it it's to in at of me "
        "on by near now this here".split()
    )

    @staticmethod
    def _word_segs(d: Any) -> list[Any]:
        return [
            s
            for s in (d.seg() or ())
            if not (s.word.startswith("<") or s.word.startswith("[") or s.word.startswith("++"))
        ]

    def _phone_score(self, pcm: np.ndarray, a: int, b: int, cmn: str) -> float | None:
        """The phone loop's score (natural log) of frames ``a..b`` of the utterance, decoded
        alone from the utterance's cepstral mean ``cmn``; None if the decoder gives no path.
        Frame f covers samples [160 f, 160 f + 400) (10 ms hop, 25 ms window)."""
        ph = self._phone
        ph.set_cmn(cmn)
        ph.start_utt()
        ph.process_raw(pcm[a * 160 : (b + 1) * 160 + 240].tobytes(), False, False)
        ph.end_utt()
        h = ph.hyp()
        return None if h is None else _ln(h.score) * 1000.0

    def _span_margin(
        self, d: Any, cold: bool, track: list[tuple[int, float]] | None = None
    ) -> dict[str, float]:
        """``span_margin``: the grammar path's acoustic score over the speech its words cover
        (first word's start frame to last word's end frame, fillers between them included)
        minus the free phone loop's over the same frames, per frame (about nats per 10 ms).
        The whole-utterance ``margin`` also counts the silence and SAD padding around the
        words, which the phone loop fits better than the grammar's silence model: a short
        command ("stop", "no") is diluted by its silence and scores like chatter.

        Streamed utterances read the phone loop's score over the span from its best partial
        path scores recorded after each chunk (no extra decoding after the end of speech;
        linear between chunks); whole-segment and cold-start decodes decode the span's samples
        once more with the phone loop. ``span_frames`` is the span's length; ``track``: the
        partial scores to read (default the main phone loop's)."""
        segs = self._word_segs(d)
        if not segs:
            return {}
        a, b = segs[0].start_frame, segs[-1].end_frame
        n = b - a + 1
        g = sum(_ln(s.ascore) for s in (d.seg() or ()) if a <= s.start_frame and s.end_frame <= b)
        track = self._phone_track if track is None else track
        if track and not cold and len(track) >= 2:
            f = np.array([t[0] for t in track], dtype=float)
            v = np.array([t[1] for t in track])
            # partial path score up to frame k ~ the score after k + 1 frames
            pa = float(np.interp(a, np.r_[0.0, f], np.r_[0.0, v]))
            pb = float(np.interp(b + 1, np.r_[0.0, f], np.r_[0.0, v]))
            p = pb - pa
        else:
            if not self._utt_pcm:
                return {}
            pcm = np.frombuffer(b"".join(self._utt_pcm), dtype="<i2")
            cmn = self._phone.get_cmn(False)
            p = self._phone_score(pcm, a, b, cmn)
            self._phone.set_cmn(cmn)  # the live mean carried on is unchanged
            if p is None:
                return {}
        return {"span_margin": (g - p) / n, "span_frames": float(n)}

    #: words shorter than this (10 ms frames) are not scored on their own (too few frames
    #: for the phone loop to say anything).
    WORD_MIN_FRAMES = 12
    #: words whose own margin is not measured: short function words, whose few frames the
    #: phone loop fits loosely.
    FUNCTION_WORDS = frozenset(
        "a an the my our your i i'm am we we're are you you're is it it's to in at of me "
        "on by near now this here".split()
    )

    def _word_margins(self, d: Any) -> dict[str, float]:
        """Per-word confidence: each content word of the grammar's best path (not in
        ``FUNCTION_WORDS``, at least ``WORD_MIN_FRAMES`` long) is scored against the free
        phone loop over the word's own frames. The grammar side is the word's acoustic score
        on the path (``seg().ascore``, natural log); the phone-loop side decodes the word's
        samples alone with the phone decoder, starting from the utterance's cepstral mean.
        ``(grammar - phone loop) / frames`` is the word's margin (about nats per 10 ms frame,
        as ``margin``). Measured on the bench (docs/benchmarks.md, fourth pass): chatter
        forced through a sentence often leaves a content word that fits badly, but so do
        correct sentences' short or multi-word names; on held-out data it adds nothing to
        ``span_margin``, so ``word_check`` is off by default.

        Returns ``word_margin_content_min`` (the worst content word), ``word_margin_first``
        (the first word when it is a content word: the keyword in navigation mode) and
        ``word_margin_content_mean``; the worst word's text is kept in ``self._worst_word``.
        Costs one phone-loop decode per content word (~0.01-0.02 s CPU each)."""
        self._worst_word = ""
        segs = self._word_segs(d)
        if not segs or not self._utt_pcm:
            return {}
        pcm = np.frombuffer(b"".join(self._utt_pcm), dtype="<i2")
        cmn = self._phone.get_cmn(False)
        margins: list[tuple[str, float]] = []
        first = 99.0
        for i, s in enumerate(segs):
            word = s.word.split("(")[0]
            n = s.end_frame - s.start_frame + 1
            if word in self.FUNCTION_WORDS or n < self.WORD_MIN_FRAMES:
                continue
            p = self._phone_score(pcm, s.start_frame, s.end_frame, cmn)
            if p is None:
                continue
            m = (_ln(s.ascore) - p) / n
            margins.append((word, m))
            if i == 0:
                first = m
        self._phone.set_cmn(cmn)  # the live mean carried to the next utterance is unchanged
        if not margins:
            return {}
        worst = min(margins, key=lambda wm: wm[1])
        self._worst_word = worst[0]
        return {
            "word_margin_content_min": worst[1],
            "word_margin_first": first,
            "word_margin_content_mean": float(np.mean([m for _, m in margins])),
        }

    def _utterance_snr(self) -> float:
        """The utterance's SNR estimate (dB) for the midpoint's regime (99 when the regimes
        are off or no estimate can be made): the one denoising made of the original samples,
        else an estimate from the samples fed (streamed: the original audio)."""
        if self.noisy_below_db <= 0:
            return 99.0
        if self._snr_db < 99.0:
            return self._snr_db
        from .denoise import estimate_noise

        est = estimate_noise(np.frombuffer(b"".join(self._utt_pcm), dtype="<i2"))
        return est.snr_db if est is not None else 99.0

    def _denoise(self, samples: np.ndarray) -> np.ndarray:
        """Spectral subtraction of a whole utterance (``denoise_below_db``; see
        :mod:`.denoise`); the SNR estimate goes to ``self._snr_db``."""
        if self.denoise_below_db <= 0:
            return samples
        from .denoise import spectral_subtract

        out, self._snr_db = spectral_subtract(samples, self.denoise_below_db)
        return out

    def _redecode_whole(self, pcm: bytes, grammar_decoder: Any = None) -> None:
        """Decode ``pcm`` again with both decoders as one whole utterance with batch CMN (its
        own cepstral mean), which then becomes the live mean the next streamed utterance
        starts from. ``reinit_feat`` first: pocketsphinx switches a decoder configured for
        batch CMN to live CMN at the first chunk fed without ``full_utt`` and stays live.
        With ``denoise_below_db`` the samples are denoised first (and scored so)."""
        if self.denoise_below_db > 0:
            x = self._denoise(np.frombuffer(pcm, dtype="<i2"))
            pcm = x.astype("<i2").tobytes()
            self._utt_pcm = [pcm]
        for dec in (grammar_decoder or self._decoder, self._phone):
            dec.reinit_feat()
            dec.start_utt()
            dec.process_raw(pcm, False, True)
            dec.end_utt()
            dec.set_cmn(dec.get_cmn(True))

    def finish(self) -> Recognition:
        if self._stream_key is None:
            raise SpeechError("finish() before start_stream()")
        t0 = time.perf_counter()
        c0 = time.thread_time()
        d = self._decoder
        if self._prime_buf is not None:
            self._flush_prime()  # an utterance shorter than cmn_prime_s
        key, self._stream_key = self._stream_key, None
        d.end_utt()
        self._phone.end_utt()
        rs_ready = self._rs_on
        self._rs_end(flush=True)
        audio_s = self._stream_n / 16000.0
        self._utt_snr_db = self._utterance_snr()
        if not self.warm and self._cold_buf:
            # Cold start: live CMN began from pocketsphinx's generic initial mean, which can
            # lose the first utterance; decode it again whole (batch CMN), which also gives
            # both decoders this speaker's mean for the streamed utterances that follow.
            # pocketsphinx switches a decoder configured for batch CMN to live CMN at the
            # first chunk fed without ``full_utt`` and stays live: without ``reinit_feat``
            # this "batch" re-decode was a live one starting from the half-adapted mean the
            # streamed pass left (measured: the CI recording's first line "i am in front of
            # you" scored -0.79 instead of -0.65 nats/frame and was rejected).
            self._redecode_whole(b"".join(self._cold_buf))
            feats_cold = 1.0
        else:
            feats_cold = 0.0
        cold = feats_cold == 1.0
        self._cold_buf = []
        # the decoder, samples and cepstral mean behind the result (for the slot check)
        src: tuple[Any, list[bytes], str] = (d, self._utt_pcm, d.get_cmn(False))
        if audio_s >= self.WARM_AFTER_S:
            self.warm = True
        hyps, why, raw, feats = self._score(key, cold)
        near = feats.get("margin_used", -99.0) >= feats.get("margin_mid", 0.0) - (
            self.stream_rescue_within
        )
        lost = (why == "low confidence" and near) or why in self.RESCUE_ALWAYS
        if self._live and not cold and self.stream_rescue_within > 0 and lost and rs_ready:
            # Second chance, decoded while the speech went on: the streamed rescue pair
            # (wide beams, live mean started from this utterance's own start).
            assert self._rs is not None
            g, ph = self._rs
            feats["rescue_from_s"] = self.rescue_stream_after_s
            r_hyps, r_why, r_raw, r_feats = self._score(key, False, g, ph, self._rs_track)
            r_feats.update(rescue_wide=1.0, rescue_streamed=1.0)
            if not r_why and r_hyps[0].confidence < self.RESCUE_MIN_CONFIDENCE:
                r_why = "low confidence"
            r_feats["rescued"] = 1.0 if not r_why else 0.0
            # what the rescue pair made of it (kept whether or not it passed)
            feats.update(
                rescue_margin=r_feats.get("margin_used", -99.0),
                rescue_grammar_ln=r_feats.get("grammar_ln", -1e9),
            )
            r_feats.update(rescue_margin=feats["rescue_margin"])
            r_feats["rescue_grammar_ln"] = feats["rescue_grammar_ln"]
            # the main pair carries this utterance's mean on, as after a whole re-decode
            mean = ph.get_cmn(False)
            self._decoder.set_cmn(mean)
            self._phone.set_cmn(mean)
            if self._rs_snr_db < 99.0:
                r_feats["rescue_snr_db"] = self._rs_snr_db
            if not r_why:
                hyps, why, raw, feats = r_hyps, r_why, r_raw, r_feats
                src = (g, self._rs_pcm, g.get_cmn(False))
            else:
                feats.update(rescue_tried=1.0, rescue_streamed=1.0)
        elif self._live and not cold and self.stream_rescue_within > 0 and lost:
            # Second chance: the live mean carried from the previous utterance (another
            # speaker, another room) can sink a correct streamed hypothesis; decode the
            # utterance again whole with its own mean (batch CMN) and keep that result if it
            # passes. Costs a whole decode after the end of speech, only for rejected ones
            # near the threshold (measured on the bench: docs/benchmarks.md, fifth pass).
            # (no complete path: the search lost it, decode with wider beams)
            wide = self._wide_decoder(key) if why in self.RESCUE_ALWAYS else None
            self._redecode_whole(b"".join(self._utt_pcm), wide)
            if wide is not None:
                # the main grammar decoder carries the same (this utterance's) mean on as the
                # phone loop, so the next utterance's scores are comparable
                self._decoder.set_cmn(self._phone.get_cmn(False))
            r_hyps, r_why, r_raw, r_feats = self._score(key, True, wide)
            r_feats["rescue_wide"] = 1.0 if wide is not None else 0.0
            if not r_why and r_hyps[0].confidence < self.RESCUE_MIN_CONFIDENCE:
                r_why = "low confidence"
            r_feats["rescued"] = 1.0 if not r_why else 0.0
            if not r_why:
                hyps, why, raw, feats = r_hyps, r_why, r_raw, r_feats
                dec = wide if wide is not None else d
                src = (dec, self._utt_pcm, dec.get_cmn(False))
            else:
                feats["rescue_tried"] = 1.0
        if self.slot_check and hyps and not why:
            hyps, why = self._check_slots(key, hyps, feats, *src)
        if self._active != key:
            d.activate_search(self._searches[self._active])  # a grammar set mid-utterance
        tail_s, tail_cpu = time.perf_counter() - t0, time.thread_time() - c0
        feats.update(tail_s=tail_s, tail_cpu_s=tail_cpu, decode_cpu_s=self._stream_cpu + tail_cpu)
        # how far the stream's decoding would have lagged behind the audio at its end, had
        # the audio arrived in real time (the streamed rescue's catch-up can make it lag)
        feats["backlog_s"] = max(0.0, self._rt_done - audio_s)
        if self.denoise_below_db > 0:
            feats["snr_db"], self._snr_db = self._snr_db, 99.0
        return Recognition(hyps, why, raw, self._stream_wall + tail_s, audio_s, feats)

    def _check_slots(
        self,
        key: str,
        hyps: tuple[Hypothesis, ...],
        feats: dict[str, float],
        dec: Any,
        pcm: list[bytes],
        cmn: str,
    ) -> tuple[tuple[Hypothesis, ...], str]:
        """The slot check of an accepted result decoded by ``dec`` from samples ``pcm`` with
        cepstral mean ``cmn``: ``slot_margin`` (the worst slot's, nats per frame; 99 when the
        best path has no slot) goes to ``feats``, the best hypothesis's confidence is scaled
        by its logistic (``slot_margin_mid``, ``margin_scale``) and below ``reject_below`` the
        result is rejected. Returns the hypotheses and the rejection reason."""
        from .slotcheck import SlotChecker

        if self._slots is None:

            def prepare(slot_dec: Any) -> None:
                for w, phones in self.added_words.items():
                    if w not in self._slot_words:
                        slot_dec.add_word(w, " ".join(phones), True)
                        self._slot_words.add(w)

            # (wide beams: at the main ones the one-of-all-others search can end with no
            # complete path on a clean, unambiguous name)
            self._slots = SlotChecker(
                lambda: self._new_grammar_decoder(self.WIDE_BEAM_FACTOR),
                prepare,
                self.slot_renominate,
            )
        words = [(s.word.split("(")[0], s.start_frame, s.end_frame) for s in self._word_segs(dec)]
        samples = np.frombuffer(b"".join(pcm), dtype="<i2")
        found = self._slots.margins(words, self._jsgf[key], samples, cmn)
        if not found:
            feats["slot_margin"] = 99.0
            return hyps, ""
        worst = min(found, key=lambda m: m.margin)
        feats.update(slot_margin=worst.margin, slot_frames=float(worst.frames))
        self.last_slot = worst
        if self.slot_margin_mid <= -99.0:
            return hyps, ""  # recorded only
        z = max(-60.0, min(60.0, -(worst.margin - self.slot_margin_mid) / self.margin_scale))
        factor = 1.0 / (1.0 + math.exp(z))
        feats["slot_factor"] = factor
        best = hyps[0]
        hyps = (Hypothesis(best.text, best.score, best.confidence * factor), *hyps[1:])
        if hyps[0].confidence < self.reject_below:
            return (), f"slot {worst.name!r} near {worst.runner_up!r} ({worst.margin:.2f})"
        return hyps, ""

    #: beam and pbeam of the rescue's decoder for "no hypothesis"/"partial path" results:
    #: this much wider than ``ps_beam``/``ps_pbeam`` (1e-48 -> 1e-60). Measured: the CI voice
    #: tour's "we are now in the elevator lobby" finds no complete path at 1e-48 and the right
    #: one at 1e-60 (the wider beams as the default search cost clean accuracy, third pass).
    WIDE_BEAM_FACTOR = 1e-12
    #: a rescued result (a second decode: a second chance for chatter too) must reach this
    #: confidence. Measured on the bench's rescued trials (all of them, not a held-out half):
    #: below 0.4 were 6 right, 3 wrong and 3 out-of-grammar; above, 15 right, 4 wrong, none.
    RESCUE_MIN_CONFIDENCE = 0.4

    def _wide_decoder(self, key: str) -> Any:
        """The rescue's grammar decoder with ``key``'s grammar active (created, and given the
        words and grammars it lacks, on first use)."""
        if self._wide is None:
            self._wide = self._new_grammar_decoder(self.WIDE_BEAM_FACTOR, rescue=True)
        self._grammar_into(self._wide, key, self._wide_words, self._wide_searches)
        return self._wide

    def _score(
        self,
        key: str,
        cold: bool,
        d: Any = None,
        phone: Any = None,
        track: list[tuple[int, float]] | None = None,
    ) -> tuple[tuple[Hypothesis, ...], str, str, dict[str, float]]:
        """The hypotheses, rejection reason, raw best path and features of the utterance the
        decoders have just ended (``cold``: decoded whole with batch CMN, not streamed; ``d``:
        the grammar decoder that decoded it, default the main one; ``phone``, ``track``: the
        phone-loop decoder that decoded it beside ``d`` and its partial scores, default the
        main pair's)."""
        d = self._decoder if d is None else d
        phone = self._phone if phone is None else phone
        feats_cold = 1.0 if cold else 0.0
        fsg = self._fsgs[key]
        hyp, n_frames = d.hyp(), d.n_frames()
        raw = hyp.hypstr.strip() if hyp is not None and hyp.hypstr else ""
        # n-best scores come from the lattice and are comparable among themselves, not with
        # the Viterbi path's ``hyp().score`` (measured: the lattice's top entry outscored an
        # in-grammar best path in 40 of 530 bench trials, and the best path was the better
        # answer in clean speech: "the family room", not "a family room").
        raw_ok = bool(raw) and bool(fsg.accept(raw))
        nbest: dict[str, float] = {}
        for i, nb in enumerate(d.nbest()):
            if i >= self.nbest or nb is None:
                break
            text = (nb.hypstr or "").strip()
            if text and text not in nbest and fsg.accept(text):
                nbest[text] = _ln(nb.score)
        if raw_ok and self.best_path_first:
            # the best path first, with the lattice score of its own entry (else the top's)
            top = nbest.get(raw, max(nbest.values(), default=0.0))
            cands = {raw: top, **{t: v for t, v in nbest.items() if t != raw}}
        else:
            cands = ({raw: _ln(hyp.score)} if raw_ok else {}) | {
                t: v for t, v in nbest.items() if t != raw
            }
        posterior = float(d.get_prob()) if raw else 0.0
        feats: dict[str, float] = {"frames": float(n_frames), "posterior": posterior}
        feats.update(self._coverage(d), cold_start=feats_cold)
        if not cands:
            return (), "partial path" if raw else "no hypothesis", raw, feats
        phone_hyp = phone.hyp()
        phone_ln = _ln(phone_hyp.score) if phone_hyp is not None else -745.0
        if raw_ok and self.best_path_first:
            best_text, best_ln = raw, _ln(hyp.score)
        else:
            best_text = max(cands, key=cands.get)
            best_ln = cands[best_text]
        # hyp scores come back as exp(score) with pocketsphinx's 10-bit acoustic score shift:
        # 1000 * ln(value) is close to natural-log likelihood units.
        margin = (best_ln - phone_ln) * 1000.0 / max(1, n_frames)
        feats.update(margin=margin, grammar_ln=best_ln, phone_ln=phone_ln)
        track = self._phone_track if track is None else track
        if self.margin_feature == "span" or self.word_check or (track and not cold):
            # (free when streamed: read from the phone loop's partial scores)
            feats.update(self._span_margin(d, cold, track))
        used = margin
        if self.margin_feature == "span" and "span_margin" in feats:
            used = feats["span_margin"]
        # Length calibration: a long hypothesis must fit the audio better per frame than a
        # short one ("yes", "stop" score low per frame; chatter forced through a sentence of
        # the grammar scores like a short command), so the midpoint rises with the words' time.
        if self._utt_snr_db < self.noisy_below_db:
            mid = margin_midpoint(
                feats["word_s"],
                self.noisy_margin_mid,
                self.noisy_margin_mid_per_s,
                self.noisy_margin_mid_short_per_s,
            )
        else:
            mid = margin_midpoint(
                feats["word_s"], self.margin_mid, self.margin_mid_per_s, self.margin_mid_short_per_s
            )
        feats["utt_snr_db"] = self._utt_snr_db
        z = max(-60.0, min(60.0, -(used - mid) / self.margin_scale))
        accept = 1.0 / (1.0 + math.exp(z))
        feats.update(margin_mid=mid, margin_used=used)
        unmatched = feats["filler_s"] + feats["outside_s"]
        noisy = self._utt_snr_db < self.noisy_below_db
        max_unmatched = self.noisy_max_unmatched_s if noisy else self.max_unmatched_s
        ordered = sorted(cands.items(), key=lambda kv: kv[1], reverse=True)
        if raw_ok and self.best_path_first:
            ordered = [(raw, cands[raw])] + [kv for kv in ordered if kv[0] != raw]
        lns = np.array([v for _, v in ordered]) * 1000.0 / self.nbest_scale
        post = np.exp(lns - lns.max())
        post /= post.sum()
        feats.update(accept=accept, nbest_posterior=float(post[0]), n_hyps=float(len(ordered)))
        if self.word_check:
            feats.update(self._word_margins(d))
        hyps = tuple(
            Hypothesis(text, float(score), float(accept * p))
            for (text, score), p in zip(ordered, post, strict=True)
        )
        if unmatched > max_unmatched:
            return (), f"speech outside the grammar's words ({unmatched:.2f} s)", raw, feats
        if feats.get("word_margin_content_min", 99.0) < self.min_word_margin:
            worst = self._worst_word or "?"
            return (), f"word {worst!r} fits the audio badly", raw, feats
        if hyps[0].confidence < self.reject_below:
            return (), "low confidence", raw, feats
        return hyps, "", raw, feats


class VoskRecognizer(Recognizer):
    """vosk (Kaldi) in grammar mode: the grammar's phrase list plus ``[unk]`` as the garbage
    path. The model directory comes from ``speech.vosk_model`` or the environment variable
    ``TOURGUIDE_VOSK_MODEL``; it must be a model with a dynamic graph (the small en-us models).

    Words outside the model's vocabulary are dropped from the phrase list (vosk would warn and
    ignore them); hypotheses containing ``[unk]`` or not in the phrase set are rejected.
    Confidence is the mean word confidence vosk reports (``SetWords``), times the n-best
    posterior of the alternatives (``SetMaxAlternatives``).
    """

    name = "vosk"
    ENV = "TOURGUIDE_VOSK_MODEL"

    def __init__(self, config: dict[str, Any] | None = None) -> None:
        sc = speech_config(config)
        path = str(sc.get("vosk_model", "") or os.environ.get(self.ENV, ""))
        if not path:
            raise SpeechError(
                "vosk needs a model directory: set speech.vosk_model in the config or the "
                f"environment variable {self.ENV} (e.g. an unpacked vosk-model-small-en-us)"
            )
        if not Path(path, "am").is_dir() and not Path(path, "final.mdl").exists():
            raise SpeechError(f"vosk model directory {path!r} is missing or not a vosk model")
        try:
            import vosk
        except ImportError as exc:  # pragma: no cover
            raise SpeechError("vosk is not installed: pip install 'tourguide[speech]'") from exc
        vosk.SetLogLevel(-1)
        try:
            self._model = vosk.Model(path)
        except Exception as exc:  # vosk raises a bare Exception
            raise SpeechError(f"vosk could not load the model in {path!r}: {exc}") from exc
        self._vosk = vosk
        self.reject_below = float(sc.get("reject_below", 0.3))
        self.nbest = int(sc.get("nbest", 10))
        self._grammars: dict[str, list[str]] = {}
        self._active: str | None = None

    def set_grammar(self, key: str, grammar: GrammarLike) -> None:
        if key not in self._grammars:
            phrases = []
            for p in grammar.phrases():
                p = " ".join(p.lower().split())
                if p and all(self._model.find_word(w) >= 0 for w in p.split()):
                    phrases.append(p)
            if not phrases:
                raise SpeechError(f"grammar {key!r}: no phrase uses only words the model knows")
            self._grammars[key] = sorted(set(phrases))
        self._active = key

    def recognize(self, samples: np.ndarray) -> Recognition:
        if self._active is None:
            raise SpeechError("no grammar set: call set_grammar() first")
        t0 = time.perf_counter()
        phrases = self._grammars[self._active]
        rec = self._vosk.KaldiRecognizer(self._model, 16000, json.dumps([*phrases, "[unk]"]))
        rec.SetWords(True)
        rec.SetMaxAlternatives(self.nbest)
        rec.AcceptWaveform(np.asarray(samples, dtype=np.int16).astype("<i2").tobytes())
        result = json.loads(rec.FinalResult())
        allowed = set(phrases)
        alts = result.get("alternatives", [result])
        cands: list[tuple[str, float, float]] = []
        for alt in alts:
            text = " ".join(alt.get("text", "").split())
            words = alt.get("result", [])
            if not text or "[unk]" in text or text not in allowed:
                continue
            conf = float(np.mean([w.get("conf", 1.0) for w in words])) if words else 0.0
            if text not in [c[0] for c in cands]:
                cands.append((text, float(alt.get("confidence", 0.0)), conf))
        raw = " ".join(alts[0].get("text", "").split()) if alts else ""
        audio_s = len(samples) / 16000.0
        if not cands:
            why = "out of grammar" if raw else "no hypothesis"
            return Recognition((), why, raw, time.perf_counter() - t0, audio_s)
        scores = np.array([c[1] for c in cands])
        post = np.exp(scores - scores.max())
        post /= post.sum()
        hyps = tuple(
            Hypothesis(t, s, float(wc * p)) for (t, s, wc), p in zip(cands, post, strict=True)
        )
        elapsed = time.perf_counter() - t0
        feats = {"word_conf": cands[0][2], "nbest_posterior": float(post[0])}
        if hyps[0].confidence < self.reject_below:
            return Recognition((), "low confidence", raw, elapsed, audio_s, feats)
        return Recognition(hyps, "", raw, elapsed, audio_s, feats)


def make_recognizer(config: dict[str, Any] | None = None) -> Recognizer:
    """The backend named by ``speech.asr`` ("pocketsphinx" or "vosk")."""
    backend = str(speech_config(config).get("asr", "pocketsphinx"))
    if backend == "pocketsphinx":
        return PocketsphinxRecognizer(config)
    if backend == "vosk":
        return VoskRecognizer(config)
    raise SpeechError(f"speech.asr: unknown backend {backend!r} (pocketsphinx or vosk)")
