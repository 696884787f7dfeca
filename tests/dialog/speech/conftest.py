"""Shared fixtures of the speech tests: espeak-ng synthesis cached per test session."""

from __future__ import annotations

import hashlib
import shutil

import numpy as np
import pytest

needs_espeak = pytest.mark.skipif(
    shutil.which("espeak-ng") is None, reason="espeak-ng is not installed"
)


@pytest.fixture(scope="session")
def synth(tmp_path_factory):
    """``synth(text, voice="en-us", rate=160) -> float samples at 16 kHz`` (cached on disk)."""
    if shutil.which("espeak-ng") is None:
        pytest.skip("espeak-ng is not installed (scripts/install-debian-packages.sh)")
    from tourguide.dialog.speech.audio import EspeakSynth

    cache = tmp_path_factory.mktemp("espeak")
    synths: dict[tuple[str, int], EspeakSynth] = {}

    def make(text: str, voice: str = "en-us", rate: int = 160) -> np.ndarray:
        key = hashlib.sha1(f"{voice}|{rate}|{text}".encode()).hexdigest()
        path = cache / f"{key}.npy"
        if path.exists():
            return np.load(path)
        s = synths.setdefault((voice, rate), EspeakSynth(voice, rate))
        x = s.synthesize(text)
        np.save(path, x)
        return x

    return make


@pytest.fixture(scope="session")
def recognizer():
    """One pocketsphinx recognizer with both compact grammars (set-up is the slow part)."""
    pytest.importorskip("pocketsphinx")
    from tourguide.dialog.speech.asr import PocketsphinxRecognizer

    return PocketsphinxRecognizer(None)


@pytest.fixture(scope="session")
def tour_recognizer():
    """``tour_recognizer(**speech_overrides)``: a new pocketsphinx recognizer on the
    defaults with those ``[speech]`` keys replaced, the compact tour grammar set."""
    pytest.importorskip("pocketsphinx")
    from tourguide.config import default_config
    from tourguide.dialog.speech.asr import PocketsphinxRecognizer
    from tourguide.dialog.speech.speech_grammar import compact_grammar_provider

    def make(**over):
        config = default_config()
        config["speech"].update(over)
        r = PocketsphinxRecognizer(config)
        r.set_grammar("tour", compact_grammar_provider("tour", (), ()))
        return r

    return make


def continuous_recording(pieces, rng, gap_s=1.0, noise=30.0):
    """Concatenate speech pieces with ``gap_s`` of faint noise between them; returns
    (samples, [(start_s, end_s)]) with the times of each piece's speech."""
    sr = 16000
    parts = [np.zeros(int(gap_s * sr))]
    spans = []
    t = gap_s
    for x in pieces:
        spans.append((t, t + len(x) / sr))
        parts += [np.asarray(x, dtype=float), np.zeros(int(gap_s * sr))]
        t += len(x) / sr + gap_s
    y = np.concatenate(parts)
    return y + rng.normal(0.0, noise, len(y)), spans


@pytest.fixture(scope="session")
def recording():
    """The :func:`continuous_recording` helper as a fixture (tests cannot import conftest)."""
    return continuous_recording


def speech_bursts(rng, spans, total_s=6.0, level=30.0, amp=3000.0, rate=16000) -> np.ndarray:
    """int16 audio of ``total_s`` s of Gaussian noise (std ``level``) with a speech-like burst
    (a 150 Hz buzz with harmonics, amplitude-modulated at 4 Hz, ``amp`` peak) in each
    (start, end) span (s), at ``rate`` Hz."""
    y = rng.normal(0, level, int(total_s * rate))
    for a, b in spans:
        i, j = int(a * rate), int(b * rate)
        t = np.arange(j - i) / rate
        buzz = sum(np.sin(2 * np.pi * 150 * k * t) / k for k in range(1, 6))
        y[i:j] += amp * buzz * (0.6 + 0.4 * np.sin(2 * np.pi * 4 * t))
    return np.clip(y, -32768, 32767).astype(np.int16)


@pytest.fixture(scope="session")
def bursts():
    """The :func:`speech_bursts` helper as a fixture."""
    return speech_bursts
