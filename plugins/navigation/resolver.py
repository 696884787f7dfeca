"""Request → destination: labels, objects, synonyms, region types and activities.

``DestinationResolver.resolve(text, maps, pose, floor)`` turns what the user asked for (the
grammar's ``label`` slot, or a whole phrase such as "I want to watch television") into
candidate (Region, SemanticMap) pairs, best first:

1. a region label or a tagged object ("the kitchen", "the microwave": the region where the
   object was tagged), through the synonym groups of ``destinations.toml``;
2. a region type or category ("a bathroom": the nearest region whose label or type is in
   the category);
3. an activity ("watch television"): the activity's objects/places in order, the first that
   exists on some floor.

On the current floor the nearest match (Euclidean to the chair) comes first; one candidate is
kept per floor, so a label on two floors gives two candidates and the dialog asks which.
The mapping file is TOML (see ``destinations.toml`` for the format); a user file given by
``[navigation] destinations_file`` is merged over the built-in one. Bad files raise
``DestinationsError`` naming the file and the key.
"""

from __future__ import annotations

import math
import re
import tomllib
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any

from ...robot.messages import Pose2D
from ...robot.semantic_map import Region, SemanticMap
from .. import hookimpl

__all__ = ["DestinationsError", "DestinationResolver", "load_destinations", "normalize"]

_ARTICLES = re.compile(r"^(?:a|an|the|my|some)\s+")
_PREFIXES = re.compile(
    r"^(?:(?:wheelchair[, ]*)?(?:please\s+)?(?:take me to|go to|drive to|bring me to|"
    r"i want to go to|i would like to go to|i'd like to go to|i want to|i would like to|"
    r"i'd like to|i need to|let's go to|let me)\s+)"
)


class DestinationsError(ValueError):
    """A destinations mapping file is malformed (message names the file and key)."""


def normalize(text: str) -> str:
    """Lower case, punctuation other than apostrophes removed, request words and articles
    stripped: "Wheelchair, take me to the TV room!" → "tv room"."""
    t = text.strip().lower()
    t = re.sub(r"[^\w' ]+", " ", t)
    t = re.sub(r"\s+", " ", t).strip()
    t = _PREFIXES.sub("", t)
    t = _ARTICLES.sub("", t)
    return t.strip()


@dataclass
class Destinations:
    """The mapping tables (all keys and names normalized)."""

    synonyms: list[set[str]] = field(default_factory=list)
    types: dict[str, list[str]] = field(default_factory=dict)
    activities: dict[str, list[str]] = field(default_factory=dict)

    def names_for(self, label: str) -> list[str]:
        """``label`` and its synonyms (``label`` first)."""
        out = [label]
        for group in self.synonyms:
            if label in group:
                out += sorted(group - {label})
        return out


def _table(doc: dict, key: str, where: str) -> dict[str, list[str]]:
    t = doc.get(key, {})
    if not isinstance(t, dict):
        raise DestinationsError(f"{where}: [{key}] must be a table")
    out = {}
    for k, v in t.items():
        if not (isinstance(v, list) and all(isinstance(x, str) for x in v)):
            raise DestinationsError(f"{where}: {key}.{k} must be a list of strings")
        out[normalize(k) if key == "activities" else k] = [normalize(x) for x in v]
    return out


def _parse(text: str, where: str, into: Destinations) -> None:
    try:
        doc = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise DestinationsError(f"{where}: not valid TOML: {exc}") from exc
    unknown = set(doc) - {"synonyms", "types", "activities"}
    if unknown:
        raise DestinationsError(f"{where}: unknown tables {sorted(unknown)}")
    for _k, names in _table(doc, "synonyms", where).items():
        into.synonyms.append(set(names))
    into.types.update(_table(doc, "types", where))
    into.activities.update(_table(doc, "activities", where))


def load_destinations(user_file: str | Path | None = None) -> Destinations:
    """The built-in mapping, with ``user_file`` (if any) merged over it."""
    d = Destinations()
    text = resources.files(__package__).joinpath("destinations.toml").read_text("utf-8")
    _parse(text, "destinations.toml", d)
    if user_file:
        path = Path(user_file)
        try:
            user = path.read_text(encoding="utf-8")
        except OSError as exc:
            raise DestinationsError(f"{path}: cannot read: {exc.strerror}") from exc
        _parse(user, str(path), d)
    return d


class DestinationResolver:
    """See the module docstring."""

    def __init__(self, destinations: Destinations | None = None) -> None:
        self.d = destinations or load_destinations()

    @classmethod
    def from_config(cls, config: dict[str, Any] | None) -> DestinationResolver:
        nav = (config or {}).get("navigation", {})
        return cls(load_destinations(nav.get("destinations_file") or None))

    def _by_name(self, name: str, smap: SemanticMap) -> list[Region]:
        hits: list[Region] = []
        for n in self.d.names_for(name):
            for r in smap.find(n):
                if r not in hits:
                    hits.append(r)
        return hits

    def _by_type(self, name: str, smap: SemanticMap) -> list[Region]:
        cats = self.d.types.get(name) or self.d.types.get(name.rstrip("s"))
        if not cats:
            return []
        return [r for r in smap.regions if r.label.lower() in cats or r.type.lower() in cats]

    def matches(self, text: str, smap: SemanticMap) -> tuple[list[Region], str]:
        """Regions of one floor for ``text`` and how they were found ("label", "type",
        "activity", or "" when nothing matched)."""
        key = normalize(text)
        if not key:
            return [], ""
        hits = self._by_name(key, smap)
        if hits:
            return hits, "label"
        hits = self._by_type(key, smap)
        if hits:
            return hits, "type"
        for act, targets in self.d.activities.items():
            if key == act or key.startswith(act + " ") or key.endswith(" " + act):
                for target in targets:
                    hits = self._by_name(target, smap) or self._by_type(target, smap)
                    if hits:
                        return hits, "activity"
        return [], ""

    def resolve(
        self,
        text: str,
        maps: list[SemanticMap],
        pose: Pose2D | None = None,
        floor: str | None = None,
    ) -> list[tuple[Region, SemanticMap]]:
        """Candidates for ``text`` (best first; one per floor, current floor first)."""
        out: list[tuple[Region, SemanticMap]] = []
        for smap in maps:
            regions, _how = self.matches(text, smap)
            if not regions:
                continue
            if pose is not None and smap.floor == floor:
                regions = sorted(
                    regions,
                    key=lambda r: math.hypot(
                        (r.goal or r.centroid)[0] - pose.x, (r.goal or r.centroid)[1] - pose.y
                    ),
                )
            out.append((regions[0], smap))
        out.sort(key=lambda rm: 0 if rm[1].floor == floor else 1)
        return out


class DestinationsPlugin:
    """The ``tourguide.destinations`` plug-in: answers ``tourguide_navigation_resolve`` with
    a DestinationResolver (kept apart from driving, so the text body resolves requests the
    same way as the simulated or real chair)."""

    def __init__(self, config: dict[str, Any]) -> None:
        self.resolver = DestinationResolver.from_config(config)

    @hookimpl
    def tourguide_navigation_resolve(
        self, request: str, semantic_maps: list[SemanticMap], pose: Pose2D | None, floor: str
    ) -> list[tuple[Region, SemanticMap]]:
        return self.resolver.resolve(request, semantic_maps, pose, floor)


def make_plugin(config: dict[str, Any]) -> DestinationsPlugin:
    return DestinationsPlugin(config)
