"""Confidence features of the pocketsphinx recognizer: the span margin (grammar words vs. the
phone loop over the speech they cover), its streamed estimate, and the per-word margins."""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("pocketsphinx")

from tourguide.config import default_config  # noqa: E402
from tourguide.dialog.speech.audio import to_int16  # noqa: E402
from tourguide.dialog.speech.calibrate import apply_thresholds  # noqa: E402
from tourguide.dialog.speech.corpus import IN_GRAMMAR, OUT_OF_GRAMMAR  # noqa: E402


@pytest.fixture(scope="module")
def wide():
    """A recognizer with the wider search measured in the fourth pass (pocketsphinx's beam
    and pbeam, wbeam 1e-20, topn 8), the span margin, no rejection and the word check on."""
    from tourguide.dialog.speech.asr import PocketsphinxRecognizer
    from tourguide.dialog.speech.speech_grammar import compact_grammar_provider

    config = default_config()
    config["speech"].update(
        ps_beam=1e-48,
        ps_pbeam=1e-48,
        ps_wbeam=1e-20,
        ps_topn=8,
        margin_feature="span",
        reject_below=0.0,
        max_unmatched_s=99.0,
        word_check=True,
    )
    r = PocketsphinxRecognizer(config)
    r.set_grammar("tour", compact_grammar_provider("tour", (), ()))
    return r


def _padded(x, seed):
    rng = np.random.default_rng(seed)
    y = np.concatenate([np.zeros(4800), x, np.zeros(4800)])
    return to_int16(y + rng.normal(0, 30, len(y)))


def test_span_margin_is_not_diluted_by_silence(wide, synth):
    # A short command in a long segment: the whole-utterance margin counts the silence, which
    # the phone loop fits better than the grammar's silence model; the span margin does not.
    x = np.concatenate([np.zeros(8000), synth("start listening", "en-us+f2", 160)])
    rec = wide.recognize(_padded(x, 1))
    assert rec.raw == "start listening"
    f = rec.features
    assert f["span_frames"] < 0.7 * f["frames"]
    assert f["span_margin"] > f["margin"] + 0.3


def test_streamed_span_margin_matches_the_whole_segment_one(wide, synth):
    pcm = _padded(synth("we are now in the kitchen", "en-us", 160), 2)
    whole = wide.recognize(pcm)  # also warms the live mean up (no cold-start re-decode)
    wide.start_stream()
    for i in range(0, len(pcm), 480):
        wide.feed(pcm[i : i + 480])
    streamed = wide.finish()
    assert streamed.raw == whole.raw == "we are now in the kitchen"
    assert streamed.features["cold_start"] == 0.0
    # the streamed estimate reads the phone loop's partial scores instead of decoding again
    # (live vs batch CMN: within 0.3 nats/frame or 10%; the adapted default's margins of
    # clean in-grammar speech are ~3.5, the wheel model's ~1: 3.35 streamed vs 3.67 whole)
    assert streamed.features["span_margin"] == pytest.approx(
        whole.features["span_margin"], abs=0.3, rel=0.1
    )


def test_forced_chatter_leaves_a_badly_fitting_content_word(wide, synth):
    good = wide.recognize(_padded(synth("this is the dining room", "en+m1", 160), 3))
    assert good.raw == "this is the dining room"
    # chatter forced through the grammar ("we are going into our toilet")
    bad = wide.recognize(_padded(synth("we are going to lunch soon", "en+m1", 160), 3))
    assert bad.raw.startswith("we are going into")
    g = good.features["word_margin_content_min"]
    b = bad.features["word_margin_content_min"]
    assert b < g - 1.0, (good.raw, g, bad.raw, b)


def test_thresholds_on_the_span_margin_and_the_worst_word():
    ig = [t for _, t in IN_GRAMMAR]

    def trial(kind, ref, margin, span, word):
        return {
            "kind": kind,
            "ref": ref,
            "cond": "clean",
            "accepted": True,
            "margin": margin,
            "span_margin": span,
            "word_margin_content_min": word,
            "word_s": 0.5,
            "filler_s": 0.0,
            "outside_s": 0.0,
            "nbest_posterior": 1.0,
            "semantic": kind == "ig",
            "exact": kind == "ig",
        }

    trials = [
        trial("ig", ig[0], -1.0, 0.5, 0.2),  # a short command diluted by silence
        trial("ig", ig[2], 0.5, 99.0, 99.0),  # no span measured: the margin is used
        trial("oog", OUT_OF_GRAMMAR[0], 0.5, 0.5, -3.0),  # forced chatter, one bad word
    ]
    utt = apply_thresholds(trials, -0.4, 0.0, 0.4)
    assert utt["clean_semantic"] == pytest.approx(0.5) and utt["oog_clean"] == 1.0
    span = apply_thresholds(trials, -0.4, 0.0, 0.4, margin_feature="span")
    assert span["clean_semantic"] == 1.0 and span["oog_clean"] == 1.0
    both = apply_thresholds(trials, -0.4, 0.0, 0.4, min_word_margin=-1.0, margin_feature="span")
    assert both["clean_semantic"] == 1.0 and both["oog_clean"] == 0.0


def test_margin_midpoint_rises_for_long_and_falls_for_short_hypotheses():
    from tourguide.dialog.speech.asr import margin_midpoint

    assert margin_midpoint(0.75, -0.2, 0.2, 2.0) == pytest.approx(-0.2)
    assert margin_midpoint(1.75, -0.2, 0.2, 2.0) == pytest.approx(0.0)
    assert margin_midpoint(5.0, -0.2, 0.2, 2.0) == pytest.approx(0.05)  # capped at 2 s
    assert margin_midpoint(0.45, -0.2, 0.2, 2.0) == pytest.approx(-0.8)  # "stop"
    assert margin_midpoint(0.45, -0.2, 0.2) == pytest.approx(-0.2)  # no short slope


def test_short_command_slope_in_the_thresholds():
    ig = [t for _, t in IN_GRAMMAR]
    stop = {
        "kind": "ig",
        "ref": ig[0],
        "cond": "clean",
        "accepted": True,
        "margin": -0.5,
        "word_s": 0.45,
        "filler_s": 0.0,
        "outside_s": 0.0,
        "nbest_posterior": 1.0,
        "semantic": True,
        "exact": True,
    }
    assert apply_thresholds([stop], -0.2, 0.2, 0.4)["clean_semantic"] == 0.0
    lowered = apply_thresholds([stop], -0.2, 0.2, 0.4, margin_mid_short_per_s=2.0)
    assert lowered["clean_semantic"] == 1.0


def test_cold_start_redecode_is_the_whole_segment_decode(synth):
    """The first streamed utterance is decoded again whole with batch CMN. pocketsphinx
    switches a decoder to live CMN once it has been fed without ``full_utt``; without
    ``reinit_feat`` the re-decode started from the mean the streamed pass left and scored
    the CI recording's first line 0.14 nats/frame worse than a whole-segment decode."""
    from tourguide.dialog.speech.asr import PocketsphinxRecognizer
    from tourguide.dialog.speech.speech_grammar import compact_grammar_provider

    config = default_config()
    config["speech"].update(reject_below=0.0, max_unmatched_s=99.0, margin_feature="span")
    grammar = compact_grammar_provider("tour", (), ())
    pcm = _padded(synth("i am in front of you", "en-us", 160), 11)
    fresh = PocketsphinxRecognizer(config)
    fresh.set_grammar("tour", grammar)
    whole = fresh.recognize(pcm)
    streamed_rec = PocketsphinxRecognizer(config)
    streamed_rec.set_grammar("tour", grammar)
    streamed_rec.start_stream()
    for i in range(0, len(pcm), 480):
        streamed_rec.feed(pcm[i : i + 480])
    cold = streamed_rec.finish()
    assert cold.features["cold_start"] == 1.0 and streamed_rec.warm
    assert cold.raw == whole.raw == "i am in front of you"
    assert cold.features["grammar_ln"] == pytest.approx(whole.features["grammar_ln"], abs=1e-6)
    assert cold.features["span_margin"] == pytest.approx(whole.features["span_margin"], abs=1e-6)
