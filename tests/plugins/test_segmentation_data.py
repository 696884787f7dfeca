"""One real map of the room-segmentation dataset (skips without ../shared/data)."""

from __future__ import annotations

import numpy as np
import pytest

from tourguide.plugins.segmentation import segment
from tourguide.plugins.segmentation.bench import _load_dataset_map, data_dir, random_room_tags
from tourguide.plugins.segmentation.evaluate import score

pytestmark = pytest.mark.data


def test_freiburg52_semantic_and_basic():
    if not data_dir().is_dir():
        pytest.skip(f"dataset folder {data_dir()} is absent (../shared/data/segmentation)")
    grid, truth = _load_dataset_map("Freiburg52_scan")
    assert len(truth.ids) == 10
    tags = random_room_tags(grid, truth, np.random.default_rng(0))
    sem = score(segment(grid, tags, "semantic"), truth)
    basic = score(segment(grid, [], "basic"), truth)
    assert sem["iou_mean"] >= 0.75
    assert sem["iou_mean"] > basic["iou_mean"] > 0.5
