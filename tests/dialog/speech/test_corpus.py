"""The benchmark corpus and the compact recognition grammar agree with the parsing grammars."""

from __future__ import annotations

import pytest

from tourguide.dialog.speech.corpus import IN_GRAMMAR, OUT_OF_GRAMMAR
from tourguide.dialog.speech.speech_grammar import CompactGrammar, compact_grammar_provider
from tourguide.grammars import load_grammar


@pytest.fixture(scope="module")
def grammars():
    return {m: load_grammar(m) for m in ("tour", "navigation")}


def test_corpus_sentences_parse_as_labelled(grammars):
    assert len(IN_GRAMMAR) >= 100 and len(OUT_OF_GRAMMAR) >= 50
    for mode, text in IN_GRAMMAR:
        assert grammars[mode].parse(text).intent != "none", (mode, text)
    for text in OUT_OF_GRAMMAR:
        for mode, g in grammars.items():
            assert g.parse(text).intent == "none", (mode, text)


def test_compact_grammar_covers_the_corpus():
    ps = pytest.importorskip("pocketsphinx")
    from tourguide.dialog.speech.asr import PocketsphinxRecognizer

    rec = PocketsphinxRecognizer(None)
    for mode in ("tour", "navigation"):
        rec.set_grammar(mode, compact_grammar_provider(mode, (), ()))
        fsg = rec._fsgs[mode]
        missing = [t for m, t in IN_GRAMMAR if m == mode and not fsg.accept(t)]
        assert missing == [], missing
        assert not fsg.accept("did you watch the game last night")
    assert ps is not None


def test_navigation_grammar_uses_learned_labels_only(grammars):
    g = CompactGrammar("navigation", grammars["navigation"], places=("stata lobby",))
    jsgf = g.to_jsgf()
    assert "<place> = stata lobby;" in jsgf
    assert "kitchen" not in jsgf
    assert "kitchen" in CompactGrammar("navigation", grammars["navigation"]).to_jsgf()
    assert g.parse("wheelchair take me to the kitchen").intent == "goto"  # parsing is the full one


def test_vocabulary_restricts_names_and_keeps_synonyms(grammars):
    g = CompactGrammar("tour", grammars["tour"], vocabulary=(("restroom", "kitchen"), ("piano",)))
    jsgf = g.to_jsgf()
    place_rule = next(line for line in jsgf.splitlines() if line.startswith("<place> ="))
    assert "kitchen" in place_rule and "bathroom" in place_rule  # a synonym of restroom
    assert "mailroom" not in place_rule and "bedroom" not in place_rule
    assert "<object> = piano;" in jsgf
    # Learned labels are added to the building's names.
    g2 = compact_grammar_provider("tour", ("stata lobby",), (), (("kitchen",), ()))
    assert "stata lobby" in g2.places and "kitchen" in g2.places
    assert g2.parse("we are in the stata lobby").slots["label"] == "stata lobby"


def test_vocabulary_from_config():
    from tourguide.config import default_config
    from tourguide.dialog.speech.base import SpeechError
    from tourguide.dialog.speech.speech_grammar import vocabulary_from_config

    config = default_config()
    assert vocabulary_from_config(config) is None  # auto without lists: every name
    config["speech"]["vocabulary_places"] = ["Kitchen", "john's  room"]
    assert vocabulary_from_config(config) == (("kitchen", "john's room"), ())
    config["speech"]["vocabulary"] = "all"
    assert vocabulary_from_config(config) is None
    config["speech"].update(vocabulary="listed", vocabulary_places=[])
    with pytest.raises(SpeechError, match="vocabulary_places"):
        vocabulary_from_config(config)
    config["speech"]["vocabulary"] = "some"
    with pytest.raises(SpeechError, match="speech.vocabulary"):
        vocabulary_from_config(config)


def test_coverage_counts_speech_left_to_fillers():
    from types import SimpleNamespace

    from tourguide.dialog.speech.asr import PocketsphinxRecognizer

    def dec(segs, n_frames):
        seg = [SimpleNamespace(word=w, start_frame=b, end_frame=e) for w, b, e in segs]
        return SimpleNamespace(seg=lambda: seg, n_frames=lambda: n_frames)

    # "yes" at the end of 2 s of chatter: 1.2 s of silence/noise before the word.
    f = PocketsphinxRecognizer._coverage(dec([("<sil>", 0, 149), ("yes", 150, 189)], 220))
    assert f["word_s"] == pytest.approx(0.4)
    assert f["outside_s"] == pytest.approx(1.0)  # 150 frames before, 50 of them allowed
    assert f["filler_s"] == 0.0
    # A sentence with a long filler in the middle, then the SAD padding only.
    f = PocketsphinxRecognizer._coverage(
        dec([("<sil>", 0, 29), ("we", 30, 49), ("++noise++", 50, 109), ("are", 110, 139)], 170)
    )
    assert f["filler_s"] == pytest.approx(0.6) and f["outside_s"] == 0.0
    assert PocketsphinxRecognizer._coverage(dec([], 100)) == {
        "word_s": 0.0,
        "filler_s": 0.0,
        "outside_s": 0.0,
    }
