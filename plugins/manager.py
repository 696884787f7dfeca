"""The plug-in manager: default plug-ins, entry-point discovery and per-session instances.

Default plug-ins are listed once, in ``DEFAULT_PLUGINS`` (name → "module:factory"). A factory
takes the merged configuration and returns the plug-in object (stateful stages) or module.
Third-party plug-ins load from the entry-point group ``tourguide`` unless
``TOURGUIDE_DISABLE_PLUGIN_AUTOLOAD`` is set (to anything but "" or "0") or the config's
``plugins.autoload`` is false. ``plugins.disable`` lists names not to register.
After registration ``check_pending()`` rejects implementations of hooks that have no spec.
"""

from __future__ import annotations

import importlib
import os
from dataclasses import dataclass
from typing import Any

import pluggy

from . import hookspecs

__all__ = [
    "PROJECT_NAME",
    "DEFAULT_PLUGINS",
    "AUTOLOAD_ENV",
    "PluginError",
    "make_plugin_manager",
    "describe_plugins",
    "PluginInfo",
]

PROJECT_NAME = "tourguide"
AUTOLOAD_ENV = "TOURGUIDE_DISABLE_PLUGIN_AUTOLOAD"
hookimpl = pluggy.HookimplMarker(PROJECT_NAME)

#: The default plug-ins, in registration order: name → "module:factory".
DEFAULT_PLUGINS: dict[str, str] = {
    "tourguide.tracking": "tourguide.plugins.tracking:make_plugin",
    "tourguide.following": "tourguide.plugins.following:make_plugin",
    "tourguide.slam": "tourguide.plugins.slam:make_plugin",
    "tourguide.segmentation": "tourguide.plugins.segmentation:make_plugin",
    "tourguide.grounding": "tourguide.plugins.grounding:make_plugin",
    "tourguide.questions": "tourguide.plugins.questions:make_plugin",
    "tourguide.navigation": "tourguide.plugins.navigation:make_plugin",
    "tourguide.destinations": "tourguide.plugins.navigation.resolver:make_plugin",
}


class PluginError(RuntimeError):
    """A plug-in could not be loaded or implements a hook that has no specification."""


def _autoload_enabled(config: dict[str, Any]) -> bool:
    env = os.environ.get(AUTOLOAD_ENV, "")
    if env not in ("", "0"):
        return False
    return bool(config.get("plugins", {}).get("autoload", True))


def _load_factory(name: str, target: str):
    module_name, _, attr = target.partition(":")
    try:
        module = importlib.import_module(module_name)
    except ImportError as exc:
        raise PluginError(f"default plug-in {name!r}: cannot import {module_name}: {exc}") from exc
    if not attr:
        return lambda config: module
    try:
        return getattr(module, attr)
    except AttributeError as exc:
        raise PluginError(f"default plug-in {name!r}: {module_name} has no {attr!r}") from exc


def make_plugin_manager(
    config: dict[str, Any],
    extra: list[tuple[str, object]] | None = None,
    defaults: dict[str, str] | None = None,
) -> pluggy.PluginManager:
    """A fresh manager for one session: defaults, then entry points, then ``extra``.

    ``extra`` (name, plug-in object) pairs are registered last, so they answer firstresult
    hooks first (tests use this to override a stage). ``defaults`` replaces DEFAULT_PLUGINS.
    """
    pm = pluggy.PluginManager(PROJECT_NAME)
    pm.add_hookspecs(hookspecs)
    disabled = set(config.get("plugins", {}).get("disable", []))
    for name, target in (DEFAULT_PLUGINS if defaults is None else defaults).items():
        if name in disabled:
            pm.set_blocked(name)
            continue
        factory = _load_factory(name, target)
        pm.register(factory(config), name=name)
    for name in disabled:
        pm.set_blocked(name)
    if _autoload_enabled(config):
        pm.load_setuptools_entrypoints(PROJECT_NAME)
    for name, plugin in extra or []:
        if name not in disabled:
            pm.register(plugin, name=name)
    try:
        pm.check_pending()
    except pluggy.PluginValidationError as exc:
        raise PluginError(str(exc)) from exc
    return pm


@dataclass(frozen=True)
class PluginInfo:
    """What ``tourguide plugins`` prints: a plug-in's name, where it comes from, its hooks."""

    name: str
    origin: str
    hooks: tuple[str, ...]


def describe_plugins(pm: pluggy.PluginManager) -> list[PluginInfo]:
    """Every registered plug-in with the hooks it implements (sorted by hook name)."""
    dists = {id(plugin): dist for plugin, dist in pm.list_plugin_distinfo()}
    infos = []
    for name, plugin in pm.list_name_plugin():
        if plugin is None:
            continue
        hooks = tuple(sorted(h.name for h in pm.get_hookcallers(plugin) or []))
        if id(plugin) in dists:
            dist = dists[id(plugin)]
            origin = f"entry point ({dist.project_name} {dist.version})"
        elif name in DEFAULT_PLUGINS:
            origin = "default"
        else:
            origin = "registered"
        infos.append(PluginInfo(name, origin, hooks))
    return infos
