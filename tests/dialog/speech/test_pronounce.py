"""Generated pronunciations (espeak-ng IPA → ARPAbet) and the dynamic vocabulary."""

from __future__ import annotations

import shutil

import numpy as np
import pytest

from tourguide.dialog.speech.base import SpeechError
from tourguide.dialog.speech.pronounce import ARPABET, generate_pronunciation, ipa_to_arpabet

pytestmark = pytest.mark.skipif(shutil.which("espeak-ng") is None, reason="needs espeak-ng")


def test_ipa_mapping():
    assert ipa_to_arpabet("kˈɪtʃən") == ["K", "IH", "CH", "AH", "N"]
    assert ipa_to_arpabet("lˈaʊndʒ") == ["L", "AW", "N", "JH"]
    assert ipa_to_arpabet("θˈɔːtfəl") == ["TH", "AO", "T", "F", "AH", "L"]
    with pytest.raises(SpeechError, match="cannot map IPA symbol"):
        ipa_to_arpabet("kʘt")


@pytest.mark.parametrize(
    ("word", "expected"),
    [("hemachandra", "HH EH M AH CH AH N D R AH"), ("stata", "S T AA T AH")],
)
def test_names_get_pronunciations(word, expected):
    phones = generate_pronunciation(word)
    assert " ".join(phones) == expected
    assert set(phones) <= ARPABET


def test_known_words_agree_with_the_dictionary_closely():
    # For words the CMU dictionary has, the generated phones should be near its entry.
    cmu = {"kitchen": "K IH CH AH N", "lounge": "L AW N JH", "wheelchair": "W IY L CH EH R"}
    for word, ref in cmu.items():
        assert " ".join(generate_pronunciation(word)) == ref


def test_bad_words_are_refused():
    with pytest.raises(SpeechError, match="only letters"):
        generate_pronunciation("kitchen!")


def test_learned_label_is_recognized_in_navigation(synth):
    pytest.importorskip("pocketsphinx")
    from tourguide.config import default_config
    from tourguide.dialog.speech.audio import ArrayFrames, pad_with_noise, to_int16
    from tourguide.dialog.speech.pipeline import AudioPipelineSource

    config = default_config()
    src = AudioPipelineSource(ArrayFrames(np.zeros(0)), config, name="test")
    src.set_labels(["hemachandra's office", "stata lobby"], [])
    src.set_mode("navigation")
    added = src.recognizer.added_words
    assert "hemachandra's" in added and "stata" in added
    rng = np.random.default_rng(0)
    x = to_int16(pad_with_noise(synth("wheelchair take me to the stata lobby"), rng, 0.5, 1.0))
    heard = src.process_recording(x)
    assert [(u.intent, u.slots.get("label")) for u in heard] == [("goto", "stata lobby")]
