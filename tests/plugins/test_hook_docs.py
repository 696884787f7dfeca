"""Meta-test: every hook has a test and a documented entry in docs/plugins.md."""

from __future__ import annotations

import inspect
from pathlib import Path

import pytest

from tourguide.plugins import hookspecs

ROOT = Path(__file__).resolve().parents[2]
HOOKS = sorted(
    name
    for name, fn in inspect.getmembers(hookspecs, inspect.isfunction)
    if name.startswith("tourguide_")
)


def test_hook_names_follow_the_convention():
    assert HOOKS, "no hooks found"
    for name in HOOKS:
        parts = name.split("_")
        assert parts[0] == "tourguide" and len(parts) >= 3, name
        assert getattr(hookspecs, name).__doc__, f"{name} has no docstring"


def _test_sources() -> str:
    me = Path(__file__).resolve()
    return "\n".join(
        p.read_text(encoding="utf-8")
        for p in (ROOT / "tests").rglob("test_*.py")
        if p.resolve() != me
    )


@pytest.mark.parametrize("hook", HOOKS)
def test_every_hook_has_a_test(hook):
    assert hook in _test_sources(), f"no test mentions {hook}"


@pytest.mark.parametrize("hook", HOOKS)
def test_every_hook_is_documented(hook):
    doc = (ROOT / "docs" / "plugins.md").read_text(encoding="utf-8")
    assert f"### `{hook}" in doc, f"docs/plugins.md has no '### `{hook}(...)`' entry"
