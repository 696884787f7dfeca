"""Semantic map segmentation into named regions (thesis §6.2, seed 001 §V).

The default plug-in implements ``tourguide_segmentation_segment``; the algorithm lives in
``pipeline.segment`` (usable without a plug-in manager), the pieces in ``core`` (skeleton,
visibility, spectral clustering) and ``regions`` (types, adjacency), the scores in
``evaluate`` and the benchmarks in ``bench``. docs/segmentation.md describes it all.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ...robot.mapio import OccupancyGrid
from ...robot.messages import Tag
from ...robot.semantic_map import SemanticMap
from ..manager import hookimpl
from .core import SegmentationParams
from .pipeline import METHODS, SegmentationError, segment

__all__ = [
    "SegmentationPlugin",
    "SegmentationParams",
    "SegmentationError",
    "METHODS",
    "segment",
    "make_plugin",
]


class SegmentationPlugin:
    """The default segmentation stage: reads ``[segmentation]`` of the configuration and
    draws its k-means seeds from the session's generator."""

    def __init__(self, config: dict[str, Any]):
        self.params = SegmentationParams.from_config(config.get("segmentation", {}))
        self.rng = np.random.default_rng(0)

    @hookimpl
    def tourguide_session_start(self, config, clock, rng, body) -> None:
        self.params = SegmentationParams.from_config(config.get("segmentation", {}))
        self.rng = rng

    @hookimpl
    def tourguide_segmentation_segment(
        self, grid: OccupancyGrid, tags: list[Tag], method: str, floor: str
    ) -> SemanticMap:
        return segment(grid, list(tags), method, floor, self.params, self.rng)


def make_plugin(config: dict[str, Any]) -> SegmentationPlugin:
    """Factory named in DEFAULT_PLUGINS."""
    return SegmentationPlugin(config)
