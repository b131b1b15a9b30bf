"""Signed messages: an HMAC-SHA256 with the arena key over the canonical body, time and nonce.

Wire form (JSON object): {"v": 1, "t": <sender's wall time, s>, "nonce": <32 hex digits>,
"body": {...}, "mac": <64 hex digits>}. The MAC covers the bytes
`tol-mating-v1\\n` + json.dumps({"body", "nonce", "t"}, sort_keys, no spaces, ASCII), so any
change to the body, the time or the nonce breaks it. A receiver refuses messages whose time is
more than the replay window away from its own clock, and nonces it has already seen inside
that window (ReplayGuard). The same envelope carries the robots' UDP handshake and their
HTTP offers to the mating server.
"""

from __future__ import annotations

import hashlib
import hmac
import json
import math
import re
import secrets
from collections import OrderedDict
from dataclasses import dataclass
from typing import Any

ENVELOPE_VERSION = 1
MAC_DOMAIN = b"tol-mating-v1\n"
DEFAULT_REPLAY_WINDOW_S = 30.0
NONCE_RE = re.compile(r"^[0-9a-f]{32}$")
MAC_RE = re.compile(r"^[0-9a-f]{64}$")


class EnvelopeError(ValueError):
    """A message that is not a well-formed envelope (no signature: 'unauthenticated')."""


class SignatureError(EnvelopeError):
    """A well-formed envelope whose MAC does not match (tampered, or another key)."""


class ReplayError(EnvelopeError):
    """An envelope seen before, or from outside the time window."""


def canonical_bytes(body: Any, t: float, nonce: str) -> bytes:
    """The bytes the MAC is computed over."""
    text = json.dumps(
        {"body": body, "nonce": nonce, "t": t},
        sort_keys=True,
        separators=(",", ":"),
        ensure_ascii=True,
        allow_nan=False,
    )
    return MAC_DOMAIN + text.encode("ascii")


def mac_of(key: str, body: Any, t: float, nonce: str) -> str:
    """HMAC-SHA256 (hex) of a body, time and nonce under key."""
    return hmac.new(
        key.encode("utf-8"), canonical_bytes(body, t, nonce), hashlib.sha256
    ).hexdigest()


def seal(key: str, body: dict[str, Any], t: float, nonce: str | None = None) -> dict[str, Any]:
    """The signed envelope of body at time t (a fresh random nonce unless given)."""
    if not key:
        raise ValueError("seal: an arena key is needed to sign messages")
    nonce = secrets.token_hex(16) if nonce is None else nonce
    return {
        "v": ENVELOPE_VERSION,
        "t": t,
        "nonce": nonce,
        "body": body,
        "mac": mac_of(key, body, t, nonce),
    }


@dataclass(frozen=True)
class Opened:
    """A verified envelope: the body, its time and nonce."""

    body: dict[str, Any]
    t: float
    nonce: str


def open_envelope(key: str, data: Any) -> Opened:
    """Check an envelope's form and MAC (not its freshness: see ReplayGuard)."""
    if not isinstance(data, dict):
        raise EnvelopeError("not a signed envelope: expected a JSON object")
    missing = [k for k in ("v", "t", "nonce", "body", "mac") if k not in data]
    if missing:
        raise EnvelopeError(f"not a signed envelope: missing {', '.join(missing)}")
    if data["v"] != ENVELOPE_VERSION:
        raise EnvelopeError(f"v: envelope version {data['v']!r} is not {ENVELOPE_VERSION}")
    t = data["t"]
    if isinstance(t, bool) or not isinstance(t, int | float) or not math.isfinite(t):
        raise EnvelopeError("t: must be a finite number (seconds)")
    nonce, mac, body = data["nonce"], data["mac"], data["body"]
    if not isinstance(nonce, str) or not NONCE_RE.match(nonce):
        raise EnvelopeError("nonce: must be 32 lower-case hex digits")
    if not isinstance(mac, str) or not MAC_RE.match(mac):
        raise EnvelopeError("mac: must be 64 lower-case hex digits")
    if not isinstance(body, dict):
        raise EnvelopeError("body: must be a JSON object")
    if not key:
        raise SignatureError("no arena key to check the signature with")
    try:
        expected = mac_of(key, body, t, nonce)
    except ValueError as error:  # NaN or infinity inside the body
        raise EnvelopeError(f"body: not canonical JSON ({error})") from None
    if not hmac.compare_digest(mac, expected):
        raise SignatureError("mac: the signature does not match (tampered, or another key)")
    return Opened(body, float(t), nonce)


class ReplayGuard:
    """Refuses stale envelopes and repeated nonces (nonces are kept for twice the window)."""

    def __init__(
        self, window_s: float = DEFAULT_REPLAY_WINDOW_S, max_nonces: int = 100_000
    ) -> None:
        if window_s <= 0.0:
            raise ValueError(f"replay window {window_s} s must be > 0")
        self.window_s = window_s
        self.max_nonces = max_nonces
        self._seen: OrderedDict[str, float] = OrderedDict()

    def check(self, opened: Opened, now: float) -> None:
        """Raise ReplayError if the envelope is stale or its nonce was seen; else remember it."""
        if abs(now - opened.t) > self.window_s:
            raise ReplayError(
                f"t: {opened.t - now:+.1f} s from the receiver's clock, outside "
                f"+-{self.window_s:g} s (replayed, or a clock is wrong)"
            )
        horizon = now - 2.0 * self.window_s
        while self._seen and (
            next(iter(self._seen.values())) < horizon or len(self._seen) >= self.max_nonces
        ):
            self._seen.popitem(last=False)
        if opened.nonce in self._seen:
            raise ReplayError("nonce: already seen (a replayed or duplicated message)")
        self._seen[opened.nonce] = now


def encode(envelope: dict[str, Any]) -> bytes:
    """An envelope as compact UTF-8 JSON."""
    return json.dumps(envelope, separators=(",", ":"), allow_nan=False).encode("utf-8")


def decode(data: bytes) -> Any:
    """JSON from bytes; EnvelopeError when it is not JSON."""
    try:
        return json.loads(data.decode("utf-8"))
    except (UnicodeDecodeError, ValueError, RecursionError) as error:
        raise EnvelopeError(f"not JSON: {str(error)[:80]}") from None
