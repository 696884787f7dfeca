"""The runner-up-name margin of a hypothesis's slot values (place and object names).

A grammar decoder can be sure of a sentence and wrong about its slot: the eighth pass's noisy
test line "this is the lounge" (10 dB white) is decoded "this is the lobby" with one n-best
entry and a confident margin against the phone loop, because the acoustic model prefers
"lobby" there. The sentence frame is right; only the name is in doubt. This module measures
that doubt directly: the frames the best path gives the name (plus ``PAD_FRAMES`` either
side) are aligned once to the hypothesized name alone and once to every *other* name of the
same slot rule (one small grammar: the best of them wins the alignment), with the same
acoustic model, search settings and cepstral mean as the decode. The difference of the two
total acoustic scores per frame (about nats per 10 ms frame, as the recognizer's margins) is
the **slot margin**: large when no other name fits those frames nearly as well, near zero for
a near tie, negative when another name fits better than the one decoded.

The names come from the recognition JSGF's slot rules (``<place>``, ``<object>``, see
:mod:`.speech_grammar`); a slot in the best path is the longest name that follows a
determiner (every slot of the compact grammars does). Cost: two decodes of the slot's frames
(~0.5-1 s of audio) with one-word grammars, per slot, after the end of speech.
"""

from __future__ import annotations

import math
import re
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

__all__ = ["SlotMargin", "SlotChecker", "slot_names", "find_slots"]

#: the JSGF rules whose alternatives are slot values
SLOT_RULES = ("place", "object")
#: words a slot follows in the compact grammars (``<det>``)
DETERMINERS = frozenset("the a an my our your".split())


@dataclass(frozen=True)
class SlotMargin:
    """One slot of a best path: the name decoded, the other name that aligns best to its
    frames, the margin (hypothesized minus runner-up total acoustic score over the aligned
    frames, per frame; +99 when no other name has a path) and the frames aligned."""

    name: str
    runner_up: str
    margin: float
    frames: int


def slot_names(jsgf: str, rules: tuple[str, ...] = SLOT_RULES) -> dict[str, tuple[str, ...]]:
    """The alternatives of each slot rule of a JSGF string (rule name -> names, each a
    lower-case, single-spaced word string); rules that are missing or ``<VOID>`` are left
    out."""
    out: dict[str, tuple[str, ...]] = {}
    for rule in rules:
        m = re.search(rf"<{rule}>\s*=\s*([^;]*);", jsgf)
        if not m or "<VOID>" in m.group(1):
            continue
        names = tuple(
            dict.fromkeys(" ".join(a.split()) for a in m.group(1).split("|") if a.strip())
        )
        if names:
            out[rule] = names
    return out


def find_slots(
    words: list[tuple[str, int, int]], names: dict[str, tuple[str, ...]]
) -> list[tuple[str, int, int, tuple[str, ...]]]:
    """The slots of a best path ``words`` ((word, first frame, last frame), fillers removed):
    after each determiner the longest run of words that is a name of some slot rule. Returns
    (name, first frame, last frame, the competing names: every name of the rules that contain
    it, except itself)."""
    by_words: dict[tuple[str, ...], set[str]] = {}
    for rule, alts in names.items():
        for n in alts:
            by_words.setdefault(tuple(n.split()), set()).add(rule)
    longest = max((len(k) for k in by_words), default=0)
    out = []
    i = 1
    while i < len(words):
        if words[i - 1][0] not in DETERMINERS:
            i += 1
            continue
        for k in range(min(longest, len(words) - i), 0, -1):
            key = tuple(w for w, _, _ in words[i : i + k])
            if key in by_words:
                name = " ".join(key)
                rivals = tuple(
                    dict.fromkeys(n for r in sorted(by_words[key]) for n in names[r] if n != name)
                )
                out.append((name, words[i][1], words[i + k - 1][2], rivals))
                i += k
                break
        else:
            i += 1
    return out


def _ln(x: float) -> float:
    return math.log(x) if x > 0 else -745.0


class SlotChecker:
    """Aligns a slot's frames to names with a decoder of its own (``make_decoder()``: a
    grammar decoder with the main search settings and no search yet, created on first use).
    ``prepare(dec)`` is called before each alignment to give it the words it lacks."""

    #: frames (10 ms) aligned either side of the slot's own: the name's boundaries in the best
    #: path are the decode's, the alignment may move them (optional silence either side).
    PAD_FRAMES = 10
    #: runner-up names (nominated by a one-of-all-others search) aligned alone
    NOMINEES = 2

    def __init__(self, make_decoder: Callable[[], Any], prepare: Callable[[Any], None]) -> None:
        self._make = make_decoder
        self._prepare = prepare
        self._dec: Any = None
        self._searches: dict[tuple[str, ...], str] = {}

    def _search(self, names: tuple[str, ...]) -> str:
        """The decoder's search for the grammar "one of ``names``" (compiled once)."""
        key = tuple(sorted(names))
        if key not in self._searches:
            name = f"slot{len(self._searches)}"
            jsgf = "#JSGF V1.0;\ngrammar slot;\npublic <s> = " + " | ".join(key) + ";\n"
            self._dec.add_jsgf_string(name, jsgf)
            self._searches[key] = name
        return self._searches[key]

    def _align(
        self, names: tuple[str, ...], pcm: bytes, cmn: str
    ) -> tuple[float, str, list[str]] | None:
        """(total acoustic score of the best alignment of ``pcm`` to one of ``names``, that
        name, the names of the best path and of the n-best list in order), or None when the
        search finds no complete path."""
        dec = self._dec
        dec.activate_search(self._search(names))
        # every alignment from the same front-end state: pocketsphinx's noise removal
        # otherwise carries its estimate from the previous decode
        dec.reinit_feat()
        dec.set_cmn(cmn)
        dec.start_utt()
        dec.process_raw(pcm, False, False)
        dec.end_utt()
        hyp = dec.hyp()
        if hyp is None or not hyp.hypstr:
            return None
        # (the sentence markers: "<s>" scores nothing, "</s>" repeats the last segment's score)
        segs = [s for s in (dec.seg() or ()) if s.word not in ("<s>", "</s>")]
        if not segs:
            return None
        text = " ".join(hyp.hypstr.split())
        ranked = [text]
        if len(names) > 1:
            for i, nb in enumerate(dec.nbest()):
                if i >= 10 or nb is None:
                    break
                ranked.append(" ".join((nb.hypstr or "").split()))
        return sum(_ln(s.ascore) for s in segs), text, ranked

    def margins(
        self, words: list[tuple[str, int, int]], jsgf: str, pcm: np.ndarray, cmn: str
    ) -> list[SlotMargin]:
        """The slot margin of every slot of the best path ``words`` (see :func:`find_slots`)
        over the utterance's samples ``pcm`` (int16, frame f = samples [160 f, 160 f + 400)),
        decoded from the cepstral mean ``cmn`` (pocketsphinx's comma-separated form)."""
        slots = find_slots(words, slot_names(jsgf))
        if not slots:
            return []
        if self._dec is None:
            self._dec = self._make()
        self._prepare(self._dec)
        out = []
        n_frames = max(0, (len(pcm) - 400) // 160 + 1)
        for name, a, b, rivals in slots:
            a0 = max(0, a - self.PAD_FRAMES)
            b0 = min(n_frames - 1, b + self.PAD_FRAMES)
            chunk = np.asarray(pcm[a0 * 160 : b0 * 160 + 400], dtype="<i2").tobytes()
            n = max(1, b0 - a0 + 1)
            own = self._align((name,), chunk, cmn)
            if own is None:
                out.append(SlotMargin(name, "", -99.0, n))
                continue
            found = self._align(rivals, chunk, cmn) if rivals else None
            if found is None:
                out.append(SlotMargin(name, "", 99.0, n))
                continue
            # The one-of-many search only nominates the runner-ups: its word-boundary phones
            # have no exact context, so its scores are not comparable with a one-name
            # alignment (measured: the same "lounge" frames -199.6 in it, -102.1 alone).
            # Its best ``NOMINEES`` names (best path, then its n-best list) are each aligned
            # alone, as the decoded name was.
            nominees = list(dict.fromkeys(c for c in found[2] if c in rivals))[: self.NOMINEES]
            best: tuple[float, str] | None = None
            for cand in nominees:
                r = self._align((cand,), chunk, cmn)
                if r is not None and (best is None or r[0] > best[0]):
                    best = (r[0], cand)
            if best is None:
                out.append(SlotMargin(name, "", 99.0, n))
                continue
            out.append(SlotMargin(name, best[1], (own[0] - best[0]) / n, n))
        return out
