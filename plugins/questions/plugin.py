"""The question plug-in: QMDP selection (``qmdp``) over the grounding plug-in's state.

It finds the grounding plug-in of its session through ``grounding_for(body)`` (both get the
session's body in ``tourguide_session_start``), or is given one (``QuestionsPlugin(config,
grounding=...)``, for tests and the benchmark).
"""

from __future__ import annotations

import time as _time
from dataclasses import replace
from typing import Any

import numpy as np
from threadpoolctl import threadpool_limits

from ...dialog.replies import RELATION_WORDS, article, describe_phrase
from ...robot.messages import Pose2D, Question
from ..grounding.grounding import CORRIDOR_WORDS, Answer, entropy, joint_conditionals
from ..grounding.plugin import GroundingPlugin, grounding_for
from ..manager import hookimpl
from .qmdp import (
    Candidate,
    QuestionParams,
    answer_likelihood_matrix,
    expected_value,
    joint_expected_value,
    question_cost,
    situated_relations,
    with_unmapped,
)

__all__ = ["QuestionsPlugin", "make_plugin", "question_text"]


def question_text(figure: str, relation: str, landmark: str, context: str = "") -> str:
    """The words of a question, e.g. "Is the lounge behind me?"; ``context`` (a description
    said long ago) is put first: "You said the lounge is down the hallway. Is ...?"."""
    if relation == "in":
        q = f"Are we in {article(figure)}?"
        return f"{context} {q}" if context else q
    rel = RELATION_WORDS.get(relation, relation.replace("_", " "))
    lm = "me" if landmark == "robot" else article(landmark)
    q = f"Is {article(figure)} {rel} {lm}?"
    return f"{context} {q}" if context else q


class QuestionsPlugin:
    """QMDP question asking (see ``qmdp``'s docstring)."""

    def __init__(self, config: dict[str, Any], grounding: GroundingPlugin | None = None):
        self.params = QuestionParams.from_config(config.get("questions", {}))
        self._grounding = grounding
        self._body = None
        self.last_question_time: float | None = None
        self.last_description: int | None = None
        self.asked: list[tuple[float, Question]] = []
        self._poses: dict[str, Pose2D] = {}
        self.timings: list[float] = []

    @property
    def grounding(self) -> GroundingPlugin | None:
        if self._grounding is None and self._body is not None:
            self._grounding = grounding_for(self._body)
        return self._grounding

    @hookimpl
    def tourguide_session_start(self, config, clock, rng, body) -> None:
        self._body = body

    # ------------------------------------------------------------------ selection
    def candidates(self, time: float, pose: Pose2D | None) -> list[tuple[Candidate, float]]:
        """Every valid question with its QMDP value Q̄(a) (Eq. 7), best first."""
        g = self.grounding
        prm = self.params
        if g is None or g.graph is None or not g.descriptions or pose is None:
            return []
        # particles with the same segmentation (resampled copies) have the same regions,
        # groundings and question values: evaluate one of each, with their summed weight
        groups: dict[tuple[int, ...], list] = {}
        for p in g.graph.particles:
            groups.setdefault(tuple(p.region_of), []).append(p)
        particles = [ps[0] for ps in groups.values()]
        weights = np.array([sum(q.weight for q in ps) for ps in groups.values()])
        weights = weights / weights.sum()
        totals: dict[Candidate, float] = {}
        seen: dict[Candidate, float] = {}
        per_particle = [g.particle_groundings(p) for p in particles]
        liks_pp = [g.particle_likelihoods(p) for p in particles] if prm.joint_value else []
        mapped_pp = [{i: g.mapped(p, i) for i in g.descriptions} for p in particles]
        settled = [self._settled(p, regions, pose) for p, (regions, _) in zip(
            particles, per_particle, strict=True)]  # fmt: skip
        here_tags = [self._here_tags(regions, pose) for regions, _ in per_particle]
        # answers are valued at the guide's expected error rate given the answers so far
        # (the reliability mixture's posterior mean; the model's own rate when it is off)
        models = [
            replace(g.answer_model, error_rate=g.error_rate_now(regions))
            for regions, _ in per_particle
        ]
        for d in g.descriptions.values():
            if d.asked >= prm.max_per_description:
                continue
            cost = question_cost(prm, time, self.last_question_time, d.last_asked, d.asked)
            cands = [Candidate(d.id, rel, "robot") for rel in situated_relations()]
            if prm.non_situated:
                labels: set[str] = set()
                for regions, _ in per_particle:
                    for k in range(len(regions)):
                        tl = regions.tag_label_prob
                        for lab in regions.labels[k]:
                            if lab == d.sdc.figure or lab in CORRIDOR_WORDS:
                                continue  # every room is "near the hallway": no landmark
                            if tl(lab)[k] >= prm.landmark_confidence:
                                labels.add(lab)
                cands += [
                    Candidate(d.id, rel, lab)
                    for lab in sorted(labels)
                    for rel in prm.region_relations
                ]
            mapped = [mp[d.id] for mp in mapped_pp]
            # per particle, how an answer about d moves the other descriptions (the joint
            # "one place per region"): (m_e, p(γ_e | γ_d), q_e) for joint_expected_value
            coupled: list[list] = [[] for _ in particles]
            for pi, liks in enumerate(liks_pp):
                # one variable per figure (descriptions of one figure share a likelihood);
                # d stands for its own
                rep: dict[str, int] = {}
                for i in liks:
                    rep.setdefault(g.descriptions[i].sdc.figure, i)
                rep[d.sdc.figure] = d.id
                ids = list(rep.values())
                if d.id not in liks or len(ids) < 2:
                    continue
                figs = list(rep)
                _, cond = joint_conditionals(
                    [liks[i] for i in ids], figs, g.exclusion, ids.index(d.id)
                )
                dists = per_particle[pi][1]
                for e, ce in cond.items():
                    qe = dists.get(ids[e])
                    if qe is not None:
                        coupled[pi].append((mapped_pp[pi][ids[e]], ce, np.asarray(qe)))
            # seed 000's γ_f per particle (Eqs. 2, 3, 9), when the value uses it
            beta = prm.relation_weight if prm.value_over == "posterior" else 1.0
            rel_pp = [
                g.relation_distribution(regions, d.id) if beta > 0 else None
                for regions, _ in per_particle
            ]
            for c in cands:
                q = 0.0
                for pi, (w, (regions, dists), pm) in enumerate(
                    zip(weights, per_particle, mapped, strict=True)
                ):
                    p = dists.get(d.id)
                    p_rel = rel_pp[pi]
                    if prm.value_over == "relation":  # seed 000's γ_f (Eqs. 2, 3, 9)
                        p = p_rel
                    value = 0.0
                    if c.relation == "in" and not settled[pi]:
                        p = None  # just entered: the guide may name the place first
                    if c.relation == "in" and here_tags[pi] - {d.sdc.figure}:
                        p = None  # the guide has named this place: it is another one
                    if p is not None and entropy(p) > 1e-6:
                        m = answer_likelihood_matrix(
                            regions, c.relation, c.landmark, pose, g.relation_params,
                            models[pi], prm.question_range,
                        )  # fmt: skip
                        if m is not None and pm * float(p[m[1]].sum()) >= prm.min_mass:
                            pa, lik = with_unmapped(
                                p,
                                m[0],
                                pm,
                                g.answer_model,
                                c.relation,
                                c.landmark,
                                prm.unmapped_answers,
                            )
                            if coupled[pi] and prm.value_over == "posterior":
                                value = joint_expected_value(pa, lik, coupled[pi], prm.info_weight)
                            else:
                                value = expected_value(pa, lik, prm.info_weight)
                            if 0 < beta < 1 and p_rel is not None:
                                # tenth pass: V = (1 − β) V_posterior + β V_γf
                                pr, lr = with_unmapped(
                                    p_rel, m[0], pm, g.answer_model, c.relation,
                                    c.landmark, prm.unmapped_answers,
                                )  # fmt: skip
                                v_rel = expected_value(pr, lr, prm.info_weight)
                                value = (1 - beta) * value + beta * v_rel
                            seen[c] = seen.get(c, 0.0) + w
                    q += w * (value - cost)  # Eqs. 4 and 7
                totals[c] = q
        ranked = [(c, v) for c, v in totals.items() if seen.get(c, 0.0) > 0]
        ranked.sort(key=lambda cv: (-cv[1], cv[0].description_id, cv[0].relation, cv[0].landmark))
        return ranked

    def _settled(self, p, regions, pose: Pose2D) -> bool:
        """Whether "Are we in the F?" may be asked in particle ``p``: the chair's newest
        ``in_settle_nodes`` nodes all lie in the region that holds it (``RegionSet.containing``).
        Right after entering a place the guide usually names it ("we are in the kitchen"),
        and the region holding the chair is still the one it came from or a mix of both:
        asked then, the question is answered "no" about a place that was never a candidate."""
        n = self.params.in_settle_nodes
        if n <= 0:
            return True
        inside = regions.containing(pose.x, pose.y)
        if not inside.any() or len(p.region_of) < n:
            return False
        rid = int(regions.ids[int(np.argmax(inside))])
        return all(r == rid for r in p.region_of[-n:])

    @staticmethod
    def _here_tags(regions, pose: Pose2D) -> set[str]:
        """The place names (not hallway words) tagged in the region holding the chair. "Are we
        in the F?" is not asked there about another F: the guide has just said where we are
        (sixth pass: "Are we in the lounge?" was asked in the cubicle the guide had named,
        whose region held most of the grounding only because nothing else was mapped yet)."""
        inside = regions.containing(pose.x, pose.y)
        if not inside.any():
            return set()
        ev = regions.labels[int(np.argmax(inside))]
        return {lab for lab, n in ev.items() if n > 0 and lab not in CORRIDOR_WORDS}

    def select(self, time: float, pose: Pose2D | None) -> Question | None:
        """The best question if it beats following the guide (Q̄(A_F) = −follow_cost)."""
        if not self.params.enabled:
            return None
        t0 = _time.perf_counter()
        with threadpool_limits(1, "blas"):
            ranked = self.candidates(time, pose)
        self.timings.append(_time.perf_counter() - t0)
        if not ranked or ranked[0][1] <= -self.params.follow_cost:
            return None
        c = ranked[0][0]
        g = self.grounding
        assert g is not None and pose is not None
        d = g.descriptions[c.description_id]
        context = ""
        if time - d.sdc.time > self.params.context_after or self.last_description != d.id:
            s = d.sdc
            context = f"You said {describe_phrase(s.figure, s.relation, s.landmark)}."
        key = f"{c.description_id}|{c.relation}|{c.landmark}|{len(self.asked)}"
        self._poses[key] = pose
        q = Question(
            text=question_text(d.sdc.figure, c.relation, c.landmark, context),
            figure=d.sdc.figure,
            relation=c.relation,
            landmark=c.landmark,
            description_id=c.description_id,
            key=key,
        )
        d.asked += 1
        d.last_asked = time
        self.last_question_time = time
        self.last_description = d.id
        self.asked.append((time, q))
        return q

    @hookimpl
    def tourguide_questions_select(self, time: float, pose: Pose2D | None) -> Question | None:
        return self.select(time, pose)

    # ------------------------------------------------------------------ answers
    def answer(self, question: Question, answer: str, time: float) -> None:
        """Couple the answer with its question (§V.A.5) and integrate it by Eq. 9."""
        g = self.grounding
        if g is None or question.description_id not in g.descriptions:
            return
        pose = self._poses.get(question.key)
        if pose is None:
            return  # not one of ours
        if answer not in ("yes", "no"):
            return  # "invalid": the question made no sense; nothing learned
        g.add_answer(
            question.description_id,
            Answer(question.relation, question.landmark, pose, answer),
            time,
        )

    @hookimpl
    def tourguide_questions_answer(self, question: Question, answer: str, time: float) -> None:
        self.answer(question, answer, time)


def make_plugin(config: dict[str, Any]) -> QuestionsPlugin:
    """The default question plug-in (``[questions]`` of the configuration)."""
    return QuestionsPlugin(config)
