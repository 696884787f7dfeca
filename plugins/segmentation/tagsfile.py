"""Tags files for ``tourguide segment --tags``: a YAML or JSON list of tags in map coordinates.

Each entry is a mapping with ``label`` (str, required), ``x`` and ``y`` (m, map frame,
required), ``kind`` ("place" or "object", default "place") and optionally ``position`` ("at",
"entering", "facing", "approaching", "near"; default "at" — "near" tags do not shape the
segmentation) and ``time`` (s). The top level may also be a mapping with a ``tags`` list.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import yaml

from ...robot.messages import Pose2D, Tag

__all__ = ["TagsFileError", "load_tags", "KINDS", "POSITIONS"]

KINDS = ("place", "object")
POSITIONS = ("at", "entering", "facing", "approaching", "near")


class TagsFileError(ValueError):
    """A tags file is malformed (the message names the file, the entry and the field)."""


def load_tags(path: str | Path) -> list[Tag]:
    """Read a tags file (module docstring); raises TagsFileError naming file/entry/field."""
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as exc:
        raise TagsFileError(f"{path}: cannot read: {exc.strerror}") from exc
    try:
        if path.suffix.lower() == ".json":
            doc = json.loads(text)
        else:
            doc = yaml.safe_load(text)
    except json.JSONDecodeError as exc:
        raise TagsFileError(f"{path}: line {exc.lineno}: not valid JSON: {exc.msg}") from exc
    except yaml.YAMLError as exc:
        raise TagsFileError(f"{path}: not valid YAML: {exc}") from exc
    if isinstance(doc, dict) and "tags" in doc:
        doc = doc["tags"]
    if doc is None:
        return []
    if not isinstance(doc, list):
        raise TagsFileError(f"{path}: expected a list of tags (or a mapping with 'tags')")
    tags = []
    for i, entry in enumerate(doc):
        where = f"{path}: tag {i + 1}"
        if not isinstance(entry, dict):
            raise TagsFileError(f"{where}: expected a mapping with label, x, y, kind")
        unknown = set(entry) - {"label", "x", "y", "kind", "position", "time"}
        if unknown:
            raise TagsFileError(f"{where}: unknown field(s) {sorted(unknown)}")
        label = entry.get("label")
        if not isinstance(label, str) or not label.strip():
            raise TagsFileError(f"{where}: field 'label' must be a non-empty string")
        coords = []
        for key in ("x", "y"):
            v = entry.get(key)
            if isinstance(v, bool) or not isinstance(v, int | float) or not math.isfinite(v):
                raise TagsFileError(f"{where} ({label!r}): field '{key}' must be a number (m)")
            coords.append(float(v))
        kind = entry.get("kind", "place")
        if kind not in KINDS:
            raise TagsFileError(f"{where} ({label!r}): field 'kind' must be one of {KINDS}")
        position = entry.get("position", "at")
        if position not in POSITIONS:
            raise TagsFileError(f"{where} ({label!r}): field 'position' must be one of {POSITIONS}")
        time = entry.get("time", 0.0)
        if isinstance(time, bool) or not isinstance(time, int | float):
            raise TagsFileError(f"{where} ({label!r}): field 'time' must be a number (s)")
        tags.append(
            Tag(
                label=label.strip(),
                kind=kind,
                position=position,
                time=float(time),
                pose=Pose2D(coords[0], coords[1], 0.0),
            )
        )
    return tags
