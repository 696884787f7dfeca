"""Segmentation benchmarks for ``tourguide bench`` (docs/benchmarks.md, "Segmentation").

- ``dataset_benchmark(quick)`` (STANDALONE): the room-segmentation maps of ../shared/data —
  one place tag per truth room at a random free cell inside it, four draws per room (seed
  001's perturbed-labels test), semantic method; and the basic method with no tags at all.
- ``worlds_benchmark(quick)`` (STANDALONE): the simulator's built-in worlds' true maps with one
  tag per room (at the room's goal point, then at random points), semantic vs basic.
- ``runtime_benchmark(quick)`` (STANDALONE): synthetic office floors of three sizes at 0.05 m,
  median wall time of ``segment`` over several runs.
- ``tour_metrics(run)`` (TOUR_METRICS): the regions a simulated tour produced against the
  world's rooms: ``seg_iou_mean`` (semantic) and ``seg_iou_basic``.

Every figure is measured by running ``segment``; nothing is typed in.
"""

from __future__ import annotations

import time
from pathlib import Path
from statistics import median

import numpy as np
from PIL import Image

from ...robot.mapio import FREE, OCCUPIED, OccupancyGrid, load_map
from ...robot.messages import Pose2D, Tag
from .core import SegmentationParams
from .evaluate import TruthRooms, score, truth_from_label_image
from .pipeline import segment

__all__ = [
    "data_dir",
    "DATASET_MAPS",
    "random_room_tags",
    "dataset_benchmark",
    "worlds_benchmark",
    "runtime_benchmark",
    "synthetic_office",
    "tour_metrics",
    "align_trajectories",
    "score_tour_map",
]

#: Dataset maps, smallest first (rooms > 100 px: 10, 11, 17, 27, 30, 56).
DATASET_MAPS = ("Freiburg52_scan", "lab_ipa", "lab_c_scan", "office_f", "office_b", "NLB")
QUICK_MAPS = ("Freiburg52_scan", "lab_ipa")


def data_dir() -> Path:
    """``../shared/data/segmentation`` relative to the repository root (pyproject.toml)."""
    here = Path(__file__).resolve()
    for parent in here.parents:
        if (parent / "pyproject.toml").exists():
            return parent.parent / "shared" / "data" / "segmentation"
    return here.parents[3] / "shared" / "data" / "segmentation"


def random_room_tags(grid: OccupancyGrid, truth: TruthRooms, rng: np.random.Generator) -> list[Tag]:
    """One place tag per truth room at a uniformly drawn free cell inside it."""
    free = grid.free()
    tags = []
    flat = np.where(free, truth.labels, 0).ravel()
    order = np.argsort(flat, kind="stable")
    sorted_ids = flat[order]
    for rid in truth.ids:
        lo, hi = np.searchsorted(sorted_ids, [rid, rid + 1])
        if hi <= lo:
            continue
        k = order[lo + int(rng.integers(hi - lo))]
        cell = np.array([[k // grid.width, k % grid.width]])
        x, y = grid.cell_to_world(cell)[0]
        name = truth.names.get(rid) or f"room {rid}"
        tags.append(Tag(name, pose=Pose2D(float(x), float(y))))
    return tags


def _load_dataset_map(name: str) -> tuple[OccupancyGrid, TruthRooms]:
    d = data_dir()
    grid = load_map(d / f"{name}.yaml")
    with Image.open(d / f"{name}_gt_segmentation.png") as img:
        pixels = np.asarray(img.convert("RGB"))
    return grid, truth_from_label_image(pixels, 100, f"{name}_gt_segmentation.png")


def dataset_benchmark(quick: bool = False, params: SegmentationParams | None = None) -> dict:
    """Mean IoU over the dataset maps (see the module docstring); {} without the data."""
    if not data_dir().is_dir():
        return {}
    maps = QUICK_MAPS if quick else DATASET_MAPS
    draws = 2 if quick else 4
    out: dict[str, float] = {}
    sem_all, basic_all, rec, prec, times = [], [], [], [], []
    for name in maps:
        grid, truth = _load_dataset_map(name)
        rng = np.random.default_rng(2016)
        ious = []
        for _ in range(draws):
            tags = random_room_tags(grid, truth, rng)
            t0 = time.perf_counter()
            smap = segment(grid, tags, "semantic", params=params, rng=rng)
            times.append(time.perf_counter() - t0)
            ious.append(score(smap, truth)["iou_mean"])
        basic = score(segment(grid, [], "basic", params=params, rng=rng), truth)
        key = name.lower()
        out[f"seg_{key}_iou"] = round(float(np.mean(ious)), 4)
        out[f"seg_{key}_iou_basic_untagged"] = round(basic["iou_mean"], 4)
        sem_all.append(float(np.mean(ious)))
        basic_all.append(basic["iou_mean"])
        rec.append(basic["recall"])
        prec.append(basic["precision"])
    out["seg_maps_iou_mean"] = round(float(np.mean(sem_all)), 4)
    out["seg_maps_iou_basic_untagged"] = round(float(np.mean(basic_all)), 4)
    out["seg_maps_recall_basic"] = round(float(np.mean(rec)), 4)
    out["seg_maps_precision_basic"] = round(float(np.mean(prec)), 4)
    out["seg_maps_time_s_median"] = round(median(times), 3)
    return out


def worlds_benchmark(quick: bool = False, params: SegmentationParams | None = None) -> dict:
    """Built-in simulator worlds' true maps, tags at the rooms: semantic vs basic IoU."""
    try:
        from ...sim.world import BUILTIN_WORLDS, builtin_world_path, load_world
    except ImportError:  # the simulator is not there
        return {}
    out: dict[str, float] = {}
    for name in BUILTIN_WORLDS:
        world = load_world(builtin_world_path(name))
        truth = TruthRooms(
            np.asarray(world.labels, dtype=np.int32),
            {r.label_id: r.name for r in world.rooms.values()},
        )
        goal_tags = [
            Tag(r.name, pose=Pose2D(float(r.goal[0]), float(r.goal[1])))
            for r in world.rooms.values()
        ]
        rng = np.random.default_rng(7)
        tag_sets = [goal_tags] + [
            random_room_tags(world.grid, truth, rng) for _ in range(1 if quick else 4)
        ]
        sem, basic = [], []
        for tags in tag_sets:
            sem.append(score(segment(world.grid, tags, "semantic", params=params), truth))
            basic.append(score(segment(world.grid, tags, "basic", params=params), truth))
        out[f"seg_world_{name}_iou"] = round(float(np.mean([s["iou_mean"] for s in sem])), 4)
        out[f"seg_world_{name}_iou_basic"] = round(
            float(np.mean([s["iou_mean"] for s in basic])), 4
        )
    return out


def synthetic_office(
    area_m2: float, resolution: float = 0.05, room_m: float = 5.0, corridor_m: float = 2.0
) -> tuple[OccupancyGrid, TruthRooms, list[Tag]]:
    """A floor of about ``area_m2`` of free space: rows of ``room_m`` square rooms on both sides
    of corridors, each room with a 1 m door; returns the grid, the truth and one tag per room
    (at its centre) and per corridor."""
    wall = 0.15
    bay = 2 * room_m + corridor_m  # one corridor with a row of rooms on each side
    per_column = room_m * room_m * 2 + corridor_m * room_m
    columns = max(1, int(round(np.sqrt(area_m2 / per_column))))
    bays = max(1, int(round(area_m2 / (per_column * columns))))
    width = columns * room_m + 2 * wall
    height = bays * bay + 2 * wall
    h, w = int(np.ceil(height / resolution)), int(np.ceil(width / resolution))
    data = np.full((h, w), OCCUPIED)
    truth = np.zeros((h, w), dtype=np.int32)
    names: dict[int, str] = {}
    tags: list[Tag] = []

    def carve(x0: float, y0: float, x1: float, y1: float, rid: int) -> None:
        r0, r1 = int(round(y0 / resolution)), int(round(y1 / resolution))
        c0, c1 = int(round(x0 / resolution)), int(round(x1 / resolution))
        data[r0:r1, c0:c1] = FREE
        if rid:
            truth[r0:r1, c0:c1] = rid

    rid = 0
    half = wall / 2
    for b in range(bays):
        y_base = wall + b * bay
        yc0, yc1 = y_base + room_m, y_base + room_m + corridor_m
        rid += 1
        names[rid] = f"corridor {b + 1}"
        carve(wall, yc0 + half, width - wall, yc1 - half, rid)
        tags.append(Tag(names[rid], pose=Pose2D(width / 2, (yc0 + yc1) / 2)))
        for c in range(columns):
            x0 = wall + c * room_m
            for side, (ya, yb) in enumerate(((y_base, yc0), (yc1, y_base + bay))):
                rid += 1
                names[rid] = f"room {b + 1}.{c + 1}.{side}"
                carve(x0 + half, ya + half, x0 + room_m - half, yb - half, rid)
                tags.append(Tag(names[rid], pose=Pose2D(x0 + room_m / 2, (ya + yb) / 2)))
                # a 1 m door through the wall between the room and the corridor
                dy0, dy1 = (
                    (yc0 - half - 0.01, yc0 + half + 0.01)
                    if side == 0
                    else (
                        yc1 - half - 0.01,
                        yc1 + half + 0.01,
                    )
                )
                carve(x0 + room_m / 2 - 0.5, dy0, x0 + room_m / 2 + 0.5, dy1, 0)
    grid = OccupancyGrid(data, resolution)
    truth = np.where(grid.free(), truth, 0)
    return grid, TruthRooms(truth, names), tags


def runtime_benchmark(quick: bool = False, params: SegmentationParams | None = None) -> dict:
    """Median wall time and CPU time of ``segment`` (semantic, one tag per room) on synthetic
    floors of about 500, 1000 and 2000 m² at 0.05 m; also their IoU (a sanity check)."""
    out: dict[str, float] = {}
    runs = 1 if quick else 3
    for area in (500, 1000, 2000):
        grid, truth, tags = synthetic_office(area)
        free_m2 = float(grid.free().sum() * grid.resolution**2)
        times, cpu = [], []
        smap = None
        for _ in range(runs):
            t0, c0 = time.perf_counter(), time.process_time()
            smap = segment(grid, tags, "semantic", params=params)
            times.append(time.perf_counter() - t0)
            cpu.append(time.process_time() - c0)
        out[f"seg_time_s_{area}m2"] = round(median(times), 3)
        # CPU time of the process (all threads): what one free core would take
        out[f"seg_cpu_s_{area}m2"] = round(median(cpu), 3)
        out[f"seg_free_m2_{area}m2"] = round(free_m2, 1)
        assert smap is not None
        out[f"seg_iou_{area}m2"] = round(score(smap, truth)["iou_mean"], 4)
    return out


def align_trajectories(est: np.ndarray, ref: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Least-squares rigid transform (Kabsch, no scale) taking points ``est`` (N×2, SLAM map
    frame) onto ``ref`` (N×2, world frame): returns (R 2×2, t 2) with ref ≈ est @ R.T + t."""
    ce, cr = est.mean(axis=0), ref.mean(axis=0)
    u, _, vt = np.linalg.svd((est - ce).T @ (ref - cr))
    d = np.sign(np.linalg.det(vt.T @ u.T)) or 1.0
    rot = vt.T @ np.diag([1.0, d]) @ u.T
    return rot, cr - ce @ rot.T


def _map_to_world(run) -> tuple[np.ndarray, np.ndarray]:
    """The rigid transform from SLAM's map frame to the world frame: fitted to the run's
    estimated trajectory against the ground truth (matched by time); without enough pairs,
    the world's start pose (SLAM's map frame starts at the chair's start pose)."""
    gt = {round(float(r["t"]), 3): (r["x"], r["y"]) for r in run.groundtruth}
    pairs = [(e[1:3], gt[round(e[0], 3)]) for e in run.estimated if round(e[0], 3) in gt]
    if len(pairs) >= 10 and getattr(run, "estimate_source", "") == "slam":
        est = np.array([p[0] for p in pairs], dtype=float)
        ref = np.array([p[1] for p in pairs], dtype=float)
        if np.ptp(est, axis=0).max() > 1.0:
            return align_trajectories(est, ref)
    s = run.world.start
    c, si = np.cos(s.theta), np.sin(s.theta)
    return np.array([[c, -si], [si, c]]), np.array([s.x, s.y])


def tour_metrics(run, min_mapped_fraction: float = 0.25) -> dict[str, float]:
    """``seg_iou_mean`` / ``seg_iou_basic`` of a finished simulated tour run: the SLAM map and
    the place tags the tour produced, segmented both ways, against the world's rooms.

    The world's room labels are carried into SLAM's map frame by ``_map_to_world`` (the rigid
    fit of the SLAM trajectory onto the true one) and sampled at each SLAM cell's centre.
    Rooms of which less than ``min_mapped_fraction`` of the true free area is free in the
    SLAM map (rooms only glimpsed through a door) are not scored; ``seg_rooms_scored`` says
    how many were. Also ``seg_regions`` (semantic), ``seg_tagged_rooms`` and the semantic
    method's ``seg_recall`` / ``seg_precision``."""
    session = getattr(run, "session", None)
    world = getattr(run, "world", None)
    if session is None or world is None:
        return {}
    grid = session.pm.hook.tourguide_slam_grid(floor=None)
    if grid is None or not grid.free().any():
        return {}
    tags = [t for t in getattr(session.dialog, "tags", []) if t.pose is not None]
    rot, off = _map_to_world(run)
    params = SegmentationParams.from_config(
        (getattr(session, "config", None) or {}).get("segmentation", {})
    )
    return score_tour_map(grid, tags, world, rot, off, params, run.seed, min_mapped_fraction)


def score_tour_map(
    grid: OccupancyGrid,
    tags: list[Tag],
    world,
    rot: np.ndarray,
    off: np.ndarray,
    params: SegmentationParams | None = None,
    seed: int = 0,
    min_mapped_fraction: float = 0.25,
) -> dict[str, float]:
    """The body of ``tour_metrics``: segment ``grid`` (SLAM map frame) with ``tags`` both ways
    and score against ``world``'s rooms carried into the map frame (x_world = R x_map + t)."""
    truth_world = TruthRooms(
        np.asarray(world.labels, dtype=np.int32),
        {r.label_id: r.name for r in world.rooms.values()},
    )
    truth = _truth_on_grid(truth_world, world.grid, grid, rot, off)
    # rooms mapped well enough to be judged
    free = grid.free()
    res_ratio = (grid.resolution / world.grid.resolution) ** 2
    true_area = np.bincount(
        np.where(world.grid.free(), truth_world.labels, 0).ravel(),
        minlength=int(truth_world.labels.max()) + 1,
    )
    mapped = (
        np.bincount(np.where(free, truth.labels, 0).ravel(), minlength=true_area.size)[
            : true_area.size
        ]
        * res_ratio
    )
    keep = np.zeros(true_area.size, dtype=bool)
    keep[1:] = mapped[1:] >= min_mapped_fraction * np.maximum(true_area[1:], 1)
    truth = TruthRooms(np.where(keep[truth.labels], truth.labels, 0), truth.names)
    out: dict[str, float] = {}
    for method, key in (("semantic", "seg_iou_mean"), ("basic", "seg_iou_basic")):
        smap = segment(grid, tags, method, params=params, rng=np.random.default_rng(seed))
        sc = score(smap, truth)
        out[key] = round(sc["iou_mean"], 4)
        if method == "semantic":
            out["seg_recall"] = round(sc["recall"], 4)
            out["seg_precision"] = round(sc["precision"], 4)
            out["seg_regions"] = sc["regions"]
            out["seg_tagged_rooms"] = sc["tagged_rooms"]
            out["seg_rooms_scored"] = sc["rooms"]
    return out


def _truth_on_grid(
    truth: TruthRooms,
    src: OccupancyGrid,
    dst: OccupancyGrid,
    rot: np.ndarray | None = None,
    off: np.ndarray | None = None,
) -> TruthRooms:
    """Resample a truth label image from grid ``src`` onto grid ``dst`` (nearest cell); with
    ``rot``/``off``, ``dst``'s frame maps into ``src``'s as x_src = R x_dst + t."""
    rows, cols = np.indices(dst.shape)
    xy = dst.cell_to_world(np.column_stack([rows.ravel(), cols.ravel()]))
    if rot is not None and off is not None:
        xy = xy @ np.asarray(rot).T + np.asarray(off)
    rc = src.world_to_cell(xy)
    ok = src.in_bounds(rc)
    lab = np.zeros(rows.size, dtype=np.int32)
    lab[ok] = truth.labels[rc[ok, 0], rc[ok, 1]]
    return TruthRooms(lab.reshape(dst.shape), dict(truth.names))
