"""Navigation mode (issue 8): cost map, planner, Monte Carlo localization, destination
resolver and the plug-in that drives the chair to a region (docs/navigation.md)."""

from __future__ import annotations

from .plugin import NavigationParams, NavigationPlugin, make_plugin

__all__ = ["NavigationParams", "NavigationPlugin", "make_plugin"]
