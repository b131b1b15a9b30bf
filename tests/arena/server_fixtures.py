"""Shared set-up of the arena server tests: a config with keys and a fix-driven clock."""

from __future__ import annotations

import json
import time
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

from flask.testing import FlaskClient
from werkzeug.test import TestResponse

from arena.server.config import KnownRobot, ServerConfig
from arena.server.service import ArenaService
from firmware.credentials import RobotKey, sign_request

ADMIN = {"X-Arena-Key": "admin-secret"}
TRACKER = {"X-Arena-Key": "tracker-secret"}
ROBOT3_KEY = RobotKey.generate()  # robot 3's own key pair; the arena knows its public half


def as_robot(
    method: str, path: str, body: bytes = b"", key: RobotKey = ROBOT3_KEY, marker: int = 3
) -> dict[str, str]:
    """The headers that sign one request as robot `marker` with `key` (robot 3's)."""
    return sign_request(key, marker, method, path, body, time.time())


@dataclass(frozen=True)
class AsRobot:
    """Sign a request as this robot (for helpers that take either a key header or this)."""

    key: RobotKey = ROBOT3_KEY
    marker: int = 3

    def headers(self, method: str, path: str, body: bytes) -> dict[str, str]:
        """The signature headers of one request."""
        return as_robot(method, path, body, self.key, self.marker)


ROBOT3 = AsRobot()


def robot_post(
    client: FlaskClient,
    path: str,
    body: Any = None,
    key: RobotKey = ROBOT3_KEY,
    marker: int = 3,
) -> TestResponse:
    """POST (JSON body or none) signed as a robot, as the firmware's client sends it."""
    data = b"" if body is None else json.dumps(body).encode()
    headers = as_robot("POST", path, data, key, marker)
    return client.post(path, data=data, content_type="application/json", headers=headers)


def keyed_config(data_dir: Path, **changes: Any) -> ServerConfig:
    """Admin and tracker keys, robot 3 with its public key, robot 5 without; time from the
    fixes."""
    config = ServerConfig(
        host="127.0.0.1",
        port=0,
        legacy_port=None,
        data_dir=data_dir,
        admin_key="admin-secret",
        tracker_key="tracker-secret",
        robots=(KnownRobot(3, "spider9", ROBOT3_KEY.public_hex), KnownRobot(5, "gecko")),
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
