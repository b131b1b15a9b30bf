"""Shared set-up of the arena server tests: a config with keys and a fix-driven clock."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path
from typing import Any

from arena.server.config import RobotConfig, ServerConfig
from arena.server.service import ArenaService

ADMIN = {"X-Arena-Key": "admin-secret"}
TRACKER = {"X-Arena-Key": "tracker-secret"}
ROBOT3 = {"X-Arena-Key": "robot3-secret"}


def keyed_config(data_dir: Path, **changes: Any) -> ServerConfig:
    """Admin and tracker keys, robot 3 with its own key, robot 5 without; time from the fixes."""
    config = ServerConfig(
        host="127.0.0.1",
        port=0,
        legacy_port=None,
        data_dir=data_dir,
        admin_key="admin-secret",
        tracker_key="tracker-secret",
        robots=(RobotConfig(3, "spider9", "robot3-secret"), RobotConfig(5, "gecko")),
        time_source="fixes",
        flush_interval_s=0.05,
    )
    return replace(config, **changes)


def fix(marker: int, x: float, y: float, t: float, heading: float = 0.0) -> dict[str, Any]:
    """One fix as the API takes it."""
    return {"marker": marker, "x": x, "y": y, "heading": heading, "t": t}


def fertile(service: ArenaService, *markers: int) -> None:
    """Robots that have told the arena they are fertile (offers are taken only from such)."""
    for marker in markers or (3, 5):
        service.tracker.set_state(marker, "fertile")
