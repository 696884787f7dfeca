"""Scan matching: correlative search (Olson 2009 style) and point-to-line ICP.

Frames: a *scan* is an N×2 array of points (m) in the robot frame; a *reference* is a set of
points in some fixed frame (the map frame for the local map, a node's frame for a loop-closure
submap). Matching finds the pose of the robot in the reference frame.

- :class:`Reference` holds the reference points, their normals (from a scipy ``cKDTree``'s
  neighbours) and, built on demand, a likelihood field (a lookup table exp(-d²/2σ²) of the
  distance d to the nearest occupied cell, splatted ring by ring up to 4σ) with, per cell,
  the nearest occupied cell's point (the correspondence lookup of the ICP).
- :func:`correlative_search` evaluates every pose of a window (translations on the grid, a set
  of headings) on a max-pooled coarse table, then the best coarse cells at full resolution, so
  it finds the global optimum of the window's score rather than a local one.
- :func:`icp` refines a pose by point-to-line Gauss-Newton with a distance gate (at most the
  field's 4σ reach), correspondences from the grid lookup; its Hessian gives the covariance.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.ndimage import maximum_filter
from scipy.spatial import cKDTree

from ...robot.messages import Pose2D

__all__ = ["Reference", "MatchResult", "voxel_filter", "correlative_search", "icp"]


def voxel_filter(points: np.ndarray, size: float) -> np.ndarray:
    """One point per ``size``-metre square cell (the first one met), order kept."""
    pts = np.asarray(points, dtype=float).reshape(-1, 2)
    if len(pts) == 0 or size <= 0:
        return pts
    keys = np.floor(pts / size).astype(np.int64)
    flat = keys[:, 0] * 73856093 ^ keys[:, 1] * 19349663
    _, first = np.unique(flat, return_index=True)
    return pts[np.sort(first)]


def _rot(theta: float) -> np.ndarray:
    c, s = math.cos(theta), math.sin(theta)
    return np.array([[c, -s], [s, c]])


@dataclass(frozen=True)
class MatchResult:
    """A scan-match answer: the ``pose`` of the scan in the reference frame, its 3×3
    ``covariance`` (x, y, theta), the correlative ``score`` (mean likelihood in [0, 1]), the
    ICP ``inlier_fraction`` and ``rmse`` (m) of inliers, and whether it passed the checks."""

    pose: Pose2D
    covariance: np.ndarray
    score: float
    inlier_fraction: float
    rmse: float
    ok: bool
    ambiguity: float = 0.0


class Reference:
    """Reference points (N×2, m) for matching, with a KD-tree and normals for ICP and a lazily
    built likelihood field of resolution ``resolution`` (m) and spread ``sigma`` (m)."""

    def __init__(
        self,
        points: np.ndarray,
        resolution: float = 0.05,
        sigma: float = 0.1,
        margin: float = 1.0,
    ) -> None:
        pts = np.asarray(points, dtype=float).reshape(-1, 2)
        self.points = pts
        self.resolution = resolution
        self.sigma = sigma
        self.margin = margin
        self.tree = cKDTree(pts) if len(pts) else None
        self.normals = self._normals(pts)
        self._field: np.ndarray | None = None
        self._pooled: dict[int, np.ndarray] = {}
        self._nearest = np.zeros((0, 0), dtype=np.int32)
        self._reach = 0.0
        self._origin = np.zeros(2)

    def __len__(self) -> int:
        return len(self.points)

    def _normals(self, pts: np.ndarray) -> np.ndarray:
        n = len(pts)
        if n < 3 or self.tree is None:
            return np.zeros((n, 2))
        k = min(6, n)
        _, idx = self.tree.query(pts, k=k)
        nb = pts[idx]  # n × k × 2
        centred = nb - nb.mean(axis=1, keepdims=True)
        cov = np.einsum("nki,nkj->nij", centred, centred)
        _, vecs = np.linalg.eigh(cov)
        return vecs[:, :, 0]  # eigenvector of the smallest eigenvalue

    # ---------------------------------------------------------------- likelihood field

    def field(self) -> tuple[np.ndarray, np.ndarray]:
        """(table, origin): table[row, col] = exp(-d²/2σ²) at cell centre origin + (col, row)·res
        (float32; border cells 0), d the distance (cells) to the nearest occupied cell.

        Built by splatting a kernel truncated at 4σ (where it is 3e-4) around every occupied
        cell, one vectorized max per distance ring: cost ∝ points × kernel, not the area (an
        exact distance transform of a 40 × 40 m local map took 20x longer)."""
        if self._field is None:
            res = self.resolution
            lo = self.points.min(axis=0) - self.margin
            hi = self.points.max(axis=0) + self.margin
            shape = np.ceil((hi - lo) / res).astype(int) + 1
            h, w = int(shape[1]), int(shape[0])
            cells = np.floor((self.points - lo) / res).astype(np.int64)
            flat, first = np.unique(cells[:, 1] * w + cells[:, 0], return_index=True)
            table = np.zeros(h * w, dtype=np.float32)
            nearest = np.full(h * w, -1, dtype=np.int32)
            rad = int(math.ceil(4.0 * self.sigma / res))
            rad = min(rad, int(self.margin / res) - 1)  # kernels stay inside the margin
            ids = first.astype(np.int32)
            # rings from far to near: a later (nearer) ring overwrites, so a plain assignment
            # keeps the maximum of the likelihood and the nearest occupied cell's point
            for q, offs in _rings(rad, w):
                v = np.float32(math.exp(-q * res * res / (2 * self.sigma**2)))
                idx = (flat[None, :] + offs[:, None]).ravel()
                table[idx] = v
                nearest[idx] = np.broadcast_to(ids, (len(offs), len(ids))).ravel()
            table = table.reshape(h, w)
            table[0, :] = table[-1, :] = 0.0
            table[:, 0] = table[:, -1] = 0.0
            self._field, self._origin = table, lo
            self._nearest = nearest.reshape(h, w)
            self._reach = rad * res
        return self._field, self._origin

    def nearest(self, pts: np.ndarray) -> np.ndarray:
        """Index into ``points`` of the reference point whose cell is nearest to each query
        point's cell (-1 where none is within ``4σ``): a grid lookup built with the field,
        within half a cell diagonal of the exact nearest neighbour (a KD-tree query of 1900
        points took 1.5 ms; this lookup 0.15 ms)."""
        table, origin = self.field()
        cells = np.floor((pts - origin) / self.resolution).astype(np.int64)
        h, w = table.shape
        ok = (cells[:, 0] >= 0) & (cells[:, 0] < w) & (cells[:, 1] >= 0) & (cells[:, 1] < h)
        out = np.full(len(pts), -1, dtype=np.int64)
        out[ok] = self._nearest[cells[ok, 1], cells[ok, 0]]
        return out

    def pooled(self, k: int) -> np.ndarray:
        """The likelihood field max-pooled over k × k cells: out[r, c] = max(table[r:r+k,
        c:c+k]) (cached per k)."""
        out = self._pooled.get(k)
        if out is None:
            out = _max_pool(self.field()[0], k)
            self._pooled[k] = out
        return out

    def score(self, scan: np.ndarray, pose: Pose2D) -> float:
        """Mean likelihood (0..1) of the scan points placed at ``pose``."""
        table, origin = self.field()
        pts = pose.transform_points(scan)
        cells = np.floor((pts - origin) / self.resolution).astype(int)
        cols = np.clip(cells[:, 0], 0, table.shape[1] - 1)
        rows = np.clip(cells[:, 1], 0, table.shape[0] - 1)
        return float(table[rows, cols].mean()) if len(pts) else 0.0


def _rings(rad: int, width: int) -> list[tuple[int, np.ndarray]]:
    """Offsets of a disk of radius ``rad`` cells in a row-major grid ``width`` cells wide,
    grouped by squared distance (largest first): [(d², flat offsets)]."""
    key = (rad, width)
    out = _RINGS.get(key)
    if out is None:
        dy, dx = np.mgrid[-rad : rad + 1, -rad : rad + 1]
        d2 = (dx**2 + dy**2).ravel()
        offs = (dy * width + dx).ravel()
        keep = d2 <= rad * rad
        d2, offs = d2[keep], offs[keep]
        out = [(int(q), offs[d2 == q]) for q in np.unique(d2)[::-1]]
        if len(_RINGS) > 64:
            _RINGS.clear()
        _RINGS[key] = out
    return out


_RINGS: dict[tuple[int, int], list[tuple[int, np.ndarray]]] = {}


def _max_pool(table: np.ndarray, k: int) -> np.ndarray:
    """out[r, c] = max(table[r:r+k, c:c+k]) (zero beyond the edge); separable, in C."""
    if k <= 1:
        return table
    return maximum_filter(table, size=k, mode="constant", cval=0.0, origin=-(k // 2))


def correlative_search(
    ref: Reference,
    scan: np.ndarray,
    guess: Pose2D,
    linear_window: float,
    angular_window: float,
    angular_step: float = 0.01,
    coarse: int = 4,
    keep: int = 6,
    rivals: bool = True,
) -> tuple[Pose2D, float, float]:
    """Best pose of ``scan`` in ``ref`` within ±``linear_window`` (m) and ±``angular_window``
    (rad) of ``guess``: (pose, score, ambiguity).

    ``ambiguity`` is the best score of a pose at least 0.5 m or 0.1 rad from the best one
    divided by the best score (near 1: a corridor or repeated structure; 0: unique); with
    ``rivals`` off it is not computed (returned as 0).
    """
    table, origin = ref.field()
    res = ref.resolution
    h, w = table.shape
    if len(scan) == 0:
        return guess, 0.0, 1.0
    pooled = ref.pooled(coarse)
    half = int(math.ceil(linear_window / res))
    half = int(math.ceil(half / coarse)) * coarse
    offs = np.arange(-half, half + 1, coarse)
    n_ang = max(int(round(angular_window / angular_step)), 0)
    thetas = guess.theta + angular_step * np.arange(-n_ang, n_ang + 1)
    base = np.array([guess.x, guess.y]) - origin
    coarse_scores = np.empty((len(thetas), len(offs), len(offs)), dtype=np.float32)
    cell_sets = []
    for a, th in enumerate(thetas):
        pts = scan @ _rot(th).T + base
        cells = np.floor(pts / res).astype(int)
        cell_sets.append(cells)
        rows = np.clip(cells[:, 1][:, None] + offs[None, :], 0, h - 1)  # N × T
        cols = np.clip(cells[:, 0][:, None] + offs[None, :], 0, w - 1)
        vals = pooled[rows[:, :, None], cols[:, None, :]]  # N × Ty × Tx
        coarse_scores[a] = vals.mean(axis=0)
    order = np.argsort(coarse_scores, axis=None)[::-1]
    fine = np.arange(coarse)

    def refine(flat: int) -> tuple[float, int, int, int]:
        a, iy, ix = np.unravel_index(flat, coarse_scores.shape)
        cells = cell_sets[a]
        rows = np.clip(cells[:, 1][:, None] + (offs[iy] + fine)[None, :], 0, h - 1)
        cols = np.clip(cells[:, 0][:, None] + (offs[ix] + fine)[None, :], 0, w - 1)
        vals = table[rows[:, :, None], cols[:, None, :]].mean(axis=0)
        fy, fx = divmod(int(np.argmax(vals)), coarse)
        return float(vals[fy, fx]), int(a), int(offs[iy] + fy), int(offs[ix] + fx)

    flat_scores = coarse_scores.reshape(-1)
    best = (-1.0, 0, 0, 0)
    for flat in order[:keep]:
        if flat_scores[flat] <= best[0]:
            break  # the pooled score bounds every fine score below it
        cand = refine(int(flat))
        if cand[0] > best[0]:
            best = cand
    score, a, dy, dx = best
    pose = Pose2D(guess.x + dx * res, guess.y + dy * res, float(thetas[a]))
    if not rivals:
        return pose, score, 0.0
    # ambiguity: the best fine score of poses far (> 0.5 m or > 0.1 rad) from the winner
    na, ny, nx = coarse_scores.shape
    aa, yy, xx = np.unravel_index(order, coarse_scores.shape)
    far = (np.hypot((offs[yy] - dy) * res, (offs[xx] - dx) * res) > 0.5 + coarse * res) | (
        np.abs(thetas[aa] - thetas[a]) > 0.1 + angular_step
    )
    rival = 0.0
    for flat in order[far][: 3 * keep]:
        if flat_scores[flat] <= rival:
            break
        cand = refine(int(flat))
        rival = max(rival, cand[0])
    ambiguity = min(rival / score, 1.0) if score > 0 else 1.0
    return pose, score, ambiguity


def icp(
    ref: Reference,
    scan: np.ndarray,
    guess: Pose2D,
    max_distance: float = 0.3,
    iterations: int = 12,
    min_points: int = 20,
    sigma_floor: tuple[float, float] = (0.02, 0.005),
) -> MatchResult:
    """Point-to-line ICP of ``scan`` (robot frame) onto ``ref`` starting at ``guess``.

    Correspondences farther than the gate (shrinking from ``max_distance`` to a third of it,
    at least 0.1 m) are dropped; residuals get Huber weights (k = 5 cm). The covariance is
    the inverse Gauss-Newton Hessian scaled by the residual variance, floored at
    ``sigma_floor`` (m, rad). The normal equations are summed column by column (no N×3
    Jacobian), and the correspondences come from the reference's grid lookup
    (:meth:`Reference.nearest`), so an iteration costs a dozen vector operations; a gate beyond
    the lookup's reach (4σ = 0.4 m) acts as that reach.
    """
    if ref.tree is None or len(scan) < min_points or len(ref) < min_points:
        return MatchResult(guess, np.diag([1.0, 1.0, 0.25]), 0.0, 0.0, math.inf, False)
    scan = np.asarray(scan, dtype=float)
    sx, sy = scan[:, 0], scan[:, 1]
    rx, ry = ref.points[:, 0], ref.points[:, 1]
    nx_all, ny_all = ref.normals[:, 0], ref.normals[:, 1]
    x, y, th = guess.as_tuple()
    gate = max_distance
    hess = np.eye(3)
    pts = np.empty_like(scan)
    res = np.zeros(0)
    inl_frac = 0.0
    k = 0.05
    for it in range(iterations):
        c, s = math.cos(th), math.sin(th)
        ox = c * sx - s * sy  # rotated scan (relative to the robot position)
        oy = s * sx + c * sy
        pts[:, 0] = ox + x
        pts[:, 1] = oy + y
        idx = ref.nearest(pts)
        found = idx >= 0
        j = idx[found]
        d2 = np.full(len(pts), np.inf)
        d2[found] = (pts[found, 0] - rx[j]) ** 2 + (pts[found, 1] - ry[j]) ** 2
        inl = d2 <= gate * gate
        n_in = int(np.count_nonzero(inl))
        inl_frac = n_in / len(scan)
        if n_in < min_points:
            return MatchResult(
                Pose2D(x, y, th), np.diag([1.0, 1.0, 0.25]), 0.0, inl_frac, math.inf, False
            )
        j = idx[inl]
        nx, ny = nx_all[j], ny_all[j]
        ix, iy = ox[inl], oy[inl]
        res = (ix + x - rx[j]) * nx + (iy + y - ry[j]) * ny
        jt = ix * ny - iy * nx  # d(residual)/d(theta)
        a = np.abs(res)
        wts = np.where(a <= k, 1.0, k / np.maximum(a, 1e-12))
        wnx, wny, wjt = wts * nx, wts * ny, wts * jt
        hess = np.array(
            [
                [wnx @ nx, wnx @ ny, wnx @ jt],
                [wny @ nx, wny @ ny, wny @ jt],
                [wjt @ nx, wjt @ ny, wjt @ jt],
            ]
        )
        hess = 0.5 * (hess + hess.T) + 1e-9 * np.eye(3)
        grad = np.array([wnx @ res, wny @ res, wjt @ res])
        step = -np.linalg.solve(hess, grad)
        x += float(step[0])
        y += float(step[1])
        th = math.atan2(math.sin(th + step[2]), math.cos(th + step[2]))
        if it >= 2:
            gate = max(max_distance / 3, 0.1)
        if max(abs(step[0]), abs(step[1])) < 1e-4 and abs(step[2]) < 1e-5 and it >= 3:
            break
    rmse = float(np.sqrt(np.mean(res**2))) if len(res) else math.inf
    var = max(rmse, 0.01) ** 2
    try:
        cov = np.linalg.inv(hess) * var
    except np.linalg.LinAlgError:
        cov = np.diag([1.0, 1.0, 0.25])
    floor = np.diag([sigma_floor[0] ** 2, sigma_floor[0] ** 2, sigma_floor[1] ** 2])
    cov = 0.5 * (cov + cov.T) + floor
    return MatchResult(Pose2D(x, y, th), cov, 0.0, inl_frac, rmse, True)
