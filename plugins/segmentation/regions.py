"""Region records from a label image: centroid, area, goal, type, neighbours and boundaries.

Region types come from shape features of the region's free cells (documented in
docs/segmentation.md):

- ``width`` = twice the 95th percentile of the clearance (distance to the nearest non-free
  cell, m) of the region's cells (about the widest inscribed circle's diameter);
- ``elongation`` = sqrt(λ1/λ2) of the covariance of its cell centres;
- ``closet`` when the area is below 3 m²; ``corridor`` when width ≤ 3 m and (elongation ≥ 2.5
  or area/width² ≥ 4); ``open_area`` when the area is at least 80 m² and width > 4 m;
  otherwise ``room``.

A boundary between two regions is the set of 4-adjacent free cell pairs with those two labels;
its ``width`` (m) is the number of distinct cells on the smaller side times the resolution, and
it is a ``doorway`` when that width is at most ``doorway_max_m`` (else ``open``).
"""

from __future__ import annotations

import numpy as np
from scipy import ndimage

from ...robot.mapio import OccupancyGrid
from ...robot.semantic_map import Boundary, Region

__all__ = ["region_type", "build_regions", "find_boundaries"]

DOORWAY_MAX_M = 2.0


def region_type(area_m2: float, width_m: float, elongation: float) -> str:
    """The type of a region from its shape features (rules in the module docstring)."""
    if area_m2 < 3.0:
        return "closet"
    if width_m <= 3.0 and (elongation >= 2.5 or area_m2 / max(width_m, 1e-6) ** 2 >= 4.0):
        return "corridor"
    if area_m2 >= 80.0 and width_m > 4.0:
        return "open_area"
    return "room"


def find_boundaries(labels: np.ndarray, grid: OccupancyGrid) -> list[Boundary]:
    """Boundaries between regions of the label image (see the module docstring)."""
    found: dict[tuple[int, int], list[np.ndarray]] = {}
    for axis in (0, 1):
        a = labels[:-1, :] if axis == 0 else labels[:, :-1]
        b = labels[1:, :] if axis == 0 else labels[:, 1:]
        m = (a > 0) & (b > 0) & (a != b)
        rows, cols = np.nonzero(m)
        if rows.size == 0:
            continue
        la, lb = a[rows, cols], b[rows, cols]
        r2, c2 = (rows + 1, cols) if axis == 0 else (rows, cols + 1)
        lo, hi = np.minimum(la, lb), np.maximum(la, lb)
        key = lo.astype(np.int64) * (int(labels.max()) + 1) + hi
        order = np.argsort(key, kind="stable")
        key_s = key[order]
        splits = np.flatnonzero(np.diff(key_s)) + 1
        for group in np.split(order, splits):
            pair = (int(lo[group[0]]), int(hi[group[0]]))
            cells_a = np.column_stack([rows[group], cols[group]])
            cells_b = np.column_stack([r2[group], c2[group]])
            found.setdefault(pair, []).append(np.vstack([cells_a, cells_b]))
    out = []
    for (ra, rb), chunks in sorted(found.items()):
        cells = np.unique(np.vstack(chunks), axis=0)
        lab = labels[cells[:, 0], cells[:, 1]]
        side = min(int((lab == ra).sum()), int((lab == rb).sum()))
        width = side * grid.resolution
        mid = grid.cell_to_world(cells).mean(axis=0)
        out.append(
            Boundary(
                a=ra,
                b=rb,
                x=float(mid[0]),
                y=float(mid[1]),
                width=round(float(width), 3),
                kind="doorway" if width <= DOORWAY_MAX_M else "open",
            )
        )
    return out


def build_regions(
    labels: np.ndarray,
    grid: OccupancyGrid,
    clearance: np.ndarray,
) -> tuple[list[Region], list[Boundary]]:
    """One Region per label id > 0 (label, tags and objects left empty), plus boundaries.

    ``clearance`` is the map-resolution clearance image (m).
    """
    ids = np.unique(labels)
    ids = ids[ids > 0]
    res = grid.resolution
    regions: list[Region] = []
    if ids.size == 0:
        return regions, []
    objs = ndimage.find_objects(labels.astype(np.int32))
    for rid in ids:
        sl = objs[rid - 1]
        sub = labels[sl] == rid
        rr, cc = np.nonzero(sub)
        rr = rr + sl[0].start
        cc = cc + sl[1].start
        cells = np.column_stack([rr, cc])
        xy = grid.cell_to_world(cells)
        area = cells.shape[0] * res * res
        centroid = xy.mean(axis=0)
        if cells.shape[0] >= 3:
            ev = np.sort(np.linalg.eigvalsh(np.cov(xy.T)))
            elong = float(np.sqrt(ev[1] / max(ev[0], 1e-9)))
        else:
            elong = 1.0
        clr = clearance[rr, cc]
        width = 2.0 * float(np.percentile(clr, 95))
        # goal: among the well-clear cells, the one nearest the centroid
        good = clr >= 0.7 * clr.max()
        cand = xy[good]
        goal = cand[np.argmin(np.hypot(*(cand - centroid).T))]
        regions.append(
            Region(
                id=int(rid),
                type=region_type(area, width, elong),
                centroid=(round(float(centroid[0]), 3), round(float(centroid[1]), 3)),
                area=round(float(area), 3),
                goal=(round(float(goal[0]), 3), round(float(goal[1]), 3)),
            )
        )
    boundaries = find_boundaries(labels, grid)
    by_id = {r.id: r for r in regions}
    for bnd in boundaries:
        by_id[bnd.a].neighbours.append(bnd.b)
        by_id[bnd.b].neighbours.append(bnd.a)
    for r in regions:
        r.neighbours = sorted(set(r.neighbours))
    return regions, boundaries
