"""The JSGF output really loads in pocketsphinx 5 and accepts exactly grammatical sentences."""

from __future__ import annotations

import pytest

from tourguide.grammars import load_grammar, out_of_dictionary

pocketsphinx = pytest.importorskip("pocketsphinx")


def _decoder_with(grammar, name: str):
    decoder = pocketsphinx.Decoder(lm=None, loglevel="FATAL")
    decoder.add_jsgf_string(name, grammar.to_jsgf())
    decoder.activate_search(name)
    return decoder


@pytest.fixture(scope="module", params=["tour", "navigation"])
def loaded(request):
    grammar = load_grammar(request.param)
    return grammar, _decoder_with(grammar, request.param).get_fsg()


SAMPLES = {
    "tour": [
        "i am in front of you",
        "do you see me",
        "follow me",
        "stop",
        "we are done with the tour",
        "stop listening",
        "resume listening",
        "we are now in the kitchen",
        "we're in john's room",
        "i am near the drinking fountain",
        "the lounge is down the hallway",
        "the lounge is behind you",
        "on my right is the kitchen",
        "the lab is near the kitchen",
        "okay this is the kitchen please",
        "yes",
        "i don't know",
    ],
    "navigation": [
        "wheelchair take me to the lounge",
        "wheelchair go to the nurse's station",
        "drive to the kitchen",
        "wheelchair bring me to john's room",
        "wheelchair where am i",
        "stop",
        "no",
    ],
}

REJECT = ["kitchen the follow", "take me to", "follow", "the office", "we are now in"]


def test_jsgf_accepts_samples(loaded) -> None:
    grammar, fsg = loaded
    for text in SAMPLES[grammar.mode]:
        assert fsg.accept(text), text
        assert grammar.parse(text).intent != "none", text


def test_jsgf_rejects_partial_and_ungrammatical(loaded) -> None:
    grammar, fsg = loaded
    for text in REJECT:
        if text == "follow" and grammar.mode == "tour":
            continue  # "follow" alone is a tour command
        assert not fsg.accept(text), text


def test_phrases_are_accepted_by_the_fsg(loaded) -> None:
    grammar, fsg = loaded
    phrases = grammar.phrases(limit=400)
    rejected = [p for p in phrases if not fsg.accept(p)]
    assert not rejected, rejected[:10]


def test_every_word_is_in_the_dictionary(loaded) -> None:
    grammar, _fsg = loaded
    assert out_of_dictionary(grammar.words()) == []


def test_learned_label_with_unknown_word_can_be_added() -> None:
    grammar = load_grammar("navigation").with_labels(places=["zorbic lounge"])
    missing = out_of_dictionary(grammar.words())
    assert missing == ["zorbic"]
    decoder = pocketsphinx.Decoder(lm=None, loglevel="FATAL")
    with pytest.raises(ValueError):
        decoder.add_jsgf_string("nav", grammar.to_jsgf())
    decoder.add_word("zorbic", "Z AO R B IH K", True)
    decoder.add_jsgf_string("nav", grammar.to_jsgf())
    decoder.activate_search("nav")
    assert decoder.get_fsg().accept("wheelchair take me to the zorbic lounge")
