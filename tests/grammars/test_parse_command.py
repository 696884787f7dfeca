"""`tourguide parse`: one JSON object per input, from argv or stdin."""

from __future__ import annotations

import io
import json
from pathlib import Path

from tourguide.dialog.cli import main


def _run(capsys, argv: list[str]) -> tuple[int, list[str], str]:
    code = main(argv)
    out = capsys.readouterr()
    return code, [line for line in out.out.splitlines() if line], out.err


def test_parse_argv(capsys) -> None:
    code, lines, _ = _run(capsys, ["parse", "we're in the kitchen", "hello there"])
    assert code == 0
    objs = [json.loads(line) for line in lines]
    assert objs[0] == {
        "text": "we're in the kitchen",
        "intent": "tag_place",
        "slots": {"view": "both", "pos": "at", "label": "kitchen"},
    }
    assert objs[1]["intent"] == "none" and objs[1]["slots"] == {}


def test_parse_stdin_navigation(capsys, monkeypatch) -> None:
    monkeypatch.setattr("sys.stdin", io.StringIO("wheelchair take me to the lounge\n\nstop\n"))
    code, lines, _ = _run(capsys, ["parse", "--mode", "navigation"])
    assert code == 0
    objs = [json.loads(line) for line in lines]
    assert [o["intent"] for o in objs] == ["goto", "stop"]
    assert objs[0]["slots"] == {"keyword": "yes", "label": "lounge"}


def test_parse_extra_place_and_jsgf(capsys) -> None:
    code, lines, _ = _run(
        capsys,
        ["parse", "--mode", "navigation", "--place", "pottery studio", "go to the pottery studio"],
    )
    assert json.loads(lines[0])["slots"] == {"label": "pottery studio"}
    code, lines, _ = _run(capsys, ["parse", "--jsgf"])
    assert code == 0 and lines[0] == "#JSGF V1.0;"


def test_parse_eval(capsys, tmp_path: Path) -> None:
    f = tmp_path / "s.yaml"
    f.write_text("tests:\n  - sentences: [follow me, dance with me]\n    intent: follow\n")
    code, lines, err = _run(capsys, ["parse", "--eval", str(f), "--min", "0.9"])
    summary = json.loads("\n".join(lines))
    assert summary["sentences"] == 2 and summary["accuracy"] == 0.5
    assert code == 1 and "dance with me" in err


def test_parse_eval_bad_file(capsys, tmp_path: Path) -> None:
    f = tmp_path / "bad.yaml"
    f.write_text("tests:\n  - sentences: [follow me]\n    intnt: follow\n")
    code, _lines, err = _run(capsys, ["parse", "--eval", str(f)])
    assert code == 2
    assert "bad.yaml:2" in err and "needs 'sentences' and 'intent'" in err
