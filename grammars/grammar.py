"""The public grammar object: one source compiled to a parser, a JSGF grammar and phrases."""

from __future__ import annotations

import functools
from collections.abc import Iterable
from dataclasses import dataclass, field
from pathlib import Path

from . import targets
from .matcher import Matcher
from .normalize import basic_tokens
from .source import (
    GrammarError,
    GrammarSource,
    ListValue,
    Seq,
    Word,
    check_label,
    package_dir,
    read_source,
    read_vocab,
)

__all__ = ["Parse", "Grammar", "load_grammar", "out_of_dictionary", "MODES"]

#: the grammar modes shipped with tourguide (grammars/<mode>.yaml)
MODES = ("tour", "navigation")

#: word lists whose values ``with_labels(places=..., objects=...)`` extend
_LABEL_VOCABS = {"places": "places", "objects": "objects"}


@dataclass(frozen=True)
class Parse:
    """What a sentence means.

    ``intent`` is "none" when the text is out of the grammar's domain; ``slots`` maps slot
    names (view, pos, label, figure, relation, landmark, value, keyword) to canonical values;
    ``template`` is the source template that matched ("file:line: text"), for debugging.
    """

    text: str
    intent: str
    slots: dict[str, str] = field(default_factory=dict)
    template: str | None = None

    def to_dict(self) -> dict[str, object]:
        return {"text": self.text, "intent": self.intent, "slots": dict(self.slots)}


class Grammar:
    """A compiled grammar of one mode ("tour" or "navigation").

    Build with ``load_grammar``; instances are cached per (mode, labels, vocab folder) and
    must be treated as immutable.
    """

    def __init__(
        self,
        src: GrammarSource,
        fillers: list[str],
        extra_places: tuple[str, ...],
        extra_objects: tuple[str, ...],
        vocab_dir: Path | None,
        keyword: str | None,
    ) -> None:
        self.mode = src.mode
        self.source = src
        self.fillers = fillers
        self.extra_places = extra_places
        self.extra_objects = extra_objects
        self.vocab_dir = vocab_dir
        self.keyword = keyword
        self._matcher = Matcher(src, fillers, src.vocatives)
        self._jsgf: str | None = None
        self._words: set[str] | None = None

    @property
    def jsgf_fillers(self) -> list[str]:
        """Fillers the JSGF accepts at both ends (leading-only ones are text-only)."""
        return [f for f in self.fillers if not f.startswith("^")] + list(self.source.vocatives)

    # ------------------------------------------------------------------ parsing

    def parse(self, text: str) -> Parse:
        """Intent and slots of ``text`` (intent "none" when out of domain). Under 1 ms."""
        if not isinstance(text, str):
            raise TypeError(f"parse() needs a str, got {type(text).__name__}")
        result = self._matcher.match(text)
        if result is None:
            return Parse(text, "none", {}, None)
        tpl = result.template
        return Parse(text, result.intent, result.slots, f"{tpl.where}: {tpl.text}")

    @property
    def intents(self) -> list[str]:
        """Intent names in source order."""
        seen: dict[str, None] = {}
        for tpl in self.source.templates:
            seen[tpl.intent] = None
        return list(seen)

    def labels(self, vocab: str) -> list[str]:
        """Canonical labels of a word list used by this grammar ("places", "objects")."""
        out: dict[str, None] = {}
        for ldef in self.source.lists.values():
            if ldef.vocab == vocab:
                for v in ldef.values:
                    out[v.out] = None
        return list(out)

    # ------------------------------------------------------------------ recognizers

    def to_jsgf(self) -> str:
        """A JSGF grammar (pocketsphinx ``add_jsgf_string``); public rule ``<utterance>``."""
        if self._jsgf is None:
            self._jsgf = targets.to_jsgf(self.source, self.jsgf_fillers)
        return self._jsgf

    def phrases(self, limit: int | None = None) -> list[str]:
        """Sentences for vosk's grammar mode: all of them, or a seeded sample of ``limit``.

        ``limit=None`` means ``targets.DEFAULT_PHRASE_LIMIT`` (5000).
        """
        return [p for p in targets.phrases(self.source, limit) if p]

    def sentence_count(self) -> int:
        """Size of the (closed) language, counted without enumerating it."""
        return targets.count_sentences(self.source)

    def words(self) -> set[str]:
        """Every word the recognizers may produce (lower case, apostrophes kept)."""
        if self._words is None:
            self._words = targets.grammar_words(self.source, self.jsgf_fillers)
        return set(self._words)

    # ------------------------------------------------------------------ vocabulary

    def with_labels(self, places: Iterable[str] = (), objects: Iterable[str] = ()) -> Grammar:
        """This grammar with more place/object labels (e.g. those learned on a tour)."""
        return load_grammar(
            self.mode,
            places=tuple(self.extra_places) + tuple(places),
            objects=tuple(self.extra_objects) + tuple(objects),
            vocab_dir=self.vocab_dir,
            keyword=self.keyword,
        )

    def __repr__(self) -> str:
        return (
            f"Grammar(mode={self.mode!r}, templates={len(self.source.templates)}, "
            f"places={len(self.labels('places'))}, objects={len(self.labels('objects'))})"
        )


def _clean_labels(labels: Iterable[str] | None, what: str) -> tuple[str, ...]:
    if labels is None:
        return ()
    if isinstance(labels, str):
        labels = [labels]
    out: dict[str, None] = {}
    for label in labels:
        if not isinstance(label, str):
            raise GrammarError(f"{what} label {label!r} must be a string")
        out[check_label(label, f"{what} label")] = None
    return tuple(sorted(out))


def load_grammar(
    mode: str,
    *,
    places: Iterable[str] | None = None,
    objects: Iterable[str] | None = None,
    vocab_dir: str | Path | None = None,
    keyword: str | None = None,
) -> Grammar:
    """Load and compile ``grammars/<mode>.yaml`` ("tour" or "navigation").

    ``places``/``objects``: labels added to the default word lists (``vocab/places.txt``,
    ``vocab/objects.txt``, or those in ``vocab_dir``). ``keyword``: replaces the navigation
    keyword ("wheelchair"). Results are cached per arguments; raises GrammarError naming the
    file and line of any malformed source.
    """
    vdir = None if vocab_dir is None else Path(vocab_dir).resolve()
    if vdir is not None and not vdir.is_dir():
        raise GrammarError(f"{vocab_dir}: vocabulary folder does not exist")
    kw = None if keyword is None else check_label(keyword, "keyword")
    return _load_cached(
        mode, _clean_labels(places, "place"), _clean_labels(objects, "object"), vdir, kw
    )


@functools.lru_cache(maxsize=64)
def _load_cached(
    mode: str,
    places: tuple[str, ...],
    objects: tuple[str, ...],
    vocab_dir: Path | None,
    keyword: str | None,
) -> Grammar:
    src = read_source(mode, vocab_dir=vocab_dir)
    extra = {"places": places, "objects": objects}
    for ldef in src.lists.values():
        if ldef.vocab in extra:
            known = {v.text for v in ldef.values}
            for label in extra[ldef.vocab]:
                if label not in known:
                    ldef.values.append(ListValue(_words_node(label), label, label))
                    known.add(label)
    if keyword is not None and "keyword" in src.lists:
        src.lists["keyword"].values = [ListValue(_words_node(keyword), "yes", keyword)]
    fillers_path = (vocab_dir or package_dir() / "vocab") / "fillers.txt"
    if not fillers_path.exists():
        fillers_path = package_dir() / "vocab" / "fillers.txt"
    fillers = [canonical for canonical, _forms in read_vocab(fillers_path, allow_lead=True)]
    return Grammar(src, fillers, places, objects, vocab_dir, keyword)


def _words_node(label: str) -> Word | Seq:
    words = label.split()
    return Word(words[0]) if len(words) == 1 else Seq(tuple(Word(w) for w in words))


# --------------------------------------------------------------------------- dictionary


@functools.lru_cache(maxsize=4)
def _dictionary(path: str) -> frozenset[str]:
    words = set()
    try:
        with open(path, encoding="utf-8", errors="replace") as fh:
            for line in fh:
                head = line.split(" ", 1)[0]
                if "(" in head:
                    head = head.split("(", 1)[0]
                if head:
                    words.add(head.lower())
    except OSError as exc:
        raise GrammarError(f"{path}: cannot read pronunciation dictionary: {exc.strerror}") from exc
    return frozenset(words)


def default_dictionary_path() -> Path:
    """pocketsphinx's ``cmudict-en-us.dict`` (needs the ``speech`` extra)."""
    try:
        import pocketsphinx
    except ImportError as exc:  # pragma: no cover - speech extra missing
        raise GrammarError(
            "pocketsphinx is not installed: pass dict_path or pip install 'tourguide[speech]'"
        ) from exc
    return Path(pocketsphinx.get_model_path()) / "en-us" / "cmudict-en-us.dict"


def out_of_dictionary(words: Iterable[str], dict_path: str | Path | None = None) -> list[str]:
    """The words (sorted) that have no pronunciation in the dictionary (CMUdict format).

    The speech engineer adds pronunciations for these with ``Decoder.add_word``.
    """
    path = str(dict_path or default_dictionary_path())
    known = _dictionary(path)
    missing = set()
    for w in words:
        for tok in basic_tokens(w) or [w.lower()]:
            if tok not in known:
                missing.add(tok)
    return sorted(missing)
