"""The streaming recognizer's cepstral mean (priming from the utterance's own start, the
whole-utterance rescue) and the spectral subtraction of whole-utterance decodes."""

from __future__ import annotations

import math

import numpy as np
import pytest

from tourguide.dialog.speech.audio import add_noise, to_int16
from tourguide.dialog.speech.denoise import estimate_noise, spectral_subtract


def _padded(x, seed, noise=None):
    rng = np.random.default_rng(seed)
    if noise is not None:
        x = add_noise(x, noise, rng)
    y = np.concatenate([np.zeros(4800), x, np.zeros(4800)])
    return to_int16(y + rng.normal(0, 30, len(y)))


def _db(x):
    return float(10 * np.log10(np.mean(np.asarray(x, dtype=float) ** 2)))


def test_spectral_subtraction_only_below_the_gate(synth):
    x = synth("we are in the dining room", "en-us+m3", 160)
    clean = _padded(x, 1)
    noisy = _padded(x, 1, noise=10.0)
    est_clean, est_noisy = estimate_noise(clean), estimate_noise(noisy)
    assert est_noisy.snr_db < 16.5 < est_clean.snr_db
    same, snr = spectral_subtract(clean, 16.5)
    assert same is not None and np.array_equal(same, clean) and snr == est_clean.snr_db
    out, snr = spectral_subtract(noisy, 16.5)
    assert out.dtype == np.int16 and len(out) == len(noisy) and snr < 16.5
    # espeak-ng's last 0.2 s is near-silence: there the noise is pushed down (a mild
    # subtraction: alpha x the 10th percentile is ~20% of white noise's power), while the
    # speech keeps nearly all of its energy
    tail = slice(4800 + len(x) - 3200, 4800 + len(x))
    assert _db(out[tail]) < _db(noisy[tail]) - 1.0
    speech = slice(4800, 4800 + len(x) - 3200)
    assert _db(out[speech]) > _db(noisy[speech]) - 1.0
    assert estimate_noise(np.zeros(100)) is None


@pytest.fixture(scope="module")
def streamed(tour_recognizer):
    """A tour recognizer that accepts whatever it decodes (no confidence rejection, any
    unmatched speech) unless the overrides say otherwise."""

    def make(**over):
        return tour_recognizer(**{"reject_below": 0.0, "max_unmatched_s": 99.0, **over})

    return make


def _stream(r, pcm):
    r.start_stream()
    for i in range(0, len(pcm), 480):
        r.feed(pcm[i : i + 480])
    return r.finish()


def test_cmn_priming_starts_from_the_utterances_own_mean(streamed, synth):
    """With ``cmn_prime_s`` the live CMN of a streamed utterance starts from the cepstral
    mean of its own first 0.8 s, not from the previous utterance's (another voice here)."""
    first = _padded(synth("i am in front of you", "en-us", 160), 2)
    second = _padded(synth("follow me", "en-us+f2", 150), 3)
    # the mechanism on the wheel's model (the MAP-adapted default agrees to 2e-3 nats/frame)
    primed = streamed(cmn_prime_s=0.8, stream_rescue_within=0.0, pocketsphinx_hmm="")
    assert _stream(primed, first).features["cold_start"] == 1.0
    got = _stream(primed, second)
    # the same by hand: the estimate of the first 0.8 s set on both decoders, then streamed
    manual = streamed(cmn_prime_s=0.0, stream_rescue_within=0.0, pocketsphinx_hmm="")
    _stream(manual, first)
    mean = manual._cmn_estimate(second[:12800].astype("<i2").tobytes())
    carried = manual._decoder.get_cmn(False)
    assert mean != carried
    manual._decoder.set_cmn(mean)
    manual._phone.set_cmn(mean)
    want = _stream(manual, second)
    assert got.raw == want.raw == "follow me" and got.features["cold_start"] == 0.0
    assert got.features["grammar_ln"] == pytest.approx(want.features["grammar_ln"], abs=1e-3)
    assert got.features["phone_ln"] == pytest.approx(want.features["phone_ln"], abs=1e-3)


def test_rescue_decodes_a_rejected_streamed_utterance_again_whole(streamed, synth):
    # a midpoint far above any margin: the streamed result is rejected for low confidence
    r = streamed(stream_rescue_within=20.0, reject_below=0.5, margin_mid=10.0)
    _stream(r, _padded(synth("i am in front of you", "en-us", 160), 4))  # cold start
    rec = _stream(r, _padded(synth("this is the library", "en-us+f2", 160), 5))
    assert rec.rejected == "low confidence" and rec.features["rescue_tried"] == 1.0
    # nothing is re-decoded when no rescue is asked for
    r.stream_rescue_within = 0.0
    rec0 = _stream(r, _padded(synth("this is the library", "en-us+f2", 160), 5))
    assert rec0.rejected == "low confidence" and "rescue_tried" not in rec0.features


def test_streamed_rescue_is_decoded_while_the_speech_goes_on(streamed, synth):
    """``rescue_stream_after_s``: the rescue of a warm streamed utterance is the second decoder
    pair (wide beams) started from the cepstral mean of the utterance's own first second and
    fed the rest as it arrived, not a whole re-decode after the end of speech."""
    r = streamed(
        stream_rescue_within=20.0, reject_below=0.5, margin_mid=10.0, rescue_stream_after_s=1.0
    )
    _stream(r, _padded(synth("i am in front of you", "en-us", 160), 4))  # cold start
    second = _padded(synth("this is the library", "en-us+f2", 160), 5)
    rec = _stream(r, second)
    f = rec.features
    assert rec.rejected == "low confidence"
    assert f["rescue_tried"] == 1.0 and f["rescue_streamed"] == 1.0
    # by hand, on a fresh pair (the front end keeps state between utterances): its live mean
    # set to the estimate of the audio fed when 1 s had arrived (34 chunks of 30 ms), then
    # the whole utterance fed in 30 ms chunks
    fresh = streamed(rescue_stream_after_s=1.0)
    g, ph = fresh._rs_pair("tour")
    mean = fresh._cmn_estimate(second[: 34 * 480].astype("<i2").tobytes())
    for dec in (g, ph):
        dec.start_utt()
        dec.set_cmn(mean)
    for i in range(0, len(second), 480):
        pcm = second[i : i + 480].astype("<i2").tobytes()
        g.process_raw(pcm, False, False)
        ph.process_raw(pcm, False, False)
    g.end_utt()
    ph.end_utt()
    want = math.log(g.hyp().score)
    assert f["rescue_grammar_ln"] == pytest.approx(want, abs=1e-3)
    # the whole re-decode (batch CMN, main beams) scores it otherwise
    whole = streamed(
        stream_rescue_within=20.0, reject_below=0.5, margin_mid=10.0, rescue_stream_after_s=0.0
    )
    _stream(whole, _padded(synth("i am in front of you", "en-us", 160), 4))
    rec_w = _stream(whole, second)
    assert rec_w.features["rescue_tried"] == 1.0 and "rescue_streamed" not in rec_w.features


def test_streamed_rescue_leaves_short_utterances_to_the_whole_re_decode(streamed, synth):
    r = streamed(
        stream_rescue_within=20.0, reject_below=0.5, margin_mid=10.0, rescue_stream_after_s=5.0
    )
    _stream(r, _padded(synth("i am in front of you", "en-us", 160), 4))
    rec = _stream(r, _padded(synth("this is the library", "en-us+f2", 160), 5))
    assert rec.features["rescue_tried"] == 1.0 and "rescue_streamed" not in rec.features


def test_backlog_is_the_streams_lag_behind_real_time(streamed, synth):
    """``backlog_s``: how long after the last sample arrived (in real time) the decoders would
    still have been busy: all of the decode when the utterance comes in one chunk, next to
    nothing when it comes in 30 ms chunks."""
    r = streamed(stream_rescue_within=0.0)
    x = _padded(synth("i am in front of you", "en-us", 160), 4)
    _stream(r, x)
    r.start_stream()
    r.feed(x)
    rec = r.finish()
    f = rec.features
    assert f["backlog_s"] > 0.0
    assert f["backlog_s"] == pytest.approx(f["decode_cpu_s"] - f["tail_cpu_s"], rel=1e-6)
    chunked = _stream(r, x).features
    assert chunked["backlog_s"] < 0.5 * f["backlog_s"]
