"""The semantic graph and the particle filter over its topology (seed 000 §IV.A, Algorithm 1).

Nodes. The chair's trajectory is sampled every ``node_spacing`` m (1 m). A node keeps its
map-frame pose, its range profile (``scene.profile_from_points``: what the lidars saw around
it), the scene classifier's type probabilities and the place labels the guide gave there
(egocentric tags: "we are in the kitchen").

Regions. Each particle segments the nodes online. The newest nodes form the *open* region;
when a node arrives, the last ``window`` nodes of the open region are split in two by
spectral clustering (the sign of the Fiedler vector of the normalized Laplacian) of the
co-visibility similarity

    W_ij = (v_ij + 10⁻³) · (f + (1 − f) t_i·t_j) · exp(−d_ij / visibility_scale),
    v_ij = ½ (sees(i→j) + sees(j→i)),

where node i sees node j when i's profile in the bearing of j reaches j (line of sight) and
t_i are the nodes' scene-type probabilities (f = ``type_floor``): a lobby or open area with a
wide opening onto the hallway is seen from the hallway as well as a room from inside, and
only its different appearance separates it. The
part without the newest node is detached as a closed region with probability
σ((ncut_threshold − ncut) / ncut_softness) (normalized cut of the split) when both parts have
at least ``min_region_nodes`` nodes; the newest part stays open. Each step the open region
is also merged into a closed region that it sees well (mean co-visibility of its nodes with
that region's nodes within ``merge_radius`` above ``merge_threshold``, again sampled), where
a line of sight through a recorded doorway (within ``door_radius`` of a doorway's narrowest
point) does not count: revisiting the hallway after a room re-joins the hallway region, but
a room entered across the hallway from another, whose doors face each other, does not join
the room it sees through both doors. Splits and merges are drawn from the
session's generator, so particles are different topology samples (Algorithm 1, 1a-1c).
Region edges join regions split apart or visited one after the other.

Doorways. When the chair passed a doorway since the previous node (the free width across
its travel, ``scene.passage_width``, fell below ``door_width``), each particle closes its
open region there with probability ``door_split`` and opens a new one: rooms joined by an
inner door, or facing each other across the hallway, see each other too well for the
co-visibility cut alone. Coming back out through the door, the young region re-joins the
hallway by the merge rule above, but never the region behind the doorway it was opened by
(the kitchen seen from the lounge through their shared door).

Weights (Algorithm 1, 4; 2). A particle's log-likelihood is the semantic evidence for its
segmentation: per region, the Dirichlet-multinomial marginal likelihood of its nodes'
classified types (coherent regions score high), a penalty ``log(conflict_penalty)``
for each extra distinct label tagged inside one region, and ``door_evidence`` (nats: the
log-likelihood ratio of seeing a doorway at a region boundary rather than inside a region)
for each doorway passed that separates two regions. Without that term the marginal's Occam
factor (about 2 log n per region) made every particle that had split two rooms of the same
type lose to one that had not, and resampling kept only the merged ones. Weights are multiplied by the change
of that likelihood, normalized, and resampled (systematic) when the effective sample size
falls below half the particles.

Poses. The particles share the pose estimate SLAM gives (``slam.pose`` per frame); node
poses are not re-sampled per particle (a loop closure moves them for all particles).
"""

from __future__ import annotations

import copy
import math
from dataclasses import dataclass, field, fields
from typing import Any

import numpy as np
from scipy.special import gammaln
from threadpoolctl import threadpool_limits

from ...robot.messages import Pose2D
from .grounding import RegionSet
from .relations import sigmoid
from .scene import PROFILE_BINS, TYPE_NAMES

__all__ = ["GraphParams", "Node", "Particle", "SemanticGraph"]


@dataclass
class GraphParams:
    """Semantic graph parameters (the ``[grounding]`` keys of the same names)."""

    node_spacing: float = 1.0
    particles: int = 10
    window: int = 30
    min_region_nodes: int = 4
    ncut_threshold: float = 0.3
    ncut_softness: float = 0.03
    merge_threshold: float = 0.7
    merge_softness: float = 0.05
    merge_radius: float = 10.0
    merge_max_open: int = 12
    visibility_scale: float = 25.0
    conflict_penalty: float = 0.05
    door_width: float = 2.0
    door_split: float = 0.9
    door_evidence: float = 4.0
    type_floor: float = 0.2
    door_radius: float = 0.0
    door_reach: float = 2.0

    @classmethod
    def from_config(cls, section: dict[str, Any]) -> GraphParams:
        out = {}
        for f in fields(cls):
            if f.name in section:
                out[f.name] = (
                    int(section[f.name]) if f.type in ("int", int) else float(section[f.name])
                )
        return cls(**out)


@dataclass
class Node:
    """A trajectory node: ``id``, ``time`` (s), map-frame ``pose``, range ``profile``
    (PROFILE_BINS m), ``types`` (probabilities over TYPE_NAMES) and place ``tags``."""

    id: int
    time: float
    pose: Pose2D
    profile: np.ndarray
    types: np.ndarray
    tags: list[str] = field(default_factory=list)
    door: bool = False


@dataclass
class Particle:
    """One semantic-graph sample: node → region, region → nodes, the open region, edges,
    its log-likelihood and weight, ``version`` (bumped when its regions change) and
    ``door_from``: the region behind the doorway that opened the open region (-1: none);
    ``door_node``: the node behind that doorway (the first node of the open region)."""

    region_of: list[int] = field(default_factory=list)
    regions: dict[int, list[int]] = field(default_factory=dict)
    open_region: int = -1
    edges: set[tuple[int, int]] = field(default_factory=set)
    next_id: int = 1
    log_lik: float = 0.0
    weight: float = 1.0
    version: int = 0
    door_from: int = -1
    door_node: int = -1


class SemanticGraph:
    """Nodes shared by all particles, and the particles (see the module docstring).

    ``classify(profiles) -> M×T`` gives type probabilities (the scene classifier);
    ``rng`` is the session's generator.
    """

    def __init__(self, params: GraphParams, classify, rng: np.random.Generator):
        self.params = params
        self.classify = classify
        self.rng = rng
        self.nodes: list[Node] = []
        self._xy = np.zeros((0, 2))
        self._profiles = np.zeros((0, PROFILE_BINS))
        self._types = np.zeros((0, len(TYPE_NAMES)))
        self.particles = [Particle() for _ in range(max(1, int(params.particles)))]
        for p in self.particles:
            p.weight = 1.0 / len(self.particles)
        self._last_xy: tuple[float, float] | None = None
        self._door_ids: list[int] = []
        #: node id -> the narrowest point (x, y, m) of the doorway passed just before it
        self._door_of: dict[int, tuple[float, float]] = {}
        #: the narrowest points of the doorways passed (D×2, m, map frame)
        self._door_xy = np.zeros((0, 2))
        #: the chair's heading through each doorway (rad; nan: unknown)
        self._door_dir = np.zeros(0)
        self.pending_tags: list[tuple[float, str]] = []

    # ------------------------------------------------------------------ nodes
    def maybe_add_node(
        self,
        time: float,
        pose: Pose2D,
        profile: np.ndarray,
        door: bool = False,
        door_xy: tuple[float, ...] | None = None,
    ) -> Node | None:
        """Add a node when the chair moved ``node_spacing`` m since the last one (or for the
        first pose); returns it, or None. ``door``: the chair went through a doorway since
        the previous node (see ``add_node``)."""
        if self._last_xy is not None:
            if (
                math.hypot(pose.x - self._last_xy[0], pose.y - self._last_xy[1])
                < self.params.node_spacing
            ):
                return None
        return self.add_node(time, pose, profile, door, door_xy)

    def add_node(
        self,
        time: float,
        pose: Pose2D,
        profile: np.ndarray,
        door: bool = False,
        door_xy: tuple[float, ...] | None = None,
    ) -> Node:
        """Add a node now and update every particle (Algorithm 1, step 1).

        ``door``: the chair passed a doorway (a free width across its travel below
        ``door_width``, ``scene.passage_width``) since the previous node; each particle then
        closes its open region there with probability ``door_split`` and opens a new one.
        ``door_xy``: where the doorway's narrowest point was (map frame, m) and, optionally,
        the chair's heading there (rad, map frame: the door's normal, near enough);
        co-visibility through a recorded doorway does not count for merging
        (``_maybe_merge``).

        The small eigenproblems run with one BLAS thread: with a multi-threaded BLAS on a
        busy machine a 30×30 ``eigh`` takes 20 ms instead of 0.3 ms."""
        with threadpool_limits(1, "blas"):
            return self._add_node(time, pose, profile, door, door_xy)

    def _add_node(
        self,
        time: float,
        pose: Pose2D,
        profile: np.ndarray,
        door: bool,
        door_xy: tuple[float, ...] | None = None,
    ) -> Node:
        prof = np.asarray(profile, dtype=float).reshape(PROFILE_BINS)
        types = np.asarray(self.classify(prof[None]), dtype=float).reshape(len(TYPE_NAMES))
        node = Node(len(self.nodes), float(time), pose, prof, types, door=bool(door))
        # tags said before the first node (or between nodes) attach to this node
        self.nodes.append(node)
        if node.door and node.id > 0:
            self._door_ids.append(node.id)
        if node.door and door_xy is not None:
            self._door_of[node.id] = (float(door_xy[0]), float(door_xy[1]))
            self._door_xy = np.vstack([self._door_xy, [float(door_xy[0]), float(door_xy[1])]])
            theta = float(door_xy[2]) if len(door_xy) > 2 else math.nan
            self._door_dir = np.append(self._door_dir, theta)
        self._xy = np.vstack([self._xy, [pose.x, pose.y]])
        self._profiles = np.vstack([self._profiles, prof[None]])
        self._types = np.vstack([self._types, types[None]])
        self._last_xy = (pose.x, pose.y)
        for p in self.particles:
            self._propagate(p, node.id)
        self._reweight()
        return node

    def add_tag(self, label: str, x: float | None = None, y: float | None = None) -> Node | None:
        """An egocentric place label: attach it to the node nearest (x, y) (default: the
        newest node). Returns that node (None before any node)."""
        if not self.nodes:
            return None
        if x is None or y is None:
            node = self.nodes[-1]
        else:
            k = int(np.argmin(np.hypot(self._xy[:, 0] - x, self._xy[:, 1] - y)))
            node = self.nodes[k]
        node.tags.append(label)
        for p in self.particles:
            p.version += 1
        self._reweight()
        return node

    def update_poses(self, poses: dict[int, Pose2D]) -> None:
        """Move nodes (after a loop closure): node id → new map-frame pose."""
        for nid, pose in poses.items():
            self.nodes[nid].pose = pose
            self._xy[nid] = (pose.x, pose.y)
        for p in self.particles:
            p.version += 1

    # ------------------------------------------------------------------ visibility
    def _sees(self, src: np.ndarray, dst: np.ndarray) -> np.ndarray:
        """|src|×|dst| booleans: node src[i]'s profile reaches node dst[j]."""
        d = self._xy[dst][None, :, :] - self._xy[src][:, None, :]
        dist = np.hypot(d[..., 0], d[..., 1])
        ang = np.arctan2(d[..., 1], d[..., 0])
        k = np.clip(
            ((ang + math.pi) / (2 * math.pi) * PROFILE_BINS).astype(int), 0, PROFILE_BINS - 1
        )
        reach = np.take_along_axis(self._profiles[src], k, axis=1)
        return reach >= dist - 0.4

    def covisibility(self, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        """|a|×|b| co-visibility v_ij in {0, ½, 1}."""
        return 0.5 * (self._sees(a, b).astype(float) + self._sees(b, a).T.astype(float))

    def similarity(self, ids: np.ndarray) -> np.ndarray:
        """W_ij of the module docstring for the nodes ``ids`` (co-visibility, distance decay
        and the agreement of the nodes' scene types)."""
        v = self.covisibility(ids, ids)
        d = self._xy[ids][:, None, :] - self._xy[ids][None, :, :]
        t = self._types[ids]
        agree = self.params.type_floor + (1.0 - self.params.type_floor) * (t @ t.T)
        # a small floor keeps the graph connected, so the Fiedler vector is well defined
        w = (
            (v + 1e-3)
            * agree
            * np.exp(-np.hypot(d[..., 0], d[..., 1]) / self.params.visibility_scale)
        )
        np.fill_diagonal(w, 1.0)
        return w

    # ------------------------------------------------------------------ particles
    def _propagate(self, p: Particle, nid: int) -> None:
        prm = self.params
        changed = False
        if p.open_region < 0:
            p.open_region = p.next_id
            p.next_id += 1
            p.regions[p.open_region] = []
        elif (
            self.nodes[nid].door and p.regions[p.open_region] and self.rng.random() < prm.door_split
        ):
            # a doorway: the open region is closed behind it, a new one opens here
            old = p.open_region
            p.open_region = p.next_id
            p.next_id += 1
            p.regions[p.open_region] = []
            p.edges.add((old, p.open_region))
            p.door_from = old
            p.door_node = nid
            changed = True
        p.regions[p.open_region].append(nid)
        p.region_of.append(p.open_region)
        changed |= self._maybe_merge(p)
        members = p.regions[p.open_region]
        if len(members) >= 2 * prm.min_region_nodes:
            changed |= self._maybe_split(p, members)
        if changed:
            p.version += 1

    def _maybe_split(self, p: Particle, members: list[int]) -> bool:
        prm = self.params
        win = np.array(members[-prm.window :])
        w = self.similarity(win)
        deg = w.sum(axis=1)
        dinv = 1.0 / np.sqrt(deg)
        lap = np.eye(len(win)) - dinv[:, None] * w * dinv[None, :]
        _vals, vecs = np.linalg.eigh(lap)
        fiedler = vecs[:, 1] * dinv
        newest = fiedler[-1] >= 0
        in_b = (fiedler >= 0) == newest  # the newest node's side
        nb, na = int(in_b.sum()), int((~in_b).sum())
        if na < prm.min_region_nodes or nb < prm.min_region_nodes:
            return False
        cut = float(w[np.ix_(in_b, ~in_b)].sum())
        ncut = cut / float(deg[in_b].sum()) + cut / float(deg[~in_b].sum())
        p_split = float(sigmoid((prm.ncut_threshold - ncut) / prm.ncut_softness))
        if self.rng.random() >= p_split:
            return False
        a_nodes = set(int(x) for x in win[~in_b])
        b_nodes = [int(x) for x in win[in_b]]
        older = [m for m in members if m not in set(win.tolist())]
        old_id = p.open_region
        new_id = p.next_id
        p.next_id += 1
        if not in_b[0]:  # the oldest window node is detached: A keeps the id, B opens anew
            keep = older + [m for m in members if m in a_nodes]
            p.regions[old_id] = keep
            p.regions[new_id] = b_nodes
            p.open_region = new_id
            moved, target = b_nodes, new_id
        else:  # a middle chunk (a room visited in passing) becomes a closed region
            p.regions[new_id] = sorted(a_nodes)
            p.regions[old_id] = [m for m in members if m not in a_nodes]
            moved, target = sorted(a_nodes), new_id
        for m in moved:
            p.region_of[m] = target
        p.edges.add((min(old_id, new_id), max(old_id, new_id)))
        return True

    def _ncut(self, a: np.ndarray, b: np.ndarray) -> float:
        """Normalized cut between node sets ``a`` and ``b`` under ``similarity``."""
        ids = np.concatenate([a, b])
        w = self.similarity(ids)
        in_a = np.arange(len(ids)) < len(a)
        cut = float(w[np.ix_(in_a, ~in_a)].sum())
        return cut / float(w[in_a].sum()) + cut / float(w[~in_a].sum())

    def _maybe_merge(self, p: Particle) -> bool:
        prm = self.params
        members = p.regions[p.open_region]
        if len(p.regions) < 2 or len(members) > prm.merge_max_open:
            return False  # only a young open region (just entered) can re-join an old one
        recent = np.array(members[-prm.min_region_nodes :])
        if len(recent) < prm.min_region_nodes:
            return False
        best, best_score = None, 0.0
        door = self._door_of.get(p.door_node) if p.door_from >= 0 else None
        for rid, nodes in p.regions.items():
            if rid == p.open_region or rid == p.door_from or not nodes:
                continue  # never back through the doorway just passed
            ids = np.array(nodes)
            if prm.door_reach > 0 and not self._door_reachable(p, members, nodes, door):
                continue
            d = np.hypot(
                self._xy[ids][:, None, 0] - self._xy[recent][None, :, 0],
                self._xy[ids][:, None, 1] - self._xy[recent][None, :, 1],
            ).min(axis=1)
            near = ids[d < prm.merge_radius]
            if len(near) < prm.min_region_nodes:
                continue
            # what is seen through a doorway is another place (a room across the hallway
            # seen through both doors), not the same region
            score = float(
                (self.covisibility(recent, near) * self._not_through_door(recent, near)).mean()
            )
            if score > best_score:
                best, best_score = rid, score
        if best is None:
            return False
        p_merge = float(sigmoid((best_score - prm.merge_threshold) / prm.merge_softness))
        if self.rng.random() >= p_merge:
            return False
        # the open region joins ``best``; ``best`` becomes the open region
        for m in members:
            p.region_of[m] = best
        p.regions[best] = sorted(p.regions[best] + members)
        old = p.open_region
        del p.regions[old]
        p.edges = {(a if a != old else best, b if b != old else best) for a, b in p.edges}
        p.edges = {(min(a, b), max(a, b)) for a, b in p.edges if a != b}
        p.open_region = best
        p.door_from = -1
        p.door_node = -1
        return True

    def _door_reachable(
        self, p: Particle, young: list[int], nodes: list[int], door: tuple[float, float] | None
    ) -> bool:
        """Whether the young open region (``young``, entered through ``door`` or None) may
        join the region of ``nodes`` (sixth pass, ``door_reach``): a region entered through
        a doorway joins only a region with a node within ``door_reach`` of that doorway (the
        hallway it opens on, the same room entered again), and a room that was itself
        entered through a doorway (its first node is behind one) is joined only by a region
        with a node at that doorway. Rooms facing each other across the hallway see each
        other through both doors (and a lobby sees the room across from its wide opening),
        but neither has a node at the other's door, so they stay apart."""
        reach = self.params.door_reach

        def near(ids: list[int], xy: tuple[float, float]) -> bool:
            pts = self._xy[np.asarray(ids)]
            return float(np.hypot(pts[:, 0] - xy[0], pts[:, 1] - xy[1]).min()) <= reach

        if door is not None and not near(nodes, door):
            return False
        first = min(nodes)
        own = self._door_of.get(first)
        if own is not None and first > 0 and p.region_of[first - 1] != p.region_of[first]:
            return near(young, own)
        return True

    def _not_through_door(self, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        """|a|×|b|: 0 where the segment between nodes a[i] and b[j] passes within
        ``door_radius`` m of a recorded doorway (``_door_xy``) more than 1 m from both
        nodes, else 1."""
        out = np.ones((len(a), len(b)))
        if len(self._door_xy) == 0:
            return out
        pa = self._xy[a][:, None, None, :]  # A×1×1×2
        pb = self._xy[b][None, :, None, :]  # 1×B×1×2
        dd = self._door_xy[None, None, :, :]  # 1×1×D×2
        seg = pb - pa
        L2 = np.maximum((seg**2).sum(-1), 1e-9)
        t = np.clip(((dd - pa) * seg).sum(-1) / L2, 0.0, 1.0)
        closest = pa + t[..., None] * seg
        dist = np.hypot(*(closest - dd).transpose(3, 0, 1, 2))
        # a doorway within a metre of either end is the one the chair just passed or stands
        # beside, not one it looks through
        end_a = np.hypot(*(dd - pa).transpose(3, 0, 1, 2)) > 1.0
        end_b = np.hypot(*(dd - pb).transpose(3, 0, 1, 2)) > 1.0
        # looking through a door means looking along its normal (the heading through it),
        # not along the wall beside it (hallway nodes near a door see each other past it)
        u = seg / np.sqrt(L2)[..., None]
        th = np.nan_to_num(self._door_dir, nan=0.0)
        along = np.abs(u[..., 0] * np.cos(th) + u[..., 1] * np.sin(th))
        along = np.where(np.isnan(self._door_dir), 1.0, along)
        through = ((dist < self.params.door_radius) & end_a & end_b & (along > 0.5)).any(axis=-1)
        out[through] = 0.0
        return out

    def _log_likelihood(self, p: Particle) -> float:
        ll = 0.0
        k = len(TYPE_NAMES)
        for nodes in p.regions.values():
            if not nodes:
                continue
            counts = np.bincount(
                np.argmax(np.array([self.nodes[n].types for n in nodes]), axis=1), minlength=k
            )
            ll += float(gammaln(k) - gammaln(k + counts.sum()) + gammaln(1 + counts).sum())
            labels = {t for n in nodes for t in self.nodes[n].tags}
            if len(labels) > 1:
                ll += (len(labels) - 1) * math.log(self.params.conflict_penalty)
        # doorways passed that are region boundaries in this sample
        ro = p.region_of
        n_door = sum(1 for n in self._door_ids if ro[n] != ro[n - 1])
        return ll + self.params.door_evidence * n_door

    def _reweight(self) -> None:
        lls = np.array([self._log_likelihood(p) for p in self.particles])
        prev = np.array([p.log_lik for p in self.particles])
        logw = np.log(np.array([max(p.weight, 1e-300) for p in self.particles])) + (lls - prev)
        logw -= logw.max()
        w = np.exp(logw)
        w /= w.sum()
        for p, wi, ll in zip(self.particles, w, lls, strict=True):
            p.weight, p.log_lik = float(wi), float(ll)
        ess = 1.0 / float(np.sum(w**2))
        if ess < 0.5 * len(self.particles):
            self._resample(w)

    def _resample(self, w: np.ndarray) -> None:
        n = len(self.particles)
        positions = (self.rng.random() + np.arange(n)) / n
        idx = np.minimum(np.searchsorted(np.cumsum(w), positions), n - 1)
        new = []
        for i in idx:
            q = copy.deepcopy(self.particles[int(i)])
            q.weight = 1.0 / n
            q.version += 1
            new.append(q)
        self.particles = new

    # ------------------------------------------------------------------ views
    @property
    def weights(self) -> np.ndarray:
        return np.array([p.weight for p in self.particles])

    def best(self) -> Particle:
        return self.particles[int(np.argmax(self.weights))]

    def region_set(self, p: Particle) -> RegionSet:
        """The regions of particle ``p`` as the grounding sees them."""
        ids = sorted(r for r, nodes in p.regions.items() if nodes)
        pts, labels, types, cents = [], [], [], []
        for rid in ids:
            nodes = p.regions[rid]
            xy = self._xy[nodes]
            pts.append(xy)
            cents.append(xy.mean(axis=0))
            ev: dict[str, float] = {}
            for n in nodes:
                for t in self.nodes[n].tags:
                    ev[t] = ev.get(t, 0.0) + 1.0
            labels.append(ev)
            types.append(np.mean([self.nodes[n].types for n in nodes], axis=0))
        return RegionSet(
            ids=np.array(ids, dtype=int),
            centroids=np.array(cents).reshape(-1, 2),
            points=pts,
            labels=labels,
            types=np.array(types).reshape(-1, len(TYPE_NAMES)),
            type_names=TYPE_NAMES,
        )
