"""Global planning by dynamic programming over the cost map (thesis §3.4.3).

``cost_to_goal`` runs Dijkstra *from the goal* over the 8-connected coarse cost map: every
traversable cell gets its minimum cost to the goal (the "cost map based on the distance to
the goal"), and a predecessor pointing one step toward it. A path from any cell is read off
by following predecessors, so after the chair drifts off its path a new path comes from the
same field without searching again; only a changed map (a blocked way) needs a new field.

Edge cost = step length (m) × mean of the two cells' costs; diagonal steps may not cut the
corner of a lethal cell. The raw staircase path is then shortened by line of sight
(``shortcut``): a segment replaces a run of cells when every point on it keeps at least
``clearance`` to obstacles, so paths are near-geodesic but never hug walls.
"""

from __future__ import annotations

import heapq
import math
from dataclasses import dataclass

import numpy as np
from numba import njit

from .costmap import CostMap

__all__ = ["CostToGoal", "PlanError", "cost_to_goal", "extract_path", "shortcut", "path_length"]

_SQ2 = math.sqrt(2.0)


class PlanError(ValueError):
    """No plan: the start or the goal is not traversable, or no way connects them."""


@njit(cache=True)
def _dijkstra(cost, goal, dist, pred):  # pragma: no cover - compiled
    h, w = cost.shape
    dr = np.array([-1, 1, 0, 0, -1, -1, 1, 1])
    dc = np.array([0, 0, -1, 1, -1, 1, -1, 1])
    ln = np.array([1.0, 1.0, 1.0, 1.0, _SQ2, _SQ2, _SQ2, _SQ2])
    dist[goal // w, goal % w] = 0.0
    heap = [(0.0, goal)]
    while len(heap) > 0:
        d, k = heapq.heappop(heap)
        r = k // w
        c = k % w
        if d > dist[r, c]:
            continue
        ck = cost[r, c]
        for i in range(8):
            rr = r + dr[i]
            cc = c + dc[i]
            if rr < 0 or rr >= h or cc < 0 or cc >= w:
                continue
            cn = cost[rr, cc]
            if not np.isfinite(cn):
                continue
            if i >= 4 and (not np.isfinite(cost[rr, c]) or not np.isfinite(cost[r, cc])):
                continue  # no corner cutting
            nd = d + ln[i] * 0.5 * (ck + cn)
            if nd < dist[rr, cc]:
                dist[rr, cc] = nd
                pred[rr, cc] = k
                heapq.heappush(heap, (nd, rr * w + cc))


@dataclass
class CostToGoal:
    """The field of ``cost_to_goal``: ``dist`` (cost units × m, inf unreachable), ``pred``
    (flat index of the next cell toward the goal, -1 none), the goal cell and point."""

    costmap: CostMap
    dist: np.ndarray
    pred: np.ndarray
    goal_cell: tuple[int, int]
    goal: tuple[float, float]

    def reachable(self, xy: tuple[float, float]) -> bool:
        rc = self.costmap.world_to_cell(np.array([xy]))
        if not self.costmap.in_bounds(rc)[0]:
            return False
        return bool(np.isfinite(self.dist[rc[0, 0], rc[0, 1]]))

    def cost_at(self, xy: tuple[float, float]) -> float:
        rc = self.costmap.world_to_cell(np.array([xy]))
        if not self.costmap.in_bounds(rc)[0]:
            return math.inf
        return float(self.dist[rc[0, 0], rc[0, 1]]) * self.costmap.resolution


def cost_to_goal(costmap: CostMap, goal: tuple[float, float]) -> CostToGoal:
    """Dijkstra from ``goal`` (map frame, m) over the whole cost map. PlanError when the goal
    cell is not traversable."""
    rc = costmap.world_to_cell(np.array([goal]))
    if not costmap.in_bounds(rc)[0]:
        raise PlanError(f"the goal ({goal[0]:.2f}, {goal[1]:.2f}) is off the map")
    cost = np.ascontiguousarray(costmap.cost)
    r, c = int(rc[0, 0]), int(rc[0, 1])
    if not np.isfinite(cost[r, c]):
        raise PlanError(f"the goal ({goal[0]:.2f}, {goal[1]:.2f}) is inside an obstacle")
    dist = np.full(cost.shape, np.inf)
    pred = np.full(cost.shape, -1, dtype=np.int64)
    _dijkstra(cost, np.int64(r * cost.shape[1] + c), dist, pred)
    return CostToGoal(costmap, dist, pred, (r, c), (float(goal[0]), float(goal[1])))


def extract_path(field: CostToGoal, start: tuple[float, float]) -> np.ndarray:
    """The cell path (K×2 map-frame points, start first, goal last) from ``start`` down the
    field. When the start cell is not traversable (the chair brushed a wall) the nearest
    reachable cell within 0.5 m is used. PlanError when the goal cannot be reached."""
    cm = field.costmap
    rc = cm.world_to_cell(np.array([start]))[0]
    h, w = cm.shape
    ok = cm.in_bounds(rc[None])[0] and np.isfinite(field.dist[rc[0], rc[1]])
    if not ok:
        near = cm.nearest_traversable(start, 0.5, mask=np.isfinite(field.dist))
        if near is None:
            raise PlanError(
                f"no way from ({start[0]:.2f}, {start[1]:.2f}) to "
                f"({field.goal[0]:.2f}, {field.goal[1]:.2f})"
            )
        rc = cm.world_to_cell(np.array([near]))[0]
    k = int(rc[0]) * w + int(rc[1])
    goal_k = field.goal_cell[0] * w + field.goal_cell[1]
    cells = [k]
    pred = field.pred.ravel()
    for _ in range(h * w):
        if k == goal_k:
            break
        k = int(pred[k])
        if k < 0:
            raise PlanError("the cost-to-goal field is broken (no predecessor)")
        cells.append(k)
    arr = np.array(cells)
    pts = cm.cell_to_world(np.column_stack([arr // w, arr % w]))
    pts[0] = start
    pts[-1] = field.goal
    return pts


def _segment_clear(cm: CostMap, p: np.ndarray, q: np.ndarray, clearance: float) -> bool:
    n = max(2, int(math.hypot(*(q - p)) / (cm.resolution * 0.5)) + 1)
    t = np.linspace(0.0, 1.0, n)[:, None]
    return bool(np.all(cm.clearance_at(p + t * (q - p)) >= clearance))


def shortcut(cm: CostMap, pts: np.ndarray, clearance: float) -> np.ndarray:
    """Shorten a cell path by line of sight keeping ``clearance`` (m) (see module doc)."""
    if len(pts) <= 2:
        return pts
    out = [pts[0]]
    i = 0
    n = len(pts)
    while i < n - 1:
        # gallop forward, then bisect back to the farthest visible point
        lo, step = i + 1, 1
        while lo + step < n and _segment_clear(cm, pts[i], pts[lo + step], clearance):
            lo += step
            step *= 2
        hi = min(n - 1, lo + step)
        if hi > lo and _segment_clear(cm, pts[i], pts[hi], clearance):
            lo = hi
        else:
            while hi - lo > 1:
                mid = (lo + hi) // 2
                if _segment_clear(cm, pts[i], pts[mid], clearance):
                    lo = mid
                else:
                    hi = mid
        out.append(pts[lo])
        i = lo
    return np.array(out)


def path_length(pts: np.ndarray) -> float:
    """Length (m) of a polyline (K×2)."""
    if len(pts) < 2:
        return 0.0
    return float(np.hypot(*np.diff(pts, axis=0).T).sum())
