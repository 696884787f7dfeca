"""CLEAR-MOT scoring of a multi-target tracker (Bernardin & Stiefelhagen 2008), as the
leg-tracking data set's authors score it (Leigh et al., ICRA 2015; ../shared/data/README.md).

Per scored frame, ground-truth objects and hypotheses (id → position, m, same frame):

1. *Keep*: a ground-truth object keeps last frame's hypothesis when that hypothesis is present
   again and still within the gate (0.75 m) and not already taken.
2. *Match*: the remaining objects and hypotheses are matched by the Hungarian method on
   Euclidean distance; pairs farther apart than the gate are not matches.
3. *Count*: every unmatched object is a miss, every unmatched hypothesis a false positive; a
   matched object whose hypothesis differs from the one it was last matched to (in any earlier
   frame) is an identity switch.

MOTA = 1 − (misses + false positives + identity switches) / ground-truth objects;
MOTP = mean distance (m) of the matched pairs.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field

import numpy as np
from scipy.optimize import linear_sum_assignment

__all__ = ["ClearMot", "ClearMotResult", "score_sequence", "DEFAULT_GATE"]

DEFAULT_GATE = 0.75

Positions = Mapping[int, tuple[float, float]]


@dataclass(frozen=True)
class ClearMotResult:
    """Totals of one scored sequence."""

    frames: int
    objects: int
    matches: int
    misses: int
    false_positives: int
    id_switches: int
    distance_sum: float

    @property
    def mota(self) -> float:
        if self.objects == 0:
            return float("nan")
        return 1.0 - (self.misses + self.false_positives + self.id_switches) / self.objects

    @property
    def motp(self) -> float:
        return self.distance_sum / self.matches if self.matches else float("nan")

    def as_dict(self) -> dict[str, float]:
        return {
            "mota": self.mota,
            "motp_m": self.motp,
            "id_switches": float(self.id_switches),
            "misses": float(self.misses),
            "false_positives": float(self.false_positives),
            "gt_objects": float(self.objects),
            "frames": float(self.frames),
        }


@dataclass
class ClearMot:
    """Incremental scorer: call ``add(gt, hyp)`` once per scored frame, then ``result()``."""

    gate: float = DEFAULT_GATE
    _current: dict[int, int] = field(default_factory=dict)  # gt id -> hyp id, last frame
    _last_ever: dict[int, int] = field(default_factory=dict)  # gt id -> last matched hyp id
    frames: int = 0
    objects: int = 0
    matches: int = 0
    misses: int = 0
    false_positives: int = 0
    id_switches: int = 0
    distance_sum: float = 0.0

    def add(self, gt: Positions, hyp: Positions) -> dict[int, int]:
        """Score one frame; returns this frame's matches (gt id → hypothesis id)."""
        self.frames += 1
        self.objects += len(gt)
        matches: dict[int, int] = {}
        dists: dict[int, float] = {}
        taken: set[int] = set()
        for g, h in self._current.items():
            if g in gt and h in hyp and h not in taken:
                d = float(np.hypot(gt[g][0] - hyp[h][0], gt[g][1] - hyp[h][1]))
                if d <= self.gate:
                    matches[g], dists[g] = h, d
                    taken.add(h)
        free_g = [g for g in gt if g not in matches]
        free_h = [h for h in hyp if h not in taken]
        if free_g and free_h:
            a = np.array([gt[g] for g in free_g], dtype=float)
            b = np.array([hyp[h] for h in free_h], dtype=float)
            d = np.hypot(a[:, None, 0] - b[None, :, 0], a[:, None, 1] - b[None, :, 1])
            cost = np.where(d <= self.gate, d, 1e9)
            rows, cols = linear_sum_assignment(cost)
            for r, c in zip(rows.tolist(), cols.tolist(), strict=True):
                if d[r, c] <= self.gate:
                    matches[free_g[r]] = free_h[c]
                    dists[free_g[r]] = float(d[r, c])
        for g, h in matches.items():
            if g in self._last_ever and self._last_ever[g] != h:
                self.id_switches += 1
            self._last_ever[g] = h
            self.distance_sum += dists[g]
        self.matches += len(matches)
        self.misses += len(gt) - len(matches)
        self.false_positives += len(hyp) - len(matches)
        self._current = matches
        return matches

    def result(self) -> ClearMotResult:
        return ClearMotResult(
            self.frames,
            self.objects,
            self.matches,
            self.misses,
            self.false_positives,
            self.id_switches,
            self.distance_sum,
        )


def score_sequence(
    frames: Iterable[tuple[Positions, Positions]], gate: float = DEFAULT_GATE
) -> ClearMotResult:
    """Score (ground truth, hypotheses) pairs, one per frame."""
    scorer = ClearMot(gate=gate)
    for gt, hyp in frames:
        scorer.add(gt, hyp)
    return scorer.result()
