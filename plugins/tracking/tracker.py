"""Person tracking from the chair's lidars (thesis §5.1; seed 001 §IV).

Pipeline per frame (all in the **robot frame**: x forward, y left, origin at the axle):

1. *Leg observations* (§5.1.2): every scan's valid returns go to the robot frame through the
   scan's ``mount``; consecutive points (in beam order, never across two scans) are clustered
   while within ``cluster_distance`` (0.1 m); a cluster whose extent (first to last point) lies
   in [``leg_min_size``, ``leg_max_size``] (0.05–0.6 m) is a leg observation at its centroid.
   Two observations closer than ``merge_distance`` that are each other's nearest neighbour are
   merged into one at their midpoint (conservative: mutual nearest only, small distance).
2. *Prediction* (§5.1.4): all filters' particles live in one array; each frame they are carried
   into the new robot frame with the odometry change and get Brownian noise of
   ``motion_sigma`` (0.05 m) per 25 ms cycle (scaled by sqrt(dt / 0.025) at other rates).
   Method ``cv`` keeps a velocity per particle (constant-velocity model, see below).
3. *Association* (§5.1.5): estimates (particle means) and observations are paired nearest first
   within ``association_gate`` (0.4 m), each observation used once.
4. *Weighting and resampling* (§5.1.6–5.1.7): only filters with an observation are weighted
   with a Gaussian of ``observation_sigma`` (0.05 m) and resampled (systematic resampling,
   vectorized over all filters).
5. *Initiation* (§5.1.3): an unassociated observation within ``init_max_range`` (3 m) starts a
   filter when it moved since the previous scan (nearest previous observation, odometry
   compensated, between ``init_min_move`` and ``init_max_move``), no static structure (points of
   non-leg segments of the previous scan) lies within ``init_structure_radius`` of it, and no
   estimate lies within ``init_person_radius``.
6. *Management* (§5.1.9): a filter ends after ``lost_timeout_s`` (1 s, 40 scans) without an
   observation, and a non-guide filter ends when it leaves ``track_radius`` (3 m); the guide's
   filter lives up to ``guide_max_range``. When the guide's filter ends a GUIDE_LOST event
   goes to the dialog.
7. *Guide* (§5.1.8): ``lock_guide`` picks the closest estimate inside the front region
   (|bearing| <= ``lock_half_angle``, distance <= ``lock_max_distance``); with
   ``lock_recent_s`` > 0 (our extension) estimates that moved 0.3 m within that many seconds
   are preferred over long-static ones. When no filter is there
   (a guide standing still never made a leg move) and ``lock_from_observation`` is set, a filter
   is started on the closest leg observation inside the region.
8. *Guide removal* (§5.1.10): the beams of the two leg segments closest to the guide (within
   ``removal_radius``) get range ``range_max`` (no return) in the scans handed to SLAM.

9. *Occlusion-aware guide track* (``guide_occlusion``, our extension; off = the thesis): the
   guide's observed positions (odometry frame) give a least-squares velocity over the last
   ``guide_velocity_window_s``; while the guide's filter is unseen its particles coast with
   that velocity (at most ``guide_coast_s``), and the unseen time counts toward the 1 s loss
   only while some lidar has a clear view of the prediction (:func:`line_of_sight` on the
   frame's own scans: a return more than ``guide_occlusion_margin`` in front of the predicted
   position means a wall or door frame hides it); a hidden guide is lost after
   ``guide_occluded_timeout_s`` anyway. Re-acquisition uses the growing gate
   (``guide_gate_growth``, ``guide_max_gate``) around the coasted prediction, and an
   observation beyond the normal gate is taken only when no static structure of the
   previous scan lies within ``init_structure_radius`` of it.

10. *Person-like lock and re-acquisition within reach* (fifth pass, options; off = the
   thesis): ``lock_person_like`` ranks the lock candidates (moving two-leg estimates first)
   and ``lock_wide_half_angle``/``lock_near_distance`` widen the region when the front holds
   nobody (:meth:`PeopleTracker.lock_guide`); ``guide_reach_speed`` re-acquires an unseen
   guide on a two-leg observation (or hands its id to a track born on it) within the
   distance it could have walked from where it was last seen, and counts it as hidden while
   a place it could have reached is hidden (:meth:`PeopleTracker._reach_candidate`,
   :meth:`PeopleTracker._reach_handover`, :meth:`PeopleTracker._guide_hidden`).

11. *Decaying coast and new-only re-acquisition* (sixth pass, options; off = the thesis):
   with ``guide_coast_tau_s`` > 0 the coast velocity decays with exp(-unseen / tau), so the
   estimate of a guide who stopped while hidden runs at most speed x tau on (not 2 m into
   the furniture beyond); with ``guide_reacquire_new`` the unseen guide's filter takes no
   observation (normal gate, grown gate or reach) within 0.2 m of a leg observation that was
   already there, elsewhere than the guide, in the last frame the guide was seen
   (:meth:`PeopleTracker._was_there`): the guide coming out of hiding is new where it
   appears, a post, table leg or bystander seen all along is not.

12. *Phantom guide* (``guide_phantom_s`` > 0, option; off = unchanged): an unseen guide
   estimate whose odometry-frame mean stayed within ``guide_phantom_radius`` of one spot for
   ``guide_phantom_s`` s of the unseen spell while a lidar sees that spot
   (:meth:`PeopleTracker._phantom`) loses the occlusion grace, and any confirmed track that
   moved within ``static_track_s`` may take over within reach
   (:meth:`PeopleTracker._reach_handover`). Measured, not adopted (docs/tracking.md).

Methods (``[tracking] method``):

- ``thesis``: the baseline above, exactly as the thesis describes it.
- ``cv``: the same observations with a constant-velocity particle filter (state x, y, vx, vy;
  acceleration noise ``cv_accel_sigma``), optimal (Hungarian) association against the
  predicted means, both legs of a person fused into one measurement (the second leg within
  ``cv_pair_distance`` of the first one joins it, as in Leigh et al. 2015's joint leg
  tracking), and track confirmation: a new track is reported only after ``cv_confirm_hits``
  associated frames in which it moved ``cv_confirm_move`` in total; unconfirmed tracks end after
  ``cv_tentative_timeout_s`` without an observation.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from scipy.optimize import linear_sum_assignment

from ...config import dataclass_from_section
from ...robot.messages import (
    Event,
    EventKind,
    LaserScan,
    Odometry,
    PersonEstimate,
    Pose2D,
    SensorFrame,
    TrackingResult,
)
from .. import hookimpl

__all__ = [
    "TrackingParams",
    "LegObservations",
    "scan_points",
    "extract_legs",
    "merge_legs",
    "PeopleTracker",
    "TrackingPlugin",
    "make_plugin",
    "METHODS",
    "TrackingLog",
]

METHODS = ("thesis", "cv")
_NOMINAL_DT = 0.025  # the thesis' scan period (40 Hz); motion noise is stated per cycle


@dataclass(frozen=True)
class TrackingParams:
    """The ``[tracking]`` section of the configuration (units: m, s, rad)."""

    method: str = "thesis"
    particles: int = 100
    cluster_distance: float = 0.1
    leg_min_size: float = 0.05
    leg_max_size: float = 0.6
    merge_distance: float = 0.25
    motion_sigma: float = 0.05
    observation_sigma: float = 0.05
    association_gate: float = 0.4
    init_max_range: float = 3.0
    init_min_move: float = 0.03
    init_max_move: float = 0.5
    init_structure_radius: float = 0.2
    init_person_radius: float = 0.6
    lost_timeout_s: float = 1.0
    guide_lost_timeout_s: float = 1.0
    guide_gate_growth: float = 0.0
    guide_max_gate: float = 1.2
    guide_occlusion: bool = False
    guide_occluded_timeout_s: float = 7.0
    guide_coast_s: float = 2.0
    guide_coast_tau_s: float = 0.0
    guide_reacquire_new: bool = False
    guide_velocity_window_s: float = 1.0
    guide_max_speed: float = 1.8
    guide_occlusion_margin: float = 0.35
    track_radius: float = 3.0
    guide_max_range: float = 8.0
    lock_half_angle: float = math.radians(35.0)
    lock_max_distance: float = 3.0
    lock_from_observation: bool = True
    lock_recent_s: float = 0.0
    lock_person_like: bool = False
    lock_wide_half_angle: float = 0.0
    lock_pair_min: float = 0.1
    lock_near_distance: float = 0.0
    guide_reach_speed: float = 0.0
    guide_reach_max: float = 2.5
    guide_reach_min_s: float = 0.3
    guide_twin_radius: float = 0.0
    guide_phantom_s: float = 0.0
    guide_phantom_radius: float = 0.1
    guide_phantom_ends_grace: bool = True
    guide_phantom_reach: float = 0.0
    removal_radius: float = 0.5
    static_evidence: bool = False
    static_cell: float = 0.1
    static_tau_s: float = 10.0
    static_min_s: float = 1.5
    static_track_s: float = 3.0
    static_range: float = 4.0
    static_person_clear: float = 0.4
    cv_accel_sigma: float = 2.0
    cv_position_sigma: float = 0.02
    cv_max_speed: float = 2.5
    cv_pair_distance: float = 0.45
    cv_confirm_hits: int = 4
    cv_confirm_move: float = 0.15
    cv_tentative_timeout_s: float = 0.3

    @staticmethod
    def from_config(config: dict[str, Any] | None) -> TrackingParams:
        """Parameters from the merged configuration's ``[tracking]`` section."""
        section = dict((config or {}).get("tracking", {}))
        for key in ("lock_half_angle", "lock_wide_half_angle"):
            if f"{key}_deg" in section:
                section[key] = math.radians(float(section.pop(f"{key}_deg")))
        params = dataclass_from_section(TrackingParams, section, "tracking")
        if params.method not in METHODS:
            raise ValueError(
                f"[tracking] method: {params.method!r} is not one of {', '.join(METHODS)}"
            )
        if params.particles < 1:
            raise ValueError("[tracking] particles: must be at least 1")
        return params


# --------------------------------------------------------------------------- observations


@dataclass(frozen=True)
class LegObservations:
    """Segments and leg observations of one frame (robot frame, m).

    ``points`` (N×2) are all valid returns in beam order, ``scan_index``/``beam_index`` (N,)
    say where each came from, ``segment`` (N,) its cluster id; ``legs`` (M×2) are the leg
    observation centres, ``leg_segment`` (M,) their cluster ids; ``structure`` (K×2) are the
    points of clusters too large to be legs (static structure for the initiation check).
    """

    points: np.ndarray
    scan_index: np.ndarray
    beam_index: np.ndarray
    segment: np.ndarray
    legs: np.ndarray
    leg_segment: np.ndarray
    structure: np.ndarray


def scan_points(scans: tuple[LaserScan, ...] | list[LaserScan]) -> tuple[np.ndarray, ...]:
    """All valid returns of ``scans`` in the robot frame: (points N×2, scan index, beam index).

    Non-finite ranges and ranges outside [range_min, range_max) are dropped; a scan whose
    ranges are not a 1-D array is skipped.
    """
    pts, sidx, bidx = [], [], []
    for i, scan in enumerate(scans):
        r = np.asarray(scan.ranges, dtype=float)
        if r.ndim != 1 or r.size == 0:
            continue
        with np.errstate(invalid="ignore"):
            valid = np.isfinite(r) & (r >= scan.range_min) & (r < scan.range_max)
        beams = np.flatnonzero(valid)
        a = scan.angle_min + scan.angle_increment * beams
        rv = r[beams]
        local = np.column_stack([rv * np.cos(a), rv * np.sin(a)])
        pts.append(scan.mount.transform_points(local))
        sidx.append(np.full(beams.size, i, dtype=np.int32))
        bidx.append(beams.astype(np.int32))
    if not pts:
        empty = np.zeros((0, 2))
        return empty, np.zeros(0, np.int32), np.zeros(0, np.int32)
    return np.concatenate(pts), np.concatenate(sidx), np.concatenate(bidx)


def extract_legs(
    points: np.ndarray,
    scan_index: np.ndarray,
    beam_index: np.ndarray,
    cluster_distance: float = 0.1,
    min_size: float = 0.05,
    max_size: float = 0.6,
) -> LegObservations:
    """Cluster consecutive points and keep leg-sized clusters (thesis §5.1.2), vectorized.

    A new cluster starts where consecutive points are more than ``cluster_distance`` apart or
    belong to different scans. A cluster's size is the distance between its first and last
    point; leg observations are clusters with min_size <= size <= max_size, at the centroid.
    """
    n = len(points)
    if n == 0:
        z = np.zeros((0, 2))
        zi = np.zeros(0, np.int64)
        return LegObservations(points, scan_index, beam_index, zi, z, zi, z)
    gaps = np.hypot(*(np.diff(points, axis=0).T)) > cluster_distance
    gaps |= np.diff(scan_index) != 0
    starts = np.concatenate([[0], np.flatnonzero(gaps) + 1])
    ends = np.concatenate([starts[1:], [n]])  # exclusive
    segment = np.repeat(np.arange(len(starts)), ends - starts)
    size = np.hypot(*(points[ends - 1] - points[starts]).T)
    counts = ends - starts
    sums = np.add.reduceat(points, starts, axis=0)
    centres = sums / counts[:, None]
    is_leg = (size >= min_size) & (size <= max_size)
    is_structure = size > max_size
    return LegObservations(
        points=points,
        scan_index=scan_index,
        beam_index=beam_index,
        segment=segment,
        legs=centres[is_leg],
        leg_segment=np.flatnonzero(is_leg),
        structure=points[is_structure[segment]],
    )


def merge_legs(legs: np.ndarray, merge_distance: float) -> np.ndarray:
    """Merge pairs of leg observations that are mutual nearest neighbours within
    ``merge_distance`` (m) into their midpoint; others pass unchanged. Returns M'×2."""
    m = len(legs)
    if m < 2 or merge_distance <= 0:
        return legs.copy()
    d = np.hypot(legs[:, None, 0] - legs[None, :, 0], legs[:, None, 1] - legs[None, :, 1])
    np.fill_diagonal(d, np.inf)
    nn = np.argmin(d, axis=1)
    idx = np.arange(m)
    mutual = (nn[nn] == idx) & (d[idx, nn] <= merge_distance)
    first = mutual & (idx < nn)
    merged = 0.5 * (legs[first] + legs[nn[first]])
    keep = ~mutual
    return np.concatenate([legs[keep], merged])


def _pairwise(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    if len(a) == 0 or len(b) == 0:
        return np.zeros((len(a), len(b)))
    return np.hypot(a[:, None, 0] - b[None, :, 0], a[:, None, 1] - b[None, :, 1])


def _greedy_pairs(d: np.ndarray, gate: float | np.ndarray) -> list[tuple[int, int]]:
    """Nearest-first one-to-one pairs (row, col) with distance <= gate (a scalar, or one
    gate per row)."""
    if d.size == 0:
        return []
    gates = np.broadcast_to(np.asarray(gate, float), (d.shape[0],))
    order = np.argsort(d, axis=None)
    rows, cols = np.unravel_index(order, d.shape)
    used_r, used_c, pairs = set(), set(), []
    top = float(gates.max())
    for r, c in zip(rows.tolist(), cols.tolist(), strict=True):
        if d[r, c] > top:
            break
        if d[r, c] > gates[r] or r in used_r or c in used_c:
            continue
        used_r.add(r)
        used_c.add(c)
        pairs.append((r, c))
    return pairs


def _hungarian_pairs(d: np.ndarray, gate: float | np.ndarray) -> list[tuple[int, int]]:
    """Minimum-total-distance one-to-one pairs with distance <= gate (scalar or per row)."""
    if d.size == 0:
        return []
    gates = np.broadcast_to(np.asarray(gate, float), (d.shape[0],))
    ok = d <= gates[:, None]
    cost = np.where(ok, d, 1e6)
    rows, cols = linear_sum_assignment(cost)
    return [(r, c) for r, c in zip(rows.tolist(), cols.tolist(), strict=True) if ok[r, c]]


def _systematic_resample(weights: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    """Indices (F×P) of systematic resampling of each row of ``weights`` (F×P, unnormalized),
    vectorized over rows."""
    f, p = weights.shape
    w = weights / weights.sum(axis=1, keepdims=True)
    cum = np.cumsum(w, axis=1)
    cum[:, -1] = 1.0
    offsets = np.arange(f)[:, None]
    positions = (rng.random((f, 1)) + np.arange(p)[None, :]) / p + offsets
    idx = np.searchsorted((cum + offsets).ravel(), positions.ravel(), side="left")
    idx = np.minimum(idx, (offsets + 1).ravel().repeat(p) * p - 1)
    return idx.reshape(f, p) - offsets * p


# --------------------------------------------------------------------------- tracker


@dataclass
class _Track:
    id: int
    last_seen: float
    created: float
    hits: int = 1
    moved: float = 0.0
    confirmed: bool = True
    origin: np.ndarray = field(default_factory=lambda: np.zeros(2))
    velocity: np.ndarray = field(default_factory=lambda: np.zeros(2))
    last_mean: np.ndarray = field(default_factory=lambda: np.zeros(2))
    occluded: float = 0.0  # s of the current unseen spell spent hidden (guide only)
    replaced: bool = False  # the guide's filter handed over to a new track (ends quietly)
    anchor: np.ndarray | None = None  # odometry-frame position when it last moved 0.3 m
    last_moved: float = -math.inf  # time (s) it last moved 0.3 m (from its creation on)
    still_anchor: np.ndarray | None = None  # odometry-frame mean when it last moved (guide)
    still_since: float = -math.inf  # time (s) since which the mean stayed near still_anchor


def line_of_sight(
    scans: tuple[LaserScan, ...], xy: np.ndarray, margin: float, half_width: float = 0.15
) -> bool | None:
    """Whether any lidar has a clear view of the robot-frame point ``xy`` (m): True when the
    beams of some scan covering ±``half_width`` m around it all return no closer than
    ``margin`` m in front of it (so a person there would be seen), False when every scan that
    covers the point has a return well in front of it (a wall or door frame hides it),
    None when no scan covers it."""
    covered = False
    for scan in scans:
        r = np.asarray(scan.ranges, dtype=float)
        if r.ndim != 1 or r.size == 0 or scan.angle_increment == 0:
            continue
        q = scan.mount.inverse_transform_points(np.asarray(xy, float)[None, :])[0]
        dist = float(np.hypot(q[0], q[1]))
        if dist < 1e-6:
            continue
        a = math.atan2(q[1], q[0])
        inc = abs(scan.angle_increment)
        k = int(math.ceil(math.atan2(half_width, dist) / inc))
        centre = int(round((a - scan.angle_min) / scan.angle_increment))
        lo, hi = max(0, centre - k), min(r.size, centre + k + 1)
        if hi <= lo:
            continue
        covered = True
        seg = r[lo:hi]
        with np.errstate(invalid="ignore"):
            ok = np.isfinite(seg) & (seg >= scan.range_min) & (seg < scan.range_max)
        if not (ok & (seg < dist - margin)).any():
            return True
    return False if covered else None


class StaticEvidence:
    """How long each 0.1 m cell of the floor has been seen occupied, recently: a small
    evidence grid in the **odometry frame** (the chair's dead-reckoned frame; its drift over
    the decay time is a few cm), so the tracker knows static structure without the SLAM map.

    Every frame each cell hit by a return (within ``radius`` m of the chair) gains the
    frame's duration ``dt`` (s); evidence decays with time constant ``tau_s``, so a cell that
    has been occupied in every frame for T s holds about T s (for T << tau). Furniture legs,
    wall fragments at grazing angles and door frames build evidence while the chair sees
    them; a walking person's feet stay in a cell for a fraction of a second. The grid is
    ``size`` × ``size`` cells, re-centred on the chair (by whole cells, contents shifted)
    when it comes within a quarter of the grid of an edge; cells shifted out are forgotten.
    """

    def __init__(
        self, cell: float = 0.1, tau_s: float = 10.0, size: int = 256, radius: float = 4.0
    ) -> None:
        if cell <= 0 or tau_s <= 0 or size < 16:
            raise ValueError("StaticEvidence: cell, tau_s must be positive and size >= 16")
        self.cell, self.tau, self.size, self.radius = cell, tau_s, int(size), radius
        self.ev = np.zeros((self.size, self.size), np.float32)  # evidence (s) at ``tl``
        self.tl = np.zeros((self.size, self.size), np.float32)  # last update time (s)
        self.origin: np.ndarray | None = None  # odometry-frame position of cell (0, 0)
        self.t0 = 0.0  # times are stored relative to this (float32 precision)

    def _recentre(self, centre: np.ndarray) -> None:
        half = self.size * self.cell / 2
        if self.origin is None:
            self.origin = np.floor((centre - half) / self.cell) * self.cell
            return
        rel = (centre - self.origin) / self.cell
        q = self.size / 4
        if (rel < q).any() or (rel > self.size - q).any():
            new = np.floor((centre - half) / self.cell) * self.cell
            shift = np.round((new - self.origin) / self.cell).astype(int)
            ev, tl = np.zeros_like(self.ev), np.zeros_like(self.tl)
            n = self.size
            sx, sy = int(shift[0]), int(shift[1])
            if abs(sx) < n and abs(sy) < n:
                src = (slice(max(sx, 0), n + min(sx, 0)), slice(max(sy, 0), n + min(sy, 0)))
                dst = (slice(max(-sx, 0), n + min(-sx, 0)), slice(max(-sy, 0), n + min(-sy, 0)))
                ev[dst], tl[dst] = self.ev[src], self.tl[src]
            self.ev, self.tl, self.origin = ev, tl, new

    def _cells(self, pts: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        assert self.origin is not None
        ij = np.floor((pts - self.origin) / self.cell).astype(np.int64)
        ok = ((ij >= 0) & (ij < self.size)).all(axis=1)
        return ij, ok

    def add(self, pts_odo: np.ndarray, chair_odo: np.ndarray, time: float, dt: float) -> None:
        """Add one frame's returns (N×2, odometry frame) seen from ``chair_odo`` (2,)."""
        self._recentre(np.asarray(chair_odo, float))
        if len(pts_odo) == 0 or dt <= 0:
            return
        near = np.hypot(*(pts_odo - chair_odo).T) <= self.radius
        ij, ok = self._cells(pts_odo[near])
        ij = ij[ok]
        if len(ij) == 0:
            return
        flat = np.unique(ij[:, 0] * self.size + ij[:, 1])
        ev, tl = self.ev.reshape(-1), self.tl.reshape(-1)
        t = np.float32(time - self.t0)
        ev[flat] = ev[flat] * np.exp((tl[flat] - t) / self.tau) + np.float32(dt)
        tl[flat] = t

    def evidence(self, pts_odo: np.ndarray, time: float, reach: int = 0) -> np.ndarray:
        """Decayed evidence (s) at the points (N×2, odometry frame): the largest over the
        (2·reach + 1)² cells around each point's cell; 0 outside the grid."""
        out = np.zeros(len(pts_odo))
        if self.origin is None or len(pts_odo) == 0:
            return out
        ij, _ = self._cells(np.asarray(pts_odo, float))
        t = time - self.t0
        for di in range(-reach, reach + 1):
            for dj in range(-reach, reach + 1):
                i, j = ij[:, 0] + di, ij[:, 1] + dj
                ok = (i >= 0) & (i < self.size) & (j >= 0) & (j < self.size)
                if not ok.any():
                    continue
                e = self.ev[i[ok], j[ok]] * np.exp((self.tl[i[ok], j[ok]] - t) / self.tau)
                out[ok] = np.maximum(out[ok], e)
        return out


class PeopleTracker:
    """Multi-person particle-filter tracker (no pluggy; the plug-in wraps it).

    ``update(time, odom_pose, scans)`` runs one frame and returns the TrackingResult;
    ``lock_guide(time)`` selects the guide. Particles of all filters are one array
    (F × P × D, D = 2 for ``thesis``, 4 for ``cv``).
    """

    def __init__(self, params: TrackingParams, rng: np.random.Generator | None = None) -> None:
        self.p = params
        self.rng = rng if rng is not None else np.random.default_rng(0)
        self.dim = 4 if params.method == "cv" else 2
        self.particles = np.zeros((0, params.particles, self.dim))
        self.tracks: list[_Track] = []
        self.next_id = 1
        self.guide_id: int | None = None
        self.prev_pose: Pose2D | None = None
        self.prev_time: float | None = None
        self.prev_legs = np.zeros((0, 2))
        self.prev_structure = np.zeros((0, 2))
        self.last_obs: LegObservations | None = None
        self.last_result: TrackingResult | None = None
        # guide_occlusion: the chair's accumulated odometry pose and the guide's observed
        # positions in that frame [(t, x, y)], for a constant-velocity coast while unseen
        self.odo = Pose2D()
        self.guide_hist: list[tuple[float, float, float]] = []
        self.guide_occluded = False
        # guide_phantom_s: the unseen guide's estimate stands still in plain view
        self.guide_phantom = False
        self._static_ok = False
        # guide_reacquire_new: the other leg observations (odometry frame) of the last frame
        # in which the guide was seen
        self._seen_without_guide = np.zeros((0, 2))
        self.static = (
            StaticEvidence(params.static_cell, params.static_tau_s, radius=params.static_range)
            if params.static_evidence
            else None
        )

    # ----------------------------------------------------------------- helpers
    def means(self) -> np.ndarray:
        """Current estimates (F×2, robot frame)."""
        if len(self.tracks) == 0:
            return np.zeros((0, 2))
        return self.particles[:, :, :2].mean(axis=1)

    def _new_track(self, pos: np.ndarray, time: float, confirmed: bool) -> _Track:
        p = self.p
        noise = self.rng.normal(0.0, p.observation_sigma, (p.particles, 2))
        block = np.zeros((1, p.particles, self.dim))
        block[0, :, :2] = pos + noise
        if self.dim == 4:
            block[0, :, 2:] = self.rng.normal(0.0, 0.5, (p.particles, 2))
        self.particles = np.concatenate([self.particles, block])
        track = _Track(self.next_id, time, time, confirmed=confirmed, origin=pos.copy())
        track.last_mean = pos.copy()
        self.next_id += 1
        self.tracks.append(track)
        return track

    def _remove(self, keep: np.ndarray) -> None:
        self.particles = self.particles[keep]
        self.tracks = [t for t, k in zip(self.tracks, keep, strict=True) if k]

    def _predict(self, delta: Pose2D, dt: float) -> None:
        if len(self.tracks) == 0:
            return
        p = self.p
        f, n, _ = self.particles.shape
        flat = self.particles.reshape(-1, self.dim)
        c, s = math.cos(delta.theta), math.sin(delta.theta)
        rot = np.array([[c, -s], [s, c]])
        scale = math.sqrt(max(dt, 1e-3) / _NOMINAL_DT)
        if self.dim == 4:
            flat[:, :2] += flat[:, 2:] * dt
            flat[:, 2:] += self.rng.normal(
                0.0, p.cv_accel_sigma * math.sqrt(max(dt, 1e-3)), (f * n, 2)
            )
            speed = np.hypot(flat[:, 2], flat[:, 3])
            too_fast = speed > p.cv_max_speed
            flat[too_fast, 2:] *= (p.cv_max_speed / speed[too_fast])[:, None]
            flat[:, :2] += self.rng.normal(0.0, p.cv_position_sigma * scale, (f * n, 2))
            # velocities are relative to the ground: rotate into the new frame
            flat[:, 2:] = flat[:, 2:] @ rot
        else:
            flat[:, :2] += self.rng.normal(0.0, p.motion_sigma * scale, (f * n, 2))
        # positions: previous robot frame -> current robot frame
        flat[:, :2] = (flat[:, :2] - np.array([delta.x, delta.y])) @ rot
        self.particles = flat.reshape(f, n, self.dim)

    def _gates(self, time: float) -> np.ndarray:
        """Association gate (m) per filter: ``association_gate``, and for the guide's filter
        while it is unseen (occluded by a door frame or a passer-by) a gate that grows by
        ``guide_gate_growth`` m per s unseen up to ``guide_max_gate`` (the guide walks on
        while the estimate stands still)."""
        p = self.p
        gates = np.full(len(self.tracks), p.association_gate)
        for i, t in enumerate(self.tracks):
            if t.id == self.guide_id:
                unseen = max(0.0, time - t.last_seen - 0.1)
                gates[i] = min(p.guide_max_gate, p.association_gate + p.guide_gate_growth * unseen)
        return gates

    def guide_velocity(self) -> np.ndarray:
        """The guide's ground velocity (m/s) in the odometry frame: a least-squares line
        through its observed positions of the last ``guide_velocity_window_s`` (zero with
        less than half of the window observed), capped at ``guide_max_speed``."""
        p = self.p
        h = self.guide_hist
        if len(h) < 3:
            return np.zeros(2)
        arr = np.asarray(h)
        t = arr[:, 0] - arr[-1, 0]
        if -t[0] < p.guide_velocity_window_s / 2:
            return np.zeros(2)
        tc = t - t.mean()
        den = float((tc**2).sum())
        if den <= 1e-9:
            return np.zeros(2)
        v = (tc[:, None] * (arr[:, 1:] - arr[:, 1:].mean(axis=0))).sum(axis=0) / den
        speed = float(np.hypot(*v))
        if speed > p.guide_max_speed:
            v *= p.guide_max_speed / speed
        return v

    def _coast_guide(self, dt: float, time: float) -> None:
        """guide_occlusion: while the guide's filter is unseen (since the previous frame),
        move its particles with the guide's last velocity (constant-velocity coast, at most
        ``guide_coast_s`` after the last observation). The ``cv`` particles coast by
        themselves. With ``guide_coast_tau_s`` > 0 the coast velocity decays with
        exp(-unseen / tau) (sixth pass)."""
        gi = self._guide_index()
        if gi is None or dt <= 0 or self.dim == 4:
            return  # cv particles carry their own velocity
        t = self.tracks[gi]
        if self.prev_time is None or t.last_seen >= time - dt - 1e-9:
            return  # seen in the previous frame: the filter follows the observations
        if time - t.last_seen > self.p.guide_coast_s:
            return
        v_odo = self.guide_velocity()
        if self.p.guide_coast_tau_s > 0:
            # a person's velocity decorrelates: the coast slows with exp(-unseen / tau), so
            # it runs at most speed x tau past the last observation (a guide who stopped
            # behind a passer-by no longer has its estimate carried 2 m on into clutter)
            v_odo = v_odo * math.exp(-(time - t.last_seen) / self.p.guide_coast_tau_s)
        c, s = math.cos(self.odo.theta), math.sin(self.odo.theta)
        v = np.array([c * v_odo[0] + s * v_odo[1], -s * v_odo[0] + c * v_odo[1]])
        self.particles[gi, :, :2] += v * dt

    def _guide_index(self) -> int | None:
        if self.guide_id is None:
            return None
        for i, t in enumerate(self.tracks):
            if t.id == self.guide_id:
                return i
        return None

    def _reacquire_ok(self, z: np.ndarray, delta: Pose2D) -> bool:
        """An observation beyond the normal gate may re-acquire the unseen guide only when
        no static structure of the previous scan lies within ``init_structure_radius`` of it
        (the filter must not latch onto a door frame or a table leg)."""
        if len(self.prev_structure) == 0:
            return True
        st = delta.inverse_transform_points(self.prev_structure)
        return bool(np.hypot(*(st - z).T).min() > self.p.init_structure_radius)

    def _was_there(self, z: np.ndarray) -> bool:
        """``guide_reacquire_new``: whether a leg observation was already within 0.2 m of
        the robot-frame point ``z`` when the guide was last seen (elsewhere): a post, a
        table leg or a person standing there then is not the guide coming out of hiding."""
        if not self.p.guide_reacquire_new or len(self._seen_without_guide) == 0:
            return False
        w = self.odo.transform_points(np.asarray(z, float)[None, :])[0]
        return bool(np.hypot(*(self._seen_without_guide - w).T).min() <= 0.2)

    def _reach_candidate(
        self,
        gi: int,
        zs: np.ndarray,
        unused: np.ndarray,
        static_z: np.ndarray,
        legs: np.ndarray,
        delta: Pose2D,
        time: float,
        phantom: bool = False,
    ) -> int | None:
        """``guide_reach_speed``: the observation that may re-acquire the unseen guide
        beyond its gate, or None. The guide walks at most ``guide_reach_speed`` m/s, so while
        unseen for u s it is within ``association_gate`` + speed·u (at most
        ``guide_reach_max``) of where it was last seen (odometry frame), whatever the coast
        predicted (a guide turning 90° through a door while the coast carries the estimate
        straight on). Only after ``guide_reach_min_s`` unseen (short gaps are the gate's).
        Candidates: observations no filter took, with two legs (``legs``: the frame's leg
        observations, see :meth:`_two_legs`), not on static evidence, with no static
        structure of the previous scan within ``init_structure_radius``, not within
        ``association_gate`` of another estimate; the one nearest the last-seen position
        wins (the coast may have gone the wrong way). While the estimate is a ``phantom``
        the reach is capped by :meth:`_reach_cap` instead."""
        p = self.p
        if not self.guide_hist:
            return None
        unseen = time - self.tracks[gi].last_seen
        if unseen < p.guide_reach_min_s:
            return None
        reach = min(self._reach_cap(phantom), p.association_gate + p.guide_reach_speed * unseen)
        _, lx, ly = self.guide_hist[-1]
        last = self.odo.inverse_transform_points(np.array([[lx, ly]]))[0]
        ok = unused & ~static_z & (np.hypot(*(zs - last).T) <= reach)
        if ok.any():
            # a person, not clutter seen from a moving chair: two legs there
            ok &= self._two_legs(zs, legs)
        if len(self.tracks) > 1:
            # true distances (dmat is inf where static evidence kept a filter off)
            others = _pairwise(np.delete(self.means(), gi, axis=0), zs)
            ok &= others.min(axis=0) > p.association_gate
        cand = np.flatnonzero(ok)
        cand = [
            c
            for c in cand.tolist()
            if self._reacquire_ok(zs[c], delta) and not self._was_there(zs[c])
        ]
        if not cand:
            return None
        d = np.hypot(*(zs[cand] - last).T)
        return cand[int(np.argmin(d))]

    def _guide_hidden(
        self, scans: tuple[LaserScan, ...], points: np.ndarray, pred: np.ndarray, unseen: float
    ) -> bool:
        """Whether the unseen guide may be hidden from both lidars (robot frame, m): the
        coasted prediction ``pred`` is behind a wall or door frame, or (with
        ``guide_reach_speed``) one of the places it could have walked to since it was last
        seen is: eight points on the circle of radius min(speed·``unseen``,
        ``guide_reach_max``) round the last-seen position and the point halfway to the
        prediction, each only when the straight way to it from the last-seen position has
        no return of this frame (``points``) within 0.15 m (the guide cannot walk through a
        wall). A guide who turned through a door beside the chair's path is hidden by the
        door's frame while the straight coast runs on in plain view."""
        p = self.p
        if line_of_sight(scans, pred, p.guide_occlusion_margin) is False:
            return True
        if p.guide_reach_speed <= 0 or not self.guide_hist:
            return False
        _, lx, ly = self.guide_hist[-1]
        last = self.odo.inverse_transform_points(np.array([[lx, ly]]))[0]
        r = min(p.guide_reach_max, p.guide_reach_speed * unseen)
        if r < 0.2:
            return False
        a = np.arange(8) * (math.pi / 4)
        ends = np.vstack([last + r * np.column_stack([np.cos(a), np.sin(a)]), (last + pred) / 2])
        if len(points):
            near = points[np.hypot(*(points - last).T) <= r + 0.2]
            if len(near):
                # distance of every return to every way last -> end (segments)
                d = ends - last
                rel = near[None, :, :] - last[None, None, :]
                u = np.clip((rel * d[:, None, :]).sum(-1) / (d**2).sum(-1)[:, None], 0.0, 1.0)
                gap = np.hypot(*(rel - u[:, :, None] * d[:, None, :]).transpose(2, 0, 1))
                ends = ends[(gap > 0.15).all(axis=1)]
        return any(line_of_sight(scans, q, p.guide_occlusion_margin) is False for q in ends)

    def _reach_cap(self, phantom: bool) -> float:
        """The largest distance (m) from the guide's last-seen position at which the unseen
        guide may be re-acquired on an observation no filter took (:meth:`_reach_candidate`):
        ``guide_reach_max``, or while its estimate is a phantom (:meth:`_phantom`)
        ``guide_phantom_reach`` when that is larger (tenth pass: the guide walked on and
        waits, standing still, 3-4 m beyond the stale estimate in plain view). Hand-overs to
        tracks (:meth:`_reach_handover`) keep ``guide_reach_max``: a walker's track is not
        the waiting guide."""
        if phantom:
            return max(self.p.guide_reach_max, self.p.guide_phantom_reach)
        return self.p.guide_reach_max

    def _phantom(self, t: _Track, m: np.ndarray, time: float, scans: tuple[LaserScan, ...]) -> bool:
        """``guide_phantom_s`` (> 0): whether the unseen guide's estimate (track ``t``,
        robot-frame mean ``m``, m) is a phantom, not a person hidden by a wall or door frame:
        during the current unseen spell its mean (odometry frame) has stayed within
        ``guide_phantom_radius`` of one spot for ``guide_phantom_s`` s (the coast is over),
        and a lidar has a clear view of that spot (:func:`line_of_sight` True: a person
        standing there would be seen). Then only the guide's reach can be hidden (it walked
        on behind the wall while the estimate stayed at the jamb), and the chair, turning to
        face an estimate 1-2 m away, will never come round to see it: the occlusion grace no
        longer applies. A guide waiting hidden behind a wall keeps its grace (its estimate
        is behind the wall too), and a guide standing in plain view is seen, so never
        unseen for long."""
        p = self.p
        if p.guide_phantom_s <= 0 or t.still_anchor is None:
            return False
        if time - max(t.still_since, t.last_seen) < p.guide_phantom_s:
            return False
        return line_of_sight(scans, m, p.guide_occlusion_margin) is True

    def _reach_handover(
        self,
        gi: int,
        legs: np.ndarray,
        time: float,
        seen: set[int],
        phantom: bool = False,
    ) -> None:
        """``guide_reach_speed``: a track started since the guide was last seen (on one leg
        of the guide coming back into view, before both legs showed) that is seen now (its
        index in ``seen``: it got an observation this frame), has
        two legs (``legs``: this frame's leg observations) and lies within the guide's reach
        of its last-seen position (odometry frame) becomes the guide; the old filter ends
        without a loss. The closest to the last-seen position wins. While the guide's
        estimate is a ``phantom`` (:meth:`_phantom`, decided by the caller for this frame),
        any track that moved 0.3 m within ``static_track_s`` qualifies too, not only those
        born since."""
        p = self.p
        g = self.tracks[gi]
        unseen = time - g.last_seen
        if unseen < p.guide_reach_min_s or not self.guide_hist:
            return
        reach = min(p.guide_reach_max, p.association_gate + p.guide_reach_speed * unseen)
        _, lx, ly = self.guide_hist[-1]
        last = self.odo.inverse_transform_points(np.array([[lx, ly]]))[0]
        means = self.means()
        young = [
            i
            for i, t in enumerate(self.tracks)
            if i != gi
            and i in seen
            and (
                t.created > g.last_seen
                or (phantom and t.confirmed and time - t.last_moved <= p.static_track_s)
            )
        ]
        if not young:
            return
        d = np.hypot(*(means[young] - last).T)
        two = self._two_legs(means[young], legs)
        ok = (d <= reach) & two
        if not ok.any():
            return
        j = young[int(np.argmin(np.where(ok, d, np.inf)))]
        g.replaced = True
        self.guide_phantom = False
        self.guide_id = self.tracks[j].id
        self.tracks[j].confirmed = True

    def _absorb_twins(self, gi: int, meas: dict[int, np.ndarray], time: float) -> None:
        """``guide_twin_radius`` (seventh pass): a second filter within this distance (m) of
        the guide's estimate is the guide (a filter started on one of its legs): it ends,
        and when it took this frame's observation while the guide's filter got none, the
        guide's filter takes that observation. Only while the guide was seen within
        ``guide_lost_timeout_s`` and only for observations that were not there while it
        was in view (``guide_reacquire_new``). A standing guide whose two legs merge into
        one observation fed the twin every frame and was lost "not seen for 1.0 s" with
        its estimate on the true guide (procedural 15)."""
        p = self.p
        g = self.tracks[gi]
        if time - g.last_seen > p.guide_lost_timeout_s:
            return
        means = self.means()
        d = np.hypot(*(means - means[gi]).T)
        for j in np.flatnonzero(d <= p.guide_twin_radius).tolist():
            if j == gi or self.tracks[j].replaced:
                continue
            if j in meas and gi not in meas and not self._was_there(meas[j]):
                meas[gi] = meas.pop(j)
            self.tracks[j].replaced = True
            meas.pop(j, None)

    def _person_positions(self, time: float) -> np.ndarray:
        """Robot-frame means (K×2) of the guide's track and of tracks that moved within
        ``static_track_s``: where returns are people, not static structure."""
        if not self.tracks:
            return np.zeros((0, 2))
        means = self.means()
        keep = [
            i
            for i, t in enumerate(self.tracks)
            if t.id == self.guide_id or time - t.last_moved <= self.p.static_track_s
        ]
        return means[keep, :2] if keep else np.zeros((0, 2))

    def _on_static(self, legs: np.ndarray, time: float, reach: int = 0) -> np.ndarray:
        """Mask of robot-frame points that lie on static evidence (cells occupied for at
        least ``static_min_s`` recently, within ``reach`` cells); all False when the
        evidence grid is off."""
        if self.static is None or not self._static_ok or len(legs) == 0:
            return np.zeros(len(legs), bool)
        ev = self.static.evidence(self.odo.transform_points(legs), time, reach)
        return ev >= self.p.static_min_s

    def _measurements(self, legs: np.ndarray) -> np.ndarray:
        if self.p.method == "cv":
            return legs  # legs are fused per track in _associate_cv
        return merge_legs(legs, self.p.merge_distance)

    def _associate_cv(
        self, means: np.ndarray, legs: np.ndarray, static: np.ndarray | None = None
    ) -> tuple[dict[int, np.ndarray], np.ndarray]:
        """Hungarian association of leg observations to tracks; the second leg of a person
        (an unused observation within cv_pair_distance of the first and within the gate)
        joins the measurement. Returns {track index: measurement} and the unused mask."""
        p = self.p
        d = _pairwise(means, legs)
        if static is not None and static.any() and len(self.tracks):
            others = np.array([t.id != self.guide_id for t in self.tracks])
            d[np.ix_(others, static)] = np.inf
        gates = self._gates(self.prev_time if self.prev_time is not None else 0.0)
        pairs = _hungarian_pairs(d, gates)
        used = np.zeros(len(legs), bool)
        for _, c in pairs:
            used[c] = True
        meas: dict[int, np.ndarray] = {}
        for r, c in sorted(pairs, key=lambda rc: d[rc[0], rc[1]]):
            z = legs[c]
            cand = np.flatnonzero(~used)
            if cand.size:
                dl = np.hypot(*(legs[cand] - z).T)
                dm = d[r, cand]
                ok = (dl <= p.cv_pair_distance) & (dm <= gates[r])
                if ok.any():
                    j = cand[np.argmin(np.where(ok, dl, np.inf))]
                    used[j] = True
                    z = 0.5 * (z + legs[j])
            meas[r] = z
        return meas, ~used

    # ----------------------------------------------------------------- main update
    def update(
        self, time: float, odom_pose: Pose2D | None, scans: tuple[LaserScan, ...]
    ) -> TrackingResult:
        """Run one frame: ``odom_pose`` is the chair's odometry pose (None: not moving),
        ``scans`` the frame's scans. Returns people and the guide in the robot frame."""
        p = self.p
        events: list[Event] = []
        delta = Pose2D()
        if odom_pose is not None and self.prev_pose is not None:
            delta = self.prev_pose.between(odom_pose)
        dt = _NOMINAL_DT if self.prev_time is None else max(0.0, time - self.prev_time)
        self.prev_pose = odom_pose if odom_pose is not None else self.prev_pose
        self.prev_time = time
        # static evidence needs odometry: without it (a recording with scans only) the grid
        # would sit in the moving laser frame, where a person followed at a constant distance
        # looks static
        self._static_ok = odom_pose is not None

        self._predict(delta, dt)
        self.odo = odom_pose if odom_pose is not None else self.odo.compose(delta)
        if p.guide_occlusion:
            self._coast_guide(dt, time)
        pts, sidx, bidx = scan_points(scans)
        obs = extract_legs(pts, sidx, bidx, p.cluster_distance, p.leg_min_size, p.leg_max_size)
        have_scan = len(scans) > 0

        means = self.means()
        if p.method == "cv":
            static_legs = self._on_static(obs.legs, time)
            meas, unused = self._associate_cv(means, obs.legs, static_legs)
            candidates = obs.legs[unused & ~self._on_static(obs.legs, time, reach=1)]
        else:
            zs = self._measurements(obs.legs)
            dmat = _pairwise(means, zs)
            static_z = self._on_static(zs, time)
            if static_z.any() and len(self.tracks):
                # static evidence: a leg-sized return on a cell that has been occupied for
                # static_min_s feeds no filter but the guide's (furniture, wall fragments)
                others = np.array([t.id != self.guide_id for t in self.tracks])
                dmat[np.ix_(others, static_z)] = np.inf
            gates = self._gates(time)
            gi = self._guide_index() if p.guide_occlusion else None
            if gi is not None and gates[gi] > p.association_gate and len(zs):
                far = dmat[gi] > p.association_gate
                cand = np.flatnonzero(far & (dmat[gi] <= gates[gi]))
                # with re-acquisition within reach (fifth pass) an observation beyond the
                # normal gate must also have two legs: the grown gate took a wall fragment
                # 0.9 m away while the guide walked on, and followed it for 8 s
                two = (
                    self._two_legs(zs[cand], obs.legs)
                    if p.guide_reach_speed > 0 and len(cand)
                    else np.ones(len(cand), bool)
                )
                for c, ok2 in zip(cand.tolist(), two.tolist(), strict=True):
                    if (
                        static_z[c]
                        or not ok2
                        or not self._reacquire_ok(zs[c], delta)
                        or self._was_there(zs[c])
                    ):
                        dmat[gi, c] = np.inf
            if (
                gi is not None
                and p.guide_reacquire_new
                and len(zs)
                and time - self.tracks[gi].last_seen > 0.05
            ):
                # the unseen guide (coasting) takes nothing that stood there while it was in
                # view elsewhere, whatever the gate
                for c in np.flatnonzero(dmat[gi] <= gates[gi]).tolist():
                    if self._was_there(zs[c]):
                        dmat[gi, c] = np.inf
            pairs = _greedy_pairs(dmat, gates)
            meas = {r: zs[c] for r, c in pairs}
            unused = np.ones(len(zs), bool)
            for _, c in pairs:
                unused[c] = False
            if gi is not None and gi not in meas and p.guide_reach_speed > 0:
                phantom = self._phantom(self.tracks[gi], means[gi], time, scans)
                c = self._reach_candidate(gi, zs, unused, static_z, obs.legs, delta, time, phantom)
                if c is not None:
                    # the guide reappeared where it could have walked (round a door frame)
                    # but far from the coast: restart its cloud on the observation
                    meas[gi] = zs[c]
                    unused[c] = False
                    noise = self.rng.normal(0.0, p.observation_sigma, (p.particles, 2))
                    self.particles[gi, :, :2] = zs[c] + noise
                else:
                    self._reach_handover(gi, obs.legs, time, set(meas), phantom)
            if p.guide_twin_radius > 0 and self._guide_index() is not None:
                self._absorb_twins(self._guide_index(), meas, time)
            candidates = zs[unused & ~self._on_static(zs, time, reach=1)]

        # weight and resample only the filters with an observation
        if meas:
            rows = np.array(sorted(meas))
            z = np.array([meas[r] for r in rows])
            sub = self.particles[rows]
            d2 = ((sub[:, :, :2] - z[:, None, :]) ** 2).sum(axis=2)
            logw = -0.5 * d2 / p.observation_sigma**2
            w = np.exp(logw - logw.max(axis=1, keepdims=True))
            idx = _systematic_resample(w, self.rng)
            self.particles[rows] = np.take_along_axis(sub, idx[:, :, None], axis=1)
            for r in rows.tolist():
                t = self.tracks[r]
                t.last_seen = time
                t.hits += 1
                if p.guide_reacquire_new and t.id == self.guide_id and len(obs.legs):
                    # what else was there while the guide was in view (its own legs
                    # excluded): none of it may later re-acquire the hidden guide
                    others = obs.legs[np.hypot(*(obs.legs - meas[r]).T) > 0.5]
                    self._seen_without_guide = self.odo.transform_points(others)

        # summarize, velocities, termination
        means = self.means()
        keep = np.ones(len(self.tracks), bool)
        for i, t in enumerate(self.tracks):
            m = means[i]
            if self.dim == 4:
                t.velocity = self.particles[i, :, 2:].mean(axis=0)
            elif dt > 0:
                prev = delta.inverse_transform_points(t.last_mean[None, :])[0]
                t.velocity = 0.8 * t.velocity + 0.2 * (m - prev) / dt
            t.moved = max(
                t.moved,
                float(np.hypot(*(m - delta.inverse_transform_points(t.origin[None, :])[0]))),
            )
            t.origin = delta.inverse_transform_points(t.origin[None, :])[0]
            t.last_mean = m.copy()
            w = self.odo.transform_points(m[None, :])[0]
            if t.id == self.guide_id and (
                t.still_anchor is None
                or math.hypot(w[0] - t.still_anchor[0], w[1] - t.still_anchor[1])
                > p.guide_phantom_radius
            ):
                t.still_anchor, t.still_since = w, time
            if t.anchor is None:
                t.anchor = w
            elif math.hypot(w[0] - t.anchor[0], w[1] - t.anchor[1]) > 0.3:
                t.anchor, t.last_moved = w, time
            if p.method == "cv" and not t.confirmed:
                if t.hits >= p.cv_confirm_hits and t.moved >= p.cv_confirm_move:
                    t.confirmed = True
                elif time - t.last_seen > p.cv_tentative_timeout_s:
                    keep[i] = False
                    continue
            if t.replaced:
                keep[i] = False
                continue
            unseen = time - t.last_seen
            dist = float(np.hypot(*m))
            is_guide = t.id == self.guide_id
            if (
                self.static is not None
                and self._static_ok
                and not is_guide
                and time - max(t.last_moved, t.created) >= p.static_track_s
                and self._on_static(m[None, :], time)[0]
            ):
                # a track that has not moved for static_track_s and sits on static
                # evidence is furniture, not a person: end it quietly
                keep[i] = False
                continue
            limit = p.guide_max_range if is_guide else p.track_radius
            timeout = p.guide_lost_timeout_s if is_guide else p.lost_timeout_s
            lost = unseen > timeout
            if is_guide and p.guide_occlusion:
                if unseen <= 0.0:
                    t.occluded = 0.0
                    self.guide_occluded = False
                    self.guide_phantom = False
                    w = self.odo.transform_points(m[None, :])[0]
                    self.guide_hist.append((time, float(w[0]), float(w[1])))
                    while (
                        self.guide_hist and self.guide_hist[0][0] < time - p.guide_velocity_window_s
                    ):
                        self.guide_hist.pop(0)
                else:
                    # a hidden guide (wall or door frame between a lidar and the prediction)
                    # is not missing: only the time it should have been visible counts
                    self.guide_occluded = self._guide_hidden(scans, obs.points, m, unseen)
                    self.guide_phantom = self._phantom(t, m, time, scans)
                    if self.guide_phantom and p.guide_phantom_ends_grace:
                        # ... but an estimate that stands still in plain view is no person
                        # walking round a door: its unseen time counts toward the 1 s loss
                        self.guide_occluded = False
                    if self.guide_occluded:
                        t.occluded += dt
                    lost = unseen - t.occluded > timeout or unseen > p.guide_occluded_timeout_s
            if lost or dist > limit:
                keep[i] = False
                if is_guide:
                    reason = f"not seen for {unseen:.1f} s" if lost else "out of range"
                    events.append(
                        Event(
                            time,
                            EventKind.GUIDE_LOST,
                            f"I lost sight of you ({reason})",
                            {"id": t.id, "x": float(m[0]), "y": float(m[1])},
                        )
                    )
                    self.guide_id = None
                    self.guide_hist = []
                    self.guide_phantom = False
        if not keep.all():
            self._remove(keep)

        # initiation (§5.1.3) on observations no filter took
        if have_scan and len(candidates):
            self._initiate(candidates, delta, time)

        if self.static is not None and self._static_ok and have_scan:
            # after this frame's checks, so a new arrival is never its own static evidence
            chair = np.array([self.odo.x, self.odo.y])
            pts = obs.points
            people = self._person_positions(time)
            if len(pts) and len(people) and p.static_person_clear > 0:
                # a person standing still (the guide narrating) is not furniture: returns
                # near the guide's or a recently moving track build no evidence, else the
                # spot where the guide stood would later end its new track and leave only
                # furniture for the lock
                d2 = ((pts[:, None, :] - people[None, :, :]) ** 2).sum(-1).min(1)
                pts = pts[d2 > p.static_person_clear**2]
            self.static.add(self.odo.transform_points(pts), chair, time, dt)

        # compare like with like next frame: merged observations (thesis) or raw legs (cv)
        self.prev_legs = obs.legs if p.method == "cv" else zs
        self.prev_structure = obs.structure
        self.last_obs = obs
        result = self._result(time, scans, obs, events)
        self.last_result = result
        return result

    def _initiate(self, candidates: np.ndarray, delta: Pose2D, time: float) -> None:
        p = self.p
        rng_ok = np.hypot(candidates[:, 0], candidates[:, 1]) <= p.init_max_range
        cand = candidates[rng_ok]
        if len(cand) == 0:
            return
        prev_legs = (
            delta.inverse_transform_points(self.prev_legs)
            if len(self.prev_legs)
            else np.zeros((0, 2))
        )
        if len(prev_legs) == 0:
            return
        dmin = _pairwise(cand, prev_legs).min(axis=1)
        moved = (dmin > p.init_min_move) & (dmin <= p.init_max_move)
        cand = cand[moved]
        if len(cand) == 0:
            return
        if len(self.prev_structure):
            structure = delta.inverse_transform_points(self.prev_structure)
            near_structure = (_pairwise(cand, structure) <= p.init_structure_radius).any(axis=1)
            cand = cand[~near_structure]
        for z in cand:
            means = self.means()
            if len(means) and np.hypot(*(means - z).T).min() <= p.init_person_radius:
                continue
            self._new_track(z, time, confirmed=self.p.method != "cv")

    def _result(
        self, time: float, scans: tuple[LaserScan, ...], obs: LegObservations, events: list[Event]
    ) -> TrackingResult:
        means = self.means()
        people = []
        guide = None
        for i, t in enumerate(self.tracks):
            if not t.confirmed and t.id != self.guide_id:
                continue
            sig = float(np.sqrt(self.particles[i, :, :2].var(axis=0).sum()))
            vel = t.velocity
            if self.p.guide_occlusion and t.id == self.guide_id:
                # the guide's velocity from the least-squares fit (smoother than the
                # frame-to-frame mean change), rotated into the robot frame
                vo = self.guide_velocity()
                c, s = math.cos(self.odo.theta), math.sin(self.odo.theta)
                vel = np.array([c * vo[0] + s * vo[1], -s * vo[0] + c * vo[1]])
            est = PersonEstimate(
                id=t.id,
                time=time,
                x=float(means[i, 0]),
                y=float(means[i, 1]),
                vx=float(vel[0]),
                vy=float(vel[1]),
                sigma=sig,
                is_guide=t.id == self.guide_id,
                unseen_s=max(0.0, time - t.last_seen),
            )
            people.append(est)
            if est.is_guide:
                guide = est
        return TrackingResult(
            time=time,
            people=tuple(people),
            guide=guide,
            scans_without_guide=self.remove_guide(scans, obs, guide),
            events=tuple(events),
        )

    def remove_guide(
        self, scans: tuple[LaserScan, ...], obs: LegObservations, guide: PersonEstimate | None
    ) -> tuple[LaserScan, ...]:
        """The scans with the beams of the (up to) two leg segments nearest the guide set to
        ``range_max`` (no return), §5.1.10. Scans are returned unchanged without a guide."""
        if guide is None or len(obs.legs) == 0:
            return tuple(scans)
        d = np.hypot(obs.legs[:, 0] - guide.x, obs.legs[:, 1] - guide.y)
        order = np.argsort(d)[:2]
        order = order[d[order] <= self.p.removal_radius]
        if order.size == 0:
            return tuple(scans)
        segs = obs.leg_segment[order]
        mask = np.isin(obs.segment, segs)
        out = list(scans)
        for si in np.unique(obs.scan_index[mask]).tolist():
            beams = obs.beam_index[mask & (obs.scan_index == si)]
            scan = scans[si]
            ranges = np.array(scan.ranges, dtype=float, copy=True)
            ranges[beams] = scan.range_max
            out[si] = scan.with_ranges(ranges)
        return tuple(out)

    # ----------------------------------------------------------------- guide
    def lock_guide(self, time: float) -> PersonEstimate | None:
        """Lock the closest estimate in front of the chair as the guide (§5.1.8); None when
        nobody stands there.

        The front region is |bearing| <= ``lock_half_angle`` and distance <=
        ``lock_max_distance`` (robot frame, from the axle centre); with
        ``lock_from_observation``, when no estimate is there a filter is started on the
        closest leg observation there (a guide standing still never moved a leg).
        ``lock_recent_s`` (> 0) prefers estimates that moved 0.3 m within that many seconds.

        ``lock_person_like`` (our extension) ranks the candidates instead, the closest of
        the first non-empty tier winning: estimates seen in the last 0.2 s that moved
        recently, with two legs, then with one; estimates seen that are not on static
        evidence, two legs then one; leg observations (both legs of a person merged) not on
        static evidence, two legs then one; two-leg observations on static evidence (a guide
        who stood long enough to become evidence). "Two legs": two leg observations of the
        frame ``lock_pair_min``..``cv_pair_distance`` m apart around it (a person's stance; a
        wheelchair's wheels are 0.6 m apart, a table leg stands alone). Then, with
        ``lock_wide_half_angle`` > ``lock_half_angle``, the person-like tiers with two legs
        (moving estimates, then observations, non-static first) in the wider region (a guide who
        stands where the chair can see it but 40-60° to the side); then, with
        ``lock_near_distance`` > 0, the same within that distance at any bearing (a guide
        who could not get round the chair and announces from beside or behind it); last,
        anything in the front region as the thesis does.
        """
        p = self.p
        if not p.lock_person_like:
            best = self._lock_closest(time, p.lock_half_angle)
        else:
            best = self._lock_ranked(time, p.lock_half_angle, wide=False)
            if best is None and p.lock_wide_half_angle > p.lock_half_angle:
                best = self._lock_ranked(time, p.lock_wide_half_angle, wide=True)
            if best is None and p.lock_near_distance > 0:
                best = self._lock_ranked(time, math.pi, wide=True, reach=p.lock_near_distance)
            if best is None:
                best = self._lock_closest(time, p.lock_half_angle)
        if best is None:
            return None
        t = self.tracks[best]
        t.confirmed = True
        t.last_seen = max(t.last_seen, time)
        if t.id != self.guide_id:
            self.guide_hist = []
        self.guide_id = t.id
        m = self.means()[best]
        return PersonEstimate(
            t.id,
            time,
            float(m[0]),
            float(m[1]),
            float(t.velocity[0]),
            float(t.velocity[1]),
            is_guide=True,
        )

    def _in_front(self, xy: np.ndarray, half: float, reach: float | None = None) -> np.ndarray:
        """Mask of robot-frame points in the lock region of half-angle ``half`` (rad) and
        distance ``reach`` (m; default ``lock_max_distance``)."""
        if len(xy) == 0:
            return np.zeros(0, bool)
        dist = np.hypot(xy[:, 0], xy[:, 1])
        bearing = np.abs(np.arctan2(xy[:, 1], xy[:, 0]))
        limit = self.p.lock_max_distance if reach is None else reach
        return (bearing <= half) & (dist <= limit)

    def _two_legs(self, xy: np.ndarray, legs: np.ndarray) -> np.ndarray:
        """Mask of robot-frame points (a person's centre, or a filter that follows one of
        its legs) with two of the leg observations ``legs`` there: one within
        ``cv_pair_distance``/2 + 0.1 m of the point and another ``lock_pair_min`` to
        ``cv_pair_distance`` m from that one and within ``cv_pair_distance`` + 0.1 m of the
        point (a person's stance; a wheelchair's wheels are 0.6 m apart, a table leg stands
        alone)."""
        out = np.zeros(len(xy), bool)
        if len(legs) < 2 or len(xy) == 0:
            return out
        q = self.p.cv_pair_distance
        d = _pairwise(xy, legs)
        dl = _pairwise(legs, legs)
        pair = (dl >= self.p.lock_pair_min) & (dl <= q)
        for i in np.flatnonzero((d <= q / 2 + 0.1).any(axis=1)).tolist():
            first = d[i] <= q / 2 + 0.1
            second = d[i] <= q + 0.1
            out[i] = bool(pair[np.ix_(first, second)].any())
        return out

    def _closest(self, xy: np.ndarray, tiers: list[np.ndarray]) -> int | None:
        """Index of the point of ``xy`` closest to the chair in the first non-empty mask."""
        dist = np.hypot(xy[:, 0], xy[:, 1]) if len(xy) else np.zeros(0)
        for mask in tiers:
            if mask.any():
                return int(np.argmin(np.where(mask, dist, np.inf)))
        return None

    def _lock_closest(self, time: float, half: float) -> int | None:
        """The thesis lock (with ``lock_recent_s``): the closest estimate in the region, else
        (``lock_from_observation``) a new filter on the closest leg observation there."""
        p = self.p
        means = self.means()
        if len(means):
            ok = self._in_front(means, half)
            if p.lock_recent_s > 0:
                # "I am in front of you" is said by someone who just walked there: prefer
                # estimates that moved within lock_recent_s over long-static ones (a track
                # latched onto furniture or a wall fragment would win on distance alone)
                recent = np.array([time - t.last_moved <= p.lock_recent_s for t in self.tracks])
                if (ok & recent).any():
                    ok &= recent
            best = self._closest(means, [ok])
            if best is not None:
                return best
        if p.lock_from_observation and self.last_obs is not None:
            legs = merge_legs(self.last_obs.legs, p.cv_pair_distance)
            best = self._closest(legs, [self._in_front(legs, half)])
            if best is not None:
                self._new_track(legs[best], time, confirmed=True)
                return len(self.tracks) - 1
        return None

    def _lock_ranked(
        self, time: float, half: float, wide: bool, reach: float | None = None
    ) -> int | None:
        """``lock_person_like``: the candidate of the first non-empty tier (see
        :meth:`lock_guide`) in the region of half-angle ``half`` (and distance ``reach``,
        default ``lock_max_distance``); ``wide``: only moving estimates and two-leg
        observations (non-static first)."""
        p = self.p
        raw = self.last_obs.legs if self.last_obs is not None else np.zeros((0, 2))
        means = self.means()
        if len(means):
            ok = self._in_front(means, half, reach)
            horizon = p.lock_recent_s if p.lock_recent_s > 0 else 10.0
            recent = np.array([time - t.last_moved <= horizon for t in self.tracks])
            seen = np.array([time - t.last_seen <= 0.2 for t in self.tracks])
            static = self._on_static(means, time)
            two = self._two_legs(means, raw)
            ok &= seen
            tiers = [ok & recent & two] if wide else [ok & recent & two, ok & recent]
            if not wide:
                tiers += [ok & ~static & two, ok & ~static]
            best = self._closest(means, tiers)
            if best is not None:
                return best
        if not p.lock_from_observation or len(raw) == 0:
            return None
        legs = merge_legs(raw, p.cv_pair_distance)
        ok = self._in_front(legs, half, reach)
        static = self._on_static(legs, time)
        # a merged observation stands for two legs when two raw legs are there
        two = self._two_legs(legs, raw)
        tiers = [ok & ~static & two, ok & two]
        if not wide:
            tiers.insert(1, ok & ~static)
        best = self._closest(legs, tiers)
        if best is None:
            return None
        self._new_track(legs[best], time, confirmed=True)
        return len(self.tracks) - 1

    def guide(self) -> PersonEstimate | None:
        if self.last_result is None or self.guide_id is None:
            return None
        return self.last_result.guide


# --------------------------------------------------------------------------- plug-in


@dataclass
class TrackingLog:
    """What the plug-in reports, kept for the benchmarks (one row per frame):
    ``times`` (s), ``people`` ((id, x, y) tuples, robot frame, m), ``guide`` (the guide's id
    or None), ``ms`` (wall ms of the update), ``cpu_ms`` (the thread's CPU ms), ``locks`` ((time, success) per lock request),
    ``frames`` (the SensorFrames when recording is on)."""

    times: list[float] = field(default_factory=list)
    people: list[tuple[tuple[int, float, float], ...]] = field(default_factory=list)
    guide: list[int | None] = field(default_factory=list)
    ms: list[float] = field(default_factory=list)
    cpu_ms: list[float] = field(default_factory=list)
    locks: list[tuple[float, bool]] = field(default_factory=list)
    frames: list[SensorFrame] = field(default_factory=list)

    def add(
        self,
        result: TrackingResult,
        ms: float,
        frame: SensorFrame | None = None,
        cpu_ms: float = 0.0,
    ) -> None:
        self.times.append(result.time)
        self.cpu_ms.append(cpu_ms)
        self.people.append(tuple((p.id, p.x, p.y) for p in result.people))
        self.guide.append(result.guide.id if result.guide is not None else None)
        self.ms.append(ms)
        if frame is not None:
            self.frames.append(frame)


class TrackingPlugin:
    """The default ``tourguide.tracking`` plug-in: a PeopleTracker per session."""

    def __init__(self, config: dict[str, Any]) -> None:
        self.params = TrackingParams.from_config(config)
        seed = int((config or {}).get("loop", {}).get("seed", 0))
        self.tracker = PeopleTracker(self.params, np.random.default_rng(seed))
        self.last_ms: float = 0.0
        self.log = TrackingLog()
        #: set True (before the session starts) to keep every frame in ``log.frames``
        #: for replay benchmarks (about 35 kB per frame with two 1081-beam lidars)
        self.record_frames = False

    @hookimpl
    def tourguide_session_start(self, config, clock, rng, body) -> None:
        self.params = TrackingParams.from_config(config)
        self.tracker = PeopleTracker(self.params, rng)
        self.log = TrackingLog()

    @hookimpl
    def tourguide_tracking_update(self, frame: SensorFrame) -> TrackingResult:
        odom: Odometry | None = frame.odometry
        pose = odom.pose if odom is not None else None
        t0, c0 = time.perf_counter(), time.thread_time()
        result = self.tracker.update(frame.time, pose, tuple(frame.scans))
        self.last_ms = (time.perf_counter() - t0) * 1e3
        cpu = (time.thread_time() - c0) * 1e3
        self.log.add(result, self.last_ms, frame if self.record_frames else None, cpu)
        return result

    @hookimpl
    def tourguide_tracking_lock_guide(self, time: float) -> PersonEstimate | None:
        guide = self.tracker.lock_guide(time)
        self.log.locks.append((time, guide is not None))
        return guide

    @hookimpl
    def tourguide_tracking_guide(self) -> PersonEstimate | None:
        return self.tracker.guide()


def make_plugin(config: dict[str, Any]) -> TrackingPlugin:
    """Factory named in DEFAULT_PLUGINS."""
    return TrackingPlugin(config)
