"""Test credentials: an arena's signing key and certified robot keys (made in memory)."""

from __future__ import annotations

import time

from cryptography.hazmat.primitives.asymmetric.ed25519 import Ed25519PublicKey

from firmware.credentials import Certificate, RobotKey, issue_certificate

ARENA = RobotKey.generate()  # the test arena's signing key
ARENA_PUBLIC: Ed25519PublicKey = ARENA.public


def certified(
    marker: int, authority: RobotKey = ARENA, valid_s: float = 3600.0
) -> tuple[RobotKey, Certificate]:
    """A fresh robot key and the arena's certificate of it."""
    key = RobotKey.generate()
    return key, issue_certificate(authority, marker, key.public_hex, time.time() + valid_s)
