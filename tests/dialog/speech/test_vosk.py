"""The vosk backend: a clear error without a model; recognition when one is configured."""

from __future__ import annotations

import os

import numpy as np
import pytest

from tourguide.dialog.speech.asr import VoskRecognizer, make_recognizer
from tourguide.dialog.speech.base import SpeechError


def test_missing_model_is_a_clear_error(monkeypatch, tmp_path):
    monkeypatch.delenv("TOURGUIDE_VOSK_MODEL", raising=False)
    with pytest.raises(SpeechError, match="TOURGUIDE_VOSK_MODEL"):
        VoskRecognizer({"speech": {"vosk_model": ""}})
    with pytest.raises(SpeechError, match="not a vosk model"):
        VoskRecognizer({"speech": {"vosk_model": str(tmp_path)}})
    with pytest.raises(SpeechError, match="unknown backend"):
        make_recognizer({"speech": {"asr": "whisper"}})


def test_vosk_recognizes_in_grammar_mode(synth):
    model = os.environ.get("TOURGUIDE_VOSK_MODEL", "")
    if not model:
        pytest.skip("no vosk model: set TOURGUIDE_VOSK_MODEL to an unpacked vosk model directory")
    pytest.importorskip("vosk")
    from tourguide.dialog.speech.audio import pad_with_noise, to_int16
    from tourguide.grammars import load_grammar

    rec = VoskRecognizer({"speech": {"vosk_model": model}})
    rec.set_grammar("navigation", load_grammar("navigation"))
    x = to_int16(
        pad_with_noise(synth("wheelchair take me to the kitchen"), np.random.default_rng(0))
    )
    r = rec.recognize(x)
    assert r.best is not None and "kitchen" in r.best.text
