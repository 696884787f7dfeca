"""The segmentation algorithm: skeleton, co-visibility graph, distances, spectral clustering.

Thesis §6.2.2 and seed 001 §V, on a working grid coarser than the map (``cell_m``):

1. free space → coarse grid (a coarse cell is free only when every map cell in it is free,
   so one-pixel walls survive); Euclidean distance transform = clearance (m);
2. skeleton = ridge of the clearance (a local maximum along one of four directions) where the
   clearance is at least ``min_clearance_m``; sampled by keeping the highest-clearance ridge
   cell in every ``spacing_m`` square;
3. co-visibility graph: points within ``visibility_range_m`` whose straight segment stays in
   free space (line sampling at half a cell, vectorized);
4. distances: "basic" (Brunskill et al.) = Euclidean; "semantic" = the thesis rule — a pair
   where neither point sees a tagged place is linked with the mean of spatial and semantic
   distance; when either sees one, the pair is linked only when both see a common place, with
   (4·spatial + semantic)/5. Semantic distance = ``semantic_scale_m`` × (1 − Jaccard index of
   the sets of visible places);
5. similarity exp(−d²/2σ²); per connected component of the graph, the top eigenvectors of the
   normalized affinity D^-1/2 W D^-1/2 (scipy ``eigsh``) and k-means on the row-normalized
   embedding (Ng, Jordan & Weiss); the number of clusters is chosen by the eigengap, never below
   the number of places tagged in the component.

Everything here works in coarse *cell* coordinates (row, col as floats); callers convert.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit
from scipy import ndimage, sparse
from scipy.sparse import csgraph
from scipy.sparse.linalg import ArpackNoConvergence, eigsh
from scipy.spatial import cKDTree
from sklearn.cluster import KMeans

from ...config import dataclass_from_section

__all__ = [
    "SegmentationParams",
    "coarse_free",
    "skeleton_points",
    "segments_clear",
    "covisibility_pairs",
    "landmark_visibility",
    "pair_distances",
    "segment_min_value",
    "doorway_factor",
    "spectral_labels",
]


@dataclass(frozen=True)
class SegmentationParams:
    """Parameters of the algorithm (the ``[segmentation]`` section of defaults.toml)."""

    cell_m: float = 0.1
    min_clearance_m: float = 0.25
    spacing_m: float = 0.6
    visibility_range_m: float = 6.0
    landmark_range_m: float = 12.0
    sigma_m: float = 2.0
    semantic_scale_m: float = 6.0
    max_regions: int = 80
    strict_links: bool = False
    absorb_fraction: float = 0.6
    merge_ratio: float = 0.1
    door_clearance_m: float = 0.7
    door_weight: float = 0.1
    split_walk: bool = True
    min_region_m2: float = 4.0
    pocket_width_m: float = 0.7
    alcove_width_m: float = 2.5
    min_eigengap: float = 0.02
    kmeans_init: int = 2
    snap_radius_m: float = 1.5
    duplicate_merge_m: float = 15.0
    min_component_m2: float = 0.5
    goal_clearance_m: float = 0.6

    @staticmethod
    def from_config(section: dict) -> SegmentationParams:
        """The parameters from ``[segmentation]``; ``method`` picks the algorithm and is not
        a parameter; any other unknown key is a ConfigError naming it."""
        params = {k: v for k, v in dict(section or {}).items() if k != "method"}
        return dataclass_from_section(SegmentationParams, params, "segmentation")


# --------------------------------------------------------------------------- line kernels
# One segment at a time, compiled (numba, one core): samples every half cell (t = k / steps,
# k = 0..steps, steps = ceil(2 * length)), cell = rint of the sample; the visibility test
# stops at the first blocked sample. ``cache=True`` compiles once per checkout.


@njit(cache=True)
def _clear_kernel(free, a, b, length, out):  # pragma: no cover - compiled
    h, w = free.shape
    for i in range(a.shape[0]):
        steps = max(1, int(np.ceil(length[i] * 2.0)))
        r0, c0 = a[i, 0], a[i, 1]
        dr, dc = b[i, 0] - r0, b[i, 1] - c0
        ok = True
        for k in range(steps + 1):
            t = k / steps
            r = min(max(int(np.rint(r0 + dr * t)), 0), h - 1)
            c = min(max(int(np.rint(c0 + dc * t)), 0), w - 1)
            if not free[r, c]:
                ok = False
                break
        out[i] = ok


@njit(cache=True)
def _min_kernel(image, a, b, out):  # pragma: no cover - compiled
    h, w = image.shape
    for i in range(a.shape[0]):
        r0, c0 = a[i, 0], a[i, 1]
        dr, dc = b[i, 0] - r0, b[i, 1] - c0
        steps = max(1, int(np.ceil(np.sqrt(dr * dr + dc * dc) * 2.0)))
        best = np.inf
        for k in range(steps + 1):
            t = k / steps
            r = min(max(int(np.rint(r0 + dr * t)), 0), h - 1)
            c = min(max(int(np.rint(c0 + dc * t)), 0), w - 1)
            v = image[r, c]
            if v < best:
                best = v
        out[i] = best


# --------------------------------------------------------------------------- grids


def coarse_free(free: np.ndarray, factor: int) -> np.ndarray:
    """Coarse free mask: a coarse cell is free iff all ``factor``×``factor`` map cells are free.

    The map is padded (with not-free) to a multiple of ``factor``; row 0 stays at the bottom.
    """
    if factor <= 1:
        return free.copy()
    h, w = free.shape
    hp, wp = -(-h // factor) * factor, -(-w // factor) * factor
    padded = np.zeros((hp, wp), dtype=bool)
    padded[:h, :w] = free
    blocks = padded.reshape(hp // factor, factor, wp // factor, factor)
    return blocks.all(axis=(1, 3))


def skeleton_points(
    free: np.ndarray, cell_m: float, min_clearance_m: float, spacing_m: float
) -> tuple[np.ndarray, np.ndarray]:
    """Sampled skeleton of the free mask: (N×2 int cells (row, col), clearance (m) per point)
    and the clearance image (m) as the second element of a tuple ``(points, clearance)``.

    Returns ``(points, clearance_image)``; the clearance of point i is
    ``clearance_image[points[i, 0], points[i, 1]]``.
    """
    dt = ndimage.distance_transform_edt(free) * cell_m
    h, w = dt.shape
    pad = np.pad(dt, 1, mode="constant")
    centre = pad[1:-1, 1:-1]
    ridge = np.zeros_like(free)
    for dr, dc in ((0, 1), (1, 0), (1, 1), (1, -1)):
        a = pad[1 + dr : 1 + dr + h, 1 + dc : 1 + dc + w]
        b = pad[1 - dr : 1 - dr + h, 1 - dc : 1 - dc + w]
        # a strict maximum on one side and no smaller on the other keeps plateaus one wide
        ridge |= (centre > a) & (centre >= b)
    ridge &= free & (dt >= min_clearance_m)
    rows, cols = np.nonzero(ridge)
    if rows.size == 0:
        return np.zeros((0, 2), dtype=int), dt
    k = max(1, int(round(spacing_m / cell_m)))
    block = (rows // k) * (w // k + 1) + cols // k
    # the highest-clearance ridge cell of each block
    order = np.lexsort((-dt[rows, cols], block))
    block_sorted = block[order]
    first = np.ones(order.size, dtype=bool)
    first[1:] = block_sorted[1:] != block_sorted[:-1]
    keep = order[first]
    pts = np.column_stack([rows[keep], cols[keep]])
    return pts, dt


def segments_clear(
    free: np.ndarray,
    a: np.ndarray,
    b: np.ndarray,
    clearance: np.ndarray | None = None,
) -> np.ndarray:
    """For each segment a[i] → b[i] (float cell coordinates, row/col), True when every sample
    along it (every half cell, both ends included) lies on a free cell.

    With ``clearance`` (distance in *cells* from each cell to the nearest non-free one), a
    segment no longer than the clearance of its two ends together (less a cell of margin) is
    clear without sampling: the two free discs around its ends cover it.
    """
    a = np.asarray(a, dtype=float).reshape(-1, 2)
    b = np.asarray(b, dtype=float).reshape(-1, 2)
    n = a.shape[0]
    out = np.ones(n, dtype=bool)
    if n == 0:
        return out
    h, w = free.shape
    length = np.hypot(*(b - a).T)
    todo = np.arange(n)
    if clearance is not None:
        ia = np.clip(np.rint(a).astype(np.int64), 0, [h - 1, w - 1])
        ib = np.clip(np.rint(b).astype(np.int64), 0, [h - 1, w - 1])
        ra = clearance[ia[:, 0], ia[:, 1]]
        rb = clearance[ib[:, 0], ib[:, 1]]
        easy = (length <= ra + rb - 2.0) & (ra > 1.0) & (rb > 1.0)
        todo = np.flatnonzero(~easy)
        if todo.size == 0:
            return out
        out[todo] = segments_clear(free, a[todo], b[todo], None)
        return out
    _clear_kernel(np.ascontiguousarray(free, dtype=np.bool_), a, b, length, out)
    return out


def segment_min_value(image: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """For each segment a[i] → b[i] (float cell coordinates), the smallest value of ``image``
    at its samples (every half cell, both ends included); used with the clearance image to
    find the narrowest point a link passes through (a doorway)."""
    a = np.asarray(a, dtype=float).reshape(-1, 2)
    b = np.asarray(b, dtype=float).reshape(-1, 2)
    n = a.shape[0]
    out = np.zeros(n)
    if n == 0:
        return out
    _min_kernel(np.ascontiguousarray(image, dtype=np.float64), a, b, out)
    return out


#: A doorway's narrowest clearance is below this fraction of both ends' clearance.
DOOR_RATIO = 0.7


def doorway_factor(
    pts: np.ndarray,
    pairs: np.ndarray,
    clearance: np.ndarray,
    door_clearance_cells: float,
    factor: float,
) -> np.ndarray:
    """Similarity multiplier per link: ``factor`` for a link that passes a doorway, else 1.

    A link passes a doorway when the narrowest point along it has a clearance (cells) below
    ``door_clearance_cells`` (half a door's width) and below ``DOOR_RATIO`` of the clearance
    of both its ends: a constriction between two open spaces. Links along a wall (low
    clearance at the ends too) are not doorways. Links short enough to be covered by the free
    discs of their ends cannot pass a constriction and are not sampled.
    """
    out = np.ones(len(pairs))
    if len(pairs) == 0 or factor >= 1.0:
        return out
    pa, pb = pts[pairs[:, 0]].astype(float), pts[pairs[:, 1]].astype(float)
    ca = clearance[pts[pairs[:, 0], 0], pts[pairs[:, 0], 1]]
    cb = clearance[pts[pairs[:, 1], 0], pts[pairs[:, 1], 1]]
    length = np.hypot(*(pb - pa).T)
    ends = np.minimum(ca, cb)
    todo = np.flatnonzero((length > ca + cb - 2.0) & (ends > door_clearance_cells))
    if todo.size == 0:
        return out
    narrow = segment_min_value(clearance, pa[todo], pb[todo])
    door = (narrow < door_clearance_cells) & (narrow < DOOR_RATIO * ends[todo])
    out[todo[door]] = factor
    return out


def covisibility_pairs(
    free: np.ndarray, pts: np.ndarray, range_cells: float, clearance: np.ndarray | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """Pairs (i < j) of points within ``range_cells`` that see each other: (P×2 ints, lengths
    in cells)."""
    if len(pts) < 2:
        return np.zeros((0, 2), dtype=int), np.zeros(0)
    tree = cKDTree(pts)
    pairs = tree.query_pairs(range_cells, output_type="ndarray")
    if pairs.size == 0:
        return np.zeros((0, 2), dtype=int), np.zeros(0)
    ok = segments_clear(free, pts[pairs[:, 0]], pts[pairs[:, 1]], clearance)
    pairs = pairs[ok]
    length = np.hypot(*(pts[pairs[:, 0]] - pts[pairs[:, 1]]).T)
    return pairs, length


def landmark_visibility(
    free: np.ndarray,
    pts: np.ndarray,
    places: list[np.ndarray],
    range_cells: float,
    clearance: np.ndarray | None = None,
) -> np.ndarray:
    """N×P boolean: point i sees place p (any of p's tag cells, within range, clear line)."""
    vis = np.zeros((len(pts), len(places)), dtype=bool)
    if len(pts) == 0:
        return vis
    tree = cKDTree(pts)
    for p, cells in enumerate(places):
        for cell in np.asarray(cells, dtype=float).reshape(-1, 2):
            idx = np.asarray(tree.query_ball_point(cell, range_cells), dtype=int)
            if idx.size == 0:
                continue
            ok = segments_clear(free, pts[idx], np.repeat(cell[None], idx.size, axis=0), clearance)
            vis[idx[ok], p] = True
    return vis


def pair_distances(
    pairs: np.ndarray,
    length_m: np.ndarray,
    vis: np.ndarray | None,
    semantic_scale_m: float,
    strict: bool = True,
) -> tuple[np.ndarray, np.ndarray]:
    """Combined distance (m) of each co-visible pair and which pairs stay linked.

    With ``vis`` None (basic method) the distance is Euclidean and every pair is linked.
    Otherwise the thesis rule of the module docstring applies.
    """
    if vis is None or vis.shape[1] == 0:
        return length_m, np.ones(len(pairs), dtype=bool)
    vi, vj = vis[pairs[:, 0]], vis[pairs[:, 1]]
    inter = (vi & vj).sum(axis=1)
    union = (vi | vj).sum(axis=1)
    both_empty = union == 0
    jacc = np.where(both_empty, 1.0, inter / np.maximum(union, 1))
    d_sem = semantic_scale_m * (1.0 - jacc)
    dist = np.where(both_empty, 0.5 * (length_m + d_sem), (4.0 * length_m + d_sem) / 5.0)
    linked = both_empty | (inter > 0) if strict else np.ones(len(pairs), dtype=bool)
    return dist, linked


def _choose_k(eigvals: np.ndarray, kmin: int, kmax: int, min_gap: float) -> int:
    """Eigengap rule on eigenvalues of the normalized affinity sorted in descending order:
    k in [kmin, kmax] maximizing λ_k − λ_{k+1}; below ``min_gap`` everywhere → kmin."""
    kmax = min(kmax, len(eigvals) - 1)
    if kmax <= kmin:
        return max(1, min(kmin, len(eigvals)))
    gaps = eigvals[kmin - 1 : kmax] - eigvals[kmin : kmax + 1]
    best = int(np.argmax(gaps))
    if gaps[best] < min_gap:
        return kmin
    return kmin + best


def spectral_labels(
    n: int,
    pairs: np.ndarray,
    weights: np.ndarray,
    kmin_per_component: np.ndarray | None,
    max_regions: int,
    min_gap: float,
    rng: np.random.Generator,
    n_init: int = 4,
) -> np.ndarray:
    """Cluster ``n`` points linked by ``pairs`` with similarity ``weights``.

    Each connected component of the graph is clustered on its own (its eigenvectors would
    otherwise only separate components). ``kmin_per_component`` maps each point to the minimum
    number of clusters of its component (the tagged places in it); returns labels 0..K-1.
    """
    labels = -np.ones(n, dtype=int)
    if n == 0:
        return labels
    w = sparse.coo_matrix((weights, (pairs[:, 0], pairs[:, 1])), shape=(n, n)).tocsr()
    w = w + w.T
    ncomp, comp = csgraph.connected_components(w, directed=False)
    next_label = 0
    for c in range(ncomp):
        idx = np.flatnonzero(comp == c)
        kmin = 1 if kmin_per_component is None else int(max(1, kmin_per_component[idx].max()))
        m = idx.size
        if m <= 2 or (m <= kmin):
            k = min(kmin, m)
            sub = np.arange(m) % k if k > 1 else np.zeros(m, dtype=int)
            labels[idx] = next_label + sub
            next_label += k
            continue
        ws = w[idx][:, idx]
        deg = np.asarray(ws.sum(axis=1)).ravel()
        dinv = sparse.diags(1.0 / np.sqrt(np.maximum(deg, 1e-12)))
        a = dinv @ ws @ dinv
        # at most one region per ~10 skeleton points (6 m of skeleton at 0.6 m spacing),
        # a few more than kmin, never more than max_regions
        kcap = int(min(max_regions, max(kmin + 5, m // 10), m - 1))
        nev = min(m - 1, kcap + 1)
        if nev < 2:
            k = 1
            vecs = np.ones((m, 1))
        else:
            if m <= 300:
                vals, vecs = np.linalg.eigh(a.toarray())
                vals, vecs = vals[::-1][:nev], vecs[:, ::-1][:, :nev]
            else:
                v0 = rng.standard_normal(m)
                try:
                    vals, vecs = eigsh(a, k=nev, which="LA", v0=v0, tol=1e-6, maxiter=5000)
                except ArpackNoConvergence as exc:  # keep what converged
                    vals, vecs = exc.eigenvalues, exc.eigenvectors
                order = np.argsort(vals)[::-1]
                vals, vecs = vals[order], vecs[:, order]
            k = _choose_k(vals, kmin, min(kcap, len(vals) - 1), min_gap)
        if k <= 1:
            labels[idx] = next_label
            next_label += 1
            continue
        emb = vecs[:, :k]
        emb = emb / np.maximum(np.linalg.norm(emb, axis=1, keepdims=True), 1e-12)
        km = KMeans(n_clusters=k, n_init=n_init, random_state=int(rng.integers(0, 2**31 - 1)))
        sub = km.fit_predict(emb)
        labels[idx] = next_label + sub
        next_label += k
    return labels


def split_disconnected(labels: np.ndarray, pairs: np.ndarray, linked: np.ndarray) -> np.ndarray:
    """Split every cluster into the connected components of its own subgraph; relabel 0..K-1."""
    n = labels.size
    same = linked & (labels[pairs[:, 0]] == labels[pairs[:, 1]])
    p = pairs[same]
    g = sparse.coo_matrix((np.ones(len(p)), (p[:, 0], p[:, 1])), shape=(n, n))
    _, comp = csgraph.connected_components(g, directed=False)
    _, relabel = np.unique(comp, return_inverse=True)
    return relabel


def graph_distance_from(
    n: int, pairs: np.ndarray, length: np.ndarray, sources: list[np.ndarray], members: np.ndarray
) -> np.ndarray:
    """Shortest-path length (cells) over the co-visibility graph restricted to ``members`` from
    each source set; returns S×len(members) (inf when unreachable)."""
    pos = -np.ones(n, dtype=int)
    pos[members] = np.arange(members.size)
    keep = (pos[pairs[:, 0]] >= 0) & (pos[pairs[:, 1]] >= 0)
    p, ln = pairs[keep], length[keep]
    g = sparse.coo_matrix(
        (np.maximum(ln, 1e-6), (pos[p[:, 0]], pos[p[:, 1]])), shape=(members.size,) * 2
    ).tocsr()
    out = np.full((len(sources), members.size), math.inf)
    for s, src in enumerate(sources):
        local = pos[np.asarray(src, dtype=int)]
        local = local[local >= 0]
        if local.size == 0:
            continue
        d = csgraph.dijkstra(g, directed=False, indices=local, min_only=True)
        out[s] = d
    return out


def random_walk_assign(
    n: int,
    pairs: np.ndarray,
    weights: np.ndarray,
    sources: list[np.ndarray],
    members: np.ndarray,
) -> np.ndarray:
    """Random-walker split (Grady 2006) of the subgraph on ``members``: for each member, the
    probability that a walk over the links (steps proportional to ``weights``) reaches each
    source set first; returns S×len(members). Solves the Dirichlet problem L_uu x = -L_us m
    with scipy's sparse LU. Members no walk can reach get equal probabilities."""
    pos = -np.ones(n, dtype=int)
    pos[members] = np.arange(members.size)
    keep = (pos[pairs[:, 0]] >= 0) & (pos[pairs[:, 1]] >= 0)
    i, j, wt = pos[pairs[keep, 0]], pos[pairs[keep, 1]], np.maximum(weights[keep], 1e-12)
    m = members.size
    ns = len(sources)
    prob = np.full((ns, m), 1.0 / max(ns, 1))
    seed_of = -np.ones(m, dtype=int)
    for s, src in enumerate(sources):
        local = pos[np.asarray(src, dtype=int)]
        local = local[local >= 0]
        seed_of[local] = s
    seeded = seed_of >= 0
    if not seeded.any():
        return prob
    w = sparse.coo_matrix((np.r_[wt, wt], (np.r_[i, j], np.r_[j, i])), shape=(m, m)).tocsr()
    deg = np.asarray(w.sum(axis=1)).ravel()
    lap = (sparse.diags(deg) - w).tocsr()
    u = np.flatnonzero(~seeded)
    sidx = np.flatnonzero(seeded)
    prob[:, sidx] = 0.0
    prob[seed_of[sidx], sidx] = 1.0
    if u.size == 0:
        return prob
    l_uu = lap[u][:, u] + sparse.diags(np.full(u.size, 1e-9))
    onehot = np.zeros((sidx.size, ns))
    onehot[np.arange(sidx.size), seed_of[sidx]] = 1.0
    rhs = -(lap[u][:, sidx] @ onehot)
    from scipy.sparse.linalg import splu

    x = splu(l_uu.tocsc()).solve(np.asarray(rhs))
    x = np.atleast_2d(x.T) if x.ndim == 1 else x.T
    total = x.sum(axis=0)
    ok = total > 1e-9
    prob[:, u[ok]] = x[:, ok] / total[ok]
    return prob
