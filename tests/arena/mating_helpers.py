"""Signed offers for the mating server tests."""

from __future__ import annotations

import time
from typing import Any

from firmware.mating.envelope import seal
from firmware.mating.offers import Offer
from genome.formats import read_genome
from genome.formats.canonical_json import write_json

ARENA_KEY = "arena-secret"
PAIR = "3-5-0123456789abcdef"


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


def signed(item: Offer, key: str = ARENA_KEY, t: float | None = None) -> dict[str, Any]:
    """The envelope a robot posts."""
    return seal(key, item.to_json(), time.time() if t is None else t)
