"""Text normalization shared by the template compiler and the parser.

Both the words of the templates and the text to parse go through the same steps, so a
template written ``we're`` matches the typed text ``We are`` or ``WE'RE`` (but not ``were``,
which is a real word and stays as it is); see ``CONTRACTIONS`` for the table.

Steps (see docs/grammar.md):

1. lower case; typographic quotes to ``'``; hyphens and slashes to spaces;
2. every character other than letters, digits, spaces and apostrophes is removed;
3. contractions are expanded (``i'm`` -> ``i am``, ``here's`` -> ``here is``); unambiguous
   apostrophe-less spellings too (``im``, ``youre``, ``dont``, ``thats``, ``heres``);
4. a word ``X's`` that is not part of a known label and where ``X`` ends a label is read as
   ``X is`` ("the kitchen's down the hall");
5. remaining apostrophes are dropped (``john's`` and ``johns`` become the same token).
"""

from __future__ import annotations

import re
from collections.abc import Iterable

__all__ = [
    "CONTRACTIONS",
    "basic_tokens",
    "normalize_tokens",
    "normalize_with_index",
    "surface_words",
]

#: contraction (as typed, apostrophes included or not) -> expansion
CONTRACTIONS: dict[str, str] = {
    "i'm": "i am",
    "im": "i am",
    "we're": "we are",
    "you're": "you are",
    "youre": "you are",
    "they're": "they are",
    "i've": "i have",
    "ive": "i have",
    "we've": "we have",
    "you've": "you have",
    "youve": "you have",
    "i'll": "i will",
    "we'll": "we will",
    "you'll": "you will",
    "youll": "you will",
    "i'd": "i would",
    "we'd": "we would",
    "you'd": "you would",
    "it's": "it is",
    "that's": "that is",
    "thats": "that is",
    "here's": "here is",
    "heres": "here is",
    "there's": "there is",
    "theres": "there is",
    "this's": "this is",
    "what's": "what is",
    "whats": "what is",
    "where's": "where is",
    "wheres": "where is",
    "who's": "who is",
    "let's": "let us",
    "don't": "do not",
    "dont": "do not",
    "doesn't": "does not",
    "doesnt": "does not",
    "didn't": "did not",
    "didnt": "did not",
    "isn't": "is not",
    "isnt": "is not",
    "aren't": "are not",
    "arent": "are not",
    "wasn't": "was not",
    "can't": "can not",
    "cant": "can not",
    "cannot": "can not",
    "couldn't": "could not",
    "won't": "will not",
    "wouldn't": "would not",
    "haven't": "have not",
    "havent": "have not",
    "gonna": "going to",
    "wanna": "want to",
    "gotta": "got to",
    "ya": "you",
}

_QUOTES = str.maketrans({"\u2019": "'", "\u2018": "'", "`": "'", "\u00b4": "'"})
_SPACERS = re.compile(r"[-_/\u2013\u2014]+")
_DROP = re.compile(r"[^a-z0-9' ]+")


def basic_tokens(text: str) -> list[str]:
    """Steps 1-2: lower-cased tokens with apostrophes kept (quotes at word edges dropped)."""
    text = _SPACERS.sub(" ", text.lower().translate(_QUOTES))
    text = _DROP.sub(" ", text)
    out = []
    for tok in text.split():
        tok = tok.strip("'")
        if tok:
            out.append(tok)
    return out


def surface_words(text: str) -> list[str]:
    """Words as a recognizer spells them: lower case, apostrophes kept, punctuation removed."""
    return basic_tokens(text)


def normalize_tokens(
    tokens: Iterable[str],
    label_possessives: frozenset[str] = frozenset(),
    label_finals: frozenset[str] = frozenset(),
) -> list[str]:
    """Steps 3-5 on ``basic_tokens`` output.

    ``label_possessives``: tokens with ``'s`` that occur inside labels ("john's"), kept.
    ``label_finals``: last words of labels ("kitchen"); ``kitchen's`` becomes ``kitchen is``.
    """
    out: list[str] = []
    for tok in tokens:
        exp = CONTRACTIONS.get(tok)
        if exp is not None:
            out.extend(exp.split())
            continue
        if tok.endswith("'s") and tok not in label_possessives and tok[:-2] in label_finals:
            out.extend((tok[:-2], "is"))
            continue
        out.append(tok.replace("'", ""))
    return out


def normalize_with_index(
    tokens: list[str],
    label_possessives: frozenset[str] = frozenset(),
    label_finals: frozenset[str] = frozenset(),
) -> tuple[list[str], list[int]]:
    """``normalize_tokens`` plus, for each output token, the index of its source token."""
    out: list[str] = []
    idx: list[int] = []
    for i, tok in enumerate(tokens):
        new = normalize_tokens((tok,), label_possessives, label_finals)
        out.extend(new)
        idx.extend([i] * len(new))
    return out, idx
