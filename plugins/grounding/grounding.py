"""Grounding spatial description clauses over a set of regions (seed 000 §IV.B, Eqs. 1-3, 9).

A description "F is SR L" (figure F, spatial relation SR, landmark L) grounds to a
distribution over which region is F:

- Eq. 1, the landmark: p(γ_l = R_j) = p(φ^l_Rj = T) / Σ_j p(φ^l_Rj = T), where
  p(φ^l_Rj = T) is the probability that region R_j carries the label L (from the region's
  label distribution; for type words such as "hallway", its type distribution). Egocentric
  landmarks ("robot", "guide") are the chair's pose when the words were said.
- Eq. 2, the figure likelihood marginalized over landmarks:
  p(φ^f_Ri = T) = Σ_j p(φ^f_Ri = T | γ_l = R_j, SR) p(γ_l = R_j), with the relation models of
  ``relations.py``, times a compatibility factor: a region whose label (from tags) is
  already another place, or a hallway when F is not one, is unlikely to be F.
- Eq. 9, answers: each (question, answer) pair multiplies p(z | a, R_i) in.
- Eq. 3: normalize over the candidate regions.

Entropies are in nats (seed 000 Table I prints −H).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np

from ...robot.messages import Pose2D
from .relations import (
    Axis,
    RelationParams,
    adjacency_likelihood,
    landmark_frame,
    relation_likelihood,
)

__all__ = [
    "EGOCENTRIC",
    "CORRIDOR_WORDS",
    "RegionSet",
    "Answer",
    "AnswerModel",
    "ANSWER_CALIBRATION",
    "calibrate",
    "landmark_distribution",
    "relation_to_landmark",
    "reliability_mixture",
    "hallway_axis",
    "compatibility",
    "figure_likelihood",
    "ground",
    "ground_evidence",
    "relation_grounding",
    "mapped_probability",
    "joint_exclusion",
    "joint_conditionals",
    "entropy",
]

#: Landmark words that mean the chair (descriptions are in the robot's frame, seed 000 fn. 2).
EGOCENTRIC = {"robot", "guide", "me", "you", "us"}
#: Labels that are region types rather than names: they ground through the type distribution.
CORRIDOR_WORDS = {"hallway", "hall", "corridor"}
TYPE_WORDS = {"hallway": "corridor", "hall": "corridor", "corridor": "corridor"}


@dataclass
class RegionSet:
    """The regions of one semantic-graph sample, as the grounding sees them.

    ``ids`` (K ints), ``centroids`` (K×2 m, map frame), ``points`` (per region the node
    positions, n×2), ``labels`` (per region a dict label → evidence weight from *tags*),
    ``described`` (per region label → grounding mass from descriptions), ``types`` (K×T
    probabilities over ``type_names``).
    """

    ids: np.ndarray
    centroids: np.ndarray
    points: list[np.ndarray]
    labels: list[dict[str, float]]
    types: np.ndarray
    type_names: tuple[str, ...]
    described: list[dict[str, float]] = field(default_factory=list)
    _axes: dict[int, Axis] = field(default_factory=dict, repr=False)

    def __len__(self) -> int:
        return len(self.ids)

    def index(self, region_id: int) -> int:
        return int(np.flatnonzero(self.ids == region_id)[0])

    def axis(self, k: int) -> Axis:
        """The principal axis of region k's nodes (cached)."""
        if k not in self._axes:
            self._axes[k] = Axis.from_points(self.points[k])
        return self._axes[k]

    def containing(self, x: float, y: float, radius: float = 2.0) -> np.ndarray:
        """1 for the region holding the node nearest map point (x, y) (m) when it lies within
        ``radius`` m, else 0: which region "we are in" (the situated question "Are we in
        the F?", seed 000's abstract)."""
        out = np.zeros(len(self))
        best, best_d = -1, radius
        for k, pts in enumerate(self.points):
            if len(pts) == 0:
                continue
            d = float(np.min(np.hypot(pts[:, 0] - x, pts[:, 1] - y)))
            if d <= best_d:
                best, best_d = k, d
        if best >= 0:
            out[best] = 1.0
        return out

    def type_prob(self, type_name: str) -> np.ndarray:
        if type_name not in self.type_names or len(self) == 0:
            return np.zeros(len(self))
        return self.types[:, self.type_names.index(type_name)]

    def tag_label_prob(self, label: str, prior: float = 1.0) -> np.ndarray:
        """p(label(R) = ``label``) from tags: evidence / (total evidence + ``prior``)."""
        out = np.zeros(len(self))
        for k, ev in enumerate(self.labels):
            tot = sum(ev.values())
            if tot > 0:
                out[k] = ev.get(label, 0.0) / (tot + prior)
        return out

    def label_prob(self, label: str, prior: float = 1.0) -> np.ndarray:
        """p(label(R) = ``label``) from tags, descriptions and (for type words) types."""
        out = np.zeros(len(self))
        for k in range(len(self)):
            ev = dict(self.labels[k])
            if self.described:
                for lab, m in self.described[k].items():
                    ev[lab] = ev.get(lab, 0.0) + m
            tot = sum(ev.values())
            if tot > 0:
                out[k] = ev.get(label, 0.0) / (tot + prior)
        type_name = TYPE_WORDS.get(label)
        if type_name is not None:
            out = np.maximum(out, self.type_prob(type_name))
        return out


@dataclass(frozen=True)
class Answer:
    """A question and its answer: the ``relation``, the ``landmark`` ("robot" or a label),
    the chair's ``pose`` when asked (map frame) and the ``answer`` ("yes", "no", "invalid")."""

    relation: str
    landmark: str
    pose: Pose2D
    answer: str


#: Answer calibration (fitted by ``bench.fit_answer_calibration`` on the training floors
#: 300-305): per "relation|robot" or "relation|region" the (slope, intercept) of
#: p(the guide says the relation holds) = σ(slope · logit(r) + intercept), r the relation model
#: at the region, and the base rate of "yes" over all rooms (the answer likelihood of a place
#: not yet mapped, ``AnswerModel.unmapped_likelihood``). The guide judges from the rooms' true centroids, the model from the
#: regions' (means of the chair's nodes): e.g. "Is the F near the L?" between two rooms was
#: never true for the guide (0 of 2977 examples; adjacent rooms' centroids are 5-12 m apart)
#: while the model gave up to 0.7, so such questions were asked and wasted.
ANSWER_CALIBRATION: dict[str, tuple[float, float, float]] = {
    "near|robot": (2.08, -5.205, 0.14),
    "away|robot": (2.08, 5.205, 0.86),
    "front|robot": (0.353, 0.003, 0.197),
    "behind|robot": (0.449, -0.117, 0.408),
    "left|robot": (1.042, 0.343, 0.197),
    "right|robot": (0.884, 0.243, 0.198),
    "near|region": (0.0, -7.999, 0.0),
}


def calibrate(
    r: np.ndarray, relation: str, landmark: str, table: dict[str, tuple[float, ...]]
) -> np.ndarray:
    """The calibrated probability that the guide answers yes given the relation model's r
    (``ANSWER_CALIBRATION``); r unchanged for relations without an entry ("in")."""
    kind = "robot" if landmark in EGOCENTRIC else "region"
    ab = table.get(f"{relation}|{kind}")
    r = np.asarray(r, dtype=float)
    if ab is None:
        return r
    q = np.clip(r, 1e-4, 1 - 1e-4)
    return 0.5 * (1.0 + np.tanh(0.5 * (ab[0] * np.log(q / (1 - q)) + ab[1])))


@dataclass
class AnswerModel:
    """p(z | a, R) of Eq. 9: a guide answers "invalid" with probability ``invalid_rate`` and
    otherwise says the truth with probability 1 − ``error_rate``: p(yes | a, R) =
    (1 − ι)(ε + (1 − 2ε) r(R)) with r the relation model, calibrated (``calibrate``) when
    ``calibration`` has an entry for the question's relation and landmark kind.

    ε = 0 (the default since the seventh pass) is seed 000's model (§V.A.5: the answer and
    its question are an equivalent description, so p(yes | a, R) ∝ r(R) and p(no | a, R) ∝
    1 − r(R); ι cancels in Eq. 9). ε > 0 bounds one answer's effect on two regions to
    (1 − ε) / ε; it is the model's assumed unreliability, separate from how often a
    (simulated) guide actually errs."""

    error_rate: float = 0.0
    invalid_rate: float = 0.05
    calibration: dict[str, tuple[float, ...]] = field(default_factory=dict)

    def likelihood(
        self, answer: str, r: np.ndarray, relation: str | None = None, landmark: str = "robot"
    ) -> np.ndarray:
        if relation is not None and self.calibration:
            r = calibrate(r, relation, landmark, self.calibration)
        return self._likelihood(answer, r)

    def unmapped_likelihood(self, answer: str, relation: str, landmark: str) -> float:
        """p(z | a) for a place not yet mapped: the answer likelihood at the question's base
        rate of "yes" (``ANSWER_CALIBRATION``; 0.5 without an entry). "Are we in the F?" is
        answered from the region holding the chair, which is mapped: a place not yet mapped
        is not here, so its rate of "yes" is 0 (sixth pass; it was 0.5, and a "yes" in the
        described room left half the mass on "not yet mapped")."""
        if relation == "in":
            return float(self._likelihood(answer, np.array([0.0]))[0])
        kind = "robot" if landmark in EGOCENTRIC else "region"
        ab = self.calibration.get(f"{relation}|{kind}")
        rate = 0.5 if ab is None or len(ab) < 3 else float(ab[2])
        return float(self._likelihood(answer, np.array([rate]))[0])

    def likelihood_at(
        self, answer: str, r: np.ndarray, error_rate: float, relation: str | None = None,
        landmark: str = "robot",
    ) -> np.ndarray:  # fmt: skip
        """``likelihood`` with the guide's error rate ``error_rate`` instead of the model's
        (the guide-reliability mixture, ``reliability_mixture``)."""
        if relation is not None and self.calibration:
            r = calibrate(r, relation, landmark, self.calibration)
        return self._likelihood(answer, r, error_rate)

    def _likelihood(
        self, answer: str, r: np.ndarray, error_rate: float | None = None
    ) -> np.ndarray:
        e = self.error_rate if error_rate is None else float(error_rate)
        inv = self.invalid_rate
        if answer == "yes":
            return (1 - inv) * (e + (1 - 2 * e) * r)
        if answer == "no":
            return (1 - inv) * (e + (1 - 2 * e) * (1 - r))
        return np.full_like(np.asarray(r, dtype=float), inv)


def reliability_mixture(
    priors: dict[int, np.ndarray],
    products: dict[int, list[np.ndarray]],
    weights: np.ndarray,
) -> tuple[dict[int, np.ndarray], np.ndarray]:
    """The answers' factor of Eq. 9 when the guide's error rate is not known but one of a few
    values ε_k with prior ``weights`` (shared by every answer of the tour: one guide).

    ``priors``: per description d its grounding before answers over the K regions
    (normalized); ``products``: per description, per ε_k, Π_a p(z_a | a, R_i, ε_k) over
    the regions. With Z_{d,k} = Σ_i prior_d(i) products[d][k](i) = p(d's answers | ε_k),
    the posterior over ε_k given the *other* descriptions' answers is
    c_{d,k} ∝ weights_k Π_{e≠d} Z_{e,k}, and d's grounding given all answers is
    p(γ_d = i | A) ∝ prior_d(i) Σ_k c_{d,k} products[d][k](i) — exactly, since γ_d enters
    only d's own answers. Returns (per description the factor f_d = Σ_k c_{d,k}
    products[d][k], to multiply into the prior like one answer's likelihood; and the
    posterior over ε_k given all answers, p(ε_k | A) ∝ weights_k Π_d Z_{d,k})."""
    w = np.asarray(weights, dtype=float)
    logw = np.log(np.maximum(w, 1e-300))
    logz: dict[int, np.ndarray] = {}
    for d, prods in products.items():
        z = np.array([float(np.dot(priors[d], pk)) for pk in prods])
        logz[d] = np.log(np.maximum(z, 1e-300))
    total = logw + (sum(logz.values()) if logz else 0.0)
    live = w > 0  # a rate of prior 0 stays at 0 (not at the floor's 1e-300)
    post = np.exp(total - total.max()) * live
    post = post / post.sum()
    out: dict[int, np.ndarray] = {}
    for d, prods in products.items():
        lc = total - logz[d]
        c = np.exp(lc - lc.max()) * live
        c = c / c.sum()
        out[d] = sum(ck * pk for ck, pk in zip(c, prods, strict=True))
    return out, post


def landmark_distribution(regions: RegionSet, landmark: str) -> np.ndarray:
    """Eq. 1: p(γ_l = R_j) for every region (zeros when no region can be the landmark)."""
    phi = regions.label_prob(landmark)
    s = float(phi.sum())
    return phi / s if s > 0 else phi


def relation_to_landmark(
    regions: RegionSet,
    relation: str,
    landmark: str,
    pose: Pose2D,
    params: RelationParams,
    exclude_self: bool = True,
) -> tuple[np.ndarray, bool]:
    """Eq. 2 without the compatibility factor: for each region R_i the likelihood that the
    relation holds with the landmark, marginalized over the landmark's grounding.

    ``pose`` is the chair's pose when the words were said. Returns (likelihoods, grounded):
    ``grounded`` is False when the landmark has no candidate region yet (the description
    stays pending)."""
    n = len(regions)
    if n == 0:
        return np.zeros(0), False
    fig = regions.centroids
    if relation == "in":
        if landmark not in EGOCENTRIC:
            raise ValueError(f"relation 'in' needs the chair as landmark, got {landmark!r}")
        return regions.containing(pose.x, pose.y), True
    if landmark in EGOCENTRIC:
        return relation_likelihood(relation, fig, pose, params, viewer=pose), True
    p_l = landmark_distribution(regions, landmark)
    if p_l.sum() <= 0:
        return np.zeros(n), False
    if relation in ("next_to", "across"):
        hall = hallway_axis(regions)
        if hall is not None:
            out = np.zeros(n)
            for j in np.flatnonzero(p_l > 1e-3):
                r = adjacency_likelihood(relation, regions.points, int(j), hall, params)
                if exclude_self:
                    r[j] = 0.0
                out += p_l[j] * r
            return out, True
    if params.region_width != params.distance_width and relation in ("near", "away", "next_to"):
        params = replace(params, distance_width=params.region_width)
    if relation == "down" and landmark in CORRIDOR_WORDS:
        whole = _whole_hallway(regions, p_l)
        if whole is not None:
            axis, members = whole
            r = relation_likelihood(relation, fig, pose, params, axis=axis, viewer=pose)
            r[members] = 0.0
            return r, True
    out = np.zeros(n)
    for j in np.flatnonzero(p_l > 1e-3):
        cj = regions.centroids[j]
        axis = regions.axis(j) if relation in ("down", "across") else None
        if relation == "down":
            ref = pose
        else:
            ref = landmark_frame(pose, (cj[0], cj[1]))
        r = relation_likelihood(relation, fig, ref, params, axis=axis, viewer=pose)
        if exclude_self:
            r = r.copy()
            r[j] = 0.0
        out += p_l[j] * r
    return out, True


#: Fragments of one hallway are joined for "down the hallway" when the union of their nodes
#: lies within this lateral spread (m, standard deviation across the principal axis).
HALLWAY_STRAIGHT = 1.5


def _whole_hallway(regions: RegionSet, p_l: np.ndarray) -> tuple[Axis, np.ndarray] | None:
    """ "Down the hallway" when the hallway is split into several regions (segmentation
    splits a long hallway at lobbies and junctions): the regions that are likely the hallway
    (p ≥ 0.5 of the normalized landmark distribution's maximum) as one straight hallway —
    the principal axis and extent of all their nodes — when they are collinear (lateral
    spread ≤ ``HALLWAY_STRAIGHT``); None otherwise (an L-shaped hallway keeps per-region
    axes). Fifth pass: in the office the hallway was two regions ending 7 m before the
    lounge, and "the lounge is down the hallway" excluded the lounge."""
    members = np.flatnonzero(p_l >= 0.5 * float(p_l.max()))
    if len(members) < 2:
        return None
    pts = np.vstack([regions.points[j] for j in members])
    if len(pts) < 3:
        return None
    c = pts - pts.mean(axis=0)
    w = np.linalg.eigvalsh(np.cov(c.T))
    if math.sqrt(max(float(w[0]), 0.0)) > HALLWAY_STRAIGHT:
        return None
    return Axis.from_points(pts), members


def hallway_axis(regions: RegionSet) -> Axis | None:
    """The hallway's axis for "next to" / "across from" between regions: the whole straight
    hallway (``_whole_hallway`` over the hallway label's landmark distribution) or the most
    likely hallway region's own axis; None when no region is likely a hallway."""
    p_h = landmark_distribution(regions, "hallway")
    if len(p_h) == 0 or float(p_h.sum()) <= 0:
        return None
    whole = _whole_hallway(regions, p_h)
    if whole is not None:
        return whole[0]
    return regions.axis(int(np.argmax(p_h)))


def compatibility(
    regions: RegionSet,
    figure: str,
    label_prior: float = 0.1,
    others: list[np.ndarray] | None = None,
    exclusion: float = 0.0,
) -> np.ndarray:
    """How compatible each region is with being ``figure``, from what else is known of it.

    - Tags (a Dirichlet over the region's name with concentration ``label_prior``):
      (n_F + α) / (n + α) with n the tag count and n_F the tags naming the figure, so a
      region tagged once as another place keeps α / (1 + α) (0.09 for α = 0.1) and an
      untagged region 1.
    - Type: a corridor is unlikely to be a named room: × (1 − 0.9 p(corridor)) unless the
      figure is a hallway word.
    - Other descriptions (``others``: the groundings of descriptions of *other* figures,
      one distribution over the regions each): one region holds one named place, so
      × Π (1 − ``exclusion`` · p_other(R)).
    """
    compat = np.ones(len(regions))
    for k, ev in enumerate(regions.labels):
        tot = sum(ev.values())
        if tot > 0:
            compat[k] = (ev.get(figure, 0.0) + label_prior) / (tot + label_prior)
    if figure not in CORRIDOR_WORDS:
        compat *= 1.0 - 0.9 * regions.type_prob("corridor")
    for q in others or []:
        compat *= 1.0 - exclusion * np.asarray(q, dtype=float)
    return compat


def figure_likelihood(
    regions: RegionSet,
    figure: str,
    relation: str,
    landmark: str,
    pose: Pose2D,
    params: RelationParams,
    label_prior: float = 0.1,
    others: list[np.ndarray] | None = None,
    exclusion: float = 0.0,
) -> tuple[np.ndarray, bool]:
    """Eq. 2 times ``compatibility`` (its docstring); (likelihoods, grounded)."""
    lik, ok = relation_to_landmark(regions, relation, landmark, pose, params)
    if not ok:
        return lik, False
    return lik * compatibility(regions, figure, label_prior, others, exclusion), True


def ground(
    regions: RegionSet,
    figure: str,
    relation: str,
    landmark: str,
    pose: Pose2D,
    params: RelationParams,
    answers: list[tuple[Answer, np.ndarray]] | None = None,
    label_prior: float = 0.1,
    others: list[np.ndarray] | None = None,
    exclusion: float = 0.0,
) -> np.ndarray | None:
    """Eqs. 2, 9 and 3: the normalized distribution over regions of the figure, with the
    answer likelihoods (``answers``: (answer, p(z | a, R_i) per region)) multiplied in.
    ``label_prior``, ``others``, ``exclusion``: see ``compatibility``.
    None while the description cannot be grounded (no landmark or no candidate)."""
    lik = ground_evidence(
        regions, figure, relation, landmark, pose, params, answers, label_prior, others, exclusion
    )
    if lik is None:
        return None
    s = float(lik.sum())
    if s <= 1e-12:
        return None
    return lik / s


def ground_evidence(
    regions: RegionSet,
    figure: str,
    relation: str,
    landmark: str,
    pose: Pose2D,
    params: RelationParams,
    answers: list[tuple[Answer, np.ndarray]] | None = None,
    label_prior: float = 0.1,
    others: list[np.ndarray] | None = None,
    exclusion: float = 0.0,
) -> np.ndarray | None:
    """``ground`` before Eq. 3's normalization: per region the unnormalized likelihood
    (Eq. 2 × compatibility × the answers' Eq. 9 factors), None while pending. Its sum is
    the evidence that the figure is among the mapped regions (``mapped_probability``)."""
    lik, ok = figure_likelihood(
        regions, figure, relation, landmark, pose, params, label_prior, others, exclusion
    )
    if not ok:
        return None
    for _ans, like in answers or []:
        lik = lik * like
    return lik


def relation_grounding(
    regions: RegionSet,
    relation: str,
    landmark: str,
    pose: Pose2D,
    params: RelationParams,
    answers: list[tuple[Answer, np.ndarray]] | None = None,
) -> np.ndarray | None:
    """Seed 000's figure grounding γ_f as its Eqs. 2, 3 and 9 define it: the relation model
    marginalized over the landmark's grounding (Eq. 2), times each answer's likelihood
    p(z | a, R_i) (``answers``, Eq. 9), normalized over the regions (Eq. 3). Unlike
    ``ground`` it has no compatibility factor (a region tagged as another place, or a
    hallway, keeps its relation share) and no joint "one place per region": in the paper the
    labels enter the region label variables of the semantic layer's factor graph, not γ_f.
    Table I's entropies are of this distribution (eighth pass; docs/grounding.md): the
    benchmark reports it beside the plug-in's posterior. None while pending or all zero."""
    lik, ok = relation_to_landmark(regions, relation, landmark, pose, params)
    if not ok:
        return None
    lik = np.asarray(lik, dtype=float).copy()
    for _ans, like in answers or []:
        lik = lik * like
    s = float(lik.sum())
    if s <= 1e-12:
        return None
    return lik / s


def mapped_probability(
    evidence: float, unmapped_evidence: float, n_answers: int = 0, answer_factor: float = 0.475
) -> float:
    """p(the figure is one of the mapped regions) against a *not yet mapped* hypothesis
    whose unnormalized likelihood is ``unmapped_evidence`` (as for one region that fits the
    description and is compatible with being the figure, it would be ≈ 1) times an
    uninformative answer likelihood ``answer_factor`` ((1 − ι)/2 for yes/no) per answer:
    evidence / (evidence + u · answer_factor^n). Before
    the described room is visited only tagged rooms and hallways (compatibility ≈ 0.1)
    carry the evidence, and most of the mass is on "not yet mapped"."""
    u = float(unmapped_evidence) * float(answer_factor) ** int(n_answers)
    total = float(evidence) + u
    return float(evidence) / total if total > 0 else 0.0


def _exact_joint(
    norm: list[np.ndarray], live: list[int], figures: list[str], exclusion: float, k: int
) -> np.ndarray:
    """The joint over the groundings of the ``live`` descriptions (indices, ascending) as a
    K×…×K array, unnormalized: the product of their normalized likelihoods ``norm`` and
    (1 − ``exclusion``) wherever two descriptions of different figures take the same region."""
    n = len(live)
    joint = np.ones((k,) * n)
    for axis, d in enumerate(live):
        shape = [1] * n
        shape[axis] = k
        joint = joint * norm[d].reshape(shape)
    factor = 1.0 - exclusion * np.eye(k)
    for a in range(n):
        for b in range(a + 1, n):
            if figures[live[a]] != figures[live[b]]:
                shape = [1] * n
                shape[a], shape[b] = k, k
                joint = joint * factor.reshape(shape)
    return joint


def joint_exclusion(
    liks: list[np.ndarray], figures: list[str], exclusion: float, max_states: int = 200_000
) -> list[np.ndarray]:
    """Marginals of the joint grounding of several descriptions under "one region holds one
    named place".

    ``liks``: per description the unnormalized likelihood over the K regions (Eq. 2 ×
    compatibility × answers); ``figures``: their figure labels. The joint is
    p(γ_1..γ_n) ∝ Π_d lik_d(γ_d) · Π_{d<e, F_d ≠ F_e} (1 − ``exclusion`` · [γ_d = γ_e]):
    two *different* places in one region are unlikely (not impossible: a region may hold two
    rooms the segmentation merged); descriptions of the same figure are not coupled. Exact by
    enumeration while K^n ≤ ``max_states``, else mean field (20 sweeps). Returns normalized
    marginals (a zero likelihood stays a zero vector).

    Unlike one pass of the per-description factor (1 − exclusion · p_other), this settles
    assignments: three descriptions that each favour the same room, with one of them sure of
    it (an answered question), push the other two to their next-best rooms."""
    n = len(liks)
    if n == 0:
        return []
    k = len(liks[0])
    norm = [np.asarray(v, dtype=float) / max(float(np.sum(v)), 1e-300) for v in liks]
    couple = [(d, e) for d in range(n) for e in range(d + 1, n) if figures[d] != figures[e]]
    if not couple or exclusion <= 0 or k == 0:
        return norm
    live = [d for d in range(n) if float(np.sum(liks[d])) > 0]
    if len(live) < 2:
        return norm
    if float(k) ** len(live) <= max_states:
        joint = _exact_joint(norm, live, figures, exclusion, k)
        total = float(joint.sum())
        out = list(norm)
        if total <= 0:
            return out
        for axis, d in enumerate(live):
            other = tuple(i for i in range(len(live)) if i != axis)
            out[d] = joint.sum(axis=other) / total
        return out
    q = list(norm)
    log_ex = np.log(max(1.0 - exclusion, 1e-12))
    for _ in range(20):
        for d in live:
            logf = np.log(np.maximum(norm[d], 1e-300))
            for a, b in couple:
                if d in (a, b):
                    e = b if d == a else a
                    logf = logf + q[e] * log_ex  # E_q[log factor]
            f = np.exp(logf - logf.max()) * (norm[d] > 0)
            q[d] = f / f.sum()
    return q


def joint_conditionals(
    liks: list[np.ndarray],
    figures: list[str],
    exclusion: float,
    d: int,
    max_states: int = 200_000,
) -> tuple[np.ndarray, dict[int, np.ndarray]]:
    """Description ``d``'s marginal under the joint of ``joint_exclusion`` and, for every
    other live description e coupled to it, the conditional p(γ_e = j | γ_d = i) (K×K, rows
    normalized; a row whose γ_d = i is impossible holds e's marginal).

    With these an answer about d, which multiplies d's likelihood by p(z | a, R_i), moves
    every other description exactly: p'(γ_e) = Σ_i p'(γ_d = i) p(γ_e | γ_d = i), because
    the answer's factor depends on γ_d alone. The question asker uses it to value a question
    by the entropy it removes from all the groundings (``qmdp.joint_expected_value``).
    Exact by enumeration while K^n ≤ ``max_states``; beyond, the conditionals of the mean
    field (e independent of the rest: p(γ_e = j | γ_d = i) ∝ q_e(j)(1 − exclusion·[i = j])).
    """
    n = len(liks)
    k = len(liks[d])
    norm = [np.asarray(v, dtype=float) / max(float(np.sum(v)), 1e-300) for v in liks]
    live = [e for e in range(n) if float(np.sum(liks[e])) > 0]
    others = [e for e in live if e != d and figures[e] != figures[d]]
    marg = joint_exclusion(liks, figures, exclusion, max_states)
    if d not in live or not others or exclusion <= 0 or k == 0:
        return marg[d], {}
    cond: dict[int, np.ndarray] = {}
    if float(k) ** len(live) <= max_states:
        joint = _exact_joint(norm, live, figures, exclusion, k)
        ad = live.index(d)
        for e in others:
            ae = live.index(e)
            rest = tuple(i for i in range(len(live)) if i not in (ad, ae))
            pair = joint.sum(axis=rest) if rest else joint
            if ad > ae:
                pair = pair.T
            cond[e] = pair
    else:
        for e in others:
            cond[e] = marg[e][None, :] * (1.0 - exclusion * np.eye(k))
    for e in others:
        c = cond[e]
        z = c.sum(axis=1, keepdims=True)
        cond[e] = np.where(z > 1e-300, c / np.maximum(z, 1e-300), marg[e][None, :])
    return marg[d], cond


def entropy(p: np.ndarray) -> float:
    """Shannon entropy (nats) of a distribution (zeros ignored)."""
    q = np.asarray(p, dtype=float)
    q = q[q > 0]
    if len(q) == 0:
        return 0.0
    q = q / q.sum()
    return max(0.0, float(-(q * np.log(q)).sum()))  # no -0.0 for a certain grounding
