"""Ground truth and scores: the seeds' region IoU and Bormann et al.'s recall/precision.

Ground truth is a label image over the same cells as the map (``TruthRooms``): one id > 0 per
room, 0 elsewhere. It is read from

- a PNG/PGM **label image** of the map's size (image row 0 at the top, as map images):
  a 16-bit or multi-valued 8-bit image is taken as ids directly (0 = no room); an image with
  only black and white (the Bormann et al. style, rooms closed by black lines) or an RGB one is
  thresholded at > 250 (all channels) and its 4-connected components are the rooms;
- a **GeoJSON** FeatureCollection of Polygon/MultiPolygon features in map coordinates (m), with
  an optional ``name`` property (the room's label) and ``type``.

Rooms of ``min_room_cells`` cells or fewer are dropped (the benchmark drops ≤ 100 px).

Scores (all over *free map cells*):

- **seed IoU** (seed 001 §VI.C): per truth room, |truth ∩ assigned| / |truth ∪ assigned| where
  "assigned" is the predicted region holding that room's place tag (a region whose label
  equals the room's name, else one holding a place tag that lies in the room), or, when the
  room has no tag, the best-overlapping predicted region; the mean over rooms;
- **recall** (Bormann et al. 2016): per truth room, the largest fraction of it covered by one
  predicted region, averaged over rooms; **precision**: per predicted region, the largest
  fraction of it inside one truth room, averaged over predicted regions.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from PIL import Image, ImageDraw
from scipy import ndimage

from ...robot.mapio import OccupancyGrid
from ...robot.semantic_map import SemanticMap

__all__ = ["TruthError", "TruthRooms", "load_truth", "truth_from_label_image", "score"]


class TruthError(ValueError):
    """A ground-truth file is malformed or does not match the map (names file and field)."""


@dataclass
class TruthRooms:
    """Ground-truth rooms: ``labels`` (same shape as the grid, row 0 at the bottom), and per id
    the room's ``names`` (may be "")."""

    labels: np.ndarray
    names: dict[int, str] = field(default_factory=dict)

    @property
    def ids(self) -> list[int]:
        return [int(i) for i in np.unique(self.labels) if i > 0]


def truth_from_label_image(
    pixels: np.ndarray, min_room_cells: int = 100, source: str = "label image"
) -> TruthRooms:
    """Truth rooms from image pixels (row 0 at the TOP, as in the file)."""
    arr = np.asarray(pixels)
    if arr.ndim == 3:
        arr = arr[..., :3]
        mask = (arr > 250).all(axis=2)
        lab, _ = ndimage.label(mask)
    elif arr.dtype != np.uint8 or len(np.unique(arr)) > 8:
        lab = arr.astype(np.int64)
    else:
        lab, _ = ndimage.label(arr > 250)
    if arr.ndim == 2 and arr.dtype == np.uint8 and len(np.unique(arr)) <= 8:
        pass
    lab = np.flipud(lab)
    sizes = np.bincount(lab.ravel())
    drop = sizes <= min_room_cells
    drop[0] = True
    lab = np.where(drop[lab], 0, lab)
    _, inv = np.unique(lab, return_inverse=True)
    lab = inv.reshape(lab.shape)
    if lab.max() == 0:
        raise TruthError(f"{source}: no room larger than {min_room_cells} cells")
    return TruthRooms(lab.astype(np.int32), {int(i): "" for i in np.unique(lab) if i > 0})


def _rasterize(features: list, grid: OccupancyGrid, path: Path) -> TruthRooms:
    h, w = grid.shape
    img = Image.new("I", (w, h), 0)
    draw = ImageDraw.Draw(img)
    names: dict[int, str] = {}
    rid = 0
    for i, feat in enumerate(features):
        where = f"{path}: features[{i}]"
        geom = feat.get("geometry") if isinstance(feat, dict) else None
        if not isinstance(geom, dict) or geom.get("type") not in ("Polygon", "MultiPolygon"):
            raise TruthError(f"{where}: field 'geometry' must be a Polygon or MultiPolygon")
        polys = geom.get("coordinates")
        if not isinstance(polys, list):
            raise TruthError(f"{where}: field 'geometry.coordinates' must be a list")
        if geom["type"] == "Polygon":
            polys = [polys]
        rid += 1
        props = feat.get("properties") or {}
        names[rid] = str(props.get("name", ""))
        for poly in polys:
            for ring_no, ring in enumerate(poly):
                try:
                    xy = np.asarray(ring, dtype=float)[:, :2]
                except (TypeError, ValueError, IndexError) as exc:
                    raise TruthError(f"{where}: a ring is not a list of [x, y]") from exc
                local = grid.origin.inverse_transform_points(xy) / grid.resolution
                # image coordinates: x = col, y = row from the top
                pix = [(float(c), float(h - r)) for c, r in local]
                draw.polygon(pix, fill=rid if ring_no == 0 else 0)
    lab = np.flipud(np.asarray(img, dtype=np.int64)).astype(np.int32)
    return TruthRooms(lab, names)


def load_truth(path: str | Path, grid: OccupancyGrid, min_room_cells: int = 100) -> TruthRooms:
    """Read ground truth (label image or GeoJSON, see the module docstring) for ``grid``.

    Raises TruthError when the file is unreadable or its size does not match the map.
    """
    path = Path(path)
    if path.suffix.lower() in (".geojson", ".json"):
        try:
            doc = json.loads(path.read_text(encoding="utf-8"))
        except OSError as exc:
            raise TruthError(f"{path}: cannot read: {exc.strerror}") from exc
        except json.JSONDecodeError as exc:
            raise TruthError(f"{path}: line {exc.lineno}: not valid JSON: {exc.msg}") from exc
        if not isinstance(doc, dict) or doc.get("type") != "FeatureCollection":
            raise TruthError(f"{path}: field 'type' must be 'FeatureCollection'")
        feats = doc.get("features")
        if not isinstance(feats, list):
            raise TruthError(f"{path}: field 'features' must be a list")
        truth = _rasterize(feats, grid, path)
        if not truth.ids:
            raise TruthError(f"{path}: no room polygon covers any map cell")
        return truth
    try:
        with Image.open(path) as img:
            img.load()
            pixels = np.asarray(
                img if img.mode in ("I;16", "I", "L", "RGB") else img.convert("RGB")
            )
    except OSError as exc:
        raise TruthError(f"{path}: cannot read the label image: {exc}") from exc
    if pixels.shape[:2] != grid.shape:
        raise TruthError(
            f"{path}: label image is {pixels.shape[1]}×{pixels.shape[0]} pixels but the map is "
            f"{grid.width}×{grid.height}"
        )
    return truth_from_label_image(pixels, min_room_cells, str(path))


def _assigned_region(smap: SemanticMap, truth: TruthRooms, room: int) -> int | None:
    name = truth.names.get(room, "").strip().lower()
    if name:
        for r in smap.regions:
            if r.label.strip().lower() == name:
                return r.id
    in_room = truth.labels == room
    for r in smap.regions:
        for t in r.tags:
            if t.kind != "place" or t.position == "near" or t.pose is None:
                continue
            rc = smap.grid.world_to_cell(np.array([[t.pose.x, t.pose.y]]))[0]
            if smap.grid.in_bounds(rc[None])[0] and in_room[rc[0], rc[1]]:
                return r.id
    return None


def score(smap: SemanticMap, truth: TruthRooms) -> dict[str, float]:
    """Seed IoU, recall and precision (module docstring) of ``smap`` against ``truth``.

    Returns ``iou_mean``, ``recall``, ``precision``, ``rooms``, ``regions``, ``tagged_rooms``.
    """
    if truth.labels.shape != smap.labels.shape:
        raise TruthError(
            f"truth is {truth.labels.shape[::-1]} (w×h) cells but the map is "
            f"{smap.labels.shape[::-1]}"
        )
    free = smap.grid.free()
    t = np.where(free, truth.labels, 0).astype(np.int64)
    p = np.where(free, smap.labels, 0).astype(np.int64)
    nt, npred = int(t.max()) + 1, int(p.max()) + 1
    joint = np.bincount((t * npred + p).ravel(), minlength=nt * npred).reshape(nt, npred)
    t_size = joint.sum(axis=1)
    p_size = joint.sum(axis=0)
    ious, recalls, tagged = [], [], 0
    rooms = [i for i in truth.ids if t_size[i] > 0]
    for g in rooms:
        rid = _assigned_region(smap, truth, g)
        inter_row = joint[g, 1:]
        if rid is None or rid >= npred:
            rid = int(np.argmax(inter_row)) + 1 if inter_row.size and inter_row.max() > 0 else 0
        else:
            tagged += 1
        if rid > 0:
            inter = joint[g, rid]
            ious.append(inter / (t_size[g] + p_size[rid] - inter))
        else:
            ious.append(0.0)
        recalls.append(inter_row.max() / t_size[g] if inter_row.size else 0.0)
    preds = [j for j in range(1, npred) if p_size[j] > 0]
    # precision over predicted regions that overlap some truth room (free space outside the
    # drawn rooms is not judged)
    precs = []
    for j in preds:
        inside = joint[1:, j]
        if inside.sum() == 0:
            continue
        precs.append(inside.max() / inside.sum())
    return {
        "iou_mean": float(np.mean(ious)) if ious else 0.0,
        "recall": float(np.mean(recalls)) if recalls else 0.0,
        "precision": float(np.mean(precs)) if precs else 0.0,
        "rooms": float(len(rooms)),
        "regions": float(len(preds)),
        "tagged_rooms": float(tagged),
    }
