"""The configuration file: defaults, overrides and errors naming file and key."""

from __future__ import annotations

import pytest

from tourguide.config import ConfigError, apply_overrides, default_config, load_config


def test_defaults_load_and_have_the_core_sections():
    config = default_config()
    for section in ("loop", "plugins", "dialog"):
        assert section in config
    assert config["loop"]["rate_hz"] == 40.0


def test_user_file_overrides_known_keys(tmp_path):
    path = tmp_path / "my.toml"
    path.write_text('[dialog]\nkeyword = "chair"\n[loop]\nseed = 7\nrate_hz = 20\n')
    config = load_config(path)
    assert config["dialog"]["keyword"] == "chair" and config["loop"]["seed"] == 7
    assert config["loop"]["rate_hz"] == 20.0 and isinstance(config["loop"]["rate_hz"], float)


@pytest.mark.parametrize(
    "text, message",
    [
        ("[dialog]\nkeywrd = 'x'\n", "unknown key 'dialog.keywrd'"),
        ("[nosuch]\na = 1\n", "unknown key 'nosuch'"),
        ("[loop]\nseed = 'seven'\n", "'loop.seed' must be int, got str"),
        ("[loop]\nseed = true\n", "'loop.seed' must be int, got bool"),
        ("loop = 3\n", "'loop' must be a table"),
        ("[loop\n", "line 1"),
    ],
)
def test_bad_files_name_file_and_key(tmp_path, text, message):
    path = tmp_path / "bad.toml"
    path.write_text(text)
    with pytest.raises(ConfigError) as info:
        load_config(path)
    assert str(path) in str(info.value) and message in str(info.value)


def test_missing_file_is_a_clear_error(tmp_path):
    with pytest.raises(ConfigError, match="cannot read"):
        load_config(tmp_path / "absent.toml")


def test_set_overrides_parse_toml_values():
    config = apply_overrides(
        default_config(), ["loop.seed=3", "dialog.keyword=chair", "plugins.disable=['a']"]
    )
    assert config["loop"]["seed"] == 3 and config["dialog"]["keyword"] == "chair"
    assert config["plugins"]["disable"] == ["a"]
    with pytest.raises(ConfigError, match="expected section.key=value"):
        apply_overrides(default_config(), ["loop.seed"])


def test_dataclass_from_section_rejects_unknown_keys():
    from dataclasses import dataclass

    from tourguide.config import dataclass_from_section

    @dataclass
    class P:
        a: float = 1.0
        b: int = 2

    assert dataclass_from_section(P, {"a": 3.0}, "stage") == P(3.0, 2)
    assert dataclass_from_section(P, None, "stage") == P()
    with pytest.raises(ConfigError, match=r"\[stage\]: unknown keys \['c'\]"):
        dataclass_from_section(P, {"c": 1}, "stage")
