"""WAV input and conversion, noise mixing, and the speech activity detector."""

from __future__ import annotations

import wave

import numpy as np
import pytest

from tourguide.dialog.speech.audio import (
    SAMPLE_RATE,
    add_noise,
    read_wav,
    resample,
    write_wav,
)
from tourguide.dialog.speech.base import SpeechError
from tourguide.dialog.speech.sad import SpeechDetector


def _write(path, data: np.ndarray, rate: int, channels: int, width: int = 2):
    with wave.open(str(path), "wb") as w:
        w.setnchannels(channels)
        w.setsampwidth(width)
        w.setframerate(rate)
        w.writeframes(data.tobytes())


def test_wav_is_converted_to_16k_mono(tmp_path):
    t = np.arange(44100) / 44100.0
    tone = (8000 * np.sin(2 * np.pi * 440 * t)).astype("<i2")
    stereo = np.column_stack([tone, tone]).ravel()
    p = tmp_path / "stereo44.wav"
    _write(p, stereo, 44100, 2)
    x = read_wav(p)
    assert x.dtype == np.int16 and len(x) == pytest.approx(SAMPLE_RATE, abs=2)
    spectrum = np.abs(np.fft.rfft(x.astype(float)))
    assert np.argmax(spectrum) * SAMPLE_RATE / len(x) == pytest.approx(440, abs=2)
    with pytest.raises(SpeechError, match=r"stereo44\.wav: expected 16 kHz mono.*44100 Hz, 2"):
        read_wav(p, convert=False)


def test_unreadable_wav_is_named(tmp_path):
    p = tmp_path / "junk.wav"
    p.write_bytes(b"RIFF1234not a wave at all")
    with pytest.raises(SpeechError, match=r"junk\.wav: not a readable PCM WAV"):
        read_wav(p)
    with pytest.raises(SpeechError, match="no such WAV"):
        read_wav(tmp_path / "none.wav")


def test_write_read_roundtrip_and_resample(tmp_path):
    x = (np.random.default_rng(0).normal(0, 1000, 16000)).astype(np.int16)
    write_wav(tmp_path / "a.wav", x)
    assert np.array_equal(read_wav(tmp_path / "a.wav"), x)
    assert len(resample(np.ones(22050), 22050)) == 16000


def test_add_noise_hits_the_requested_snr():
    rng = np.random.default_rng(1)
    speech = np.concatenate([np.zeros(8000), 5000 * np.sin(np.arange(16000) * 0.1)])
    noisy = add_noise(speech, 10.0, rng)
    noise = noisy - speech
    active = np.abs(speech) > 50
    snr = 10 * np.log10(np.mean(speech[active] ** 2) / np.mean(noise**2))
    assert snr == pytest.approx(10.0, abs=0.3)
    with pytest.raises(ValueError, match="babble"):
        add_noise(speech, 10.0, rng, kind="babble")


@pytest.mark.parametrize("classifier", ["energy", "webrtc"])
def test_detector_finds_utterance_times(classifier, bursts):
    rng = np.random.default_rng(2)
    spans = [(1.0, 2.2), (3.5, 4.4)]
    x = bursts(rng, spans)
    sad = SpeechDetector(classifier=classifier, t0=10.0)
    segs = []
    for i in range(0, len(x), 1234):  # odd chunk sizes: framing must not care
        segs += sad.process(x[i : i + 1234])
    segs += sad.flush()
    assert len(segs) == 2
    for seg, (a, b) in zip(segs, spans, strict=True):
        assert seg.start_time == pytest.approx(10.0 + a, abs=0.07)
        assert seg.end_time == pytest.approx(10.0 + b, abs=0.07)
        assert seg.detected_time >= seg.end_time + 0.25  # offset hangover
        assert len(seg.samples) / SAMPLE_RATE == pytest.approx(b - a + 0.6, abs=0.1)


def test_noise_silence_and_clicks_give_no_segments():
    rng = np.random.default_rng(3)
    sad = SpeechDetector()
    assert sad.process(np.zeros(3 * SAMPLE_RATE, dtype=np.int16)) == []
    sad = SpeechDetector()
    assert sad.process(rng.normal(0, 300, 5 * SAMPLE_RATE).astype(np.int16)) == []
    click = rng.normal(0, 300, SAMPLE_RATE)
    click[8000:8300] += 10000
    assert sad.process(click.astype(np.int16)) + sad.flush() == []


def test_detector_learns_a_new_noise_level(bursts):
    rng = np.random.default_rng(5)
    sad = SpeechDetector()
    quiet = rng.normal(0, 30, 2 * SAMPLE_RATE)
    loud = rng.normal(0, 300, 6 * SAMPLE_RATE)
    segs = sad.process(np.concatenate([quiet, loud]).astype(np.int16))
    # The level step may open one utterance, closed within the floor window (2 s) ...
    assert len(segs) <= 1 and all(s.duration < 2.5 for s in segs)
    assert not sad.in_speech
    # ... after which speech over the louder noise is found again.
    x = bursts(rng, [(1.0, 2.0)], total_s=3.0, level=300.0, amp=6000.0)
    segs = sad.process(x) + sad.flush()
    assert len(segs) == 1 and segs[0].duration == pytest.approx(1.0, abs=0.1)


def test_clipping_is_measured(bursts):
    rng = np.random.default_rng(4)
    x = bursts(rng, [(1.0, 2.0)], total_s=3.0, amp=40000.0)
    sad = SpeechDetector()
    segs = sad.process(x) + sad.flush()
    assert len(segs) == 1 and segs[0].clipped > 0.05


def test_bad_settings_are_rejected():
    with pytest.raises(SpeechError, match="classifier"):
        SpeechDetector(classifier="magic")
    with pytest.raises(SpeechError, match="onset"):
        SpeechDetector(onset_frames=6, onset_window=5)
