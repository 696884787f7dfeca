"""Learning semantic maps through dialog, grounding half (seed 000 §IV): relation models
(``relations``), the grounding equations 1-3 and 9 (``grounding``), the laser scene
classifier (``scene``), the semantic graph with its particle filter over topologies
(``semantic_graph``), procedural floors (``procedural``), the plug-in (``plugin``) and the
benchmark (``bench``). docs/grounding.md describes it all."""

from __future__ import annotations

from .plugin import Description, GroundingPlugin, grounding_for, make_plugin

__all__ = ["GroundingPlugin", "Description", "grounding_for", "make_plugin"]
