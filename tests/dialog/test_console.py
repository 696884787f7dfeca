"""The text console: guide lines, console commands and their errors (text body)."""

from __future__ import annotations

import argparse

from tourguide.config import default_config
from tourguide.dialog.commands.console import build


def make_console(tmp_path):
    args = argparse.Namespace(
        config=default_config(),
        body="text",
        world="care_home",
        mode="tour",
        map=None,
        realtime=False,
        bundle_dir=str(tmp_path / "map"),
    )
    return build(args)


def test_a_short_tour_in_the_console(tmp_path):
    c = make_console(tmp_path)
    assert c.handle(":guide 1.5 0") == []
    assert "robot: I see you." in c.handle("I am in front of you")
    out = c.handle("follow me")
    assert "robot: Okay, I'm following you." in out and "  [start following]" in out
    c.handle(":guide 3.5 0")
    assert any(line.startswith("  (driving v=") for line in c.handle(":wait 1"))
    c.handle(":pose 2 1 0")
    assert "robot: Did you say we are in the kitchen?" in c.handle("we are in the kitchen")
    assert "robot: Okay, I have recorded the place kitchen." in c.handle("yes")
    tags = c.handle(":tags")
    assert len(tags) == 1 and "kitchen" in tags[0]
    where = c.handle(":where")[0]
    assert "mode=tour state=following" in where and "guide at x=3.50" in where
    view = c.handle(":map")
    assert any("R" in row for row in view) and any("K" in row for row in view)
    c.handle(":quit")
    assert c.done


def test_console_errors_are_messages_not_crashes(tmp_path):
    c = make_console(tmp_path)
    assert c.handle(":nosuch") == ["console: unknown command :nosuch (try :help)"]
    assert c.handle(":pose 1 two 3")[0].startswith("console: :pose:")
    assert c.handle(":walk kitchen") == [
        "console: :walk needs the simulated body (tourguide console --body sim)"
    ]
    assert c.handle("purple monkey dishwasher") == ["robot: Sorry, I didn't understand."]
    assert "Console commands:" in c.handle(":help")[0]


def test_the_console_on_the_simulated_body_walks_the_guide(tmp_path):
    from tourguide.dialog.sim_console import build_sim_console

    config = default_config()
    config["dialog"]["bundle_dir"] = str(tmp_path / "map")
    c = build_sim_console(config, "care_home")
    assert "robot: I see you." in c.handle("I am in front of you")
    assert "robot: Okay, I'm following you." in c.handle("follow me")
    out = c.handle(":walk dining room")
    assert out[0].startswith("(the guide walks to dining room")
    assert c.handle(":walk nowhere")[0].startswith("console: world 'care_home' has no room")
    c.handle(":wait 4")
    assert c.session.body.pose.x > c.session.body.world.start.x + 0.3  # the chair followed
    c.session.close()
