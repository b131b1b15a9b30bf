"""The arena's signing key: it certifies registered robots' public keys for their peers.

The key lives in DATA/arena-signing.key (Ed25519 PEM, mode 0600, made on first start), not
in arena.sqlite3, which holds only public keys. Robots pin its public key (robot.toml
`arena_public_key`; `tol-arena keys` prints it).
"""

from __future__ import annotations

import logging
from pathlib import Path

from firmware.credentials import (
    Certificate,
    RobotKey,
    generate_key_file,
    issue_certificate,
    load_key_file,
)

SIGNING_KEY_FILE = "arena-signing.key"

log = logging.getLogger(__name__)


class ArenaAuthority:
    """Issues certificates (marker -> public key, for certificate_hours) with the arena's key."""

    def __init__(self, key: RobotKey, certificate_hours: float) -> None:
        self.key = key
        self.lifetime_s = certificate_hours * 3600.0

    @classmethod
    def in_folder(cls, data_dir: Path, certificate_hours: float) -> ArenaAuthority:
        """The authority of DATA/arena-signing.key, made there on first use."""
        path = data_dir / SIGNING_KEY_FILE
        if path.exists():
            return cls(load_key_file(path), certificate_hours)
        key = generate_key_file(path)
        log.info("made the arena's signing key %s (public key %s)", path, key.public_hex)
        return cls(key, certificate_hours)

    @property
    def public_hex(self) -> str:
        """The public key robots pin."""
        return self.key.public_hex

    def certify(self, marker: int, public_key: str, now: float) -> Certificate:
        """A certificate of marker's key valid from now for the configured lifetime."""
        return issue_certificate(self.key, marker, public_key, now + self.lifetime_s)
