"""``segment(grid, tags, method)``: an occupancy grid and tags to a SemanticMap.

The steps (docs/segmentation.md has the full description):

1. validate; coarse working grid; drop free components smaller than ``min_component_m2``;
2. place tags (kind "place", position not "near") → places: a label tagged several times is
   one place (§6.2.1) unless its tags lie more than ``duplicate_merge_m`` apart (single
   linkage), in which case each group is its own place with the same label (and a note);
   a tag in a wall or unknown cell snaps to the nearest free cell within ``snap_radius_m``
   (and a note says so); a tag outside the map, or with no free cell near, is an error;
3. skeleton points, co-visibility graph, distances, similarity, spectral clustering
   (``core``); clusters are split into connected pieces;
4. (semantic) tags to clusters by their closest visible skeleton point; the clusters of one
   place are merged; a cluster holding several places is split by graph distance to each
   place's tags;
5. every free cell takes the cluster of its closest visible skeleton point (nearest point
   along free space when none is visible); back to map resolution;
6. regions (type, centroid, area, goal), the adjacency graph with its doorways, labels,
   tags and objects (objects and "near" tags go to the region they lie in).

The "basic" method (Brunskill et al.) skips the semantic distance and steps 4's merge/split:
tags only name the regions they fall in.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy import ndimage
from scipy.cluster.hierarchy import fcluster, linkage
from scipy.spatial import cKDTree

from ...robot.mapio import OccupancyGrid
from ...robot.messages import Tag
from ...robot.semantic_map import SemanticMap
from . import core
from .core import SegmentationParams
from .regions import build_regions

__all__ = ["SegmentationError", "segment", "METHODS", "Place"]

METHODS = ("semantic", "basic")


class SegmentationError(ValueError):
    """The map or the tags cannot be segmented (message says which tag or why)."""


@dataclass
class Place:
    """A place the segmentation must respect: its label and the tags (and their coarse
    cells) that name it."""

    label: str
    tags: list[Tag]
    cells: np.ndarray  # K×2 coarse cells (row, col)


#: Positions said *inside* a place ("this is the kitchen", "we are facing the ..."). A tag
#: said "entering" or "approaching" a place was spoken at its door or before it.
INSIDE_POSITIONS = ("at", "facing", "", None)


def _shaping_tags(tags: list[Tag]) -> tuple[list[Tag], list[Tag]]:
    """Split tags into those that shape the segmentation and the rest (attached only).

    Objects and "near" tags never shape it (seed 001). Of a place's tags, those said inside
    it (``INSIDE_POSITIONS``) shape it; "entering"/"approaching" tags, spoken at a door or
    on the way in, shape it only when the place has no tag said inside it (they are then
    the best we know).
    """
    places = [t for t in tags if t.kind == "place" and t.position != "near"]
    inside = {t.label.strip().lower() for t in places if t.position in INSIDE_POSITIONS}
    shaping = [
        t for t in places if t.position in INSIDE_POSITIONS or t.label.strip().lower() not in inside
    ]
    chosen = {id(t) for t in shaping}
    return shaping, [t for t in tags if id(t) not in chosen]


def _snap_cells(
    grid: OccupancyGrid, free: np.ndarray, tags: list[Tag], snap_radius_m: float, notes: list[str]
) -> np.ndarray:
    """Map-resolution cells of the tags, snapped to free space (see the module docstring)."""
    if not tags:
        return np.zeros((0, 2), dtype=int)
    for t in tags:
        if t.pose is None:
            raise SegmentationError(f"tag {t.label!r} has no pose (it was never located)")
        if not (math.isfinite(t.pose.x) and math.isfinite(t.pose.y)):
            raise SegmentationError(f"tag {t.label!r} has a non-finite pose {t.pose}")
    xy = np.array([[t.pose.x, t.pose.y] for t in tags])
    cells = grid.world_to_cell(xy)
    inside = grid.in_bounds(cells)
    if not inside.all():
        bad = tags[int(np.flatnonzero(~inside)[0])]
        xmin, xmax, ymin, ymax = grid.extent
        raise SegmentationError(
            f"tag {bad.label!r} at ({bad.pose.x:.2f}, {bad.pose.y:.2f}) is outside the map "
            f"(x {xmin:.2f}..{xmax:.2f}, y {ymin:.2f}..{ymax:.2f})"
        )
    not_free = ~free[cells[:, 0], cells[:, 1]]
    if not_free.any():
        dist, (ir, ic) = ndimage.distance_transform_edt(~free, return_indices=True)
        for i in np.flatnonzero(not_free):
            r, c = cells[i]
            d = dist[r, c] * grid.resolution
            t = tags[i]
            if d > snap_radius_m:
                raise SegmentationError(
                    f"tag {t.label!r} at ({t.pose.x:.2f}, {t.pose.y:.2f}) is in a wall or "
                    f"unknown space with no free cell within {snap_radius_m} m"
                )
            cells[i] = (ir[r, c], ic[r, c])
            x, y = grid.cell_to_world(cells[i : i + 1])[0]
            notes.append(
                f"tag {t.label!r} at ({t.pose.x:.2f}, {t.pose.y:.2f}) was not on free space; "
                f"snapped {d:.2f} m to ({x:.2f}, {y:.2f})"
            )
    return cells


def _group_places(
    tags: list[Tag], coarse_cells: np.ndarray, cell_m: float, merge_m: float, notes: list[str]
) -> list[Place]:
    by_label: dict[str, list[int]] = {}
    for i, t in enumerate(tags):
        by_label.setdefault(t.label.strip().lower(), []).append(i)
    places = []
    for idx in by_label.values():
        label = tags[idx[0]].label.strip()
        pts = coarse_cells[idx].astype(float) * cell_m
        if len(idx) > 1:
            groups = fcluster(linkage(pts, method="single"), t=merge_m, criterion="distance")
        else:
            groups = np.ones(1, dtype=int)
        ng = int(groups.max())
        if ng > 1:
            notes.append(
                f"label {label!r} was tagged at {ng} places more than {merge_m} m apart; "
                f"kept as {ng} regions with the same label"
            )
        for g in range(1, ng + 1):
            members = [idx[k] for k in np.flatnonzero(groups == g)]
            places.append(Place(label, [tags[m] for m in members], coarse_cells[members]))
    return places


def _closest_visible(
    free: np.ndarray,
    pts: np.ndarray,
    tree: cKDTree,
    cells: np.ndarray,
    clearance: np.ndarray | None = None,
    k: int = 8,
) -> tuple[np.ndarray, np.ndarray]:
    """Index of the closest skeleton point visible from each cell (the nearest one when none
    of the ``k`` nearest is visible)."""
    n = len(pts)
    k = min(k, n)
    q = cells.astype(float)
    _, first = tree.query(q, k=1)  # most cells see their nearest point: one query for all
    out = np.asarray(first, dtype=np.int64).reshape(len(cells))
    todo = ~core.segments_clear(free, cells, pts[out], clearance)
    if not todo.any() or k == 1:
        return out, todo
    _, nn = tree.query(q[todo], k=k)  # the rest try their k nearest, in order
    idx = np.flatnonzero(todo)
    sub_out = out[idx]
    blind = _closest_of(free, pts, cells[idx], nn.reshape(-1, k), clearance, sub_out)
    out[idx] = sub_out
    todo[idx] = blind
    return out, todo


def _closest_of(
    free: np.ndarray,
    pts: np.ndarray,
    cells: np.ndarray,
    nn: np.ndarray,
    clearance: np.ndarray | None,
    out: np.ndarray,
) -> np.ndarray:
    """The first visible candidate of ``nn`` (rows in nearest-first order) for each cell,
    written into ``out``; returns which cells saw none (``out`` keeps the nearest)."""
    k = nn.shape[1]
    out[:] = nn[:, 0]
    todo = np.ones(len(cells), dtype=bool)
    for j in range(k):
        idx = np.flatnonzero(todo)
        if idx.size == 0:
            break
        ok = core.segments_clear(free, cells[idx], pts[nn[idx, j]], clearance)
        out[idx[ok]] = nn[idx[ok], j]
        todo[idx[ok]] = False
    return todo


def _propagate(labels: np.ndarray, free: np.ndarray, steps: int) -> np.ndarray:
    """Grow labels into unlabelled free cells through 4-neighbours (``steps`` times)."""
    lab = labels.copy()
    for _ in range(steps):
        hole = free & (lab == 0)
        if not hole.any():
            break
        grown = np.zeros_like(lab)
        grown[1:, :] = np.maximum(grown[1:, :], lab[:-1, :])
        grown[:-1, :] = np.maximum(grown[:-1, :], lab[1:, :])
        grown[:, 1:] = np.maximum(grown[:, 1:], lab[:, :-1])
        grown[:, :-1] = np.maximum(grown[:, :-1], lab[:, 1:])
        lab[hole] = grown[hole]
    return lab


def segment(
    grid: OccupancyGrid,
    tags: list[Tag],
    method: str = "semantic",
    floor: str = "1",
    params: SegmentationParams | None = None,
    rng: np.random.Generator | None = None,
) -> SemanticMap:
    """Segment ``grid`` into regions using the ``tags`` (map frame); see the module docstring.

    Raises SegmentationError for a map with no free space, an unknown method, or tags that
    cannot be placed. Deterministic for a given ``rng`` (default: seed 0).
    """
    if method not in METHODS:
        raise SegmentationError(f"unknown method {method!r} (choose from {', '.join(METHODS)})")
    p = params or SegmentationParams()
    rng = rng if rng is not None else np.random.default_rng(0)
    notes: list[str] = []
    free = grid.free()
    if not free.any():
        raise SegmentationError("the map has no free cells: nothing to segment")
    res = grid.resolution
    factor = max(1, int(round(p.cell_m / res)))
    cell_m = factor * res
    cfree = core.coarse_free(free, factor)
    comp, ncomp = ndimage.label(cfree)
    if ncomp:
        sizes = np.bincount(comp.ravel())
        small = sizes * cell_m * cell_m < p.min_component_m2
        small[0] = False
        cfree &= ~small[comp]
    if not cfree.any():
        raise SegmentationError(
            f"the map has no free area of at least {p.min_component_m2} m² at the working "
            f"cell size {cell_m:.2f} m: nothing to segment"
        )
    comp, ncomp = ndimage.label(cfree)

    # ---- tags
    place_tags, other_tags = [], []
    for t in tags:
        if t.kind not in ("place", "object"):
            raise SegmentationError(
                f"tag {t.label!r}: kind must be place or object, not {t.kind!r}"
            )
    place_tags, other_tags = _shaping_tags(tags)
    fine_place = _snap_cells(grid, free, place_tags, p.snap_radius_m, notes)
    fine_other = _snap_cells(grid, free, other_tags, p.snap_radius_m, notes)
    coarse_place = fine_place // factor
    if len(coarse_place):
        off = ~cfree[coarse_place[:, 0], coarse_place[:, 1]]
        if off.any():  # a free map cell whose coarse cell is not free: nearest coarse free cell
            _, (ir, ic) = ndimage.distance_transform_edt(~cfree, return_indices=True)
            r, c = coarse_place[off, 0], coarse_place[off, 1]
            coarse_place[off] = np.column_stack([ir[r, c], ic[r, c]])
    places = _group_places(place_tags, coarse_place, cell_m, p.duplicate_merge_m, notes)

    # ---- skeleton (every free component gets at least its most open cell)
    pts, dt_coarse = core.skeleton_points(cfree, cell_m, p.min_clearance_m, p.spacing_m)
    have = np.zeros(ncomp + 1, dtype=bool)
    have[comp[pts[:, 0], pts[:, 1]]] = True
    missing = np.flatnonzero(~have[1:]) + 1
    if missing.size:
        best = ndimage.maximum_position(dt_coarse, comp, missing)
        pts = np.vstack([pts, np.array(best, dtype=int).reshape(-1, 2)])
    n = len(pts)
    tree = cKDTree(pts)

    dt_cells = dt_coarse / cell_m
    pairs, length = core.covisibility_pairs(cfree, pts, p.visibility_range_m / cell_m, dt_cells)
    length_m = length * cell_m
    semantic = method == "semantic" and len(places) > 0
    vis = None
    if semantic:
        vis = core.landmark_visibility(
            cfree, pts, [pl.cells for pl in places], p.landmark_range_m / cell_m, dt_cells
        )
    dist, linked = core.pair_distances(pairs, length_m, vis, p.semantic_scale_m, p.strict_links)
    pairs_l, dist_l = pairs[linked], dist[linked]
    weights = np.exp(-(dist_l**2) / (2.0 * p.sigma_m**2))
    if semantic:  # links through a doorway are weak (the basic method stays the baseline)
        weights = weights * core.doorway_factor(
            pts, pairs_l, dt_cells, p.door_clearance_m / cell_m, p.door_weight
        )

    # tags → closest visible skeleton point
    tag_point: list[np.ndarray] = []
    for pl in places:
        idx, _ = _closest_visible(cfree, pts, tree, pl.cells, dt_cells)
        tag_point.append(idx)

    kmin = None
    if semantic:
        # the minimum number of clusters of a graph component = the places inside it
        from scipy import sparse
        from scipy.sparse import csgraph

        g = sparse.coo_matrix((np.ones(len(pairs_l)), (pairs_l[:, 0], pairs_l[:, 1])), (n, n))
        _, gcomp = csgraph.connected_components(g, directed=False)
        count = np.zeros(gcomp.max() + 1, dtype=int)
        for idx in tag_point:
            for c in set(gcomp[idx].tolist()):
                count[c] += 1
        kmin = count[gcomp]

    labels_pt = core.spectral_labels(
        n, pairs_l, weights, kmin, p.max_regions, p.min_eigengap, rng, p.kmeans_init
    )
    labels_pt = core.split_disconnected(labels_pt, pairs_l, np.ones(len(pairs_l), dtype=bool))

    if semantic:
        labels_pt = _merge_and_split(
            labels_pt,
            tag_point,
            n,
            pairs_l,
            length_m[linked],
            vis,
            p.absorb_fraction,
            weights,
            p.merge_ratio,
            p.split_walk,
        )

    # ---- every coarse free cell → closest visible skeleton point
    cells = np.argwhere(cfree)
    nearest, blind = _closest_visible(cfree, pts, tree, cells, dt_cells)
    coarse_lab = np.zeros(cfree.shape, dtype=np.int32)
    coarse_lab[cells[:, 0], cells[:, 1]] = labels_pt[nearest] + 1
    if blind.any():  # no skeleton point in sight: take the label grown along free space
        coarse_lab[cells[blind, 0], cells[blind, 1]] = 0
        grown = _propagate(coarse_lab, cfree, 10_000)
        coarse_lab[cells[blind, 0], cells[blind, 1]] = grown[cells[blind, 0], cells[blind, 1]]

    # ---- back to map resolution
    h, w = grid.shape
    fine = np.repeat(np.repeat(coarse_lab, factor, axis=0), factor, axis=1)[:h, :w]
    fine = np.where(free, fine, 0)
    # map cells whose coarse cell was not free (next to walls) grow from their neighbours;
    # free cells of dropped (tiny) components stay 0
    fine = _propagate(fine, free, 4 * factor + 4)
    if semantic:
        keep = {int(labels_pt[i]) + 1 for idx in tag_point for i in idx}
        if p.min_region_m2 > 0:
            fine = _absorb_small(fine, keep, p.min_region_m2 / (res * res))
        fine = _absorb_pockets(fine, keep, grid, p.pocket_width_m, p.alcove_width_m)
    ids, inverse = np.unique(fine, return_inverse=True)
    # relabel 1..K in order of first appearance, 0 stays 0
    new = np.arange(len(ids)) if ids[0] == 0 else np.arange(1, len(ids) + 1)
    fine = new[inverse].reshape(fine.shape).astype(np.int32)
    clearance = ndimage.distance_transform_edt(free) * res
    regions, boundaries = build_regions(fine, grid, clearance)
    smap = SemanticMap(grid, fine, regions, floor, boundaries, notes)
    _attach_tags(smap, places, fine_place, place_tags, other_tags, fine_other, method)
    if p.goal_clearance_m > 0:
        _goals_at_tags(smap, clearance, p.goal_clearance_m)
    return smap


def _merge_and_split(
    labels: np.ndarray,
    tag_point: list[np.ndarray],
    n: int,
    pairs: np.ndarray,
    length_m: np.ndarray,
    vis: np.ndarray,
    absorb_fraction: float,
    weights: np.ndarray | None = None,
    merge_ratio: float = 2.0,
    split_walk: bool = False,
) -> np.ndarray:
    """§6.2.2: one place's clusters merge; untagged clusters that (for at least
    ``absorb_fraction`` of their points) see one place and touch its cluster join it;
    untagged clusters strongly tied to a neighbour (``_merge_untagged``, ``merge_ratio``)
    join it; a cluster with several places is split by graph distance to each place's tags."""
    labels = labels.copy()
    parent = list(range(int(labels.max()) + 1))

    def find(a: int) -> int:
        while parent[a] != a:
            parent[a] = parent[parent[a]]
            a = parent[a]
        return a

    for idx in tag_point:
        cl = sorted(set(labels[idx].tolist()))
        for c in cl[1:]:
            parent[find(c)] = find(cl[0])
    labels = np.array([find(int(c)) for c in labels])
    if absorb_fraction <= 1.0 and vis.shape[1]:
        tagged = {int(c) for idx in tag_point for c in labels[idx]}
        touch = labels[pairs[:, 0]] != labels[pairs[:, 1]]
        a, b = labels[pairs[touch, 0]], labels[pairs[touch, 1]]
        adj = set(zip(a.tolist(), b.tolist(), strict=True)) | set(
            zip(b.tolist(), a.tolist(), strict=True)
        )
        for c in np.unique(labels).tolist():
            if c in tagged:
                continue
            members = labels == c
            share = vis[members].mean(axis=0)
            k = int(np.argmax(share))
            target = int(labels[tag_point[k][0]])
            if share[k] >= absorb_fraction and (c, target) in adj:
                labels[members] = target
    if weights is not None and merge_ratio <= 1.0:
        tagged = {int(c) for idx in tag_point for c in labels[idx]}
        labels = _merge_untagged(labels, tagged, pairs, weights, merge_ratio)
    owner: dict[int, list[int]] = {}
    for k, idx in enumerate(tag_point):
        for c in set(labels[idx].tolist()):
            owner.setdefault(c, []).append(k)
    next_label = int(labels.max()) + 1
    for c, ks in owner.items():
        if len(ks) < 2:
            continue
        members = np.flatnonzero(labels == c)
        if weights is not None and split_walk:
            prob = core.random_walk_assign(n, pairs, weights, [tag_point[k] for k in ks], members)
            nearest = np.argmax(prob, axis=0)
        else:
            d = core.graph_distance_from(n, pairs, length_m, [tag_point[k] for k in ks], members)
            nearest = np.argmin(d, axis=0)
            unreachable = ~np.isfinite(d.min(axis=0))
            if unreachable.any():
                nearest[unreachable] = 0
        for j, _k in enumerate(ks):
            if j == 0:
                continue
            labels[members[nearest == j]] = next_label
            next_label += 1
    _, labels = np.unique(labels, return_inverse=True)
    return labels


def _absorb_small(labels: np.ndarray, keep: set[int], min_cells: float) -> np.ndarray:
    """Untagged regions smaller than ``min_cells`` cells (a strip behind a desk, a corner the
    co-visibility graph left on its own) join the neighbour they share the longest boundary
    with (4-adjacent cell pairs); regions in ``keep`` (tagged) never move. Repeats until no
    small untagged region touches another region."""
    lab = labels.copy()
    for _ in range(100):
        area = np.bincount(lab.ravel())
        small = (area < min_cells) & (area > 0)
        small[0] = False
        for k in keep:
            if k < small.size:
                small[k] = False
        if not small.any():
            break
        pa, pb = [], []
        for x, y in ((lab[:-1, :], lab[1:, :]), (lab[:, :-1], lab[:, 1:])):
            m = (x > 0) & (y > 0) & (x != y)
            pa.append(np.r_[x[m], y[m]])
            pb.append(np.r_[y[m], x[m]])
        a, b = np.concatenate(pa), np.concatenate(pb)
        sel = small[a]
        if not sel.any():
            break
        key, count = np.unique(
            a[sel].astype(np.int64) * (area.size + 1) + b[sel], return_counts=True
        )
        src, dst = key // (area.size + 1), key % (area.size + 1)
        order = np.lexsort((-count, src))  # per source, the longest boundary first
        first = np.ones(order.size, dtype=bool)
        first[1:] = src[order][1:] != src[order][:-1]
        remap = np.arange(area.size)
        for c, t in zip(src[order][first].tolist(), dst[order][first].tolist(), strict=True):
            if remap[t] == t:  # do not chain through a region that moves in this round
                remap[c] = t
        lab = remap[lab]
    return lab


def _absorb_pockets(
    labels: np.ndarray, keep: set[int], grid: OccupancyGrid, pocket_m: float, alcove_m: float
) -> np.ndarray:
    """Untagged regions that are not places of their own join a neighbour (widest boundary):

    - a *pocket*: every boundary is narrower than ``pocket_m`` (the chair cannot get in, e.g.
      the strip behind a desk);
    - an *alcove*: it has one neighbour and that boundary is at least ``alcove_m`` wide (the
      far side of a table, a bay of a room; a room behind a door keeps its region).

    Regions in ``keep`` (tagged) never move; repeats until nothing changes (at most 10 times).
    """
    from .regions import find_boundaries

    lab = labels
    for _ in range(10):
        bnds = find_boundaries(lab, grid)
        by_region: dict[int, list[tuple[float, int]]] = {}
        for b in bnds:
            by_region.setdefault(b.a, []).append((b.width, b.b))
            by_region.setdefault(b.b, []).append((b.width, b.a))
        remap = np.arange(int(lab.max()) + 1)
        moved: set[int] = set()
        for r, nb in sorted(by_region.items()):
            if r in keep or r in moved:
                continue
            width, target = max(nb)
            pocket = width < pocket_m
            alcove = len(nb) == 1 and width >= alcove_m
            if (pocket or alcove) and target not in moved and remap[target] == target:
                remap[r] = target
                moved.add(r)
        if not moved:
            break
        lab = remap[lab]
    return lab


def _merge_untagged(
    labels: np.ndarray,
    tagged: set[int],
    pairs: np.ndarray,
    weights: np.ndarray,
    min_ratio: float,
) -> np.ndarray:
    """Greedy agglomeration of untagged clusters over the cluster affinity graph.

    ``cut(a, b)`` = the summed similarity of the links between clusters a and b, ``vol(a)``
    = the summed similarity of all links of a's points (internal links counted twice). The
    untagged cluster a with the highest ``cut(a, b) / vol(a)`` over its neighbours b joins
    that b (tagged or not; two tagged clusters never merge), as long as the ratio is at least
    ``min_ratio``; the merged cluster's ties are summed and the step repeats. The spectral
    step cuts rooms at furniture and corridors into pieces with strong ties to each other;
    a room behind a door keeps only weak ties (the few links through the door) once its own
    pieces have merged, and stays a region of its own.
    """
    labels = labels.copy()
    if len(pairs) == 0:
        return labels
    a, b = labels[pairs[:, 0]], labels[pairs[:, 1]]
    k = int(labels.max()) + 1
    vol = np.zeros(k)
    np.add.at(vol, a, weights)
    np.add.at(vol, b, weights)
    cross = a != b
    ties: dict[int, dict[int, float]] = {c: {} for c in range(k)}
    for x, y, wt in zip(a[cross].tolist(), b[cross].tolist(), weights[cross].tolist(), strict=True):
        ties[x][y] = ties[x].get(y, 0.0) + wt
        ties[y][x] = ties[y].get(x, 0.0) + wt
    vol_d = {c: float(vol[c]) for c in range(k)}
    tagged = set(tagged)
    target = np.arange(k)
    while True:
        best, pick = min_ratio, None
        for c in ties:
            if c in tagged or vol_d[c] <= 0:
                continue
            for t, wt in ties[c].items():
                r = wt / vol_d[c]
                if r >= best:
                    best, pick = r, (c, t)
        if pick is None:
            break
        c, t = pick
        for u, wt in ties.pop(c).items():
            ties[u].pop(c, None)
            if u == t:
                continue
            ties[t][u] = ties[t].get(u, 0.0) + wt
            ties[u][t] = ties[u].get(t, 0.0) + wt
        vol_d[t] += vol_d.pop(c)
        target[target == c] = t
    return target[labels]


def _goals_at_tags(smap: SemanticMap, clearance: np.ndarray, min_clear_m: float) -> None:
    """Move each named region's goal to where its place was tagged: the region's cell nearest
    the mean of its inside tags' positions (m, map frame) among those with at least
    ``min_clear_m`` clearance (at most 0.7 of the region's largest clearance). The guide
    named the place there, so that is where "take me to the X" should end, not the middle
    of a region that may also hold a stretch of hallway."""
    lab = smap.labels
    grid = smap.grid
    by_id = {r.id: r for r in smap.regions}
    for rid, r in by_id.items():
        if not r.label:
            continue
        pts = [
            (t.pose.x, t.pose.y)
            for t in r.tags
            if t.pose is not None
            and t.label.strip().lower() == r.label.strip().lower()
            and t.position in INSIDE_POSITIONS
        ]
        if not pts:
            continue
        rr, cc = np.nonzero(lab == rid)
        clr = clearance[rr, cc]
        good = clr >= min(min_clear_m, 0.7 * float(clr.max()))
        xy = grid.cell_to_world(np.column_stack([rr[good], cc[good]]))
        target = np.mean(np.asarray(pts, dtype=float), axis=0)
        goal = xy[int(np.argmin(np.hypot(*(xy - target).T)))]
        r.goal = (round(float(goal[0]), 3), round(float(goal[1]), 3))


def _attach_tags(
    smap: SemanticMap,
    places: list[Place],
    fine_place: np.ndarray,
    place_tags: list[Tag],
    other_tags: list[Tag],
    fine_other: np.ndarray,
    method: str,
) -> None:
    """Name regions after the places in them; attach objects and "near" tags."""
    by_id = {r.id: r for r in smap.regions}
    lab = smap.labels
    tag_row = {id(t): i for i, t in enumerate(place_tags)}

    def region_of(cell: np.ndarray) -> int:
        rid = int(lab[cell[0], cell[1]])
        if rid:
            return rid
        # a snapped tag on a free cell the segmentation dropped: nearest labelled cell
        rr, cc = np.nonzero(lab)
        if rr.size == 0:
            return 0
        k = int(np.argmin((rr - cell[0]) ** 2 + (cc - cell[1]) ** 2))
        return int(lab[rr[k], cc[k]])

    for pl in places:
        counts: dict[int, int] = {}
        for t in pl.tags:
            rid = region_of(fine_place[tag_row[id(t)]])
            if rid:
                by_id[rid].tags.append(t)
                counts[rid] = counts.get(rid, 0) + 1
        if not counts:
            continue
        for rid in counts:
            r = by_id[rid]
            if not r.label:
                r.label = pl.label
            elif r.label.lower() != pl.label.lower():
                smap.notes.append(
                    f"region {rid} holds the places {r.label!r} and {pl.label!r} "
                    f"({method} method); it is named {r.label!r}"
                )
    named = {r.label.strip().lower(): r.id for r in smap.regions if r.label}
    for t, cell in zip(other_tags, fine_other, strict=True):
        rid = region_of(cell)
        if t.kind == "place" and t.label.strip().lower() in named:
            rid = named[t.label.strip().lower()]  # "entering the lab" said at its door
        if not rid:
            continue
        if t.kind == "object":
            by_id[rid].objects.append(t)
        else:
            by_id[rid].tags.append(t)
