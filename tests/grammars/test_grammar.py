"""The grammar API: parsing conventions, labels, caching, phrases, words, bad input."""

from __future__ import annotations

from pathlib import Path

import pytest

from tourguide.grammars import Grammar, GrammarError, Parse, load_grammar, out_of_dictionary
from tourguide.grammars.source import package_dir, read_source


@pytest.fixture(scope="module")
def tour() -> Grammar:
    return load_grammar("tour")


@pytest.fixture(scope="module")
def nav() -> Grammar:
    return load_grammar("navigation")


def test_parse_returns_parse_with_text(tour: Grammar) -> None:
    p = tour.parse("We're now in the KITCHEN!")
    assert isinstance(p, Parse)
    assert p.text == "We're now in the KITCHEN!"
    assert (p.intent, p.slots) == ("tag_place", {"view": "both", "pos": "at", "label": "kitchen"})
    assert p.template and "tour.yaml" in p.template
    assert p.to_dict() == {"text": p.text, "intent": p.intent, "slots": p.slots}


def test_views_follow_the_thesis(tour: Grammar) -> None:
    assert tour.parse("I am in the lounge").slots["view"] == "guide"
    assert tour.parse("we are in the lounge").slots["view"] == "both"
    assert tour.parse("you are in the lounge").slots["view"] == "robot"


def test_apostrophes_and_case_are_normalized(tour: Grammar) -> None:
    for text in ("this is John's room", "this is johns room", "This is JOHN\u2019S room"):
        assert tour.parse(text).slots["label"] == "john's room"


def test_synonyms_map_to_canonical_label(tour: Grammar) -> None:
    assert tour.parse("the lounge is down the hall").slots["landmark"] == "hallway"
    assert tour.parse("this is the bathroom").slots["label"] == "restroom"


def test_fillers_are_optional_anywhere(tour: Grammar) -> None:
    base = tour.parse("follow me")
    for text in ("um follow me", "okay, follow me please", "follow um me", "so uh follow me now"):
        assert tour.parse(text).intent == base.intent == "follow", text
    assert tour.parse("okay").slots == {"value": "yes"}  # a filler alone is still an answer
    assert tour.parse("um uh").intent == "none"


def test_stop_and_answers_parse_in_both_modes(tour: Grammar, nav: Grammar) -> None:
    for g in (tour, nav):
        assert g.parse("stop").intent == "stop"
        assert g.parse("yes").slots == {"value": "yes"}
        assert g.parse("no").slots == {"value": "no"}
        assert g.parse("I don't know").slots == {"value": "invalid"}


def test_keyword_slot(nav: Grammar) -> None:
    with_kw = nav.parse("wheelchair, take me to the lounge")
    without = nav.parse("take me to the lounge")
    assert with_kw.slots == {"keyword": "yes", "label": "lounge"}
    assert without.slots == {"label": "lounge"}
    assert with_kw.intent == without.intent == "goto"
    assert nav.parse("wheelchair where am I").slots == {"keyword": "yes"}


def test_custom_keyword() -> None:
    g = load_grammar("navigation", keyword="robot")
    assert g.parse("robot take me to the lounge").slots == {"keyword": "yes", "label": "lounge"}
    assert g.parse("wheelchair take me to the lounge").intent == "none"


def test_modes_are_separate(tour: Grammar, nav: Grammar) -> None:
    assert nav.parse("follow me").intent == "none"
    assert tour.parse("wheelchair take me to the lounge").intent == "none"
    assert tour.mode == "tour" and nav.mode == "navigation"


def test_with_labels_adds_learned_labels(nav: Grammar) -> None:
    assert nav.parse("wheelchair take me to the pottery studio").intent == "none"
    g2 = nav.with_labels(places=["Pottery Studio", "mary's office"])
    assert g2.parse("wheelchair take me to the pottery studio").slots["label"] == "pottery studio"
    assert g2.parse("go to marys office").slots["label"] == "mary's office"
    assert "pottery" in g2.words() and "pottery" not in nav.words()
    assert "pottery studio" in g2.labels("places")
    assert g2.with_labels(objects=["kiln"]).parse("go to the kiln").slots == {"label": "kiln"}


def test_load_is_cached_per_labels() -> None:
    a = load_grammar("tour", places=["pottery studio"])
    b = load_grammar("tour", places=("Pottery Studio",))
    assert a is b
    assert load_grammar("tour") is not a


def test_bad_labels_and_modes() -> None:
    with pytest.raises(GrammarError, match="bad name"):
        load_grammar("tour", places=["room 101"])
    with pytest.raises(GrammarError, match="unknown grammar mode 'dance'.*navigation"):
        load_grammar("dance")


def test_vocabulary_sizes(tour: Grammar) -> None:
    places, objects = tour.labels("places"), tour.labels("objects")
    assert len(places) >= 60 and len(objects) >= 40
    assert sum(1 for p in places if "'s " in p) >= 5  # possessive rooms


def test_open_vocabulary_only_for_text(tour: Grammar) -> None:
    p = tour.parse("this is the physiotherapy suite")
    assert p.slots == {"view": "both", "pos": "at", "label": "physiotherapy suite"}
    assert "physiotherapy" not in tour.words()
    assert tour.parse("this is the best part").intent == "none"


def test_phrases_are_grammatical_and_deterministic(tour: Grammar, nav: Grammar) -> None:
    for g in (tour, nav):
        phrases = g.phrases(limit=300)
        assert len(phrases) == 300 == len(set(phrases))
        assert phrases == g.phrases(limit=300)
        assert all(g.parse(p).intent != "none" for p in phrases)
        assert g.sentence_count() > 10_000  # the language is large: phrases are a sample
    default = nav.phrases()
    assert len(default) == 5000
    covered = {w for p in default for w in p.split()}
    assert {w for lab in nav.labels("places") for w in lab.split()} <= covered


def test_words_and_out_of_dictionary(tour: Grammar, nav: Grammar) -> None:
    words = tour.words() | nav.words()
    assert {"kitchen", "we're", "wheelchair", "follow", "john's"} <= words
    assert out_of_dictionary(words) == []  # the defaults are all pronounceable
    assert out_of_dictionary(["kitchen", "Zorblax", "mary's"]) == ["zorblax"]


def test_out_of_dictionary_with_custom_dict(tmp_path: Path) -> None:
    d = tmp_path / "tiny.dict"
    d.write_text("hello HH AH L OW\nhello(2) HH EH L OW\nworld W ER L D\n")
    assert out_of_dictionary(["hello", "world", "there"], dict_path=d) == ["there"]


# --------------------------------------------------------------------------- bad input


def _grammar_dir(tmp_path: Path, tour_text: str, places: str = "kitchen\n") -> Path:
    (tmp_path / "vocab").mkdir(exist_ok=True)
    (tmp_path / "vocab" / "places.txt").write_text(places)
    (tmp_path / "tour.yaml").write_text(tour_text)
    return tmp_path


GOOD = """
lists:
  place: {vocab: places}
intents:
  tag_place:
    data:
      - sentences:
          - "this is [the] {place:label}"
"""


def test_minimal_source_reads(tmp_path: Path) -> None:
    src = read_source("tour", grammar_dir=_grammar_dir(tmp_path, GOOD))
    assert len(src.templates) == 1 and src.lists["place"].values[0].out == "kitchen"


@pytest.mark.parametrize(
    ("text", "message"),
    [
        (GOOD.replace("{place:label}", "{room:label}"), r"tour.yaml:8: unknown list \{room\}"),
        (GOOD.replace("[the]", "[the"), r"tour.yaml:8: bad template"),
        (GOOD.replace("sentences:", "sentencez:"), r"tour.yaml:7: .*expected 'sentences'"),
        (GOOD.replace("lists:", "listz:"), r"tour.yaml:2: unknown key 'listz'"),
        (GOOD + "  tag_place:\n    data: []\n", r"tour.yaml:9: .*duplicate key 'tag_place'"),
        (GOOD.replace("{place:label}", "<det> {place:label}"), r"unknown expansion rule <det>"),
        (GOOD.replace("vocab: places", "vocab: rooms"), r"rooms.txt: cannot read word list"),
        ("intents: [1, 2\n", r"tour.yaml:2: YAML syntax error"),
    ],
)
def test_malformed_sources_name_file_and_line(tmp_path: Path, text: str, message: str) -> None:
    gdir = _grammar_dir(tmp_path, text)
    with pytest.raises(GrammarError, match=message):
        read_source("tour", grammar_dir=gdir)


def test_malformed_word_list_names_line(tmp_path: Path) -> None:
    gdir = _grammar_dir(tmp_path, GOOD, places="# rooms\nkitchen\nlounge | \n")
    with pytest.raises(GrammarError, match=r"places.txt:3: empty name"):
        read_source("tour", grammar_dir=gdir)
    gdir = _grammar_dir(tmp_path, GOOD, places="kitchen\nroom 12\n")
    with pytest.raises(GrammarError, match=r"places.txt:2: bad name 'room 12'"):
        read_source("tour", grammar_dir=gdir)
    gdir = _grammar_dir(tmp_path, GOOD, places="kitchen\nlounge | kitchen\n")
    with pytest.raises(GrammarError, match=r"places.txt:2: 'kitchen' is already listed on line 1"):
        read_source("tour", grammar_dir=gdir)


def test_vocab_dir_replaces_word_lists(tmp_path: Path) -> None:
    vdir = tmp_path / "v"
    vdir.mkdir()
    (vdir / "places.txt").write_text("pottery studio | studio\n")
    (vdir / "objects.txt").write_text("kiln\n")
    g = load_grammar("tour", vocab_dir=vdir)
    assert g.labels("places") == ["pottery studio"]
    assert g.parse("this is the studio").slots["label"] == "pottery studio"
    assert g.parse("this is the kitchen").intent == "none"
    with pytest.raises(GrammarError, match="does not exist"):
        load_grammar("tour", vocab_dir=tmp_path / "missing")


def test_shipped_sources_exist() -> None:
    names = {p.name for p in package_dir().glob("*.yaml")}
    assert {"common.yaml", "tour.yaml", "navigation.yaml"} <= names
