"""QMDP question selection (seed 000 §V.A, Eqs. 4-11).

Actions: follow the guide (A_F), stay in place (A_S; the dialog owns it: it only asks when
it is free, so selection never runs while an answer is awaited) and templated yes/no
questions about each recorded description's figure:

- situated: "Is the F <near | away from | in front of | behind | to the left of | to the
  right of> me?" (landmark: the chair's pose now);
- non-situated: "Is the F near | next to | across from the L?" (``region_relations``) for
  a label L some region confidently carries.

For one particle (a semantic-graph sample) with grounding p(R_i) of the description:

- Eq. 11, transition likelihood: p(z | a) = Σ_i p(z | a, R_i) p(R_i), with p(z | a, R_i)
  the answer model (``grounding.AnswerModel``) on the relation model;
- Eq. 9, the posterior after answer z; Eq. 8, the information gain
  I(a, z) = H(γ_f) − H(γ_f | a, z) (nats);
- Eq. 10, E[V] = Σ_z F(I(a, z)) p(z | a) with F(I) = ``info_weight`` · I (linear);
- Eq. 4, Q(a) = γ E[V] − C(a), γ = 1;
- Eq. 7, QMDP: Q̄(a) = Σ_particles w Q(a); A_F has Q̄ = −``follow_cost`` (no modelled
  information gain from exploring). The best action wins; a question only when it beats A_F.

Which p Eqs. 8-11 use (``value_over``): "posterior", the plug-in's grounding (Eq. 3 × the
tags' and types' compatibility, the joint "one place per region": the value then sums the
entropy removed from every description through ``joint_expected_value``), or "relation",
seed 000's γ_f (Eqs. 2, 3, 9 alone). With "posterior" and ``relation_weight`` β > 0 (tenth
pass) a question's value is the mixture E[V] = (1 − β) E[V]_posterior + β E[V]_γf, each
with its own Eq. 11 answer rates: the map seed 000 keeps (γ_f) and the belief the chair
acts on (the posterior) are both worth informing.

The *not yet mapped* hypothesis (``with_unmapped``): with probability 1 − m the figure is
not among the particle's regions (m from ``grounding.mapped_probability``); it is appended
to p before Eqs. 8-11 with the mapped regions' answer rate (``unmapped_answers`` "marginal")
or an uninformative answer likelihood ("uninformative"), and the in-range mass that
``min_mass`` bounds is m · p(in range).

Regions farther than ``question_range`` (20 m, §V.A.2) from the question's reference (the
chair, or the landmark region) are outside the question's meaningful range: their answer
likelihood is uninformative (the same for yes and no), and a question whose candidate
regions within range hold less than ``min_mass`` of the grounding is not considered.

The cost of a question (Eq. 6) is linear in documented features:

    C(a) = base_cost + recent_weight · exp(−Δt_last / recent_tau)
           + grounding_weight · exp(−Δt_description / grounding_tau)
           + count_weight · n_description

with Δt_last the time since the last question (any), Δt_description since the last question
about this description and n_description the number of questions already asked about it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields
from typing import Any

import numpy as np

from ..grounding.grounding import (
    AnswerModel,
    RegionSet,
    calibrate,
    entropy,
    relation_to_landmark,
)
from ..grounding.relations import SITUATED_RELATIONS, RelationParams

__all__ = [
    "QuestionParams",
    "Candidate",
    "expected_value",
    "joint_expected_value",
    "with_unmapped",
    "question_cost",
    "ANSWERS",
]

ANSWERS = ("yes", "no", "invalid")


#: the string options of ``[questions]`` and their two allowed values
_CHOICES = {
    "unmapped_answers": ("marginal", "uninformative"),
    "value_over": ("posterior", "relation"),
}


@dataclass
class QuestionParams:
    """The ``[questions]`` keys (see the module docstring for their meaning)."""

    enabled: bool = True
    info_weight: float = 1.0
    follow_cost: float = 0.0
    base_cost: float = 0.14
    recent_weight: float = 0.2
    recent_tau: float = 15.0
    grounding_weight: float = 0.3
    grounding_tau: float = 30.0
    count_weight: float = 0.1
    max_per_description: int = 3
    question_range: float = 20.0
    min_mass: float = 0.2
    landmark_confidence: float = 0.5
    context_after: float = 30.0
    non_situated: bool = True
    joint_value: bool = True
    in_settle_nodes: int = 3
    region_relations: tuple[str, ...] = ("next_to", "across")
    unmapped_answers: str = "marginal"
    value_over: str = "posterior"
    relation_weight: float = 0.5

    @classmethod
    def from_config(cls, section: dict[str, Any]) -> QuestionParams:
        out: dict[str, Any] = {}
        for f in fields(cls):
            if f.name not in section:
                continue
            v = section[f.name]
            if f.name in _CHOICES:
                a, b = _CHOICES[f.name]
                if v not in (a, b):
                    raise ValueError(f"[questions] {f.name}: {a!r} or {b!r} (got {v!r})")
                out[f.name] = str(v)
                continue
            if f.name == "region_relations":
                bad = [r for r in v if r not in ("near", "next_to", "across")]
                if isinstance(v, str) or bad:
                    raise ValueError(
                        f"[questions] region_relations: a list of near, next_to, across (got {v!r})"
                    )
                out[f.name] = tuple(v)
                continue
            out[f.name] = (
                bool(v)
                if f.type in ("bool", bool)
                else (int(v) if f.type in ("int", int) else float(v))
            )
        if not 0.0 <= out.get("relation_weight", 0.0) <= 1.0:
            raise ValueError("[questions] relation_weight: between 0 and 1")
        return cls(**out)


@dataclass(frozen=True)
class Candidate:
    """A question: description id, relation, landmark ("robot" or a label)."""

    description_id: int
    relation: str
    landmark: str


def answer_likelihood_matrix(
    regions: RegionSet,
    relation: str,
    landmark: str,
    pose,
    rel_params: RelationParams,
    model: AnswerModel,
    question_range: float,
) -> tuple[np.ndarray, np.ndarray] | None:
    """(L, in_range): L[z, i] = p(z | a, R_i) for z in ANSWERS (regions beyond the range get
    an uninformative yes/no), and the boolean in-range mask. None if the landmark is
    unknown in this particle."""
    r, ok = relation_to_landmark(regions, relation, landmark, pose, rel_params)
    if not ok:
        return None
    if landmark == "robot":
        ref = np.array([[pose.x, pose.y]])
        dist = np.hypot(*(regions.centroids - ref).T)
    else:
        p_l = regions.label_prob(landmark)
        j = int(np.argmax(p_l))
        dist = np.hypot(*(regions.centroids - regions.centroids[j]).T)
    in_range = dist <= question_range
    if model.calibration:
        r = calibrate(r, relation, landmark, model.calibration)
    r = np.where(in_range, r, 0.5)
    lik = np.vstack([model.likelihood(z, r) for z in ANSWERS])
    return lik, in_range


def with_unmapped(
    p: np.ndarray,
    lik: np.ndarray,
    mapped: float,
    model: AnswerModel,
    relation: str | None = None,
    landmark: str = "robot",
    answers: str = "uninformative",
) -> tuple[np.ndarray, np.ndarray]:
    """The grounding with the *not yet mapped* hypothesis appended (seed 000 keeps unvisited
    places in the graph): p' = (mapped · p, 1 − mapped), and its answer likelihood column,
    uninformative ((1 − ι)/2 for yes and no, ι for invalid; also for "Are we in the F?",
    although a place not mapped is not here (``AnswerModel.unmapped_likelihood``, used for
    the belief in ``GroundingPlugin.mapped``): valued with that exact column, "Are we in"
    questions were asked in the wrong rooms while the figure was most likely not mapped
    yet (sixth pass, dev floors: top-1 with questions 0.86 -> 0.79); with a calibrated answer model
    and the question's ``relation``/``landmark``, the answer likelihood at the question's base
    rate of "yes": a question that is almost always answered "no", such as "near" between two
    rooms, must not look informative about mapped vs not mapped): an answer says nothing about
    where in the unmapped part the place is. A question about a place most likely not
    mapped yet gains little, so the chair asks once the candidates are there.

    ``answers`` = "marginal" (``[questions] unmapped_answers``, default since the seventh
    pass): the column is instead the mapped regions' own answer rate Σ_i p(z | a, R_i) p_i
    (Eq. 11), so no answer moves mass between mapped and not mapped and the value is
    ``mapped`` times Eq. 8's gain over the regions. With the uninformative column a question
    that every mapped candidate answers "no" (r ≈ 0) looked informative about mapped vs not
    mapped (dev floors: the same top-1, 1.50 -> 1.40 questions per description)."""
    pa = np.append(mapped * np.asarray(p, dtype=float), 1.0 - mapped)
    if answers == "marginal":
        col = lik @ np.asarray(p, dtype=float)  # Eq. 11 over the mapped regions
        return pa, np.column_stack([lik, col])
    inv = model.invalid_rate
    col = np.array([0.5 * (1 - inv), 0.5 * (1 - inv), inv])[: lik.shape[0]]
    if relation is not None and relation != "in" and model.calibration:
        col = np.array([model.unmapped_likelihood(z, relation, landmark) for z in ANSWERS])
        col = col[: lik.shape[0]]
    return pa, np.column_stack([lik, col])


def expected_value(p: np.ndarray, lik: np.ndarray, info_weight: float) -> float:
    """Eqs. 8-11 for one particle: Σ_z F(I(a, z)) p(z | a) with F linear."""
    h0 = entropy(p)
    pz = lik @ p  # Eq. 11
    ev = 0.0
    for z in range(lik.shape[0]):
        if pz[z] <= 1e-12:
            continue
        post = lik[z] * p / pz[z]  # Eq. 9
        ev += info_weight * (h0 - entropy(post)) * pz[z]  # Eqs. 8, 10
    return float(ev)


def _entropies(rows: np.ndarray) -> np.ndarray:
    """Row-wise Shannon entropy (nats) of non-negative rows (each normalized first)."""
    q = rows / np.maximum(rows.sum(axis=1, keepdims=True), 1e-300)
    with np.errstate(divide="ignore", invalid="ignore"):
        t = np.where(q > 0, q * np.log(np.where(q > 0, q, 1.0)), 0.0)
    return -t.sum(axis=1)


def joint_expected_value(
    p: np.ndarray,
    lik: np.ndarray,
    others: list[tuple[float, np.ndarray, np.ndarray]],
    info_weight: float,
) -> float:
    """Eqs. 8-11 over the joint of all descriptions: the expected entropy removed from the
    asked description's grounding *and* from the others' (nats), Σ_z p(z | a) F(I_z).

    ``p`` (K + 1: the regions and "not yet mapped", ``with_unmapped``) and ``lik`` (Z×(K + 1))
    as for ``expected_value``. ``others``: per other description e, (m_e, C_e, q_e): the
    probability that e's figure is mapped, p(γ_e = j | γ_d = i) (K×K,
    ``grounding.joint_conditionals``) and e's current marginal q_e (K). After answer z,
    d's posterior p'_z moves e to p'_z[:K] · C_e + p'_z[K] q_e (when d's figure is not
    mapped it exerts no exclusion: e keeps its current marginal, an approximation), and
    I_z = H(p) − H(p'_z) + Σ_e m_e (H(q_e) − H(q'_{e,z})). With no others this equals
    ``expected_value``: "Are we in the F?" answered yes in a region two descriptions
    share settles both."""
    p = np.asarray(p, dtype=float)
    pz = lik @ p  # Eq. 11
    live = pz > 1e-12
    if not np.any(live):
        return 0.0
    post = lik[live] * p[None, :] / pz[live, None]  # Eq. 9, one row per answer
    gain = entropy(p) - _entropies(post)
    k = post.shape[1] - 1
    for m_e, cond, q_e in others:
        if m_e <= 0:
            continue
        moved = post[:, :k] @ cond + post[:, k:] * q_e[None, :]
        gain = gain + m_e * (entropy(q_e) - _entropies(moved))
    return float(info_weight * np.sum(gain * pz[live]))  # Eqs. 8, 10


def question_cost(
    prm: QuestionParams, now: float, last_any: float | None, last_desc: float | None, n_desc: int
) -> float:
    """Eq. 6: the linear cost of asking (module docstring)."""
    c = prm.base_cost + prm.count_weight * n_desc
    if last_any is not None:
        c += prm.recent_weight * math.exp(-(now - last_any) / prm.recent_tau)
    if last_desc is not None:
        c += prm.grounding_weight * math.exp(-(now - last_desc) / prm.grounding_tau)
    return c


def situated_relations() -> tuple[str, ...]:
    return SITUATED_RELATIONS
