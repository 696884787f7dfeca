"""The grounding plug-in: semantic graph from the frames, descriptions, answers, groundings.

Hooks: ``tourguide_session_start`` (read ``[grounding]``, take the session's generator),
``tourguide_frame_processed`` (a node every ``node_spacing`` m with the scans' range
profile), ``tourguide_event_raised`` (TAG_RECORDED place labels become egocentric language
observations on the nearest node), ``tourguide_grounding_describe`` and
``tourguide_grounding_distribution``. The question plug-in reads the same state through
``grounding_for(body)`` (the plug-ins of one session share its body).

Groundings are computed per particle and cached by the particle's version: they are
re-evaluated whenever the particle's regions change (a split, a merge, a resampling, moved
nodes), a tag arrives or an answer is integrated. A description whose landmark or figure
has no candidate region yet stays pending (``None``) until one appears.
"""

from __future__ import annotations

import math
import weakref
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ...robot.messages import Event, EventKind, LaserScan, Pose2D, SpatialDescription
from ..manager import hookimpl
from .grounding import (
    ANSWER_CALIBRATION,
    Answer,
    AnswerModel,
    RegionSet,
    entropy,
    ground_evidence,
    joint_exclusion,
    mapped_probability,
    relation_grounding,
    relation_to_landmark,
    reliability_mixture,
)
from .relations import RelationParams
from .scene import PROFILE_BINS, passage_width, profile_from_points
from .semantic_graph import GraphParams, Particle, SemanticGraph

__all__ = ["Description", "GroundingPlugin", "make_plugin", "grounding_for", "profile_from_scans"]

#: id(body) -> the grounding plug-in (weakly) of the session driving that body. Keyed by id
#: because bodies need not be hashable (SimBody is a dataclass); ``grounding_for`` checks the
#: plug-in still holds that very body, so a recycled id cannot match.
_BY_BODY: dict[int, weakref.ref] = {}

#: A node is behind a doorway once it is this far (m) from the doorway's narrowest point.
DOOR_CLEAR = 0.5


def grounding_for(body: Any) -> GroundingPlugin | None:
    """The grounding plug-in of the session whose body is ``body`` (None if none started)."""
    ref = _BY_BODY.get(id(body))
    plugin = ref() if ref is not None else None
    if plugin is None or plugin._body is not body:
        return None
    return plugin


@dataclass
class Description:
    """A recorded description: its ``id``, the clause, the answers to questions about it,
    how many questions were asked about it and when the last was (s)."""

    id: int
    sdc: SpatialDescription
    answers: list[Answer] = field(default_factory=list)
    asked: int = 0
    last_asked: float | None = None

    @property
    def pose(self) -> Pose2D:
        return self.sdc.pose or Pose2D()


def profile_from_scans(pose: Pose2D, scans: tuple[LaserScan, ...], max_range: float) -> np.ndarray:
    """The range profile (map-frame bearings) around the chair at ``pose`` from its scans."""
    pts = [s.points_robot() for s in scans]
    if not pts:
        return np.full(PROFILE_BINS, max_range)
    robot = np.vstack(pts)
    c, s = math.cos(pose.theta), math.sin(pose.theta)
    rel = robot @ np.array([[c, s], [-s, c]])  # rotate robot-frame points to map axes
    return profile_from_points(rel, max_range)


class GroundingPlugin:
    """Semantic graph + SDC grounding (see the module docstring)."""

    def __init__(self, config: dict[str, Any], classify=None):
        section = dict(config.get("grounding", {}))
        self.section = section
        self.enabled = bool(section.get("enabled", True))
        self.graph_params = GraphParams.from_config(section)
        self.relation_params = RelationParams.from_config(section)
        self.answer_model = AnswerModel(
            float(section.get("answer_error_rate", 0.0)),
            float(section.get("answer_invalid_rate", 0.05)),
            dict(ANSWER_CALIBRATION) if section.get("answer_calibration", False) else {},
        )
        #: the guide-reliability mixture (``grounding.reliability_mixture``): the guide errs
        #: at ``answer_error_rate`` or, with prior ``answer_error_alt_prior``, at
        #: ``answer_error_alt``; 0 = off (one known error rate)
        self.error_alt = float(section.get("answer_error_alt", 0.15))
        self.error_alt_prior = float(section.get("answer_error_alt_prior", 0.0))
        if not 0.0 <= self.error_alt_prior < 1.0:
            raise ValueError(
                f"[grounding] answer_error_alt_prior: in [0, 1) (got {self.error_alt_prior!r})"
            )
        if not 0.0 <= self.error_alt < 0.5:
            raise ValueError(f"[grounding] answer_error_alt: in [0, 0.5) (got {self.error_alt!r})")
        self._factors: dict[int, tuple[RegionSet, tuple, dict[int, np.ndarray], np.ndarray]] = {}
        self.max_range = float(section.get("max_range", 30.0))
        self.label_prior = float(section.get("label_prior", 0.1))
        self.exclusion = float(section.get("exclusion", 0.9))
        self._classify = classify
        self.rng = np.random.default_rng(int(config.get("loop", {}).get("seed", 0)))
        self.graph: SemanticGraph | None = None
        self._body: Any = None
        self.descriptions: dict[int, Description] = {}
        self._next_id = 1
        self._cache: dict[int, tuple[Particle, tuple, RegionSet, dict[int, np.ndarray | None]]] = {}
        self._evidence: dict[int, dict[int, float]] = {}
        self._liks: dict[int, dict[int, np.ndarray]] = {}
        self.unmapped_evidence = float(section.get("unmapped_evidence", 0.5))
        self.pending_tags: list[tuple[str, float | None, float | None]] = []
        self.timings: list[float] = []
        #: the narrowest free width across the chair's travel since the last node (m), and
        #: where the last doorway not yet behind a node was (map frame, m)
        self.min_width = math.inf
        self._door_at: tuple[float, float, float] | None = None

    # ------------------------------------------------------------------ set-up
    def _ensure_graph(self) -> SemanticGraph:
        if self.graph is None:
            classify = self._classify
            if classify is None:
                from .scene import default_classifier

                classify = default_classifier().predict_proba
            self.graph = SemanticGraph(self.graph_params, classify, self.rng)
        return self.graph

    @hookimpl
    def tourguide_session_start(self, config, clock, rng, body) -> None:
        self.rng = rng
        if self.graph is not None:
            self.graph.rng = rng
        self._body = body
        for key in [k for k, r in _BY_BODY.items() if r() is None]:
            del _BY_BODY[key]
        _BY_BODY[id(body)] = weakref.ref(self)

    # ------------------------------------------------------------------ observations
    def observe(self, time: float, pose: Pose2D, scans: tuple[LaserScan, ...]) -> bool:
        """One pose (map frame) and its scans; adds a node every ``node_spacing`` m.
        Every call also measures the free width across the chair's travel from the scans
        (``observe_width``), so doorways passed between nodes are seen.
        Returns True when a node was added."""
        if not self.enabled:
            return False
        pts = [s.points_robot() for s in scans]
        if pts:
            self.observe_width(passage_width(np.vstack(pts)), pose.x, pose.y, pose.theta)
        graph = self._ensure_graph()
        last = graph._last_xy
        if (
            last is not None
            and math.hypot(pose.x - last[0], pose.y - last[1]) < graph.params.node_spacing
        ):
            return False
        return self.observe_profile(time, pose, profile_from_scans(pose, scans, self.max_range))

    def observe_width(self, width: float, x: float, y: float, theta: float = 0.0) -> None:
        """The free width (m) across the chair's travel at map point (x, y) (m;
        ``scene.passage_width``). Below ``door_width`` it is a doorway: the first node at
        least ``DOOR_CLEAR`` m (0.5) beyond the narrowest point is marked as behind it (a node
        standing in the door frame would otherwise be cut off with the room it leaves)."""
        if width < self.min_width:
            self.min_width = float(width)
            if width < self.graph_params.door_width:
                self._door_at = (float(x), float(y), float(theta))

    def observe_profile(self, time: float, pose: Pose2D, profile: np.ndarray) -> bool:
        """Like ``observe`` with the node's range profile already computed."""
        import time as _t

        graph = self._ensure_graph()
        t0 = _t.perf_counter()
        door = self._door_at is not None and (
            math.hypot(pose.x - self._door_at[0], pose.y - self._door_at[1]) >= DOOR_CLEAR
        )
        node = graph.maybe_add_node(
            time, pose, profile, door=door, door_xy=self._door_at if door else None
        )
        if node is not None:
            self.min_width = math.inf
            if door:
                self._door_at = None
            while self.pending_tags:
                self.add_tag(*self.pending_tags.pop(0))
            self.timings.append(_t.perf_counter() - t0)
        return node is not None

    @hookimpl
    def tourguide_frame_processed(self, frame, tracking, slam) -> None:
        pose = slam.pose if slam is not None else frame.odometry.pose
        scans = tuple((tracking.scans_without_guide if tracking is not None else ()) or frame.scans)
        if not scans:
            return  # a body without lidars (text console, transcripts): no semantic graph
        self.observe(frame.time, pose, scans)

    def add_tag(self, label: str, x: float | None = None, y: float | None = None) -> None:
        """An egocentric label at map point (x, y) (default: the chair's newest node)."""
        graph = self._ensure_graph()
        if graph.add_tag(label, x, y) is None:
            self.pending_tags.append((label, x, y))

    @hookimpl
    def tourguide_event_raised(self, event: Event) -> None:
        if event.kind != EventKind.TAG_RECORDED or event.data.get("kind", "place") != "place":
            return
        pose = event.data.get("pose")
        if pose is not None:
            self.add_tag(event.message, float(pose[0]), float(pose[1]))
        else:
            self.add_tag(event.message)

    # ------------------------------------------------------------------ descriptions
    def describe(self, description: SpatialDescription) -> int:
        did = self._next_id
        self._next_id += 1
        self.descriptions[did] = Description(did, description)
        return did

    @hookimpl
    def tourguide_grounding_describe(self, description: SpatialDescription) -> int | None:
        return self.describe(description) if self.enabled else None

    def add_answer(self, description_id: int, answer: Answer, time: float) -> None:
        """Integrate a question's answer into a description's grounding (Eq. 9)."""
        d = self.descriptions[description_id]
        d.answers.append(answer)

    # ------------------------------------------------------------------ groundings
    def particle_groundings(self, p: Particle) -> tuple[RegionSet, dict[int, np.ndarray | None]]:
        """The regions of particle ``p`` and each description's distribution over them
        (None: pending), recomputed only when something they depend on changed."""
        graph = self._ensure_graph()
        key = (
            p.version,
            len(graph.nodes),
            tuple((d.id, len(d.answers)) for d in self.descriptions.values()),
        )
        hit = self._cache.get(id(p))
        if hit is not None and hit[0] is p and hit[1] == key:
            return hit[2], hit[3]
        regions = graph.region_set(p)
        out: dict[int, np.ndarray | None] = {}
        for d in self.descriptions.values():
            out[d.id] = self._ground(regions, d)
        # the semantic layer: a grounded figure lends its label to the regions (landmarks of
        # other descriptions use it), then ground again once with those labels
        regions.described = [dict() for _ in range(len(regions))]
        for d in self.descriptions.values():
            dist = out[d.id]
            if dist is not None:
                for k, m in enumerate(dist):
                    regions.described[k][d.sdc.figure] = regions.described[k].get(
                        d.sdc.figure, 0.0
                    ) + float(m)
        evidence: dict[int, float] = {}
        liks: dict[int, np.ndarray] = {}
        for d in self.descriptions.values():
            lik = self._evidence_of(regions, d)
            if lik is not None:
                liks[d.id] = lik
                evidence[d.id] = float(lik.sum())
        # descriptions of one figure are observations of one place (fifth pass; they were
        # grounded apart, so an answer about "the lounge is behind you" did not move "the
        # lounge is down the hallway"): their normalized likelihoods multiply
        figure_of = {i: self.descriptions[i].sdc.figure for i in liks}
        members: dict[str, list[int]] = {}
        for i in liks:
            members.setdefault(figure_of[i], []).append(i)
        for ids_f in members.values():
            if len(ids_f) < 2:
                continue
            both = np.ones(len(regions))
            for i in ids_f:
                both = both * liks[i] / float(liks[i].sum())
            if float(both.sum()) > 1e-300:
                for i in ids_f:
                    liks[i] = both
        # one region holds one named place: the joint over the figures (exact)
        reps = [ids_f[0] for ids_f in members.values()]
        marg = joint_exclusion([liks[i] for i in reps], list(members), self.exclusion)
        out = {d.id: None for d in self.descriptions.values()}
        for (_fig, ids_f), m in zip(members.items(), marg, strict=True):
            for i in ids_f:
                out[i] = m
        # the final semantic layer (region_labels) from the joint marginals
        regions.described = [dict() for _ in range(len(regions))]
        for d in self.descriptions.values():
            dist = out[d.id]
            if dist is not None:
                for k, m in enumerate(dist):
                    lab = d.sdc.figure
                    regions.described[k][lab] = regions.described[k].get(lab, 0.0) + float(m)
        self._cache[id(p)] = (p, key, regions, out)
        self._evidence[id(p)] = evidence
        self._liks[id(p)] = liks
        if len(self._cache) > 4 * len(graph.particles):
            live = {id(q) for q in graph.particles}
            self._cache = {k: v for k, v in self._cache.items() if k in live}
            self._evidence = {k: v for k, v in self._evidence.items() if k in live}
            self._liks = {k: v for k, v in self._liks.items() if k in live}
        return regions, out

    def particle_likelihoods(self, p: Particle) -> dict[int, np.ndarray]:
        """Per grounded description of particle ``p`` its unnormalized likelihood over the
        regions (Eq. 2 × compatibility × answers) before the joint "one place per region":
        the input of ``grounding.joint_exclusion`` / ``joint_conditionals``. Descriptions of
        one figure share one likelihood (the product of theirs, normalized each): pass one
        of them per figure to the joint."""
        self.particle_groundings(p)
        return self._liks.get(id(p), {})

    def answer_likelihoods(
        self, regions: RegionSet, answers: list[Answer]
    ) -> list[tuple[Answer, np.ndarray]]:
        """p(z | a, R_i) for each stored answer, from the current geometry (Eq. 9)."""
        out = []
        for a in answers:
            r, ok = relation_to_landmark(
                regions, a.relation, a.landmark, a.pose, self.relation_params
            )
            if not ok:
                continue
            out.append((a, self.answer_model.likelihood(a.answer, r, a.relation, a.landmark)))
        return out

    def answer_factors(self, regions: RegionSet) -> tuple[dict[int, np.ndarray], np.ndarray]:
        """With the guide-reliability mixture on (``answer_error_alt_prior`` > 0): per
        description with answers, the factor its answers multiply into its grounding (Eq. 9
        marginalized over the guide's error rate, ``grounding.reliability_mixture``), and the
        posterior over the error rates (``answer_error_rate``, ``answer_error_alt``) given
        every answer of the tour. Cached per ``regions`` and answer count."""
        key = tuple((d.id, len(d.answers)) for d in self.descriptions.values())
        hit = self._factors.get(id(regions))
        if hit is not None and hit[0] is regions and hit[1] == key:
            return hit[2], hit[3]
        rates = (self.answer_model.error_rate, self.error_alt)
        weights = np.array([1.0 - self.error_alt_prior, self.error_alt_prior])
        priors: dict[int, np.ndarray] = {}
        products: dict[int, list[np.ndarray]] = {}
        model = self.answer_model
        for d in self.descriptions.values():
            if not d.answers:
                continue
            s = d.sdc
            lik = ground_evidence(
                regions, s.figure, s.relation, s.landmark, d.pose, self.relation_params,
                None, self.label_prior,
            )  # fmt: skip
            if lik is None or float(lik.sum()) <= 1e-12:
                continue
            prods = [np.ones(len(regions)) for _ in rates]
            for a in d.answers:
                r, ok = relation_to_landmark(
                    regions, a.relation, a.landmark, a.pose, self.relation_params
                )
                if not ok:
                    continue
                for k, e in enumerate(rates):
                    prods[k] = prods[k] * model.likelihood_at(
                        a.answer, r, e, a.relation, a.landmark
                    )
            priors[d.id] = lik / float(lik.sum())
            products[d.id] = prods
        factors, post = reliability_mixture(priors, products, weights)
        if len(self._factors) > 8 * max(1, len(self.graph.particles) if self.graph else 1):
            self._factors.clear()
        self._factors[id(regions)] = (regions, key, factors, post)
        return factors, post

    def error_rate_now(self, regions: RegionSet) -> float:
        """The guide's expected error rate given every answer so far (the mixture's posterior
        mean; ``answer_error_rate`` when the mixture is off): the rate a new question's
        answers are valued with (``qmdp.answer_likelihood_matrix``)."""
        if self.error_alt_prior <= 0:
            return self.answer_model.error_rate
        _, post = self.answer_factors(regions)
        return float(post[0] * self.answer_model.error_rate + post[1] * self.error_alt)

    def _answers_of(self, regions: RegionSet, d: Description) -> list[tuple[Answer, np.ndarray]]:
        """The answers' Eq. 9 factors of description ``d`` over ``regions``: one per answer
        with one known error rate, or the reliability mixture's single factor."""
        if self.error_alt_prior <= 0 or not d.answers:
            return self.answer_likelihoods(regions, d.answers)
        factors, _ = self.answer_factors(regions)
        f = factors.get(d.id)
        return [] if f is None else [(d.answers[-1], f)]

    def relation_distribution(
        self, regions: RegionSet, description_id: int, with_answers: bool = True
    ) -> np.ndarray | None:
        """Seed 000's γ_f of one description over ``regions`` (``grounding.
        relation_grounding``: Eqs. 2, 3 and, ``with_answers``, 9 — the relation model and
        the answers only, no compatibility factor, no joint): the distribution whose entropy
        seed 000's Table I reports. The plug-in's own grounding (``particle_groundings``)
        also weighs the regions' tags and types and the other descriptions. None: pending."""
        d = self.descriptions[description_id]
        s = d.sdc
        answers = self._answers_of(regions, d) if with_answers else None
        return relation_grounding(
            regions, s.relation, s.landmark, d.pose, self.relation_params, answers
        )

    def _ground(self, regions: RegionSet, d: Description) -> np.ndarray | None:
        """The description's normalized grounding on its own (no exclusion); None: pending."""
        lik = self._evidence_of(regions, d)
        return None if lik is None else lik / float(lik.sum())

    def _evidence_of(self, regions: RegionSet, d: Description) -> np.ndarray | None:
        """Eq. 2 × compatibility × answers (unnormalized); None while pending or all zero."""
        s = d.sdc
        lik = ground_evidence(
            regions,
            s.figure,
            s.relation,
            s.landmark,
            d.pose,
            self.relation_params,
            self._answers_of(regions, d),
            self.label_prior,
        )
        if lik is None or float(lik.sum()) <= 1e-12:
            return None
        return lik

    def mapped(self, p: Particle, description_id: int) -> float:
        """p(the description's figure is one of particle ``p``'s regions) against the
        *not yet mapped* hypothesis (``grounding.mapped_probability``, ``unmapped_evidence``);
        0 while the description is pending."""
        self.particle_groundings(p)
        ev = self._evidence.get(id(p), {}).get(description_id)
        if ev is None:
            return 0.0
        model = self.answer_model
        answers = self.descriptions[description_id].answers
        factor = float(
            np.prod([model.unmapped_likelihood(a.answer, a.relation, a.landmark) for a in answers])
        )
        return mapped_probability(ev, self.unmapped_evidence, 1, factor)

    def distribution(self, description_id: int) -> dict[int, float] | None:
        """The best particle's distribution of the description over region ids."""
        if description_id not in self.descriptions or self.graph is None:
            return None
        regions, out = self.particle_groundings(self.graph.best())
        dist = out.get(description_id)
        if dist is None:
            return None
        return {int(rid): float(pr) for rid, pr in zip(regions.ids, dist, strict=True)}

    @hookimpl
    def tourguide_grounding_distribution(self, description_id: int) -> dict[int, float] | None:
        return self.distribution(description_id)

    def entropy(self, description_id: int) -> float | None:
        dist = self.distribution(description_id)
        return None if dist is None else entropy(np.array(list(dist.values())))

    def region_labels(self, min_mass: float = 0.5) -> dict[int, str]:
        """The final semantic map's label of each region of the best particle: the label with
        the most evidence (tags count 1, a description its grounding mass) when that reaches
        ``min_mass``; else "hallway" when the region is classified a corridor; else ""."""
        if self.graph is None or not self.graph.nodes:
            return {}
        regions, _ = self.particle_groundings(self.graph.best())
        out = {}
        for k, rid in enumerate(regions.ids):
            ev = dict(regions.labels[k])
            for lab, m in (regions.described[k] if regions.described else {}).items():
                ev[lab] = ev.get(lab, 0.0) + m
            label = ""
            if ev:
                lab, m = max(ev.items(), key=lambda kv: kv[1])
                if m >= min_mass:
                    label = lab
            if not label and regions.type_prob("corridor")[k] > 0.5:
                label = "hallway"
            out[int(rid)] = label
        return out


def make_plugin(config: dict[str, Any]) -> GroundingPlugin:
    """The default grounding plug-in (``[grounding]`` of the configuration)."""
    return GroundingPlugin(config)
