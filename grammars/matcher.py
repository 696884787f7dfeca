"""The parser back end: every template compiled to one anchored regular expression.

The text is normalized (``normalize.py``) into tokens and matched as ``" t1 t2 t3"``; each
spoken word of a template becomes ``" word"``, optional parts ``(?:...)?``, alternatives
``(?:a|b)``, and each ``{list:slot}`` a named group whose text is mapped back to the list
value's ``out``. Templates are tried in source order, first on the text as said, then with
filler words removed (``vocab/fillers.txt``), then the open-vocabulary templates; the first
full match wins. Matching all ~250 templates of a mode takes well under a millisecond.
"""

from __future__ import annotations

import bisect
import re
from dataclasses import dataclass

from .normalize import basic_tokens, normalize_with_index
from .source import Alt, GrammarError, GrammarSource, ListRef, Node, RuleRef, Seq, Template, Word

__all__ = ["Matcher", "MatchResult"]

_OPEN_MAX_FREE_WORDS = 3


@dataclass
class MatchResult:
    intent: str
    slots: dict[str, str]
    template: Template


@dataclass
class _Compiled:
    template: Template
    pattern: re.Pattern[str]
    groups: list[tuple[str, str]]  # group index -> (slot, list name)


class Matcher:
    """Compiled regexes for all templates of one grammar source."""

    def __init__(
        self, src: GrammarSource, fillers: list[str], vocatives: tuple[str, ...] = ()
    ) -> None:
        self.src = src
        poss: set[str] = set()
        finals: set[str] = set()
        for ldef in src.lists.values():
            if ldef.vocab is None:
                continue
            for value in ldef.values:
                words = value.text.split()
                poss.update(w for w in words if w.endswith("'s"))
                finals.add(words[-1].replace("'", ""))
        self._norm_cache: dict[str, list[str]] = {}
        self.possessives = frozenset(poss)
        self.finals = frozenset(finals)
        self._list_rx: dict[str, str] = {}
        self._rule_rx: dict[str, str] = {}
        self._lookup: dict[str, dict[str, str]] = {}
        self._fallback: dict[str, list[tuple[re.Pattern[str], str]]] = {}
        for name, ldef in src.lists.items():
            if ldef.open_head is None:
                self._compile_list(name)
        anywhere = [f for f in fillers if not f.startswith("^")] + list(vocatives)
        self._filler_seqs = sorted(
            {tuple(self.norm_words(f)) for f in anywhere if self.norm_words(f)},
            key=len,
            reverse=True,
        )
        self._lead_seqs = sorted(
            {tuple(self.norm_words(f[1:])) for f in fillers if f.startswith("^")},
            key=len,
            reverse=True,
        )
        self.closed: list[_Compiled] = []
        self.open: list[_Compiled] = []
        for tpl in src.templates:
            groups: list[tuple[str, str]] = []
            rx = self._rx(tpl.node, groups, 0)
            try:
                pattern = re.compile(rx)
            except re.error as exc:  # pragma: no cover - would be a compiler bug
                raise GrammarError(f"{tpl.where}: cannot compile template: {exc}") from exc
            (self.open if tpl.is_open else self.closed).append(_Compiled(tpl, pattern, groups))

    # ------------------------------------------------------------------ compile

    def norm_words(self, text: str) -> list[str]:
        toks = self._norm_cache.get(text)
        if toks is None:
            toks, _ = normalize_with_index(basic_tokens(text), self.possessives, self.finals)
            self._norm_cache[text] = toks
        return toks

    def _compile_list(self, name: str) -> None:
        ldef = self.src.lists[name]
        alts: list[str] = []
        lookup: dict[str, str] = {}
        fallback: list[tuple[re.Pattern[str], str]] = []
        for value in ldef.values:
            rx = self._rx(value.node, [], 0)
            if rx not in alts:
                alts.append(rx)
            if _is_plain(value.node):
                key = " ".join(self.norm_words(" ".join(_plain_words(value.node))))
                lookup.setdefault(key, value.out)
            else:
                fallback.append((re.compile(rx), value.out))
        alts.sort(key=len, reverse=True)
        plural = "(?:e?s)?" if ldef.vocab is not None else ""  # "the vending machines"
        self._list_rx[name] = "(?:" + "|".join(alts) + ")" + plural
        self._lookup[name] = lookup
        self._fallback[name] = fallback

    def _open_rx(self, name: str) -> str:
        ldef = self.src.lists[name]
        head = self.src.lists[ldef.open_head]  # type: ignore[index]
        heads = {self.norm_words(v.text)[-1] for v in head.values if v.text.strip()}
        heads.update(self.norm_words(h)[-1] for h in ldef.open_heads)
        heads = sorted(heads)
        free = f"(?: [a-z0-9]+){{0,{_OPEN_MAX_FREE_WORDS}}}"
        return f"(?:{free}(?:" + "|".join(" " + re.escape(h) for h in heads) + "))"

    def _rx(self, node: Node, groups: list[tuple[str, str]], depth: int) -> str:
        if depth > 40:
            raise GrammarError("expansion rules nest too deeply")
        if isinstance(node, Word):
            return "".join(" " + re.escape(t) for t in self.norm_words(node.text))
        if isinstance(node, Seq):
            return "".join(self._rx(n, groups, depth + 1) for n in node.items)
        if isinstance(node, Alt):
            parts = []
            for n in node.items:
                p = self._rx(n, groups, depth + 1)
                if p not in parts:
                    parts.append(p)
            return "(?:" + "|".join(parts) + ")" + ("?" if node.optional else "")
        if isinstance(node, ListRef):
            gi = len(groups)
            groups.append((node.slot, node.name))
            ldef = self.src.lists[node.name]
            inner = self._open_rx(node.name) if ldef.open_head else self._list_rx[node.name]
            return f"(?P<g{gi}>{inner})"
        if isinstance(node, RuleRef):
            cached = self._rule_rx.get(node.name)
            if cached is not None:
                return cached
            mark = len(groups)
            rx = self._rx(self.src.rules[node.name], groups, depth + 1)
            if len(groups) == mark:  # no captures inside: safe to reuse
                self._rule_rx[node.name] = rx
            return rx
        raise TypeError(node)  # pragma: no cover

    # ------------------------------------------------------------------ match

    def _strip_fillers(self, toks: list[str], idx: list[int]) -> tuple[list[str], list[int]]:
        """Drop fillers (anywhere), leading-only fillers and repeated words/word pairs."""
        out: list[str] = []
        oidx: list[int] = []
        i = 0
        while i < len(toks):
            for seq in self._filler_seqs:
                if tuple(toks[i : i + len(seq)]) == seq:
                    i += len(seq)
                    break
            else:
                out.append(toks[i])
                oidx.append(idx[i])
                i += 1
        changed = True
        while changed and out:
            changed = False
            for seq in self._lead_seqs:
                if len(out) > len(seq) and tuple(out[: len(seq)]) == seq:
                    del out[: len(seq)], oidx[: len(seq)]
                    changed = True
                    break
        for n in (1, 2):  # disfluent repetitions: "stop stop", "follow me follow me"
            j = n
            while j + n <= len(out):
                if out[j : j + n] == out[j - n : j]:
                    del out[j : j + n], oidx[j : j + n]
                else:
                    j += 1
        return out, oidx

    def match(self, text: str) -> MatchResult | None:
        """The first template matching ``text`` (as said, then without fillers), or None."""
        raw = basic_tokens(text)
        toks, idx = normalize_with_index(raw, self.possessives, self.finals)
        if not toks:
            return None
        stages = [(toks, idx, self.closed)]
        stripped, sidx = self._strip_fillers(toks, idx)
        if stripped and stripped != toks:
            stages.append((stripped, sidx, self.closed))
        if stripped:
            stages.append((stripped, sidx, self.open))
        for tokens, index, compiled in stages:
            s = " " + " ".join(tokens)
            for comp in compiled:
                m = comp.pattern.fullmatch(s)
                if m is not None:
                    return self._result(comp, m, s, tokens, index, raw)
        return None

    def _result(
        self,
        comp: _Compiled,
        m: re.Match[str],
        s: str,
        tokens: list[str],
        index: list[int],
        raw: list[str],
    ) -> MatchResult:
        slots = dict(comp.template.slots)
        starts = []
        pos = 0
        for tok in tokens:
            starts.append(pos)
            pos += len(tok) + 1
        for gi, (slot, lname) in enumerate(comp.groups):
            text = m.group(f"g{gi}")
            if text is None:
                continue
            if self.src.lists[lname].open_head is not None:
                a, b = m.span(f"g{gi}")
                t0 = bisect.bisect_right(starts, a) - 1  # a is the space before token t0
                t1 = bisect.bisect_right(starts, b - 1) - 1
                words = raw[index[t0] : index[t1] + 1]
                slots[slot] = " ".join(words)
                continue
            key = text.strip()
            lookup = self._lookup[lname]
            out = lookup.get(key)
            if out is None and key.endswith("s"):  # a plural of a word-list label
                out = lookup.get(key[:-1]) or (lookup.get(key[:-2]) if key.endswith("es") else None)
            if out is None:
                for pat, value_out in self._fallback[lname]:
                    if pat.fullmatch(text):
                        out = value_out
                        break
            if out is None:  # pragma: no cover - the group matched one of the values
                out = key
            slots[slot] = out
        return MatchResult(comp.template.intent, slots, comp.template)


def _is_plain(node: Node) -> bool:
    if isinstance(node, Word):
        return True
    if isinstance(node, Seq):
        return all(_is_plain(n) for n in node.items)
    return False


def _plain_words(node: Node) -> list[str]:
    if isinstance(node, Word):
        return [node.text]
    assert isinstance(node, Seq)
    return [w for n in node.items for w in _plain_words(n)]
