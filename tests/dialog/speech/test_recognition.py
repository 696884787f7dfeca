"""Synthesized speech streamed as one continuous recording through SAD + ASR + NLU.

espeak-ng voices and rates vary; faint noise pads everything (pure digital silence hurts
recognition). Audio is cached per test session (conftest ``synth``).
"""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("pocketsphinx")

from tourguide.config import default_config  # noqa: E402
from tourguide.dialog.speech.audio import SAMPLE_RATE, ArrayFrames, add_noise, to_int16  # noqa: E402
from tourguide.dialog.speech.pipeline import AudioPipelineSource  # noqa: E402

TOUR_LINES = [
    ("i am in front of you", "en-us", 160, "init_tracking", {}),
    ("follow me", "en-us+f2", 150, "follow", {}),
    (
        "we are now entering the kitchen",
        "en-us+m3",
        170,
        "tag_place",
        {"label": "kitchen", "pos": "entering", "view": "both"},
    ),
    ("i am near the piano", "en+m1", 150, "tag_object", {"label": "piano", "view": "guide"}),
    ("yes", "en-us+f4", 160, "answer", {"value": "yes"}),
    ("this is the library", "en-us+f2", 180, "tag_place", {"label": "library"}),
    ("stop", "en-us", 140, "stop", {}),
    ("we are done with the tour", "en-us+m3", 160, "end_tour", {}),
]


def _stream(src, samples, step=0.1):
    out = []
    t = 0.0
    end = len(samples) / SAMPLE_RATE + 1.0
    while t <= end:
        out += src.poll(t)
        t += step
    return out


@pytest.fixture(scope="module")
def config():
    return default_config()


def _source(samples, config, mode="tour"):
    src = AudioPipelineSource(ArrayFrames(samples, t0=0.0), config, name="test")
    src.set_mode(mode)
    return src


def test_continuous_tour_recording(synth, config, recording):
    rng = np.random.default_rng(11)
    pieces = [synth(text, voice, rate) for text, voice, rate, *_ in TOUR_LINES]
    y, spans = recording(pieces, rng, gap_s=1.0)
    src = _source(to_int16(y), config)
    heard = _stream(src, to_int16(y))
    got = [(u.intent, u.slots) for u in heard]
    want = [(intent, slots) for *_, intent, slots in TOUR_LINES]
    matched = sum(
        any(g[0] == w[0] and all(g[1].get(k) == v for k, v in w[1].items()) for g in got)
        for w in want
    )
    # At most one of the eight lines lost, and only to rejection (checked below: no wrong
    # intent). With the default model "i am near the piano" (en+m1) is decoded right but
    # rejected for low confidence; isolated "yes"/"no"/"stop" by the bench's six voices at
    # 140/160/180 wpm are recognized 49/54 (the wheel's model: 42/54; docs/benchmarks.md).
    assert matched >= len(want) - 1, got
    assert len(heard) <= len(want)
    # Every utterance lies on a line's speech; its start is the speech's start, and its
    # intent and slots are that line's.
    for u in heard:
        k = min(range(len(spans)), key=lambda i: abs(spans[i][0] - u.start_time))
        a, b = spans[k]
        intent, slots = want[k]
        assert u.intent == intent and all(u.slots.get(s) == v for s, v in slots.items()), u
        assert u.start_time == pytest.approx(a, abs=0.15)
        # espeak-ng ends its output with ~0.3 s of near-silence: the speech ends before b.
        assert b - 0.5 <= u.end_time <= b + 0.1
        assert 0.0 <= u.confidence <= 1.0 and u.source == "test"


def test_noise_silence_clipping_and_chatter_give_no_intent(synth, config, recording):
    rng = np.random.default_rng(12)
    # (Out-of-grammar chatter is not asserted here: it is accepted at a measured rate,
    # asr_false_accept in tourguide bench.)
    loud = np.clip(synth("follow me", "en-us", 160) * 12.0, -32768, 32767)
    noise = rng.normal(0, 2500, 2 * SAMPLE_RATE)  # a burst of hiss
    y, _ = recording([loud, noise], rng, gap_s=1.0)
    src = _source(to_int16(y), config)
    heard = _stream(src, to_int16(y))
    assert heard == [], [(u.text, u.intent) for u in heard]
    reasons = [r.rejected for r in src.log]
    assert any(r.startswith("clipped") for r in reasons)
    silent = _source(np.zeros(3 * SAMPLE_RATE, dtype=np.int16), config)
    assert _stream(silent, np.zeros(3 * SAMPLE_RATE)) == [] and silent.log == []


def test_half_duplex_pause_drops_speech(synth, config, recording):
    rng = np.random.default_rng(13)
    pieces = [synth("follow me", "en-us", 160), synth("stop following me", "en-us", 160)]
    y, spans = recording(pieces, rng, gap_s=1.0)
    both = _stream(_source(to_int16(y), config), to_int16(y))
    assert [u.intent for u in both] == ["follow", "stop"]
    src = _source(to_int16(y), config)
    src.pause(spans[0][1] + 0.2)  # the chair talks over the first line
    heard = _stream(src, to_int16(y))
    assert [u.intent for u in heard] == ["stop"]


def test_navigation_needs_the_keyword(synth, config, recording):
    rng = np.random.default_rng(14)
    pieces = [
        synth("take me to the kitchen", "en-us", 160),
        synth("wheelchair take me to the kitchen", "en-us+f2", 160),
    ]
    y, _ = recording(pieces, rng, gap_s=1.0)
    src = _source(to_int16(y), config, mode="navigation")
    heard = _stream(src, to_int16(y))
    assert [(u.intent, u.slots.get("label")) for u in heard] == [("goto", "kitchen")]


def test_noisy_speech_is_recognized_or_rejected_never_wrong(synth, config, recording):
    rng = np.random.default_rng(15)
    lines = [("we are in the dining room", "dining room"), ("this is the lounge", "lounge")]
    pieces = [add_noise(synth(t, "en-us+m3", 160), 10.0, rng) for t, _ in lines]
    y, _ = recording(pieces, rng, gap_s=1.0)
    src = _source(to_int16(y), config)
    heard = _stream(src, to_int16(y))
    labels = {label for _, label in lines}
    assert all(u.slots.get("label") in labels for u in heard)
    assert len(heard) >= 1
