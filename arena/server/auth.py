"""Keys: who may call what. Keys travel in the X-Arena-Key header; only hashes are stored."""

from __future__ import annotations

import hashlib
import hmac
import logging
import os
import secrets
from dataclasses import dataclass
from pathlib import Path

KEY_HEADER = "X-Arena-Key"
ADMIN_KEY_FILE = "admin-key"

log = logging.getLogger(__name__)


def hash_key(key: str) -> str:
    """The stored form of a key (SHA-256, hex)."""
    return hashlib.sha256(key.encode("utf-8")).hexdigest()


def _same(key: str | None, expected: str | None) -> bool:
    if key is None or expected is None:
        return False
    return hmac.compare_digest(key.encode("utf-8"), expected.encode("utf-8"))


@dataclass(frozen=True)
class Keys:
    """The admin key, the tracker key and the shared arena key (robots' keys live per robot)."""

    admin: str
    tracker: str | None = None
    arena: str | None = None

    def is_admin(self, key: str | None) -> bool:
        """Whether key is the admin key."""
        return _same(key, self.admin)

    def may_push_fixes(self, key: str | None) -> bool:
        """Whether key may push fixes: the admin or the tracker key."""
        return self.is_admin(key) or _same(key, self.tracker)

    def may_act_for(self, key: str | None, robot_key_hash: str | None) -> bool:
        """Whether key may act for a robot: admin, the arena key, or the robot's own key.

        A robot without its own key is open when no arena key is configured, as the 2016
        robots were (they had no keys at all).
        """
        if self.is_admin(key) or _same(key, self.arena):
            return True
        if robot_key_hash is not None:
            return key is not None and hmac.compare_digest(hash_key(key), robot_key_hash)
        return self.arena is None


def load_or_create_admin_key(configured: str | None, data_dir: Path) -> str:
    """The configured admin key, or the one kept in DATA/admin-key (created on first start)."""
    if configured is not None:
        return configured
    path = data_dir / ADMIN_KEY_FILE
    if path.exists():
        key = path.read_text(encoding="utf-8").strip()
        if key:
            return key
    key = secrets.token_urlsafe(24)
    data_dir.mkdir(parents=True, exist_ok=True)
    fd = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o600)
    with os.fdopen(fd, "w", encoding="utf-8") as handle:
        handle.write(key + "\n")
    log.info("no admin key configured: created one in %s", path)
    return key
