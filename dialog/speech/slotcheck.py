"""The runner-up-name margin of a hypothesis's slot values (place and object names).

A grammar decoder can be sure of a sentence and wrong about its slot: the eighth pass's noisy
test line "this is the lounge" (10 dB white) is decoded "this is the lobby" with one n-best
entry and a confident margin against the phone loop, because the acoustic model prefers
"lobby" there. The sentence frame is right; only the name is in doubt. This module measures
that doubt directly: the utterance from the slot's determiner on is aligned to the best
path's words from there with the decoded name, and with each runner-up name in its place
(nominated by one search over every *other* name of the same slot rule, then aligned alone),
with the same acoustic model and cepstral mean as the decode (wide beams). The difference of
the two path scores per frame of the decoded name (about nats per 10 ms frame, as the
recognizer's margins) is the **slot margin**: large when no other name fits nearly as well,
near zero for a near tie, negative when another name fits better than the one decoded.

The names come from the recognition JSGF's slot rules (``<place>``, ``<object>``, see
:mod:`.speech_grammar`); a slot in the best path is the longest name that follows a
determiner (every slot of the compact grammars does). Cost, per slot after the end of
speech: four decodes of the utterance from the determiner on (~0.7-1.5 s of audio; one-path
grammars but one), about 0.05-0.07 s CPU here.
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
    """One slot of a best path: the name decoded, the other name that aligns best in its
    place, the margin (decoded minus runner-up path score, per frame of the decoded name;
    +99 when no other name completes a path, -99 when the decoded one does not) and the
    decoded name's frames."""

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
    (name, index of its first word, index of its last word, the competing names: every name
    of the rules that contain it, except itself)."""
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
                out.append((name, i, i + k - 1, rivals))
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

    #: runner-up names (nominated by a one-of-all-others search) aligned alone
    NOMINEES = 2

    def __init__(
        self, make_decoder: Callable[[], Any], prepare: Callable[[Any], None], renominate: int = 0
    ) -> None:
        self._make = make_decoder
        self._prepare = prepare
        #: searches again (at most this many times) without the nominees when none of them
        #: completes a path; 0: such a slot has no rival (margin +99)
        self.renominate = renominate
        self._dec: Any = None
        self._searches: dict[tuple[str, ...], str] = {}

    def _search(self, body: str) -> str:
        """The decoder's search for the one-rule grammar ``body`` (compiled once)."""
        if body not in self._searches:
            name = f"slot{len(self._searches)}"
            jsgf = "#JSGF V1.0;\ngrammar slot;\npublic <s> = " + body + ";\n"
            self._dec.add_jsgf_string(name, jsgf)
            self._searches[body] = name
        return self._searches[body]

    def _align(self, body: str, pcm: bytes, cmn: str) -> tuple[float, str, list[str]] | None:
        """(path score of the best alignment of ``pcm`` to the grammar ``body``, its text, the
        texts of the best path and of the n-best list in order), or None when the search
        finds no path. A body with alternatives ("(" in it) only nominates: when its search
        ends with no complete path its best partial path is returned (score -1e9)."""
        dec = self._dec
        choice = "(" in body
        dec.activate_search(self._search(body))
        # every alignment from the same front-end state: pocketsphinx's noise removal
        # otherwise carries its estimate from the previous decode
        dec.reinit_feat()
        dec.set_cmn(cmn)
        dec.start_utt()
        dec.process_raw(pcm, False, False)
        partial = dec.hyp() if choice else None  # the best path so far, final or not
        dec.end_utt()
        hyp = dec.hyp()
        if hyp is None or not hyp.hypstr:
            if partial is not None and partial.hypstr:
                return -1e9, "", [" ".join(partial.hypstr.split())]
            return None
        text = " ".join(hyp.hypstr.split())
        # The path score (pocketsphinx's 10-bit shift undone): for a one-path body acoustic
        # but for the fillers' penalties, and it does not underflow as a long word's
        # density (``seg().ascore``) can.
        ranked = [text]
        if choice:
            for i, nb in enumerate(dec.nbest()):
                if i >= 10 or nb is None:
                    break
                ranked.append(" ".join((nb.hypstr or "").split()))
        return _ln(hyp.score) * 1000.0, text, ranked

    def _nominees(self, ranked: list[str], rivals: tuple[str, ...]) -> list[str]:
        """The first ``NOMINEES`` distinct rival names of the search's ranked texts. A text
        may be a partial path (the search ends inside a long name when no name finishes
        well: "assisted" of "assisted bathroom"); the names it begins are nominated."""
        out: list[str] = []
        for text in ranked:
            for n in rivals:
                if (n == text or n.startswith(text + " ")) and n not in out:
                    out.append(n)
                    if len(out) >= self.NOMINEES:
                        return out
        return out

    def margins(
        self, words: list[tuple[str, int, int]], jsgf: str, pcm: np.ndarray, cmn: str
    ) -> list[SlotMargin]:
        """The slot margin of every slot of the best path ``words`` (see :func:`find_slots`)
        over the utterance's samples ``pcm`` (int16, frame f = samples [160 f, 160 f + 400)),
        decoded from the cepstral mean ``cmn`` (pocketsphinx's comma-separated form).

        Each slot is aligned *in its context*: the frames from its determiner's start to the
        utterance's end, against "determiner NAME the-words-after-it" for the decoded name
        and for each nominee, so the neighbours keep their own frames with exact cross-word
        contexts (aligned alone over padded frames, a longer
        rival absorbs the padding better: measured, right names in 10 dB noise then scored
        below rivals). The margin is the difference of the two path scores per frame of
        the decoded name (its frames in the best path)."""
        slots = find_slots(words, slot_names(jsgf))
        if not slots:
            return []
        if self._dec is None:
            self._dec = self._make()
        self._prepare(self._dec)
        out = []
        n_frames = max(0, (len(pcm) - 400) // 160 + 1)
        for name, i, j, rivals in slots:
            prev = words[i - 1][0]
            nxt = " ".join(w for w, _, _ in words[j + 1 :])
            # (to the utterance's end: an alignment cut inside a word can end in a state
            # that is not final, and pocketsphinx then scores a partial path, measured up to
            # 80 nats too well)
            a0, b0 = words[i - 1][1], n_frames - 1
            chunk = np.asarray(pcm[a0 * 160 : b0 * 160 + 400], dtype="<i2").tobytes()
            n = max(1, words[j][2] - words[i][1] + 1)  # the name's own frames

            def ctx(alts: tuple[str, ...], prev: str = prev, nxt: str = nxt) -> str:
                core = alts[0] if len(alts) == 1 else "( " + " | ".join(alts) + " )"
                return f"{prev} {core} {nxt}".strip()

            own = self._align(ctx((name,)), chunk, cmn)
            if own is None:
                out.append(SlotMargin(name, "", -99.0, n))
                continue
            found = self._align(ctx(rivals), chunk, cmn) if rivals else None
            if found is None:
                out.append(SlotMargin(name, "", 99.0, n))
                continue
            # The one-of-many search only nominates the runner-ups: its word-boundary phones
            # have no exact context, so its scores are not comparable with a one-name
            # alignment (measured: the same "lounge" frames -199.6 in it, -102.1 alone).
            # Its best ``NOMINEES`` names (best path, then its n-best list) are each aligned
            # alone, as the decoded name was; none that completes a path: +99 (no rival).
            ranked = [self._strip(t, prev, nxt) for t in found[2]]
            best: tuple[float, str] | None = None
            tried: list[str] = []
            for _ in range(1 + self.renominate):
                cands = self._nominees(ranked, rivals)
                for cand in cands:
                    r = self._align(ctx((cand,)), chunk, cmn)
                    if r is not None and (best is None or r[0] > best[0]):
                        best = (r[0], cand)
                tried += cands
                left = tuple(n for n in rivals if n not in tried)
                if best is not None or not cands or not left:
                    break
                # No nominee completes a path (the search ended inside a longer name:
                # "the elevator" -> "elevator lobby"): nominate again without them.
                again = self._align(ctx(left), chunk, cmn)
                if again is None:
                    break
                ranked = [self._strip(t, prev, nxt) for t in again[2]]
            if best is None:
                out.append(SlotMargin(name, "", 99.0, n))
                continue
            out.append(SlotMargin(name, best[1], (own[0] - best[0]) / n, n))
        return out

    @staticmethod
    def _strip(text: str, prev: str, nxt: str) -> str:
        """``text`` of a context alignment without its determiner and next word."""
        w, tail = text.split(), nxt.split()
        if w and w[0] == prev:
            w = w[1:]
        if tail and w[-len(tail) :] == tail:
            w = w[: -len(tail)]
        return " ".join(w)
