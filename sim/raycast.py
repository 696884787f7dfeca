"""Ray casting for the simulated lidars: sphere tracing on a distance transform, an exact
grid traversal near walls, and analytic ray-circle intersections for legs.

All kernels work in *grid units* (one unit = one cell) with the grid's origin at (0, 0): a
point (u, v) lies in cell (row = floor(v), col = floor(u)). A ray stops at the boundary of
the first non-free cell it enters, so a wall whose face is at x = 5 m is hit at exactly
5 m. Far from walls the ray jumps by the distance transform (sphere tracing); within
about 1.5 cells of an obstacle it walks cell boundaries (Amanatides-Woo), which keeps the
result exact. Compiled with numba (``cache=True``: the first run in a fresh checkout
compiles for a few seconds, later runs load the cache).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

__all__ = [
    "cast_rays",
    "cast_circles",
    "cast_circles_fan",
    "compact_distance",
    "cast_scans",
    "rect_touch",
]

_SAFE = 1.5  # cells: distance below which the traversal walks cell by cell


_LANES = 8  # rays advanced together: independent chains the CPU overlaps


@njit(cache=True)
def _cast_grid(dist, u0, v0, angles, max_t, out):  # pragma: no cover - compiled
    h, w = dist.shape
    n = angles.shape[0]
    t = np.zeros(_LANES)
    dxs = np.zeros(_LANES)
    dys = np.zeros(_LANES)
    live = np.zeros(_LANES, dtype=np.bool_)
    for base in range(0, n, _LANES):
        m = min(_LANES, n - base)
        for k in range(m):
            dxs[k] = math.cos(angles[base + k])
            dys[k] = math.sin(angles[base + k])
            t[k] = 0.0
            live[k] = True
        active = m
        while active > 0:
            for k in range(m):
                if not live[k]:
                    continue
                tk = t[k]
                dx = dxs[k]
                dy = dys[k]
                u = u0 + tk * dx
                v = v0 + tk * dy
                if tk >= max_t or u < 0.0 or v < 0.0 or u >= w or v >= h:
                    out[base + k] = max_t  # nothing within range, or the ray left the grid
                    live[k] = False
                    active -= 1
                    continue
                col = int(u)
                row = int(v)
                d = dist[row, col]
                if d == 0:
                    out[base + k] = min(tk, max_t)
                    live[k] = False
                    active -= 1
                    continue
                if d > _SAFE + 1.0:
                    t[k] = tk + d - _SAFE
                    continue
                # exact step to the next cell boundary
                if dx > 1e-12:
                    tx = (col + 1 - u) / dx
                elif dx < -1e-12:
                    tx = (col - u) / dx
                else:
                    tx = 1e30
                if dy > 1e-12:
                    ty = (row + 1 - v) / dy
                elif dy < -1e-12:
                    ty = (row - v) / dy
                else:
                    ty = 1e30
                t[k] = tk + min(tx, ty) + 1e-9
    return out


@njit(cache=True)
def _cast_circles(x0, y0, angles, cx, cy, cr, out):  # pragma: no cover - compiled
    n = cx.shape[0]
    for i in range(angles.shape[0]):
        dx = math.cos(angles[i])
        dy = math.sin(angles[i])
        best = out[i]
        for k in range(n):
            ox = cx[k] - x0
            oy = cy[k] - y0
            b = ox * dx + oy * dy  # projection of the centre on the ray
            if b <= 0.0:
                continue
            c = ox * ox + oy * oy - cr[k] * cr[k]
            disc = b * b - c
            if disc < 0.0:
                continue
            t = b - math.sqrt(disc)
            if t < 0.0:
                t = 0.0  # origin inside the circle
            if t < best:
                best = t
        out[i] = best
    return out


def compact_distance(dist_cells: np.ndarray) -> np.ndarray:
    """The distance transform (cells) as uint8 (floored, capped at 255; 0 = blocked): a
    quarter of the memory of float32, so the random reads of the traversal stay in cache."""
    return np.ascontiguousarray(np.clip(np.floor(dist_cells), 0, 255).astype(np.uint8))


def cast_rays(
    dist_cells: np.ndarray,
    u0: float,
    v0: float,
    angles: np.ndarray,
    max_cells: float,
) -> np.ndarray:
    """Ranges (grid units) of rays from (u0, v0) at ``angles`` (rad, grid frame) to the first
    blocked cell, ``max_cells`` when nothing is hit (or the ray leaves the grid).

    ``dist_cells``: ``compact_distance`` of the free space's distance transform (cells from
    each cell centre to the nearest non-free cell centre; 0 marks a blocked cell).
    """
    out = np.empty(len(angles))
    return _cast_grid(dist_cells, float(u0), float(v0), angles, float(max_cells), out)


@njit(cache=True)
def _cast_circles_fan(x0, y0, a0, inc, n, cx, cy, cr, out):  # pragma: no cover - compiled
    for k in range(cx.shape[0]):
        ox = cx[k] - x0
        oy = cy[k] - y0
        d = math.hypot(ox, oy)
        r = cr[k]
        if d <= r:
            lo, hi = 0, n - 1  # inside the circle: every beam starts at 0
        else:
            phi = math.atan2(oy, ox)
            half = math.asin(r / d)
            rel = phi - a0
            rel = rel - 2.0 * math.pi * math.floor(rel / (2.0 * math.pi))  # in [0, 2 pi)
            lo = int(math.floor((rel - half) / inc))
            hi = int(math.ceil((rel + half) / inc))
            if hi < 0 or lo > n - 1:
                if rel + half - 2.0 * math.pi < 0.0:
                    continue
                lo = int(math.floor((rel - half - 2.0 * math.pi) / inc))
                hi = int(math.ceil((rel + half - 2.0 * math.pi) / inc))
            lo = max(lo, 0)
            hi = min(hi, n - 1)
        for i in range(lo, hi + 1):
            ang = a0 + inc * i
            dx = math.cos(ang)
            dy = math.sin(ang)
            b = ox * dx + oy * dy
            if b <= 0.0 and d > r:
                continue
            c = ox * ox + oy * oy - r * r
            disc = b * b - c
            if disc < 0.0:
                continue
            t = b - math.sqrt(disc)
            if t < 0.0:
                t = 0.0
            if t < out[i]:
                out[i] = t
    return out


def cast_circles_fan(
    x0: float, y0: float, a0: float, inc: float, circles: np.ndarray, ranges: np.ndarray
) -> np.ndarray:
    """Like ``cast_circles`` for evenly spaced beams (angle of beam i = a0 + i·inc): only the
    beams within each circle's angular extent are tested."""
    if len(circles) == 0:
        return ranges
    c = np.ascontiguousarray(circles, dtype=float)
    return _cast_circles_fan(
        float(x0), float(y0), float(a0), float(inc), len(ranges),
        c[:, 0].copy(), c[:, 1].copy(), c[:, 2].copy(), ranges,
    )  # fmt: skip


def cast_circles(
    x0: float, y0: float, angles: np.ndarray, circles: np.ndarray, ranges: np.ndarray
) -> np.ndarray:
    """Shorten ``ranges`` (in place; same units as the inputs) where a ray from (x0, y0) at
    ``angles`` hits one of ``circles`` (K×3: cx, cy, radius) first. Returns ``ranges``."""
    if len(circles) == 0:
        return ranges
    c = np.ascontiguousarray(circles, dtype=float)
    return _cast_circles(
        float(x0), float(y0), angles, c[:, 0].copy(), c[:, 1].copy(), c[:, 2].copy(), ranges
    )


@njit(cache=True)
def _grid_lanes(dist, u0, v0, cdx, cdy, max_t, out):  # pragma: no cover - compiled
    """``_cast_grid`` with the ray directions given as unit vectors (cdx, cdy)."""
    h, w = dist.shape
    n = cdx.shape[0]
    t = np.zeros(_LANES)
    dxs = np.zeros(_LANES)
    dys = np.zeros(_LANES)
    live = np.zeros(_LANES, dtype=np.bool_)
    for base in range(0, n, _LANES):
        m = min(_LANES, n - base)
        for k in range(m):
            dxs[k] = cdx[base + k]
            dys[k] = cdy[base + k]
            t[k] = 0.0
            live[k] = True
        active = m
        while active > 0:
            for k in range(m):
                if not live[k]:
                    continue
                tk = t[k]
                dx = dxs[k]
                dy = dys[k]
                u = u0 + tk * dx
                v = v0 + tk * dy
                if tk >= max_t or u < 0.0 or v < 0.0 or u >= w or v >= h:
                    out[base + k] = max_t
                    live[k] = False
                    active -= 1
                    continue
                col = int(u)
                row = int(v)
                d = dist[row, col]
                if d == 0:
                    out[base + k] = min(tk, max_t)
                    live[k] = False
                    active -= 1
                    continue
                if d > _SAFE + 1.0:
                    t[k] = tk + d - _SAFE
                    continue
                if dx > 1e-12:
                    tx = (col + 1 - u) / dx
                elif dx < -1e-12:
                    tx = (col - u) / dx
                else:
                    tx = 1e30
                if dy > 1e-12:
                    ty = (row + 1 - v) / dy
                elif dy < -1e-12:
                    ty = (row - v) / dy
                else:
                    ty = 1e30
                t[k] = tk + min(tx, ty) + 1e-9
    return out


@njit(cache=True)
def _scans_kernel(
    dist,
    ox,
    oy,
    res,
    sensors,
    a_min,
    inc,
    cos_rel,
    sin_rel,
    range_min,
    range_max,
    cx,
    cy,
    cr,
    gauss,
    drops,
    out,
):  # pragma: no cover - compiled
    n = cos_rel.shape[0]
    cdx = np.empty(n)
    cdy = np.empty(n)
    row = np.empty(n)
    for s in range(sensors.shape[0]):
        sx, sy, th = sensors[s, 0], sensors[s, 1], sensors[s, 2]
        c = math.cos(th)
        sn = math.sin(th)
        for i in range(n):
            cdx[i] = cos_rel[i] * c - sin_rel[i] * sn
            cdy[i] = sin_rel[i] * c + cos_rel[i] * sn
        max_t = range_max / res
        _grid_lanes(dist, (sx - ox) / res, (sy - oy) / res, cdx, cdy, max_t, row)
        for i in range(n):
            row[i] = range_max if row[i] >= max_t else row[i] * res
        # legs and wheels: only the beams within each circle's angular extent
        a0 = th + a_min
        for k in range(cx.shape[0]):
            qx = cx[k] - sx
            qy = cy[k] - sy
            d = math.hypot(qx, qy)
            r = cr[k]
            if d <= r:
                lo, hi = 0, n - 1
            else:
                phi = math.atan2(qy, qx)
                half = math.asin(r / d)
                rel = phi - a0
                rel = rel - 2.0 * math.pi * math.floor(rel / (2.0 * math.pi))
                lo = int(math.floor((rel - half) / inc))
                hi = int(math.ceil((rel + half) / inc))
                if hi < 0 or lo > n - 1:
                    if rel + half - 2.0 * math.pi < 0.0:
                        continue
                    lo = int(math.floor((rel - half - 2.0 * math.pi) / inc))
                    hi = int(math.ceil((rel + half - 2.0 * math.pi) / inc))
                lo = max(lo, 0)
                hi = min(hi, n - 1)
            cc = qx * qx + qy * qy - r * r
            for i in range(lo, hi + 1):
                b = qx * cdx[i] + qy * cdy[i]
                if b <= 0.0 and d > r:
                    continue
                disc = b * b - cc
                if disc < 0.0:
                    continue
                t = b - math.sqrt(disc)
                if t < 0.0:
                    t = 0.0
                if t < row[i]:
                    row[i] = t
        noisy = gauss.shape[0] > s
        for i in range(n):
            rg = row[i]
            if rg >= range_max:
                rg = range_max
            elif noisy:
                rg += gauss[s, i]
            if rg < range_min:
                rg = range_min
            elif rg > range_max:
                rg = range_max
            out[s, i] = rg
    for j in range(drops.shape[0]):
        f = drops[j]
        out[f // n, f % n] = range_max
    return out


def cast_scans(
    dist_cells: np.ndarray,
    origin: tuple[float, float],
    resolution: float,
    sensors: np.ndarray,
    angle_min: float,
    angle_increment: float,
    beams: int,
    range_min: float,
    range_max: float,
    circles: np.ndarray,
    noise: np.ndarray | None = None,
    drops: np.ndarray | None = None,
    out: np.ndarray | None = None,
    _tables: dict = {},  # noqa: B006 - cache of the beam direction tables
) -> np.ndarray:
    """Every lidar of one frame in one compiled call: walls (``compact_distance`` grid),
    then legs/wheels (``circles``, K×3: cx, cy, r in m, map frame), then noise, dropouts
    and clipping. Returns ``out`` (S×beams ranges, m).

    ``sensors``: S×3 sensor poses (x, y, theta; m, rad, map frame); beam i of a sensor
    points at theta + ``angle_min`` + i·``angle_increment``. ``noise``: S×beams range
    noise (m) added to beams with a return (``None``: none); ``drops``: flat indices
    (s·beams + i) of beams that return nothing. A beam with no return reads
    ``range_max``; every range is clipped to [``range_min``, ``range_max``].
    """
    key = (float(angle_min), float(angle_increment), int(beams))
    tab = _tables.get(key)
    if tab is None:
        a = angle_min + angle_increment * np.arange(beams)
        tab = _tables[key] = (np.cos(a), np.sin(a))
    c = np.ascontiguousarray(circles, dtype=float).reshape(-1, 3)
    if out is None:
        out = np.empty((len(sensors), beams))
    if noise is None:
        noise = np.zeros((0, beams), dtype=np.float32)
    if drops is None:
        drops = np.zeros(0, dtype=np.int64)
    return _scans_kernel(
        dist_cells, float(origin[0]), float(origin[1]), float(resolution),
        np.ascontiguousarray(sensors, dtype=float), float(angle_min), float(angle_increment),
        tab[0], tab[1], float(range_min), float(range_max),
        c[:, 0].copy(), c[:, 1].copy(), c[:, 2].copy(), noise, drops.astype(np.int64), out,
    )  # fmt: skip


@njit(cache=True)
def _rect_touch(c, px, py, th, b, f, h):  # pragma: no cover - compiled
    ct = math.cos(th)
    st = math.sin(th)
    out = np.empty(c.shape[0], dtype=np.int64)
    m = 0
    for i in range(c.shape[0]):
        dx0 = c[i, 0] - px
        dy0 = c[i, 1] - py
        lx = ct * dx0 + st * dy0
        ly = -st * dx0 + ct * dy0
        ex = max(max(b - lx, lx - f), 0.0)
        ey = max(abs(ly) - h, 0.0)
        if ex * ex + ey * ey < c[i, 2] * c[i, 2]:
            out[m] = i
            m += 1
    return out[:m]


def rect_touch(
    circles: np.ndarray, x: float, y: float, theta: float, back: float, front: float, half: float
) -> np.ndarray:
    """Indices of the ``circles`` (K×3: cx, cy, r; m, map frame) that overlap the rectangle
    [back, front] × [-half, half] (m) of the robot frame at pose (x, y, theta)."""
    return _rect_touch(
        np.ascontiguousarray(circles, dtype=float), float(x), float(y), float(theta),
        float(back), float(front), float(half),
    )  # fmt: skip
