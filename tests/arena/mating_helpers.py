"""Offers signed by the robots' own keys, for the mating server tests."""

from __future__ import annotations

import json
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from arena.server.config import KnownRobot, ServerConfig
from firmware.credentials import RobotKey, sign_request
from firmware.mating.offers import OFFERS_PATH, Offer
from genome.formats import read_genome
from genome.formats.canonical_json import write_json
from tests.arena.server_fixtures import ROBOT3_KEY, keyed_config

PAIR = "3-5-0123456789abcdef"
ROBOT5_KEY = RobotKey.generate()
KEYS = {3: ROBOT3_KEY, 5: ROBOT5_KEY}


def mating_config(data_dir: Path, **changes: Any) -> ServerConfig:
    """keyed_config with both robots 3 and 5 registered with their public keys."""
    robots = (
        KnownRobot(3, "spider9", ROBOT3_KEY.public_hex),
        KnownRobot(5, "gecko", ROBOT5_KEY.public_hex),
    )
    return keyed_config(data_dir, robots=robots, **changes)


def genome_json(zoo_name: str) -> str:
    """A zoo robot's genome as the canonical JSON a robot uploads."""
    return write_json(read_genome(zoo_name))


def offer(
    robot: int,
    partner: int,
    genome: str,
    pair: str = PAIR,
    name: str = "",
    heritage: dict[str, Any] | None = None,
) -> Offer:
    """One half of a pair."""
    return Offer(pair, robot, partner, name or f"robot{robot}", genome, 1.5, heritage)


@dataclass(frozen=True)
class Signed:
    """A request body and the headers that sign it."""

    data: bytes
    headers: dict[str, str]


def signed(
    item: Offer | dict[str, Any],
    key: RobotKey | None = None,
    t: float | None = None,
    marker: int | None = None,
) -> Signed:
    """An offer (or any body) as robot `marker` (default: the offer's robot) posts it, signed
    with `key` (default: that robot's own)."""
    body = item.to_json() if isinstance(item, Offer) else item
    signer = marker if marker is not None else int(body["robot"])
    data = json.dumps(body).encode()
    now = time.time() if t is None else t
    headers = sign_request(key or KEYS[signer], signer, "POST", OFFERS_PATH, data, now)
    return Signed(data, headers)
