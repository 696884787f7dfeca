"""Streaming recognition: SAD events, the decoder fed during speech, and the threshold
calibration on a corpus split."""

from __future__ import annotations

import numpy as np
import pytest

from tourguide.dialog.speech.audio import SAMPLE_RATE
from tourguide.dialog.speech.calibrate import apply_thresholds, calibrate, split_half
from tourguide.dialog.speech.sad import SpeechDetector


class _Recorder:
    def __init__(self):
        self.events = []

    def start(self, samples):
        self.events.append(("start", len(samples)))

    def audio(self, samples):
        self.events.append(("audio", len(samples)))

    def end(self, segment):
        self.events.append(("end", segment))


def test_listener_sees_each_utterance_as_it_is_spoken(bursts):
    rng = np.random.default_rng(3)
    x = bursts(rng, [(1.0, 2.2), (3.0, 3.1), (4.0, 4.8)])  # the middle burst is too short
    sad = SpeechDetector(t0=0.0)
    rec = _Recorder()
    sad.listener = rec
    segs = []
    for i in range(0, len(x), 480):
        segs += sad.process(x[i : i + 480])
    segs += sad.flush()
    assert len(segs) == 2
    starts = [i for i, (k, _) in enumerate(rec.events) if k == "start"]
    ends = [i for i, (k, _) in enumerate(rec.events) if k == "end"]
    assert len(starts) == len(ends) == 3  # the short burst is started, then dropped (None)
    assert [rec.events[i][1] for i in ends][1] is None
    for s, e, seg in zip([starts[0], starts[2]], [ends[0], ends[2]], segs, strict=True):
        assert rec.events[e][1] is seg
        fed = sum(n for _, n in rec.events[s:e])  # every sample of the segment was streamed
        assert fed == len(seg.samples)


def test_reset_drops_the_utterance_in_progress(bursts):
    rng = np.random.default_rng(4)
    x = bursts(rng, [(1.0, 3.0)], total_s=4.0)
    sad = SpeechDetector(t0=0.0)
    rec = _Recorder()
    sad.listener = rec
    sad.process(x[: 2 * SAMPLE_RATE])
    assert sad.in_speech
    sad.reset(2.0)  # half duplex: the chair starts speaking
    assert rec.events[-1] == ("end", None)


@pytest.fixture(scope="module")
def psx():
    pytest.importorskip("pocketsphinx")
    from tourguide.dialog.speech.asr import PocketsphinxRecognizer
    from tourguide.dialog.speech.speech_grammar import compact_grammar_provider

    r = PocketsphinxRecognizer(None)
    r.set_grammar("tour", compact_grammar_provider("tour", (), ()))
    return r


def test_streamed_decode_leaves_little_after_the_end(psx, synth):
    from tourguide.dialog.speech.audio import to_int16

    rng = np.random.default_rng(5)
    x = synth("we are now entering the kitchen", "en-us", 160)
    y = np.concatenate([np.zeros(4800), x, np.zeros(4800)])
    pcm = to_int16(y + rng.normal(0, 30, len(y)))
    psx.recognize(pcm)  # warm start (batch CMN) as after the first utterance
    psx.start_stream()
    for i in range(0, len(pcm), 480):
        psx.feed(pcm[i : i + 480])
    rec = psx.finish()
    assert rec.best is not None and rec.best.text == "we are now entering the kitchen"
    f = rec.features
    assert f["cold_start"] == 0.0
    # the tail (end of utterance, n-best, confidence) is a small part of the decode's CPU
    assert f["tail_cpu_s"] < 0.5 * f["decode_cpu_s"]
    with pytest.raises(ValueError):
        psx.finish()  # no utterance in progress


def _trial(kind, ref, cond, margin, word_s=1.0, unmatched=0.0, semantic=True):
    return {
        "kind": kind,
        "ref": ref,
        "cond": cond,
        "accepted": True,
        "margin": margin,
        "word_s": word_s,
        "filler_s": unmatched,
        "outside_s": 0.0,
        "nbest_posterior": 1.0,
        "semantic": semantic,
        "exact": semantic,
    }


def test_thresholds_are_applied_as_the_recognizer_does():
    from tourguide.dialog.speech.corpus import IN_GRAMMAR, OUT_OF_GRAMMAR

    ig = [t for _, t in IN_GRAMMAR]
    trials = [
        _trial("ig", ig[0], "clean", 0.5),
        _trial("ig", ig[2], "clean", -0.6),  # below the midpoint: rejected
        _trial("ig", ig[4], "clean", 0.5, unmatched=0.9),  # unmatched speech: rejected
        _trial("oog", OUT_OF_GRAMMAR[0], "clean", -1.0, semantic=False),
        _trial("oog", OUT_OF_GRAMMAR[2], "clean", 0.5, semantic=False),
    ]
    r = apply_thresholds(trials, -0.4, 0.6, 0.4)
    assert r["clean_semantic"] == pytest.approx(1 / 3)
    assert r["oog_clean"] == pytest.approx(0.5)
    # a long hypothesis needs a better fit: word_s 2 s raises the midpoint by 0.75 s x 0.6
    long = [_trial("ig", ig[0], "clean", 0.0, word_s=2.0)]
    assert apply_thresholds(long, -0.4, 0.6, 0.4)["clean_semantic"] == 0.0
    assert apply_thresholds(long, -0.4, 0.0, 0.4)["clean_semantic"] == 1.0
    assert {split_half(t) for t in trials} == {"cal"}


def test_calibration_uses_only_the_calibration_half():
    from tourguide.dialog.speech.corpus import IN_GRAMMAR, OUT_OF_GRAMMAR

    ig = [t for _, t in IN_GRAMMAR]
    trials = []
    for i in range(20):
        # in-grammar margins 0..1; chatter at 0.2 on the calibration half only
        trials.append(_trial("ig", ig[i], "clean", i / 20))
        trials.append(_trial("oog", OUT_OF_GRAMMAR[i], "clean", 0.2 if i % 2 == 0 else 5.0))
    out = calibrate(trials, max_false_accept=0.0)
    assert out["calibration_half"]["oog_clean"] == 0.0
    # the held-out chatter (margin 5) is accepted: the split is honest about it
    assert out["held_out_half"]["oog_clean"] == 1.0


def test_pipeline_streams_when_configured(synth):
    pytest.importorskip("pocketsphinx")
    from tourguide.config import default_config
    from tourguide.dialog.speech.audio import ArrayFrames, to_int16
    from tourguide.dialog.speech.pipeline import AudioPipelineSource

    config = default_config()
    config["speech"]["streaming"] = True
    rng = np.random.default_rng(6)
    pieces = [synth("follow me", "en-us", 160), synth("we are in the kitchen", "en-us", 160)]
    gap = np.zeros(int(0.8 * SAMPLE_RATE))
    y = np.concatenate([gap, pieces[0], gap, pieces[1], gap])
    src = AudioPipelineSource(ArrayFrames(np.zeros(0)), config, name="t")
    src.set_mode("tour")
    heard = src.process_recording(to_int16(y + rng.normal(0, 30, len(y))))
    assert [u.intent for u in heard] == ["follow", "tag_place"]
    # (streamed with live CMN this voice's "kitchen" is sometimes heard as "kitchenette":
    # the accuracy cost of streaming measured in docs/benchmarks.md)
    assert heard[1].slots["label"].startswith("kitchen")
    first, second = src.log
    assert first.features["cold_start"] == 1.0 and second.features["cold_start"] == 0.0
    # streamed: what is left after the chunk that ended the utterance is a fraction of it
    assert second.tail_cpu_s < second.features["decode_cpu_s"]
    assert second.arrival_time >= second.detected_time
