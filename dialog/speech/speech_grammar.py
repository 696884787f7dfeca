"""The compact recognition grammar: what pocketsphinx decodes against, per mode.

The parsing grammars of :mod:`tourguide.grammars` accept billions of paraphrases (fillers,
synonyms, free word order); compiled whole to one FSG they take pocketsphinx 25-140 s per
utterance on this machine (measured, docs/speech.md). Recognition therefore uses a compact
grammar close to the seeds' (thesis §3.5.4 and §5.3.2): the core phrasings of every intent,
with *all* place and object names of the word lists (synonyms included) and the labels learned
on the tour; in navigation mode, once labels have been learned, only those (the places the map
knows). Every sentence it accepts is parsed by the full grammar (``parse`` delegates), so
the meaning comes from the one source of truth; a test checks that the compact language's
sentences parse to an intent.
"""

from __future__ import annotations

import re
from collections.abc import Iterable
from typing import Any

__all__ = [
    "CompactGrammar",
    "compact_grammar_provider",
    "normalize_names",
    "vocabulary_from_config",
]

_TOUR_RULES = """
<det> = the | a | an | my | our | your;
<persp> = i am | i'm | we are | we're | you are | you're;
<posloc> = in | at | inside | entering | going through | going into | facing | approaching | near;
<posobj> = at | near | next to | facing | approaching | by;
<rel> = down the hall | behind you | behind me | on your left | on your right | on my left
    | on my right | on the left | on the right | in front of you | straight ahead | around the corner
    | next door;
<relto> = next to | across from | near | behind | past | in front of;
<init_tracking> = i am in front of you | i'm in front of you;
<query_tracking> = do you see me | can you see me;
<follow> = [please] follow me [please] | [please] start following me | come with me;
<stop> = stop [following [me]] | wait;
<end_tour> = [we are] done with the tour | that is the end of the tour | the tour is over;
<stop_listening> = stop listening;
<resume_listening> = start listening;
<tag_place> = <persp> [now] <posloc> <det> <place> | (this is | here is) <det> <place>;
<tag_object> = <persp> [now] <posobj> <det> <object> | (this is | here is) <det> <object>;
<describe> = <det> <place> is <rel> | <det> <place> is <relto> <det> <place>;
<answer> = yes [it is] | no [it isn't | it is not] | i don't know;
public <utterance> = <init_tracking> | <query_tracking> | <follow> | <stop> | <end_tour>
    | <stop_listening> | <resume_listening> | <tag_place> | <tag_object> | <describe> | <answer>;
"""

_NAVIGATION_RULES = """
<det> = the | a | an | my | our;
<go> = (take me | go | bring me | drive me) [back] | drive;
<goto> = <kw> [please] <go> to <det> <place> [please];
<where> = <kw> where (am i | are we);
<stop> = [<kw>] stop;
<answer> = yes | no;
public <utterance> = <goto> | <where> | <stop> | <answer>;
"""

_WORD = re.compile(r"^[a-z][a-z' \-]*$")


def _alternatives(names: list[str]) -> str:
    clean = sorted({" ".join(n.lower().split()) for n in names if n and _WORD.match(n.lower())})
    if not clean:
        return "<VOID>"
    return " | ".join(clean)


def _spoken_names(grammar: Any, list_name: str, vocab: str) -> list[str]:
    """Every spoken form (synonyms too) of a word list of a :mod:`tourguide.grammars` grammar;
    falls back to the canonical labels when the grammar does not expose its lists."""
    names: list[str] = []
    lists = getattr(getattr(grammar, "source", None), "lists", None)
    if lists and list_name in lists:
        for v in lists[list_name].values:
            text = str(getattr(v, "text", "") or getattr(v, "out", ""))
            names.extend(t.strip() for t in text.strip("()").split("|") if t.strip())
    if not names and hasattr(grammar, "labels"):
        names = list(grammar.labels(vocab))
    return names


def _with_synonyms(grammar: Any, list_name: str, names: list[str]) -> list[str]:
    """``names`` plus every spoken form the grammar's word list maps to the same label
    ("restroom" → "bathroom", "washroom", ...): a configured label is heard however it is
    said."""
    wanted = {" ".join(n.lower().split()) for n in names}
    out = list(names)
    lists = getattr(getattr(grammar, "source", None), "lists", None)
    if lists and list_name in lists:
        for v in lists[list_name].values:
            canon = " ".join(str(getattr(v, "out", "")).lower().split())
            if canon in wanted:
                text = str(getattr(v, "text", "") or canon)
                out.extend(t.strip() for t in text.strip("()").split("|") if t.strip())
    return out


class CompactGrammar:
    """A small JSGF for one mode over the full grammar's labels; ``parse`` is the full
    grammar's. ``places``/``objects`` are extra labels (learned on the tour)."""

    def __init__(
        self,
        mode: str,
        full: Any,
        places: tuple[str, ...] = (),
        objects: tuple[str, ...] = (),
        keyword: str = "wheelchair",
        vocabulary: tuple[tuple[str, ...], tuple[str, ...]] | None = None,
    ) -> None:
        if mode not in ("tour", "navigation"):
            raise ValueError(f"unknown mode {mode!r}")
        self.mode = mode
        self.full = full
        #: the place and object names listened for before anything is learned: a building's
        #: own (``vocabulary``) or every spoken form of the word lists.
        self.vocabulary = vocabulary
        if vocabulary is not None:
            base_places = _with_synonyms(full, "place", list(vocabulary[0]))
            base_objects = _with_synonyms(full, "object", list(vocabulary[1]))
        else:
            base_places = _spoken_names(full, "place", "places")
            base_objects = _spoken_names(full, "object", "objects")
        if mode == "navigation" and places:
            # After a tour the resident can only go where the map has a name: the learned
            # labels alone keep the place list short (fewer confusions, thesis §3.5.4).
            self.places = list(places)
        else:
            self.places = base_places + list(places)
        self.objects = base_objects + list(objects)
        self.keyword = keyword
        self._jsgf: str | None = None

    def to_jsgf(self) -> str:
        if self._jsgf is None:
            rules = _TOUR_RULES if self.mode == "tour" else _NAVIGATION_RULES
            body = [
                "#JSGF V1.0;",
                f"grammar {self.mode}_speech;",
                rules.strip(),
                f"<place> = {_alternatives(self.places)};",
            ]
            if self.mode == "tour":
                body.append(f"<object> = {_alternatives(self.objects)};")
            else:
                body.append(f"<kw> = {self.keyword};")
            self._jsgf = "\n".join(body) + "\n"
        return self._jsgf

    def words(self) -> set[str]:
        from .asr import jsgf_words

        return jsgf_words(self.to_jsgf())

    def phrases(self) -> list[str]:
        """Not enumerated (vosk uses the full grammar's phrase list)."""
        return self.full.phrases()

    def parse(self, text: str):
        return self.full.parse(text)


def compact_grammar_provider(
    mode: str,
    places: tuple[str, ...],
    objects: tuple[str, ...],
    vocabulary: tuple[tuple[str, ...], tuple[str, ...]] | None = None,
):
    """Grammar provider for :class:`~tourguide.dialog.speech.pipeline.AudioPipelineSource`.
    ``vocabulary`` = (places, objects) restricts the names listened for to a building's own
    (``None``: every name of the word lists); its names are added to the parsing grammar too,
    so a room the word lists lack ("john's room") still parses to its label."""
    from ...grammars import load_grammar

    full = load_grammar(mode)
    extra_p = list(places) + (list(vocabulary[0]) if vocabulary else [])
    extra_o = list(objects) + (list(vocabulary[1]) if vocabulary else [])
    if extra_p or extra_o:
        full = full.with_labels(places=extra_p, objects=extra_o)
    return CompactGrammar(mode, full, tuple(places), tuple(objects), vocabulary=vocabulary)


def normalize_names(names: Iterable[str]) -> tuple[str, ...]:
    """Lower-case, single-spaced, de-duplicated spoken names (order kept)."""
    out = (" ".join(str(n).lower().replace("_", " ").split()) for n in names)
    return tuple(dict.fromkeys(n for n in out if n))


def vocabulary_from_config(
    config: dict[str, Any] | None,
) -> tuple[tuple[str, ...], tuple[str, ...]] | None:
    """``speech.vocabulary``: "all" → ``None`` (every name of the word lists); "listed" →
    (``speech.vocabulary_places``, ``speech.vocabulary_objects``). ("auto" and "world" are
    resolved by the tour command, which knows the simulated world; here they mean "listed"
    when lists were filled in, else "all".)"""
    from .base import SpeechError, speech_config

    sc = speech_config(config)
    kind = str(sc.get("vocabulary", "auto"))
    if kind not in ("all", "listed", "auto", "world"):
        raise SpeechError(
            f"speech.vocabulary: expected 'auto', 'all', 'listed' or 'world', got {kind!r}"
        )
    places = normalize_names(sc.get("vocabulary_places", []) or [])
    objects = normalize_names(sc.get("vocabulary_objects", []) or [])
    if kind == "all":
        return None
    if kind == "listed" and not places:
        raise SpeechError("speech.vocabulary = 'listed' needs speech.vocabulary_places")
    if not places and not objects:
        return None
    return places, objects
