"""Request → destination: labels, objects, synonyms, region types and activities.

``DestinationResolver.resolve(text, maps, pose, floor)`` turns what the user asked for (the
grammar's ``label`` slot, or a whole phrase such as "I want to watch television") into
candidate (Region, SemanticMap) pairs, best first:

1. a region label or a tagged object ("the kitchen", "the microwave": the region where the
   object was tagged), through the synonym groups of ``destinations.toml``;
2. a region type or category ("a bathroom": the nearest region whose label or type is in
   the category);
3. an activity ("watch television"): the activity's objects/places in order, the first that
   exists on some floor;
4. a relation to a landmark ("the room across from the nurse's station", built from the
   grammar's ``relation`` and ``landmark`` slots by ``relation_request``): every region of the
   landmark's floor is scored by the grounding's relation model (seed 000 Eq. 2,
   ``plugins.grounding.grounding.relation_to_landmark``: the landmark's distribution over the
   regions from their labels and objects, the relation's likelihood in the landmark's frame
   as seen from the chair, hallways along their principal axis); the most likely region that
   is neither the landmark nor a corridor is the destination when its likelihood is at least
   ``RELATION_MIN``. An unnamed region gets the request as its label ("the room across from
   the nurse's station"), which the dialog repeats and announces on arrival.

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
from dataclasses import dataclass, field, replace
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np
from scipy import ndimage

from ...grammars.requests import parse_relation_request, relation_request
from ...robot.messages import Pose2D
from ...robot.semantic_map import Region, SemanticMap
from .. import hookimpl
from ..grounding.relations import Axis, RelationParams, landmark_frame, relation_likelihood, sigmoid

__all__ = [
    "DestinationsError",
    "DestinationResolver",
    "load_destinations",
    "normalize",
    "RELATION_MIN",
]

#: A relation request resolves only to a region at least this likely to stand in the relation.
RELATION_MIN = 0.5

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

    def __init__(
        self, destinations: Destinations | None = None, relations: RelationParams | None = None
    ) -> None:
        self.d = destinations or load_destinations()
        self.relation_params = relations or RelationParams()

    @classmethod
    def from_config(cls, config: dict[str, Any] | None) -> DestinationResolver:
        nav = (config or {}).get("navigation", {})
        rel = RelationParams.from_config((config or {}).get("grounding", {}))
        return cls(load_destinations(nav.get("destinations_file") or None), rel)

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

    def by_relation(
        self, relation: str, landmark: str, smap: SemanticMap, pose: Pose2D | None
    ) -> list[tuple[Region, float]]:
        """Regions of ``smap`` standing in ``relation`` (a key of
        ``grammars.requests.RELATION_WORDS``) to the place or object ``landmark``, with their
        likelihoods, best first; [] when the landmark is not on this floor. Corridors and the
        landmark's own regions are not candidates.

        Each region is represented by where it was named (its goal, which segmentation puts
        at the tags) or, unnamed, by its centroid; the landmark by the mean of its regions'
        points. The models are the grounding's (``plugins.grounding.relations``, seed 000
        Eq. 2) in the landmark's frame as seen from ``pose`` (the chair, map frame; without
        one, the landmark seen along +x), with the axis of the corridor nearest the landmark
        as "the hall":

        - across: the grounding's "across" about the hall's axis (3–14 m, offset mostly
          perpendicular to it), on the other side of the hall's axis;
        - next_to: beside it along the hall: offset mostly parallel to the hall's axis
          (|cos| > 0.7, soft) within ``across_max``; without a corridor, from the gap (m)
          between the regions' cells, σ((1.0 − gap) / 0.3): either side of one wall or door;
        - near: the nearest rooms, σ((2 × near_distance − d) / region_width) (a resident asking
          for "the room near the chapel" means the closest one, even 8–10 m away);
        - past, behind: the grounding's models.

        Among candidates within 0.1 of the best likelihood the nearest to the landmark comes
        first (of the rooms across the hall, the one facing it; next to it, the adjacent
        one)."""
        names = self.d.names_for(landmark)
        key = next((n for n in names if smap.find(n)), None)
        if key is None or not smap.regions:
            return []
        regions = smap.regions
        land = {r.id for r in smap.find(key)}
        rep = np.array(
            [r.goal if (r.label and r.goal) else r.centroid for r in regions], dtype=float
        )
        is_land = np.array([r.id in land for r in regions])
        lm = rep[is_land].mean(axis=0)
        view = pose or Pose2D(float(lm[0]) - 1.0, float(lm[1]), 0.0)
        ref = landmark_frame(view, (float(lm[0]), float(lm[1])))
        hall = self._hall_axis(smap, lm)
        params = self.relation_params
        if relation == "next_to" and hall is not None:
            u = np.asarray(hall.direction)
            off = rep - lm
            d = np.maximum(np.hypot(off[:, 0], off[:, 1]), 1e-9)
            cos = np.abs(off @ u) / d
            lik = sigmoid((cos - 0.7) / 0.1) * sigmoid((params.across_max - d) / 1.0)
        elif relation == "next_to":  # no hall: rooms either side of one wall or door
            mask = np.isin(smap.labels, list(land))
            dist = ndimage.distance_transform_edt(~mask) * smap.grid.resolution
            ids = [r.id for r in regions]
            gap = np.asarray(ndimage.minimum(dist, smap.labels, index=ids), dtype=float)
            lik = sigmoid((1.0 - gap) / 0.3)
        elif relation == "near":  # the nearest rooms: within twice the grounding's "near"
            d = np.hypot(*(rep - lm).T)
            lik = sigmoid((2.0 * params.near_distance - d) / params.region_width)
        else:
            if relation in ("away", "next_to"):
                params = replace(params, distance_width=params.region_width)
            lik = relation_likelihood(relation, rep, ref, params, axis=hall, viewer=view)
            if relation == "across" and hall is not None:
                # on the other side of the hall: the hall's axis lies between them
                u = np.asarray(hall.direction)
                n = np.array([-u[1], u[0]])
                side_l = float((lm - np.asarray(hall.origin)) @ n)
                side_c = (rep - np.asarray(hall.origin)) @ n
                lik = lik * sigmoid(-np.sign(side_l) * side_c / 0.5)
        ok = ~is_land & np.array([r.type != "corridor" for r in regions]) & (lik > 1e-6)
        if not ok.any():
            return []
        d = np.hypot(*(rep - lm).T)
        best = float(lik[ok].max())
        top = ok & (lik >= best - 0.1)
        order = sorted(np.flatnonzero(ok), key=lambda k: (not top[k], d[k] if top[k] else -lik[k]))
        return [(regions[k], float(lik[k])) for k in order]

    @staticmethod
    def _hall_axis(smap: SemanticMap, point: np.ndarray) -> Axis | None:
        """The principal axis of the corridor region whose cells come nearest ``point``
        (m, map frame); None when the map has no corridor."""
        best, best_d = None, math.inf
        for r in smap.regions:
            if r.type != "corridor":
                continue
            rr, cc = np.nonzero(smap.labels == r.id)
            if rr.size < 3:
                continue
            xy = smap.grid.cell_to_world(np.column_stack([rr, cc]))
            dmin = float(np.min(np.hypot(*(xy - point).T)))
            if dmin < best_d:
                best, best_d = xy, dmin
        return None if best is None else Axis.from_points(best)

    def _resolve_relation(
        self,
        relation: str,
        landmark: str,
        maps: list[SemanticMap],
        pose: Pose2D | None,
        floor: str | None,
    ) -> list[tuple[Region, SemanticMap]]:
        out = []
        for smap in sorted(maps, key=lambda m: 0 if m.floor == floor else 1):
            ranked = self.by_relation(
                relation, landmark, smap, pose if smap.floor == floor else None
            )
            if not ranked or ranked[0][1] < RELATION_MIN:
                continue
            region = ranked[0][0]
            if not region.label:
                region = replace(region, label=relation_request(relation, landmark))
            out.append((region, smap))
        return out

    def resolve(
        self,
        text: str,
        maps: list[SemanticMap],
        pose: Pose2D | None = None,
        floor: str | None = None,
    ) -> list[tuple[Region, SemanticMap]]:
        """Candidates for ``text`` (best first; one per floor, current floor first)."""
        rel = parse_relation_request(normalize(text))
        if rel is not None:
            return self._resolve_relation(rel[0], rel[1], maps, pose, floor)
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
