"""Footprint-aware planning: the chair as its 1.1 m × 0.7 m rectangle, not a circle.

The cost map (``costmap.py``) keeps the *axle* at least the inscribed radius (half the width
+ margin) from walls. That is necessary but not sufficient: the rectangle reaches 0.8 m ahead
of the axle, so a path that turns right at a 1.2 m door swings the front corners into the
door frame. This module adds the heading.

- ``OrientedFootprint``: for ``headings`` (32) evenly spaced headings θ_k, a coarse boolean
  map ``free[k]`` of the axle positions (coarse cell centres) where the rectangle, grown by
  ``margin``, touches no non-free cell of the static map. Built once per map by FFT
  correlation of the fine non-free mask with the rasterised rectangle (fine cells count when
  any part of them may be inside), read at the coarse centres. A turn in place from θ_k to
  θ_k±1 sweeps the union of the two rectangles plus a sliver of r (1 − cos(Δ/2)) ≈ 4 mm
  (r = 0.87 m, Δ = 11.25°), which the margin covers: a turn fits when every table heading
  on the way fits, and a heading between two table headings fits when both do.
- ``plan_footprint``: a hybrid A* over (x, y, θ_k): straight moves of ``step`` m along θ_k
  (continuous positions, closed set on (cell, k)) and turns in place of one sector, each
  state checked in the oriented maps; cost = length × cell cost (the cost map's wall
  weighting) + ``turn_cost`` m per radian turned; heuristic = the 2-D cost-to-goal field
  (inflated by ``weight``: a weighted A*, fast and near-optimal). Forward motion only (the
  bucket controller does not reverse).
- ``shortcut_footprint``: line-of-sight shortening that accepts a segment only when the
  axle keeps ``clearance`` and the rectangle at the segment's heading fits along it, and a
  vertex only when the turn in place between its two headings fits.
"""

from __future__ import annotations

import heapq
import math
from dataclasses import dataclass

import numpy as np
from numba import njit
from scipy.signal import fftconvolve

from ...robot.body import Footprint
from .costmap import CostMap

__all__ = ["OrientedFootprint", "FootprintParams", "plan_footprint", "shortcut_footprint"]


@dataclass(frozen=True)
class FootprintParams:
    """Footprint planning parameters (counts, m, m per rad; see the module docstring)."""

    headings: int = 32
    margin: float = 0.08
    step: float = 0.15
    turn_cost: float = 0.4
    weight: float = 1.3
    max_expansions: int = 400000


class OrientedFootprint:
    """The oriented free maps ``free`` (K × h × w, coarse cells of ``costmap``)."""

    def __init__(self, costmap: CostMap, footprint: Footprint, params: FootprintParams) -> None:
        self.costmap = costmap
        self.footprint = footprint
        self.p = params
        k = params.headings
        self.thetas = np.arange(k) * (2 * math.pi / k)
        g = costmap.grid
        res = g.resolution
        blocked = (~g.free()).astype(np.float32)
        f = footprint
        front = f.center_x + f.length / 2 + params.margin
        back = f.center_x - f.length / 2 - params.margin
        half = f.width / 2 + params.margin
        reach = math.hypot(max(front, -back), half) + res
        rr = int(math.ceil(reach / res)) + 1
        fac = costmap.factor
        # the axle sits at a coarse cell's centre: a fine-cell corner when the factor is
        # even (fine centres are then half a cell off), a fine-cell centre when it is odd
        shift = 0.5 if fac % 2 == 0 else 0.0
        off = (np.arange(-rr, rr + 1) + shift) * res
        # offsets (dx right = +col, dy up = +row) from the axle to fine-cell centres; a cell
        # counts as touched when any part of it may lie inside: grow by half a cell
        grow = 0.5 * res
        dx, dy = np.meshgrid(off, off)  # rows = dy, cols = dx
        h, w = costmap.shape
        j0r = fac * np.arange(h) + fac // 2  # fine index of each coarse centre (see shift)
        j0c = fac * np.arange(w) + fac // 2
        inside_r = j0r < blocked.shape[0]
        inside_c = j0c < blocked.shape[1]
        free = np.zeros((k, h, w), dtype=np.bool_)
        for i, th in enumerate(self.thetas):
            c, s = math.cos(th), math.sin(th)
            lx = c * dx + s * dy  # into the robot frame at heading th
            ly = -s * dx + c * dy
            kern = (lx <= front + grow) & (lx >= back - grow) & (np.abs(ly) <= half + grow)
            # C[j] = sum_u blocked[j + u] kern[u + rr] = full convolution with the flipped
            # kernel, read at j + rr
            full = fftconvolve(blocked, kern[::-1, ::-1].astype(np.float32), mode="full")
            hit = full[rr : rr + blocked.shape[0], rr : rr + blocked.shape[1]] > 0.5
            fr = np.zeros((h, w), dtype=bool)
            fr[np.ix_(inside_r, inside_c)] = ~hit[np.ix_(j0r[inside_r], j0c[inside_c])]
            free[i] = fr
        self.free = free

    def heading_index(self, theta: float) -> int:
        k = self.p.headings
        return int(round((theta % (2 * math.pi)) / (2 * math.pi / k))) % k

    def fits(self, xy: np.ndarray, theta: float) -> np.ndarray:
        """Whether the rectangle fits with the axle at map-frame points ``xy`` (N×2) and
        heading ``theta`` (rad, map frame); False off the map. Both neighbouring headings of
        the table must fit: every heading between two table headings lies inside the sweep
        between them, which their union covers to within r (1 − cos(Δ/2)) (4 mm here)."""
        cm = self.costmap
        rc = cm.world_to_cell(np.asarray(xy, dtype=float).reshape(-1, 2))
        ok = cm.in_bounds(rc)
        out = np.zeros(len(rc), dtype=bool)
        nk = self.p.headings
        u = (theta % (2 * math.pi)) / (2 * math.pi / nk)
        k0 = int(math.floor(u)) % nk
        k1 = (k0 + 1) % nk
        if abs(u - round(u)) < 1e-6:
            k0 = k1 = int(round(u)) % nk
        out[ok] = self.free[k0, rc[ok, 0], rc[ok, 1]] & self.free[k1, rc[ok, 0], rc[ok, 1]]
        return out

    def turn_fits(self, xy: tuple[float, float], th0: float, th1: float) -> bool:
        """Whether a turn in place at ``xy`` from heading ``th0`` to ``th1`` (the short way)
        keeps the rectangle clear."""
        cm = self.costmap
        rc = cm.world_to_cell(np.array([xy]))[0]
        if not cm.in_bounds(rc[None])[0]:
            return False
        k = self.p.headings
        k0, k1 = self.heading_index(th0), self.heading_index(th1)
        d = (k1 - k0) % k
        if d > k // 2:
            d -= k
        step = 1 if d >= 0 else -1
        for j in range(0, d + step, step):
            if not self.free[(k0 + j) % k, rc[0], rc[1]]:
                return False
        return True


@njit(cache=True)
def _hybrid_astar(
    free,
    cost,
    heur,
    ox,
    oy,
    res,
    sx,
    sy,
    sk,
    gr,
    gc,
    goal_tol_cells,
    step,
    turn_cost,
    weight,
    max_exp,
    escape,
):  # pragma: no cover - compiled
    nk, h, w = free.shape
    dth = 2.0 * math.pi / nk
    cosk = np.cos(np.arange(nk) * dth)
    sink = np.sin(np.arange(nk) * dth)
    n_cells = nk * h * w
    g_best = np.full(n_cells, np.inf)
    closed = np.zeros(n_cells, dtype=np.bool_)
    cap = max_exp * 3 + 16
    px = np.empty(cap)
    py = np.empty(cap)
    pk = np.empty(cap, dtype=np.int64)
    parent = np.empty(cap, dtype=np.int64)
    n = 0
    px[0], py[0], pk[0], parent[0] = sx, sy, sk, -1
    n = 1
    c0 = int(math.floor((sx - ox) / res))
    r0 = int(math.floor((sy - oy) / res))
    key0 = (sk * h + r0) * w + c0
    g_best[key0] = 0.0
    gs = np.empty(cap)
    gs[0] = 0.0
    heap = [(weight * heur[r0, c0], 0)]
    expansions = 0
    while len(heap) > 0 and expansions < max_exp:
        _f, i = heapq.heappop(heap)
        x, y, k, g = px[i], py[i], pk[i], gs[i]
        c = int(math.floor((x - ox) / res))
        r = int(math.floor((y - oy) / res))
        key = (k * h + r) * w + c
        if closed[key]:
            continue
        closed[key] = True
        expansions += 1
        if abs(r - gr) <= goal_tol_cells and abs(c - gc) <= goal_tol_cells:
            return i, px[:n], py[:n], pk[:n], parent[:n], expansions
        # successors: forward step, turn left, turn right
        for m in range(3):
            if m == 0:
                nx = x + step * cosk[k]
                ny = y + step * sink[k]
                nkk = k
            elif m == 1:
                nx, ny, nkk = x, y, (k + 1) % nk
            else:
                nx, ny, nkk = x, y, (k - 1 + nk) % nk
            nc = int(math.floor((nx - ox) / res))
            nr = int(math.floor((ny - oy) / res))
            if nr < 0 or nr >= h or nc < 0 or nc >= w:
                continue
            if not np.isfinite(cost[nr, nc]):
                continue
            # a chair that already touches the margin (wedged at a door) may leave its
            # start spot: states within ``escape`` m of the start skip the rectangle check
            exempt = escape > 0.0 and math.hypot(nx - sx, ny - sy) <= escape
            if not exempt and not free[nkk, nr, nc]:
                continue
            if m == 0 and not exempt:
                # the midpoint of the step too (steps may be longer than a cell)
                mc = int(math.floor((x + 0.5 * step * cosk[k] - ox) / res))
                mr = int(math.floor((y + 0.5 * step * sink[k] - oy) / res))
                if not free[k, mr, mc]:
                    continue
                ng = g + step * 0.5 * (cost[r, c] + cost[nr, nc])
            else:
                ng = g + turn_cost * dth
            nkey = (nkk * h + nr) * w + nc
            if closed[nkey] or ng >= g_best[nkey]:
                continue
            hv = heur[nr, nc]
            if not np.isfinite(hv):
                continue
            g_best[nkey] = ng
            if n >= cap:
                return -1, px[:n], py[:n], pk[:n], parent[:n], expansions
            px[n], py[n], pk[n], parent[n], gs[n] = nx, ny, nkk, i, ng
            heapq.heappush(heap, (ng + weight * hv, n))
            n += 1
    return -1, px[:n], py[:n], pk[:n], parent[:n], expansions


def plan_footprint(
    of: OrientedFootprint,
    heur_dist: np.ndarray,
    start: tuple[float, float, float],
    goal: tuple[float, float],
    goal_tol: float = 0.2,
    escape: float = 0.0,
) -> tuple[np.ndarray, np.ndarray] | None:
    """Hybrid A* from ``start`` (x, y, θ; map frame) to within ``goal_tol`` (m) of ``goal``.
    ``heur_dist`` is the 2-D cost-to-goal field (``CostToGoal.dist``, cost × cells). Returns
    (points K×2, headings K) — start first — or None when no footprint-feasible path is
    found within ``max_expansions``. ``escape`` (m): states this close to the start skip the
    rectangle check (the start itself touches the margin: a chair wedged at a door frame
    would otherwise have no successor at all); the axle clearance still holds."""
    cm = of.costmap
    p = of.p
    g = cm.grid
    if abs(g.origin.theta) > 1e-9:
        return None
    rc = cm.world_to_cell(np.array([goal]))[0]
    res = cm.resolution
    heur = np.ascontiguousarray(heur_dist * res)
    sk = of.heading_index(start[2])
    tol = max(1, int(round(goal_tol / res)))
    i, px, py, pk, parent, _n = _hybrid_astar(
        of.free,
        np.ascontiguousarray(cm.cost),
        heur,
        g.origin.x,
        g.origin.y,
        res,
        float(start[0]),
        float(start[1]),
        np.int64(sk),
        int(rc[0]),
        int(rc[1]),
        tol,
        p.step,
        p.turn_cost,
        p.weight,
        p.max_expansions,
        float(escape),
    )
    if i < 0:
        return None
    idx = []
    while i >= 0:
        idx.append(i)
        i = int(parent[i])
    idx.reverse()
    pts = np.column_stack([px[idx], py[idx]])
    ths = pk[idx] * (2 * math.pi / p.headings)
    # drop turn-in-place duplicates: keep the last state at each position
    keep = np.ones(len(pts), dtype=bool)
    keep[:-1] = np.hypot(*(pts[1:] - pts[:-1]).T) > 1e-9
    pts, ths = pts[keep], ths[keep]
    pts = np.vstack([pts, np.asarray(goal, dtype=float)[None]])
    ths = np.append(ths, ths[-1])
    pts[0] = start[:2]
    return pts, ths


def _segment_ok(of: OrientedFootprint, p: np.ndarray, q: np.ndarray, clearance: float) -> bool:
    cm = of.costmap
    d = float(np.hypot(*(q - p)))
    if d < 1e-9:
        return True
    n = max(2, int(d / (cm.resolution * 0.5)) + 1)
    t = np.linspace(0.0, 1.0, n)[:, None]
    s = p + t * (q - p)
    if not np.all(cm.clearance_at(s) >= clearance):
        return False
    th = math.atan2(float(q[1] - p[1]), float(q[0] - p[0]))
    return bool(np.all(of.fits(s[1:], th)))


def shortcut_footprint(
    of: OrientedFootprint, pts: np.ndarray, clearance: float, start_theta: float | None = None
) -> np.ndarray:
    """Greedy line-of-sight shortening of a footprint-feasible path ``pts`` (K×2): from each
    kept vertex, the farthest later point whose segment fits (axle clearance ``clearance`` m
    and the rectangle at the segment heading), whose turn at the vertex fits (from the
    incoming segment's heading, or ``start_theta`` at the start) and from which the turn
    onto the input path's next step fits too (else the next vertex may have no way on: a
    turn the chair cannot make). Falls back to the next point of the input path when
    nothing farther fits."""
    n = len(pts)
    if n <= 2:
        return pts
    out = [pts[0]]
    i = 0
    heading = start_theta
    while i < n - 1:
        best = i + 1
        # farthest fitting point, scanning down from a galloped bound
        hi = n - 1
        j = hi
        while j > i + 1:
            if _segment_ok(of, pts[i], pts[j], clearance):
                th = math.atan2(float(pts[j, 1] - pts[i, 1]), float(pts[j, 0] - pts[i, 0]))
                if (heading is None or of.turn_fits((pts[i, 0], pts[i, 1]), heading, th)) and (
                    j == n - 1 or of.turn_fits((pts[j, 0], pts[j, 1]), th, _heading(pts, j))
                ):
                    best = j
                    break
            j = i + 1 + (j - i - 1) * 3 // 4 if j - i > 8 else j - 1
        q = pts[best]
        if np.hypot(*(q - pts[i])) > 1e-9:
            heading = math.atan2(float(q[1] - pts[i, 1]), float(q[0] - pts[i, 0]))
        out.append(q)
        i = best
    return np.array(out)


def _heading(pts: np.ndarray, j: int) -> float:
    """Heading (rad, map frame) of the step from ``pts[j]`` to ``pts[j + 1]``."""
    return math.atan2(float(pts[j + 1, 1] - pts[j, 1]), float(pts[j + 1, 0] - pts[j, 0]))
