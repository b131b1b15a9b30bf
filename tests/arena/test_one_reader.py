"""robot.toml, arena.toml and the API's JSON bodies are read by one reader, in one form."""

from __future__ import annotations

import math
import re
import tomllib
from pathlib import Path

import pytest

import arena.server.config
import firmware.config
from arena.server.api.errors import ApiError
from arena.server.api.validation import integer, number, text
from arena.server.config import parse_config as parse_arena
from firmware.config import parse_config as parse_robot
from tests.firmware.config.test_config import MINIMAL

FORM = re.compile(r"^[\w./]+\.toml: [\w.\[\]]+: ")  # FILE: table.key: ...


def _arena_error(text: str) -> str:
    with pytest.raises(firmware.config.ConfigError) as error:
        parse_arena(tomllib.loads(text), "arena.toml", Path("."))
    return str(error.value)


def _robot_error(text: str) -> str:
    with pytest.raises(firmware.config.ConfigError) as error:
        parse_robot(text, "robot.toml")
    return str(error.value)


def test_both_files_raise_the_one_config_error() -> None:
    assert arena.server.config.ConfigError is firmware.config.ConfigError


def test_inf_is_refused_in_both_files_with_the_place_named() -> None:
    robot = _robot_error(MINIMAL + "\n[tracking]\ntimeout_s = inf\n")
    arena_text = _arena_error("[arena]\nsize_x_m = inf\n")
    assert robot == "robot.toml: tracking.timeout_s: expected a finite number > 0, got inf"
    assert arena_text == "arena.toml: arena.size_x_m: expected a finite number >= 0.1, got inf"
    assert _arena_error("[tracking]\nstore_fix_hz = nan\n").endswith("got nan")


def test_unknown_keys_are_refused_in_both_files_in_one_form() -> None:
    robot = _robot_error(MINIMAL + "\n[tracking]\nurll = 'x'\n")
    arena_text = _arena_error("[tracking]\nurll = 'x'\n")
    for message, file in ((robot, "robot.toml"), (arena_text, "arena.toml")):
        assert FORM.match(message)
        assert message.startswith(f"{file}: tracking.urll: unknown key (known here: ")


def test_a_wrong_type_reads_the_same_in_both_files() -> None:
    robot = _robot_error(MINIMAL + "\n[mating]\nport = 'x'\n")
    arena_text = _arena_error("[server]\nport = 'x'\n")
    assert robot == "robot.toml: mating.port: expected an integer in 1..65535, got 'x'"
    assert arena_text == "arena.toml: server.port: expected an integer in 0..65535, got 'x'"


@pytest.mark.parametrize("value", [math.inf, -math.inf, math.nan])
def test_the_api_refuses_non_finite_numbers_in_the_same_words(value: float) -> None:
    with pytest.raises(ApiError) as error:
        number(value, "fixes[2].x", -1000.0, 1000.0)
    assert error.value.status == 400
    assert error.value.message.startswith(
        "fixes[2].x: expected a finite number in -1000..1000, got "
    )


def test_the_api_reads_integers_and_text_with_the_file_kinds() -> None:
    assert integer(3, "marker", 0, 10) == 3 and text("gecko", "name", 8) == "gecko"
    with pytest.raises(ApiError, match=r"marker: expected an integer in 0\.\.10, got true"):
        integer(True, "marker", 0, 10)
    with pytest.raises(ApiError, match="name: expected at most 8 characters, got 9"):
        text("gecko-one", "name", 8)
