"""arena.toml: the documented file parses; unknown tables and keys are refused by name."""

from __future__ import annotations

import re
import socket
import tomllib
from pathlib import Path

import pytest

from arena.runner import ArenaServer, ServeError
from arena.server.config import ConfigError, ServerConfig, parse_config

ROOT = Path(__file__).resolve().parents[3]


def _documented(doc: str) -> list[str]:
    """The TOML blocks of a doc that are arena.toml files."""
    text = (ROOT / "docs" / doc).read_text(encoding="utf-8")
    blocks = re.findall(r"```toml\n(.*?)```", text, re.S)
    return [b for b in blocks if "[server]" in b]


@pytest.mark.parametrize("doc", ["arena-api.md", "arena-setup.md"])
def test_the_documented_arena_toml_parses(doc: str) -> None:
    blocks = _documented(doc)
    assert blocks
    for block in blocks:
        config = parse_config(tomllib.loads(block), f"docs/{doc}", ROOT)
        assert config.port == 8080


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("[server]\nprot = 8080\n", "arena.toml: server.prot: unknown key"),
        ("[camra]\nsource = '0'\n", "arena.toml: camra: unknown key"),
        ("port = 8080\n", "arena.toml: port: unknown key"),
        ("[[robots]]\nmarker = 3\nnmae = 'x'\n", "arena.toml: robots[0].nmae: unknown key"),
        ("[tracking]\ntime_sorce = 'fixes'\n", "tracking.time_sorce: unknown key"),
    ],
)
def test_unknown_tables_and_keys_are_refused_by_name(text: str, message: str) -> None:
    with pytest.raises(ConfigError, match=re.escape(message)):
        parse_config(tomllib.loads(text), "arena.toml", ROOT)


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("[arena]\nmating_x_m = 3.2\n", "arena: the mating area's centre (3.2, 2.06) must lie"),
        ("[arena]\nsize_y_m = 2.0\n", "arena: the mating area's centre (2.84, 2.06) must lie"),
        (
            "[arena]\nmating_y_m = -0.1\n",
            "arena.mating_y_m: expected a finite number >= 0, got -0.1",
        ),
    ],
)
def test_a_mating_area_centred_off_the_floor_is_refused(text: str, message: str) -> None:
    with pytest.raises(ConfigError, match=re.escape(message)):
        parse_config(tomllib.loads(text), "arena.toml", ROOT)


def test_a_busy_port_is_named_with_its_part(tmp_path: Path) -> None:
    with socket.socket() as busy:
        busy.bind(("127.0.0.1", 0))
        busy.listen()
        port = busy.getsockname()[1]
        http = ServerConfig(host="127.0.0.1", port=port, legacy_port=0, data_dir=tmp_path / "a")
        with pytest.raises(ServeError, match=rf"cannot listen on 127.0.0.1:{port} \(HTTP\): "):
            ArenaServer(http)
        legacy = ServerConfig(host="127.0.0.1", port=0, legacy_port=port, data_dir=tmp_path / "b")
        with pytest.raises(
            ServeError, match=rf"cannot listen on 127.0.0.1:{port} \(legacy TCP\): address"
        ):
            ArenaServer(legacy)


def test_robots_arena_and_docs_agree_on_one_port() -> None:
    from urllib.parse import urlparse

    from arena.server.config import DEFAULT_PORT
    from firmware.config import TrackingConfig, config_for_body
    from genome.formats import read_zoo

    robot = urlparse(TrackingConfig().url).port
    packed = urlparse(config_for_body(read_zoo("spider9").body, "s", 3).tracking.url).port
    documented = set(
        re.findall(r"http://arena\.local:(\d+)", (ROOT / "docs" / "robot-setup.md").read_text())
    )
    assert robot == packed == DEFAULT_PORT == 8080
    assert documented == {str(DEFAULT_PORT)}


def test_serve_takes_the_time_source_from_the_command_line(tmp_path: Path) -> None:
    from arena.cli import build_parser
    from arena.server_commands import _config

    config = tmp_path / "arena.toml"
    config.write_text('[tracking]\ntime_source = "wall"\n')
    args = build_parser().parse_args(["serve", "--config", str(config), "--time-source", "fixes"])
    assert _config(args).time_source == "fixes"
    assert _config(build_parser().parse_args(["serve"])).time_source == "wall"
    with pytest.raises(SystemExit):
        build_parser().parse_args(["serve", "--time-source", "gps"])
