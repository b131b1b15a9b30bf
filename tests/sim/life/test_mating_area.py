"""One mating area: arena.toml's defaults, the docs, the dashboard's route and the twin agree."""

from __future__ import annotations

import math
import re
import tomllib
from pathlib import Path

import pytest

from arena.app import create_app, service_of
from arena.floor_plan import ARENA_SIZE_M, MATING_AREA
from arena.server.config import ServerConfig, parse_config
from sim.life.run import FERTILE_RADIUS_M, FERTILE_THRESHOLD, MATING_AREA_STARTS, life_light
from sim.world.scene import ARENA_LEDS

ROOT = Path(__file__).resolve().parents[3]


def test_the_arena_config_and_its_docs_default_to_the_floor_plan() -> None:
    for config in (ServerConfig(), parse_config({}, "arena.toml", ROOT)):
        assert config.arena.mating_area == MATING_AREA
        assert (config.arena.size_x, config.arena.size_y) == ARENA_SIZE_M
    text = (ROOT / "docs" / "arena-api.md").read_text(encoding="utf-8")
    block = next(b for b in re.findall(r"```toml\n(.*?)```", text, re.S) if "[arena]" in b)
    documented = tomllib.loads(block)["arena"]
    assert documented == {
        "size_x_m": ARENA_SIZE_M[0],
        "size_y_m": ARENA_SIZE_M[1],
        "mating_x_m": MATING_AREA.x,
        "mating_y_m": MATING_AREA.y,
        "mating_radius_m": MATING_AREA.radius,
    }


def test_the_dashboard_is_served_the_floor_plan_by_default(tmp_path: Path) -> None:
    app = create_app(ServerConfig(data_dir=tmp_path, legacy_port=None))
    try:
        area = app.test_client().get("/api/arena").get_json()["mating_area"]
    finally:
        service_of(app).close()
    assert area == {"x": MATING_AREA.x, "y": MATING_AREA.y, "radius": MATING_AREA.radius}


def test_the_twins_walls_leds_and_fertility_use_the_floor_plan() -> None:
    middle = tuple(sum(led[i] for led in ARENA_LEDS) / len(ARENA_LEDS) for i in (0, 1))
    assert middle == pytest.approx((MATING_AREA.x, MATING_AREA.y), abs=1e-12)
    for x, y, _ in ARENA_LEDS:  # in the corner, inside the walls
        assert 0.0 < x < ARENA_SIZE_M[0] and 0.0 < y < ARENA_SIZE_M[1]
    assert MATING_AREA.radius == FERTILE_RADIUS_M
    light = life_light()
    for angle in (math.pi, 1.25 * math.pi, 1.5 * math.pi):  # towards the floor, not the walls
        dx, dy = math.cos(angle), math.sin(angle)
        edge = (MATING_AREA.x + MATING_AREA.radius * dx, MATING_AREA.y + MATING_AREA.radius * dy)
        assert light.level_at(*edge) == pytest.approx(FERTILE_THRESHOLD, abs=0.005)
        inside = (edge[0] - 0.05 * dx, edge[1] - 0.05 * dy)
        outside = (edge[0] + 0.05 * dx, edge[1] + 0.05 * dy)
        assert light.level_at(*inside) > FERTILE_THRESHOLD > light.level_at(*outside)
    for name, (x, y, _) in MATING_AREA_STARTS.items():
        assert MATING_AREA.contains(x, y), f"{name} starts outside the mating area"
