"""How the navigation grammar's slots become the request text that
``tourguide_navigation_resolve`` receives.

A plain request is the ``label`` slot ("lounge"). A relation request ("take me to the room
across from the nurse's station") has the slots ``relation`` (a canonical value of the
navigation grammar's ``relation`` list) and ``landmark``; ``relation_request`` phrases it as
"room across from the nurse's station", the form the navigation resolver parses back with
``parse_relation_request`` (and a user may type in the text console).
"""

from __future__ import annotations

import re

__all__ = ["RELATION_WORDS", "relation_request", "parse_relation_request"]

#: How each ``relation`` slot value of the navigation grammar is said in a request.
RELATION_WORDS = {
    "across": "across from",
    "next_to": "next to",
    "near": "near",
    "past": "past",
    "behind": "behind",
}

_PATTERN = re.compile(
    r"^(?:the\s+)?(?:room|place|one|area)\s+("
    + "|".join(sorted(RELATION_WORDS.values(), key=len, reverse=True))
    + r")\s+(?:(?:a|an|the|my)\s+)?(.+)$"
)


def relation_request(relation: str, landmark: str) -> str:
    """("across", "nurse's station") → "room across from the nurse's station". Raises
    ValueError for a relation the navigation grammar does not have."""
    if relation not in RELATION_WORDS:
        raise ValueError(
            f"unknown relation {relation!r} in a navigation request "
            f"(known: {', '.join(RELATION_WORDS)})"
        )
    return f"room {RELATION_WORDS[relation]} the {landmark.strip()}"


def parse_relation_request(text: str) -> tuple[str, str] | None:
    """(relation, landmark) of a normalized (lower-case) relation request, else None."""
    m = _PATTERN.match(text.strip())
    if m is None:
        return None
    rel = next(k for k, v in RELATION_WORDS.items() if v == m.group(1))
    return rel, m.group(2).strip()
