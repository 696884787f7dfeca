"""``tourguide navigate``: bad bundles are user errors (exit 2, file named), nothing moves."""

from __future__ import annotations

import json

from tourguide.dialog.cli import main


def test_missing_bundle_is_a_user_error(tmp_path, capsys):
    rc = main(["navigate", "--map", str(tmp_path / "nope"), "--body", "text"])
    assert rc == 2
    assert "bundle.json" in capsys.readouterr().err


def test_inconsistent_bundle_names_the_field(tmp_path, capsys):
    (tmp_path / "bundle.json").write_text(
        json.dumps({"format": "tourguide-map-bundle", "version": 1, "floors": [{"name": "1"}]}),
        encoding="utf-8",
    )
    rc = main(["navigate", "--map", str(tmp_path), "--body", "text"])
    assert rc == 2
    assert "'dir'" in capsys.readouterr().err
