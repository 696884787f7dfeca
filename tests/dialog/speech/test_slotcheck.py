"""The slot check (the runner-up-name margin of a best path's place/object names; its fit:
test_calibrate_margins.py), the streamed rescue's denoising and the rescues' word-exit
beam."""

from __future__ import annotations

import numpy as np
import pytest

from tourguide.dialog.speech.audio import add_noise, to_int16
from tourguide.dialog.speech.denoise import (
    NoiseEstimate,
    StreamingSubtractor,
    estimate_noise,
    spectral_subtract,
)
from tourguide.dialog.speech.slotcheck import find_slots, slot_names

JSGF = """#JSGF V1.0;
grammar t;
<det> = the | a;
<place> = dining room | lobby | lounge | elevator lobby | room;
<object> = piano | lobby;
public <s> = this is <det> <place> | i am near <det> <object>;
"""


def test_slot_names_and_slots_of_a_best_path():
    names = slot_names(JSGF)
    assert names["place"] == ("dining room", "lobby", "lounge", "elevator lobby", "room")
    assert names["object"] == ("piano", "lobby")
    assert slot_names("<place> = <VOID>;") == {}
    words = [("this", 0, 9), ("is", 10, 19), ("the", 20, 29), ("elevator", 30, 59)]
    words += [("lobby", 60, 99)]
    # the longest name after a determiner; its rivals are the other names of its rules
    ((name, i, j, rivals),) = find_slots(words, names)
    assert (name, i, j) == ("elevator lobby", 3, 4)
    assert rivals == ("dining room", "lobby", "lounge", "room")
    # a name in two rules competes with both rules' names
    ((name, *_, rivals),) = find_slots([("the", 0, 9), ("lobby", 10, 50)], names)
    assert name == "lobby" and set(rivals) == {"dining room", "lounge", "elevator lobby"} | {
        "room",
        "piano",
    }
    # no determiner before it: not a slot ("room" in "dining room" is not matched again)
    assert find_slots([("lobby", 0, 9), ("yes", 10, 20)], names) == []
    words = [("the", 0, 9), ("dining", 10, 30), ("room", 31, 50)]
    assert [s[0] for s in find_slots(words, names)] == ["dining room"]


def test_streaming_subtraction_is_the_whole_subtraction_in_chunks():
    rng = np.random.default_rng(3)
    n = 16000
    x = to_int16(rng.normal(0, 800, n) + 4000 * np.sin(np.arange(n) * 0.07))
    # no noise: the stream comes back unchanged, sample for sample, whatever the chunks
    s = StreamingSubtractor(NoiseEstimate(np.zeros(257), 0.0))
    y = np.concatenate([s.feed(x[i : i + 333]) for i in range(0, n, 333)] + [s.flush()])
    assert y.dtype == np.int16 and np.array_equal(y, x)
    # with the noise estimate: away from the ends the same samples as the whole-utterance
    # subtraction (same STFT, gain and overlap-add), released at most one frame late
    est = estimate_noise(x)
    whole, _ = spectral_subtract(x, 99.0)
    s = StreamingSubtractor(est)
    out = [s.feed(x[i : i + 480]) for i in range(0, n, 480)]
    assert sum(len(o) for o in out) >= n - 512
    y = np.concatenate(out + [s.flush()])
    assert len(y) == n
    assert np.abs(y[600:-600].astype(int) - whole[600:-600]).max() <= 1
    assert np.std(y.astype(float) - x) > 100  # it did subtract


def _stream(r, x):
    r.start_stream()
    for i in range(0, len(x), 480):
        r.feed(x[i : i + 480])
    return r.finish()


def _padded(x, rng, snr=None):
    if snr is not None:
        x = add_noise(x, snr, rng)
    y = np.concatenate([np.zeros(4800), x, np.zeros(4800)])
    return to_int16(y + rng.normal(0, 30, len(y)))


def test_slot_check_measures_the_runner_up_name_and_rejects_below_its_midpoint(
    synth, tour_recognizer
):
    rng = np.random.default_rng(21)
    x = _padded(synth("this is the kitchen", "en-us", 160), rng)
    r = tour_recognizer(slot_check=True, slot_margin_mid=-99.0)
    rec = r.recognize(x)
    assert rec.best is not None and rec.best.text == "this is the kitchen"
    slot = r.last_slot
    assert slot.name == "kitchen" and slot.runner_up and slot.runner_up != "kitchen"
    assert rec.features["slot_margin"] == pytest.approx(slot.margin) and slot.margin > 0.0
    # recorded only (midpoint -99): the confidence is the one without the check
    plain = tour_recognizer(slot_check=False).recognize(x)
    assert rec.best.confidence == pytest.approx(plain.best.confidence)
    assert "slot_margin" not in plain.features
    # a midpoint far above the margin scales the confidence below reject_below: rejected,
    # naming the name and its runner-up
    strict = tour_recognizer(slot_check=True, slot_margin_mid=slot.margin + 2.0)
    rec = strict.recognize(x)
    assert rec.best is None and rec.rejected.startswith("slot 'kitchen' near ")
    # a sentence without a slot is not touched
    y = _padded(synth("follow me", "en-us", 160), rng)
    rec = strict.recognize(y)
    assert rec.best is not None and rec.features["slot_margin"] == 99.0


def test_streamed_rescue_is_fed_denoised_audio_when_its_start_is_noisy(synth, tour_recognizer):
    rng = np.random.default_rng(22)
    x = _padded(synth("we are now in the elevator lobby", "en-us+f2", 160), rng, snr=10.0)
    fed = {}
    r = tour_recognizer(rescue_stream_after_s=1.0, rescue_denoise_below_db=16.5)
    r.warm = True  # a warm utterance (the cold start is decoded again whole)
    r.start_stream()
    for i in range(0, len(x), 480):
        r.feed(x[i : i + 480])
        if r._rs_on and "sub" not in fed:
            fed["sub"] = r._rs_sub
    r.finish()
    assert fed["sub"] is not None and r._rs_snr_db < 16.5
    # every sample reached the rescue pair (the subtractor's last frame flushed at the end),
    # and not the samples as heard
    got = np.frombuffer(b"".join(r._rs_pcm), dtype="<i2")
    assert len(got) == len(x) and not np.array_equal(got, x)
    # off: the rescue pair hears the samples themselves
    r = tour_recognizer(rescue_stream_after_s=1.0, rescue_denoise_below_db=0.0)
    r.warm = True
    _stream(r, x)
    assert np.array_equal(np.frombuffer(b"".join(r._rs_pcm), dtype="<i2"), x)


def test_rescue_wbeam_sets_only_the_rescue_decoders_word_exit_beam(tour_recognizer):
    def _exactly(v):  # (pytest.approx's default absolute tolerance 1e-12 would equate beams)
        return pytest.approx(v, rel=1e-9, abs=0.0)

    r = tour_recognizer(ps_wbeam=1e-18, rescue_wbeam=1e-30)
    g, ph = r._rs_pair("tour")
    assert g.config["wbeam"] == _exactly(1e-30)
    assert r._wide_decoder("tour").config["wbeam"] == _exactly(1e-30)
    # the main pair and the rescue's phone loop keep ps_wbeam (margins stay comparable)
    assert r._decoder.config["wbeam"] == _exactly(1e-18)
    assert ph.config["wbeam"] == _exactly(1e-18)
    # off (0): the rescue decoders use ps_wbeam too
    r = tour_recognizer(ps_wbeam=1e-18)
    assert r._rs_pair("tour")[0].config["wbeam"] == _exactly(1e-18)


def test_slot_renominate_finds_a_rival_when_the_nominees_complete_no_path(synth, tour_recognizer):
    # "the elevator" at the utterance's end: the one-of-all-others search ends inside
    # "elevator lobby", which then completes no alignment, so without renominating the slot
    # has no rival (+99)
    rng = np.random.default_rng(23)
    x = _padded(synth("we are at the elevator", "en-us", 160), rng)
    plain = tour_recognizer(slot_check=True, slot_margin_mid=-99.0, slot_renominate=0)
    rec = plain.recognize(x)
    assert rec.best is not None and rec.best.text == "we are at the elevator"
    assert rec.features["slot_margin"] == 99.0 and plain.last_slot.runner_up == ""
    again = tour_recognizer(slot_check=True, slot_margin_mid=-99.0, slot_renominate=2)
    rec = again.recognize(x)
    slot = again.last_slot
    assert slot.name == "elevator" and slot.runner_up not in ("", "elevator lobby")
    assert slot.margin < 99.0 and rec.features["slot_margin"] == pytest.approx(slot.margin)
