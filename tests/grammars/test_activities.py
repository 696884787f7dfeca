"""Every activity the navigation grammar accepts has a destination in destinations.toml."""

from __future__ import annotations

from tourguide.grammars import load_grammar
from tourguide.plugins.navigation.resolver import load_destinations, normalize


def test_every_activity_phrase_has_a_destination():
    grammar = load_grammar("navigation")
    table = load_destinations(None).activities
    from importlib import resources

    text = resources.files("tourguide.grammars").joinpath("vocab/activities.txt").read_text()
    canonical = [
        line.split("|")[0].strip()
        for line in text.splitlines()
        if line.strip() and not line.lstrip().startswith("#")
    ]
    assert canonical, "no activities"
    missing = [a for a in canonical if normalize(a) not in table]
    assert not missing, f"activities without a destination in destinations.toml: {missing}"
    for a in canonical:
        parse = grammar.parse(f"wheelchair, I want to {a}")
        # "I want to go to bed" may parse as a destination ("bed"): same request once normalized
        assert parse.intent == "goto" and normalize(parse.slots.get("label", "")) == normalize(a)
