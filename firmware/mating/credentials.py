"""What the mating agent signs with: the robot's key, the arena's public key, a certificate.

The certificate comes from the arena (GET /api/robots/<marker>/certificate), is checked
against the pinned arena key, kept, and fetched again an hour before it expires.
"""

from __future__ import annotations

import math
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass

from cryptography.hazmat.primitives.asymmetric.ed25519 import Ed25519PublicKey

from firmware.credentials import Certificate, RobotKey, public_key_from_hex
from firmware.tracking import TrackingClient

REFRESH_BEFORE_S = 3600.0
RETRY_AFTER_S = 10.0  # after a failed fetch: rounds start at every tick while fertile


@dataclass(frozen=True)
class MatingCredentials:
    """The robot's key, the arena's key its peers are certified by, and its certificate."""

    key: RobotKey
    authority: Ed25519PublicKey
    certificate: Callable[[], Certificate | None]
    why_none: Callable[[], str] = lambda: "no certificate"


class CertificateKeeper:
    """The robot's certificate, fetched when missing or about to expire (at most once per
    retry_after_s after a failure); thread-safe."""

    def __init__(
        self,
        client: TrackingClient,
        authority: Ed25519PublicKey,
        wall_clock: Callable[[], float] = time.time,
        refresh_before_s: float = REFRESH_BEFORE_S,
        retry_after_s: float = RETRY_AFTER_S,
        clock: Callable[[], float] = time.monotonic,
    ) -> None:
        self.client = client
        self.authority = authority
        self._wall = wall_clock
        self.refresh_before_s = refresh_before_s
        self.retry_after_s = retry_after_s
        self._clock = clock
        self._failed_at = -math.inf
        self._certificate: Certificate | None = None
        self._lock = threading.Lock()
        self.last_error = ""

    def __call__(self) -> Certificate | None:
        """A certificate valid now (None, with last_error, when the arena gave none)."""
        with self._lock:
            now = self._wall()
            held = self._certificate
            if held is not None and held.not_after - now > self.refresh_before_s:
                return held
            usable = held if held is not None and held.not_after > now else None
            if self._clock() - self._failed_at < self.retry_after_s:
                return usable
            fresh = self.client.fetch_certificate(self.authority)
            if fresh is not None:
                self._certificate = fresh
                return fresh
            self._failed_at = self._clock()
            self.last_error = self.client.last_error or "the arena gave no certificate"
            return usable


def fetched_credentials(
    client: TrackingClient,
    key: RobotKey,
    arena_public_key: str,
    clock: Callable[[], float] = time.monotonic,
) -> MatingCredentials:
    """The robot's key, the pinned arena key (robot.toml's arena_public_key), and a
    certificate fetched through `client` by a CertificateKeeper (its retry wait on `clock`)."""
    authority = public_key_from_hex(arena_public_key, "arena_public_key")
    keeper = CertificateKeeper(client, authority, clock=clock)
    return MatingCredentials(key, authority, keeper, lambda: keeper.last_error)
