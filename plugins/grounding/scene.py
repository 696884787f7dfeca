"""Scene (region type) classifier on laser features (seed 000 §IV.A, "semantic appearance").

Every trajectory node keeps a *range profile*: the free distance (m) around the node in
``PROFILE_BINS`` equal map-frame bearings (bin k covers bearing −π + k·2π/B), built from the
scans (``profile_from_points``), ``max_range`` where nothing was seen. ``laser_features``
turns a profile into rotation-invariant features in the spirit of Mozos et al.'s laser place
classification: range statistics, the polygon's area, perimeter and compactness, its
principal extents, roughness, the number of range jumps (openings), and the narrowest and
widest "diameters" (a range plus the opposite one).

``SceneClassifier`` is a scikit-learn random forest over three coarse types, ``corridor``,
``room`` and ``open`` (lobbies, open-plan areas), trained on simulated scans: uniformly
sampled free points of the rooms of the built-in worlds and of procedural floors
(``training_worlds``), ray cast exactly like the simulated lidars. ``evaluate`` reports its
accuracy on held-out procedural floors (``tourguide bench``: ``scene_accuracy``).
"""

from __future__ import annotations

import hashlib
import logging
import math
import os
from functools import lru_cache
from pathlib import Path

import numpy as np

log = logging.getLogger(__name__)

__all__ = [
    "PROFILE_BINS",
    "TYPE_NAMES",
    "coarse_type",
    "profile_from_points",
    "cast_profile",
    "passage_width",
    "world_passage_width",
    "laser_features",
    "SceneClassifier",
    "sample_training_data",
    "default_classifier",
    "cached_training_data",
    "cache_dir",
]

PROFILE_BINS = 120
MAX_RANGE = 30.0
TYPE_NAMES = ("corridor", "room", "open")
_ANGLES = -math.pi + (np.arange(PROFILE_BINS) + 0.5) * (2 * math.pi / PROFILE_BINS)


def coarse_type(world_type: str) -> str:
    """Map a world's room type (corridor, room, bedroom, office, lobby, open_area ...) to one
    of ``TYPE_NAMES``."""
    t = world_type.lower()
    if t in ("corridor", "hallway", "hall"):
        return "corridor"
    if t in ("lobby", "open_area", "open", "atrium"):
        return "open"
    return "room"


def profile_from_points(points: np.ndarray, max_range: float = MAX_RANGE) -> np.ndarray:
    """The range profile (PROFILE_BINS,) from scan end points relative to the node
    (N×2, m, map-frame axes): per bearing bin the nearest return; ``max_range`` if none."""
    pts = np.asarray(points, dtype=float).reshape(-1, 2)
    prof = np.full(PROFILE_BINS, float(max_range))
    if len(pts) == 0:
        return prof
    r = np.hypot(pts[:, 0], pts[:, 1])
    a = np.arctan2(pts[:, 1], pts[:, 0])
    k = np.clip(((a + math.pi) / (2 * math.pi) * PROFILE_BINS).astype(int), 0, PROFILE_BINS - 1)
    np.minimum.at(prof, k, np.minimum(r, max_range))
    return prof


def cast_profile(world, x: float, y: float, max_range: float = MAX_RANGE) -> np.ndarray:
    """The range profile at map point (x, y) of a simulator ``World``: every bin's ray is
    sphere-traced on the world's distance transform (all rays at once), then refined to the
    first non-free cell in steps of a cell. Accurate to one cell (5 cm)."""
    g = world.grid
    dist, blocked = _world_arrays(world)
    h, w = blocked.shape
    c, s = np.cos(_ANGLES), np.sin(_ANGLES)
    t = np.zeros(PROFILE_BINS)
    active = np.ones(PROFILE_BINS, dtype=bool)
    res = g.resolution
    ox, oy = g.origin.x, g.origin.y
    for _ in range(400):
        if not active.any():
            break
        px, py = x + t * c, y + t * s
        col = np.floor((px - ox) / res).astype(int)
        row = np.floor((py - oy) / res).astype(int)
        inside = (row >= 0) & (row < h) & (col >= 0) & (col < w)
        d = np.zeros(PROFILE_BINS)
        d[inside] = dist[row[inside], col[inside]]
        hit = ~inside | (d <= 0.0)
        hit |= inside & blocked[np.clip(row, 0, h - 1), np.clip(col, 0, w - 1)]
        active &= ~hit & (t < max_range)
        t = np.where(active, t + np.maximum(d - 0.5 * res, 0.5 * res), t)
    return np.minimum(t, max_range)


def passage_width(
    points: np.ndarray, slab: float = 0.3, max_width: float = 8.0, oblique: float = 0.8
) -> float:
    """The free width (m) of the passage the chair is in: the narrowest chord through the
    axle. For line directions within ``oblique`` rad (±46°) of the chair's lateral axis (13
    directions), the nearest obstacle point on either side of the axle among ``points``
    (N×2, m, chair frame: x forward, y left) within ``slab`` m of that line, summed; the
    smallest sum over the directions. ``max_width`` when a side has no point.

    In a doorway it is the door's width (1-1.6 m) also when the chair crosses the door at
    an angle (a planner's path cuts the corner: 45° is common; the chord straight across the
    travel then passes through the door gap and misses the jambs); along a hallway the
    hallway's width (2.3-3.2 m); in a room several metres."""
    pts = np.asarray(points, dtype=float).reshape(-1, 2)
    if len(pts) == 0:
        return float(max_width)
    phi = math.pi / 2 + np.linspace(-oblique, oblique, 13)
    u = np.stack([np.cos(phi), np.sin(phi)])  # 2×K line directions
    nrm = np.stack([-np.sin(phi), np.cos(phi)])
    along = pts @ u  # N×K
    off = np.abs(pts @ nrm)
    inband = off <= slab
    big = 2.0 * max_width
    pos = np.where(inband & (along > 0), along, big).min(axis=0)
    neg = np.where(inband & (along < 0), -along, big).min(axis=0)
    return float(min(max_width, float(np.min(pos + neg))))


def world_passage_width(world, x: float, y: float, theta: float, radius: float = 3.0) -> float:
    """``passage_width`` at pose (x, y, theta) (map frame) of a simulator ``World`` from the
    blocked cells of its grid within ``radius`` m (the nearest obstacle beside the chair is
    in line of sight, so no ray casting is needed)."""
    g = world.grid
    _dist, blocked = _world_arrays(world)
    h, w = blocked.shape
    res = g.resolution
    c0 = int((x - radius - g.origin.x) / res)
    r0 = int((y - radius - g.origin.y) / res)
    n = int(2 * radius / res) + 1
    c0, r0 = max(c0, 0), max(r0, 0)
    sub = blocked[r0 : min(h, r0 + n), c0 : min(w, c0 + n)]
    rows, cols = np.nonzero(sub)
    px = g.origin.x + (cols + c0 + 0.5) * res - x
    py = g.origin.y + (rows + r0 + 0.5) * res - y
    c, s = math.cos(theta), math.sin(theta)
    local = np.column_stack([c * px + s * py, -s * px + c * py])
    return passage_width(local, max_width=2 * radius)


_ARRAYS: dict[int, tuple[object, np.ndarray, np.ndarray]] = {}


def _world_arrays(world) -> tuple[np.ndarray, np.ndarray]:
    """The world's distance transform and blocked mask, cached per world. The cache holds
    the world itself and checks it: an id alone is reused once a world is freed, and a new
    world at the old address got the old world's arrays (a test-order dependent failure)."""
    key = id(world)
    hit = _ARRAYS.get(key)
    if hit is None or hit[0] is not world:
        if len(_ARRAYS) > 8:
            _ARRAYS.clear()
        hit = (world, np.asarray(world.distance, dtype=float), ~world.grid.free())
        _ARRAYS[key] = hit
    return hit[1], hit[2]


def laser_features(profiles: np.ndarray) -> np.ndarray:
    """Features (M×17) of range profiles (M×PROFILE_BINS, m); see the module docstring."""
    r = np.atleast_2d(np.asarray(profiles, dtype=float))
    c, s = np.cos(_ANGLES), np.sin(_ANGLES)
    x, y = r * c, r * s
    xn, yn = np.roll(x, -1, axis=1), np.roll(y, -1, axis=1)
    area = 0.5 * np.abs(np.sum(x * yn - xn * y, axis=1))
    perim = np.sum(np.hypot(xn - x, yn - y), axis=1)
    compact = 4 * math.pi * area / np.maximum(perim, 1e-9) ** 2
    mx, my = x.mean(axis=1, keepdims=True), y.mean(axis=1, keepdims=True)
    dx, dy = x - mx, y - my
    sxx, syy, sxy = (dx * dx).mean(1), (dy * dy).mean(1), (dx * dy).mean(1)
    tr, det = sxx + syy, sxx * syy - sxy**2
    disc = np.sqrt(np.maximum(tr**2 / 4 - det, 0))
    l1, l2 = np.sqrt(np.maximum(tr / 2 + disc, 0)), np.sqrt(np.maximum(tr / 2 - disc, 0))
    diff = np.abs(np.diff(r, axis=1, append=r[:, :1]))
    half = PROFILE_BINS // 2
    diam = r[:, :half] + r[:, half:]
    feats = [
        r.mean(1),
        r.std(1),
        np.median(r, 1),
        r.max(1),
        r.min(1),
        (r > 5).mean(1),
        (r > 10).mean(1),
        np.sqrt(area),
        perim,
        compact,
        l1,
        l2,
        l2 / np.maximum(l1, 1e-9),
        diff.mean(1),
        (diff > 1.0).sum(1),
        diam.min(1),
        diam.max(1),
    ]
    return np.column_stack(feats)


def sample_training_data(
    worlds, per_room: int, rng: np.random.Generator, clearance: float = 0.5
) -> tuple[np.ndarray, np.ndarray]:
    """Profiles (M×B) and coarse types (M,) at random free points (≥ ``clearance`` m from
    walls) of every room of every world, ``per_room`` each (corridors 3×: they are long)."""
    profiles, types = [], []
    for world in worlds:
        g = world.grid
        dist = world.distance
        for room in world.rooms.values():
            mask = (world.labels == room.label_id) & (dist >= clearance)
            cells = np.argwhere(mask)
            if len(cells) == 0:
                continue
            t = coarse_type(room.type)
            n = per_room * (3 if t == "corridor" else 1)
            pick = cells[rng.integers(len(cells), size=n)]
            xy = g.cell_to_world(pick)
            for px, py in xy:
                profiles.append(cast_profile(world, float(px), float(py)))
                types.append(t)
    return np.array(profiles), np.array(types)


class SceneClassifier:
    """A random forest over ``laser_features`` predicting ``TYPE_NAMES`` probabilities."""

    def __init__(self, n_estimators: int = 60, max_depth: int = 12, seed: int = 0):
        from sklearn.ensemble import RandomForestClassifier

        self.model = RandomForestClassifier(
            n_estimators=n_estimators, max_depth=max_depth, random_state=seed, n_jobs=1
        )
        self.fitted = False

    def fit(self, profiles: np.ndarray, types: np.ndarray) -> SceneClassifier:
        self.model.fit(laser_features(profiles), types)
        self.fitted = True
        return self

    def predict_proba(self, profiles: np.ndarray) -> np.ndarray:
        """M×len(TYPE_NAMES) type probabilities, columns in ``TYPE_NAMES`` order."""
        x = laser_features(profiles).astype(np.float32)
        # sklearn's forest predict goes through joblib per tree (≈0.5 ms each): for one node
        # at a time the trees' compiled predict is about 50× faster and gives the same mean.
        p = np.mean(
            [est.tree_.predict(x).reshape(len(x), -1) for est in self.model.estimators_], axis=0
        )
        p = p / np.maximum(p.sum(axis=1, keepdims=True), 1e-12)
        out = np.zeros((len(p), len(TYPE_NAMES)))
        for j, cls in enumerate(self.model.classes_):
            out[:, TYPE_NAMES.index(str(cls))] = p[:, j]
        return out

    def accuracy(self, profiles: np.ndarray, types: np.ndarray) -> float:
        pred = np.array(TYPE_NAMES)[np.argmax(self.predict_proba(profiles), axis=1)]
        return float(np.mean(pred == np.asarray(types)))


def training_worlds(n_procedural: int, seed: int) -> list:
    """The built-in worlds plus ``n_procedural`` procedural floors (seeds seed, seed+1 ...)."""
    from ...sim.world import BUILTIN_WORLDS, builtin_world_path, load_world
    from .procedural import procedural_world

    worlds = [load_world(builtin_world_path(name)) for name in BUILTIN_WORLDS]
    worlds += [procedural_world(seed + i) for i in range(n_procedural)]
    return worlds


def cache_dir() -> Path:
    """Where derived data is cached between runs: ``$TOURGUIDE_CACHE_DIR``, else
    ``$XDG_CACHE_HOME/tourguide``, else ``~/.cache/tourguide``."""
    if os.environ.get("TOURGUIDE_CACHE_DIR"):
        return Path(os.environ["TOURGUIDE_CACHE_DIR"])
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base) / "tourguide"


def _training_key(per_room: int, n_procedural: int, seed: int) -> str:
    """A digest of everything the training data depends on: the arguments, this module, the
    procedural floors' and the simulator's sources and the built-in worlds' files."""
    root = Path(__file__).resolve().parents[2]
    files = [Path(__file__).resolve(), Path(__file__).with_name("procedural.py").resolve()]
    files += sorted((root / "sim").glob("*.py"))
    files += sorted(p for p in (root / "sim" / "worlds").rglob("*") if p.is_file())
    h = hashlib.sha256(f"{per_room} {n_procedural} {seed} {np.__version__}".encode())
    for f in files:
        h.update(f.name.encode())
        h.update(f.read_bytes())
    return h.hexdigest()[:20]


def cached_training_data(
    per_room: int = 12, n_procedural: int = 6, seed: int = 1000
) -> tuple[np.ndarray, np.ndarray]:
    """``sample_training_data`` over ``training_worlds``, cached on disk (``cache_dir()``)
    under a digest of its inputs: computing it ray casts ~1500 profiles (about 4 s of CPU),
    which every session would otherwise pay. A missing, stale or unreadable cache file is
    recomputed; a cache that cannot be written is logged and skipped."""
    path = cache_dir() / f"scene_training_{_training_key(per_room, n_procedural, seed)}.npz"
    try:
        with np.load(path, allow_pickle=False) as data:
            return data["profiles"], data["types"].astype(str)
    except (OSError, KeyError, ValueError):
        pass
    rng = np.random.default_rng(seed)
    prof, types = sample_training_data(training_worlds(n_procedural, seed), per_room, rng)
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp = path.with_name(path.name + f".{os.getpid()}.tmp.npz")
        np.savez_compressed(tmp, profiles=prof, types=types.astype("U16"))
        tmp.replace(path)
    except OSError as exc:
        log.warning("cannot cache the scene training data in %s: %s", path.parent, exc)
    return prof, types


@lru_cache(maxsize=2)
def default_classifier(
    per_room: int = 12, n_procedural: int = 6, seed: int = 1000
) -> SceneClassifier:
    """The classifier the plug-in uses, trained once per process on simulated data (its
    training profiles are cached on disk: see ``cached_training_data``). Procedural training
    floors use seeds from 1000 on; the benchmark tests on other seeds."""
    prof, types = cached_training_data(per_room, n_procedural, seed)
    return SceneClassifier(seed=seed).fit(prof, types)
