"""Spatial relation models: how well a candidate figure location fits "F is REL L".

Each model is a documented, vectorized function of geometry returning, per candidate figure
point, a probability in [0, 1] that the relation holds (seed 000 §IV.B, the factor
p(φ_f = T | γ_l, SR) of Eq. 2, and the answer model of Eq. 9).

Frames and units. Every model works in a *reference frame* ``ref`` (a Pose2D, map frame):

- egocentric descriptions and situated questions ("behind me / you"): the chair's pose when
  the words were said (seed 000 footnote 2: descriptions are in the robot's frame);
- a landmark region L: the frame at L's centroid whose x axis points from the viewer (the
  chair) towards L, so "in front of the kitchen" means "beyond the kitchen as I look at it"
  (the convention of the simulated guide, ``sim/guide.py``).

A candidate at local position (x, y) in ``ref`` has distance d = |(x, y)| and bearing
b = atan2(y, x). Soft thresholds are logistic functions σ(u) = 1 / (1 + e^-u).

The parameters (``RelationParams``) were designed to agree with how the simulated guide
judges a relation from ground truth (6 m for near/away, 90° sectors for the four
directions) with a soft edge, so that a region on the border is neither certain nor
excluded; ``fit_params`` re-fits the two widths from labelled examples.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields
from typing import Any

import numpy as np

from ...robot.messages import Pose2D

__all__ = [
    "RELATIONS",
    "SITUATED_RELATIONS",
    "RelationParams",
    "Axis",
    "relation_likelihood",
    "landmark_frame",
    "sigmoid",
    "fit_params",
    "adjacency_likelihood",
]

#: Canonical relation names (the grammar's ``relation`` slot values).
RELATIONS = (
    "near",
    "away",
    "front",
    "behind",
    "left",
    "right",
    "down",
    "across",
    "next_to",
    "past",
)

#: Relations the question asker uses relative to the chair (seed 000 §V.A.1 i), plus "in"
#: ("Are we in the F?": the region the chair is in; ``RegionSet.containing``).
SITUATED_RELATIONS = ("in", "near", "away", "front", "behind", "left", "right")


def sigmoid(u: np.ndarray | float) -> np.ndarray:
    """The logistic function 1 / (1 + exp(-u)), overflow-safe."""
    return 0.5 * (1.0 + np.tanh(0.5 * np.asarray(u, dtype=float)))


@dataclass
class RelationParams:
    """Parameters of the relation models (the ``[grounding]`` keys of the same names).

    ``near_distance`` (m): centre of the near/away edge; ``distance_width`` (m): its
    softness; ``sector_width`` (rad): softness of the 90° direction sectors;
    ``next_to_distance`` (m); ``down_min`` (m): "down the hallway" starts this far along the
    hallway from the chair; ``down_lateral`` (m): how far from the hallway's axis a place
    down the hallway may lie; ``across_min``/``across_max`` (m): distance range of "across
    from"; ``past_margin`` (m): how far beyond the landmark "past" begins;
    ``region_width`` (m): the distance softness used instead of ``distance_width`` when the
    landmark is a region (``grounding.relation_to_landmark``): both centroids are means of
    the chair's nodes, which cover part of a room only, so a region-to-region distance is
    less certain than one from the chair; ``side_margin`` / ``side_width`` (m): a region
    whose nodes' mean offset from the hallway's axis is below ``side_margin`` lies *on* the
    hallway, on neither side of it, and is neither next to nor across from a room
    (``adjacency_likelihood``; 0 = off).
    """

    near_distance: float = 6.0
    distance_width: float = 1.0
    sector_width: float = 0.15
    next_to_distance: float = 5.0
    down_min: float = 4.0
    down_lateral: float = 9.0
    across_min: float = 3.0
    across_max: float = 14.0
    past_margin: float = 1.0
    region_width: float = 2.0
    down_beyond: float = 3.0
    next_to_gap: float = 12.25
    across_gap: float = 6.0
    adjacency_width: float = 0.5
    side_margin: float = 1.0
    side_width: float = 0.25

    @classmethod
    def from_config(cls, section: dict[str, Any]) -> RelationParams:
        names = {f.name for f in fields(cls)}
        return cls(**{k: float(v) for k, v in section.items() if k in names})


@dataclass(frozen=True)
class Axis:
    """A hallway's axis: a point ``origin`` (x, y, m, map frame), a unit ``direction`` and the
    extent [``s_min``, ``s_max``] (m) of the hallway along it."""

    origin: tuple[float, float]
    direction: tuple[float, float]
    s_min: float
    s_max: float

    @staticmethod
    def from_points(points: np.ndarray) -> Axis:
        """The principal axis (PCA) of the nodes of a region (N×2, m)."""
        pts = np.asarray(points, dtype=float).reshape(-1, 2)
        c = pts.mean(axis=0)
        if len(pts) < 2:
            return Axis((float(c[0]), float(c[1])), (1.0, 0.0), 0.0, 0.0)
        cov = np.cov((pts - c).T)
        w, v = np.linalg.eigh(cov)
        u = v[:, int(np.argmax(w))]
        s = (pts - c) @ u
        return Axis(
            (float(c[0]), float(c[1])), (float(u[0]), float(u[1])), float(s.min()), float(s.max())
        )

    def project(self, xy: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(s, lateral): coordinate along the axis and unsigned distance from it (m)."""
        d = np.asarray(xy, dtype=float).reshape(-1, 2) - np.asarray(self.origin)
        u = np.asarray(self.direction)
        s = d @ u
        lat = np.abs(d @ np.array([-u[1], u[0]]))
        return s, lat


def landmark_frame(viewer: Pose2D, landmark_xy: tuple[float, float]) -> Pose2D:
    """The reference frame of a landmark at ``landmark_xy`` seen from ``viewer`` (module doc)."""
    lx, ly = float(landmark_xy[0]), float(landmark_xy[1])
    heading = math.atan2(ly - viewer.y, lx - viewer.x)
    if math.hypot(lx - viewer.x, ly - viewer.y) < 1e-6:
        heading = viewer.theta
    return Pose2D(lx, ly, heading)


def _sector(b: np.ndarray, lo: float, hi: float, width: float) -> np.ndarray:
    return sigmoid((b - lo) / width) * sigmoid((hi - b) / width)


def relation_likelihood(
    relation: str,
    figures: np.ndarray,
    ref: Pose2D,
    params: RelationParams | None = None,
    *,
    axis: Axis | None = None,
    viewer: Pose2D | None = None,
) -> np.ndarray:
    """p(relation holds | figure at each of ``figures``) for a reference frame ``ref``.

    ``figures``: N×2 candidate figure points (m, map frame; region centroids).
    ``ref``: the reference frame (module docstring). ``axis``: the hallway axis for "down"
    (and to orient "across"); without one, "down" is judged along ``ref``'s heading line.
    ``viewer``: the chair's pose, for "down" (where along the hallway the chair stands) and
    "past" (the landmark must lie between the chair and the figure); defaults to ``ref``.

    The models, for local distance d and bearing b in ``ref``:

    - near:    σ((near_distance − d) / distance_width)
    - away:    1 − near
    - next_to: σ((next_to_distance − d) / distance_width)
    - front:   |b| < 45°;  behind: |b| > 135°;  left: 45° < b < 135°;  right: mirrored
      (soft sector edges of width ``sector_width``), times σ(d − 0.5) (not the landmark itself)
    - down:    along the hallway axis at least ``down_min`` m from the chair's projection
               (σ((|s_f − s_viewer| − down_min) / distance_width)), within the hallway's extent
               (+3 m) and within ``down_lateral`` m of its axis
    - across:  across_min < d < across_max and the offset mostly perpendicular to the axis
               (|sin| of the angle to the axis, or to ``ref``'s heading without one)
    - past:    beyond the landmark on the viewer→landmark line: local x > past_margin and
               |b| < 60°
    """
    p = params or RelationParams()
    pts = np.asarray(figures, dtype=float).reshape(-1, 2)
    local = ref.inverse_transform_points(pts)
    d = np.hypot(local[:, 0], local[:, 1])
    b = np.arctan2(local[:, 1], local[:, 0])
    w = p.sector_width
    q = math.pi / 4
    not_here = sigmoid((d - 0.5) / 0.2)
    near = sigmoid((p.near_distance - d) / p.distance_width)
    rel = relation
    if rel == "near":
        return near
    if rel == "away":
        return 1.0 - near
    if rel == "next_to":
        return sigmoid((p.next_to_distance - d) / p.distance_width)
    if rel == "front":
        return _sector(b, -q, q, w) * not_here
    if rel == "behind":
        return (sigmoid((b - 3 * q) / w) + sigmoid((-3 * q - b) / w)) * not_here
    if rel == "left":
        return _sector(b, q, 3 * q, w) * not_here
    if rel == "right":
        return _sector(b, -3 * q, -q, w) * not_here
    if rel == "down":
        view = viewer or ref
        ax = axis or Axis((view.x, view.y), (math.cos(view.theta), math.sin(view.theta)), -1e3, 1e3)
        s_f, lat = ax.project(pts)
        s_v, _ = ax.project(np.array([[view.x, view.y]]))
        along = sigmoid((np.abs(s_f - s_v[0]) - p.down_min) / p.distance_width)
        m = p.down_beyond
        inside = sigmoid((s_f - (ax.s_min - m)) / 1.0) * sigmoid(((ax.s_max + m) - s_f) / 1.0)
        lateral = sigmoid((p.down_lateral - lat) / p.distance_width)
        return along * inside * lateral
    if rel == "across":
        if axis is not None:
            u = np.asarray(axis.direction)
        else:
            u = np.array([math.cos(ref.theta), math.sin(ref.theta)])
        off = pts - np.array([ref.x, ref.y])
        n = np.maximum(np.hypot(off[:, 0], off[:, 1]), 1e-9)
        sin = np.abs(off[:, 0] * u[1] - off[:, 1] * u[0]) / n
        dist_ok = sigmoid((d - p.across_min) / p.distance_width) * sigmoid(
            (p.across_max - d) / p.distance_width
        )
        return dist_ok * sigmoid((sin - 0.7) / 0.1)
    if rel == "past":
        return sigmoid((local[:, 0] - p.past_margin) / p.distance_width) * _sector(
            b, -math.pi / 3, math.pi / 3, w
        )
    raise ValueError(f"unknown spatial relation {relation!r} (known: {', '.join(RELATIONS)})")


def adjacency_likelihood(
    relation: str,
    points: list[np.ndarray],
    landmark: int,
    axis: Axis,
    params: RelationParams | None = None,
) -> np.ndarray:
    """ "F is next to L" / "F is across (the hallway) from L" between regions (sixth pass),
    judged along the hallway ``axis`` from the regions' nodes ``points`` (one N_k×2 array
    per region, m, map frame; ``landmark`` is L's index). Per region: its extent
    [s_min, s_max] along the axis and its mean signed offset ``lat`` from the axis; the gap
    g = max(s_min,f − s_max,L, s_min,L − s_max,f) between the two extents (< 0: they overlap).

    - next_to: same side of the hallway, σ(lat_f)σ(lat_L) + σ(−lat_f)σ(−lat_L) (offsets in m,
      unit softness), times σ((``next_to_gap`` − g) / ``adjacency_width``): neighbours along
      one wall (the nodes cover part of a room, so neighbours' extents leave a gap);
    - across: opposite sides, times σ((``across_gap`` − g) / ``adjacency_width``): facing;
    - both times b_f b_L, b = σ((|lat| − ``side_margin``) / ``side_width``), the probability
      that a region lies beside the hallway rather than on it (tenth pass): a piece of the
      hallway (|lat| ≤ 1 m: 94% of the hallway regions of the training floors, 0.8% of the
      rooms, whose median is 3.1 m) is on neither side, so it is not next to or across from
      a room. Before, its σ(0) = 0.5 side made it half "next to" and half "across from"
      every room, and no such answer could remove it (Table I row 2's hallway piece).

    The guide's judgement is geometric (``sim.guide.rooms_next_to`` / ``rooms_across``:
    shared wall; facing across a corridor); ``next_to_gap`` and ``across_gap`` are fitted on
    the training floors (``bench.fit_adjacency``)."""
    p = params or RelationParams()
    u = np.asarray(axis.direction, dtype=float)
    n = np.array([-u[1], u[0]])
    o = np.asarray(axis.origin, dtype=float)
    k = len(points)
    s_lo, s_hi, lat = np.zeros(k), np.zeros(k), np.zeros(k)
    for i, pts in enumerate(points):
        q = np.asarray(pts, dtype=float).reshape(-1, 2) - o
        if len(q) == 0:
            continue
        s = q @ u
        s_lo[i], s_hi[i], lat[i] = s.min(), s.max(), float(np.mean(q @ n))
    gap = np.maximum(s_lo - s_hi[landmark], s_lo[landmark] - s_hi)
    pos_f, pos_l = sigmoid(lat), sigmoid(lat[landmark])
    same = pos_f * pos_l + (1 - pos_f) * (1 - pos_l)
    if p.side_margin > 0:
        beside = sigmoid((np.abs(lat) - p.side_margin) / p.side_width)
        both = beside * beside[landmark]
    else:
        both = np.ones(k)
    w = p.adjacency_width
    if relation == "next_to":
        return both * same * sigmoid((p.next_to_gap - gap) / w)
    if relation == "across":
        return both * (1 - same) * sigmoid((p.across_gap - gap) / w)
    raise ValueError(f"adjacency_likelihood: {relation!r} is not next_to or across")


def fit_params(
    relation: str,
    figures: np.ndarray,
    refs: list[Pose2D],
    truth: np.ndarray,
    params: RelationParams | None = None,
    *,
    key: str | None = None,
    grid: np.ndarray | None = None,
    axes: list[Axis | None] | None = None,
    viewers: list[Pose2D] | None = None,
) -> RelationParams:
    """Fit one parameter of a relation model by maximum likelihood on labelled examples
    (grid search): ``figures`` N×2, one ``refs`` frame each and ``truth`` (N booleans: does
    the relation hold, as a person judged it); ``axes`` / ``viewers`` per example for "down"
    and "across" (``relation_likelihood``).

    ``key`` (default: ``sector_width`` for direction relations, ``distance_width`` for
    distance ones) names the ``RelationParams`` field; ``grid`` its candidate values (default:
    a geometric grid of 25 values over the field's plausible range)."""
    base = params or RelationParams()
    truth = np.asarray(truth, dtype=bool)
    if key is None:
        key = (
            "sector_width"
            if relation in ("front", "behind", "left", "right", "past")
            else "distance_width"
        )
    if key not in {f.name for f in fields(RelationParams)}:
        raise ValueError(f"fit_params: unknown parameter {key!r}")
    if grid is None:
        grid = np.geomspace(0.02, 1.0, 25) if key == "sector_width" else np.geomspace(0.1, 5.0, 25)
    best, best_ll = base, -np.inf
    for value in grid:
        cand = RelationParams(**{**base.__dict__, key: float(value)})
        pr = np.concatenate(
            [
                relation_likelihood(
                    relation,
                    figures[i : i + 1],
                    refs[i],
                    cand,
                    axis=axes[i] if axes is not None else None,
                    viewer=viewers[i] if viewers is not None else None,
                )
                for i in range(len(refs))
            ]
        )
        pr = np.clip(pr, 1e-6, 1 - 1e-6)
        ll = float(np.sum(np.where(truth, np.log(pr), np.log1p(-pr))))
        if ll > best_ll:
            best, best_ll = cand, ll
    return best
