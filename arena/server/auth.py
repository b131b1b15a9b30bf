"""Who may call what: the operators' keys (admin, tracker) and the robots' signed requests.

The admin and tracker keys are bearer keys in the X-Arena-Key header, for the arena PC's own
programs and the operator (on loopback or a trusted link: docs/security.md). Robots never
send a key: each request is signed with the robot's own Ed25519 key
(firmware.credentials.signed_requests) and checked against the public key the arena
registered for that marker, inside a replay window with a memory of nonces.
"""

from __future__ import annotations

import hmac
import logging
import os
import secrets
import threading
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from pathlib import Path

from firmware.credentials import (
    CredentialError,
    RequestSignatureError,
    SignedRequest,
    public_key_from_hex,
    read_signature,
    verify_request,
)
from firmware.mating.envelope import ReplayError, ReplayGuard

KEY_HEADER = "X-Arena-Key"
ADMIN_KEY_FILE = "admin-key"
REPLAY_WINDOW_S = 30.0

log = logging.getLogger(__name__)


def _same(key: str | None, expected: str | None) -> bool:
    if key is None or expected is None:
        return False
    return hmac.compare_digest(key.encode("utf-8"), expected.encode("utf-8"))


@dataclass(frozen=True)
class Keys:
    """The admin key and the tracker key (robots' public keys live per robot)."""

    admin: str
    tracker: str | None = None

    def is_admin(self, key: str | None) -> bool:
        """Whether key is the admin key."""
        return _same(key, self.admin)

    def may_push_fixes(self, key: str | None) -> bool:
        """Whether key may push fixes: the admin or the tracker key."""
        return self.is_admin(key) or _same(key, self.tracker)


class DeniedError(Exception):
    """A request that may not do what it asks: status 401 (no credentials) or 403."""

    def __init__(self, status: int, message: str) -> None:
        super().__init__(message)
        self.status = status
        self.message = message


class RequestVerifier:
    """Checks robots' signed requests; one nonce memory for the whole server (thread-safe)."""

    def __init__(self, window_s: float = REPLAY_WINDOW_S) -> None:
        self._guard = ReplayGuard(window_s)
        self._lock = threading.Lock()

    def signer(
        self,
        headers: Mapping[str, str],
        public_key_of: Callable[[int], str | None],
        method: str,
        target: str,
        body: bytes,
        now: float,
    ) -> int | None:
        """The marker whose key signed this request; None when it carries no signature.

        public_key_of gives a marker's registered key (None: none); DeniedError (401/403) when the
        signature is malformed, by an unknown or unregistered robot, wrong, stale or replayed.
        """
        try:
            claim = read_signature(headers)
        except RequestSignatureError as error:
            raise DeniedError(401, str(error)) from None
        if claim is None:
            return None
        key_text = public_key_of(claim.marker)
        if key_text is None:
            raise DeniedError(
                403, f"robot {claim.marker} has no public key registered with this arena"
            )
        self._check(claim, key_text, method, target, body, now)
        return claim.marker

    def _check(
        self, claim: SignedRequest, key_text: str, method: str, target: str, body: bytes, now: float
    ) -> None:
        try:
            verify_request(claim, public_key_from_hex(key_text), method, target, body)
        except (RequestSignatureError, CredentialError) as error:
            raise DeniedError(403, str(error)) from None
        try:
            with self._lock:
                self._guard.check(claim.t, claim.nonce, now)
        except ReplayError as error:
            raise DeniedError(403, f"replay refused: {error}") from None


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
