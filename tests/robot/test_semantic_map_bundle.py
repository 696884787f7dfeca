"""Map bundle save/load round trip and its errors."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from tourguide.robot.mapio import FREE, OCCUPIED, OccupancyGrid
from tourguide.robot.messages import Pose2D, Tag
from tourguide.robot.semantic_map import (
    Boundary,
    BundleFormatError,
    Region,
    SemanticMap,
    load_bundle,
    save_bundle,
)


def small_map(floor: str = "1") -> SemanticMap:
    data = np.full((20, 30), OCCUPIED)
    data[2:18, 2:28] = FREE
    grid = OccupancyGrid(data, 0.1, Pose2D(-1.0, 2.0, 0.0))
    labels = np.zeros(data.shape, dtype=np.int32)
    labels[2:18, 2:15] = 1
    labels[2:18, 15:28] = 2
    tag = Tag("kitchen", pose=Pose2D(0.0, 3.0, 0.5), time=12.5, node=3)
    obj = Tag("fridge", kind="object", pose=Pose2D(0.2, 3.1))
    regions = [
        Region(1, "kitchen", "room", (0.0, 3.0), 2.08, [tag], [obj], [2], (0.0, 3.0)),
        Region(2, "", "corridor", (1.3, 3.0), 2.08, [], [], [1], (1.3, 3.0)),
    ]
    return SemanticMap(grid, labels, regions, floor, [Boundary(1, 2, 0.5, 3.0, 1.6)], ["n"])


def test_round_trip(tmp_path: Path):
    maps = [small_map("1"), small_map("second floor")]
    path = save_bundle(maps, tmp_path)
    assert path == tmp_path / "bundle.json"
    assert (tmp_path / "floor_1" / "regions.png").exists()
    back = load_bundle(tmp_path)
    assert [m.floor for m in back] == ["1", "second floor"]
    assert [m.floor for m in load_bundle(path)] == ["1", "second floor"]  # bundle.json too
    m = back[0]
    assert np.array_equal(m.labels, maps[0].labels)
    assert m.grid.origin == maps[0].grid.origin and m.grid.shape == (20, 30)
    r = m.region(1)
    assert r.label == "kitchen" and r.neighbours == [2] and r.goal == (0.0, 3.0)
    assert r.tags[0] == maps[0].regions[0].tags[0]
    assert r.objects[0].label == "fridge" and m.find("fridge") == [r]
    assert m.boundaries == maps[0].boundaries and m.notes == ["n"]


def test_errors_name_file_and_field(tmp_path: Path):
    save_bundle([small_map()], tmp_path)
    rj = tmp_path / "floor_1" / "regions.json"
    doc = json.loads(rj.read_text())
    del doc["regions"][1]
    rj.write_text(json.dumps(doc))
    with pytest.raises(BundleFormatError, match=r"region ids \[2\]"):
        load_bundle(tmp_path)
    doc["regions"] = [{"id": 1, "area": 1.0}]
    rj.write_text(json.dumps(doc))
    with pytest.raises(BundleFormatError, match=r"regions\[0\]: missing field 'centroid'"):
        load_bundle(tmp_path)
    save_bundle([small_map()], tmp_path)
    Image.fromarray(np.zeros((5, 5), dtype=np.uint16)).save(tmp_path / "floor_1" / "labels.png")
    with pytest.raises(BundleFormatError, match="label image"):
        load_bundle(tmp_path)
    (tmp_path / "bundle.json").write_text("{")
    with pytest.raises(BundleFormatError, match="bundle.json: line 1"):
        load_bundle(tmp_path)
    with pytest.raises(ValueError, match="unique"):
        save_bundle([small_map(), small_map()], tmp_path / "x")
