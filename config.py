"""Configuration: one TOML file whose documented defaults live in ``defaults.toml``.

A user file only overrides keys that exist in the defaults; an unknown section or key, or
a value of the wrong type, is an error that names the file, the dotted key and what was
expected. The merged result is a plain nested ``dict`` handed to each stage by section name.
"""

from __future__ import annotations

import copy
import tomllib
from importlib import resources
from pathlib import Path
from typing import Any

__all__ = [
    "ConfigError",
    "load_config",
    "default_config",
    "apply_overrides",
    "dataclass_from_section",
]


class ConfigError(ValueError):
    """A configuration file or override is malformed; the message names file and key."""


def default_config() -> dict[str, Any]:
    """The embedded defaults (``defaults.toml`` in the package), freshly parsed."""
    text = resources.files("tourguide").joinpath("defaults.toml").read_text(encoding="utf-8")
    return tomllib.loads(text)


def _type_name(value: Any) -> str:
    return type(value).__name__


def merge_config(base: dict, override: dict, source: str, prefix: str = "") -> None:
    for key, value in override.items():
        dotted = f"{prefix}{key}"
        if key not in base:
            known = ", ".join(sorted(base)) or "(none)"
            raise ConfigError(f"{source}: unknown key '{dotted}' (known here: {known})")
        current = base[key]
        if isinstance(current, dict):
            if not isinstance(value, dict):
                raise ConfigError(f"{source}: '{dotted}' must be a table, got {_type_name(value)}")
            merge_config(current, value, source, dotted + ".")
            continue
        if isinstance(current, bool) != isinstance(value, bool):
            raise ConfigError(
                f"{source}: '{dotted}' must be {_type_name(current)}, got {_type_name(value)}"
            )
        if isinstance(current, float) and isinstance(value, int):
            value = float(value)
        elif current is not None and not isinstance(value, type(current)):
            raise ConfigError(
                f"{source}: '{dotted}' must be {_type_name(current)}, got {_type_name(value)}"
            )
        base[key] = value


def load_config(path: str | Path | None = None) -> dict[str, Any]:
    """Defaults merged with the TOML file at ``path`` (if given).

    Raises ConfigError naming the file (and line, for TOML syntax errors) or the key.
    """
    config = default_config()
    if path is None:
        return config
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as exc:
        raise ConfigError(f"{path}: cannot read configuration: {exc.strerror}") from exc
    try:
        user = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(f"{path}: {exc}") from exc
    merge_config(config, user, str(path))
    return config


def apply_overrides(config: dict[str, Any], overrides: list[str]) -> dict[str, Any]:
    """Apply ``section.key=value`` overrides (values parsed as TOML) to a copy of ``config``."""
    config = copy.deepcopy(config)
    for item in overrides:
        if "=" not in item:
            raise ConfigError(f"--set {item!r}: expected section.key=value")
        dotted, raw = item.split("=", 1)
        try:
            value = tomllib.loads(f"v = {raw}")["v"]
        except tomllib.TOMLDecodeError:
            value = raw  # a bare word is taken as a string
        nested: dict[str, Any] = {}
        node = nested
        parts = dotted.strip().split(".")
        for part in parts[:-1]:
            node = node.setdefault(part, {})
        node[parts[-1]] = value
        merge_config(config, nested, f"--set {item}")
    return config


def dataclass_from_section(cls, section: dict[str, Any] | None, name: str):
    """An instance of the dataclass ``cls`` from the configuration section ``[name]``.

    Every key must be a field of ``cls`` (else ConfigError naming the section and the keys);
    the stages' parameter dataclasses use this so their checks stay in one place.
    """
    section = dict(section or {})
    unknown = set(section) - set(cls.__dataclass_fields__)
    if unknown:
        raise ConfigError(f"[{name}]: unknown keys {sorted(unknown)}")
    return cls(**section)
