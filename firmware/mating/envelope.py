"""Signed handshake messages: the sender's Ed25519 signature and its arena certificate.

Wire form (JSON object): {"v": 2, "t": <sender's wall time, s>, "nonce": <32 hex digits>,
"body": {...}, "cert": {the sender's certificate}, "sig": <128 hex digits>}. The signature
covers `tol-mating-v2\\n` + json.dumps({"body", "nonce", "t"}, sort_keys, no spaces, ASCII).
A receiver checks the certificate with the arena's public key, the signature with the key
the certificate names, and that the body's "from" is the certificate's marker: so a robot's
own secret speaks only for that robot. It refuses messages whose time is more than the
replay window from its clock, and nonces already seen inside the window (ReplayGuard).
"""

from __future__ import annotations

import json
import math
import re
import secrets
from collections import OrderedDict
from dataclasses import dataclass
from typing import Any

from cryptography.hazmat.primitives.asymmetric.ed25519 import Ed25519PublicKey

from firmware.credentials import Certificate, CertificateError, RobotKey
from firmware.credentials.keys import verify_hex

ENVELOPE_VERSION = 2
DOMAIN = b"tol-mating-v2\n"
DEFAULT_REPLAY_WINDOW_S = 30.0
NONCE_RE = re.compile(r"^[0-9a-f]{32}$")
SIG_RE = re.compile(r"^[0-9a-f]{128}$")


class EnvelopeError(ValueError):
    """A message that is not a well-formed envelope (no signature: 'unauthenticated')."""


class SignatureError(EnvelopeError):
    """A well-formed envelope whose certificate or signature does not check out."""


class ReplayError(EnvelopeError):
    """An envelope seen before, or from outside the time window."""


def canonical_bytes(body: Any, t: float, nonce: str) -> bytes:
    """The bytes the signature is computed over."""
    text = json.dumps(
        {"body": body, "nonce": nonce, "t": t},
        sort_keys=True,
        separators=(",", ":"),
        ensure_ascii=True,
        allow_nan=False,
    )
    return DOMAIN + text.encode("ascii")


def seal(
    key: RobotKey,
    certificate: Certificate,
    body: dict[str, Any],
    t: float,
    nonce: str | None = None,
) -> dict[str, Any]:
    """The signed envelope of body at time t (a fresh random nonce unless given)."""
    nonce = secrets.token_hex(16) if nonce is None else nonce
    return {
        "v": ENVELOPE_VERSION,
        "t": t,
        "nonce": nonce,
        "body": body,
        "cert": certificate.to_json(),
        "sig": key.sign_hex(canonical_bytes(body, t, nonce)),
    }


@dataclass(frozen=True)
class Opened:
    """A verified envelope: the body, its time, nonce and the certified sender."""

    body: dict[str, Any]
    t: float
    nonce: str
    sender: int


class EnvelopeOpener:
    """Checks envelopes against one arena's public key; remembers certificates it checked."""

    def __init__(self, authority: Ed25519PublicKey, max_certificates: int = 256) -> None:
        self.authority = authority
        self.max_certificates = max_certificates
        self._checked: OrderedDict[str, tuple[Certificate, Ed25519PublicKey]] = OrderedDict()

    def _sender_key(self, data: Any, now: float) -> tuple[Certificate, Ed25519PublicKey]:
        try:
            certificate = Certificate.from_json(data, "cert")
        except CertificateError as error:
            raise EnvelopeError(str(error)) from None
        found = self._checked.get(certificate.sig)
        if found is not None and found[0] == certificate:
            if now > certificate.not_after:
                raise SignatureError(f"cert: robot {certificate.marker}'s certificate expired")
            return found
        try:
            key = certificate.verify(self.authority, now)
        except CertificateError as error:
            raise SignatureError(str(error)) from None
        self._checked[certificate.sig] = (certificate, key)
        while len(self._checked) > self.max_certificates:
            self._checked.popitem(last=False)
        return certificate, key

    def open(self, data: Any, now: float) -> Opened:
        """Check an envelope's form, certificate and signature (not its freshness: see
        ReplayGuard); now is the receiver's wall time, for the certificate's expiry."""
        if not isinstance(data, dict):
            raise EnvelopeError("not a signed envelope: expected a JSON object")
        missing = [k for k in ("v", "t", "nonce", "body", "cert", "sig") if k not in data]
        if missing:
            raise EnvelopeError(f"not a signed envelope: missing {', '.join(missing)}")
        if data["v"] != ENVELOPE_VERSION:
            raise EnvelopeError(f"v: envelope version {data['v']!r} is not {ENVELOPE_VERSION}")
        t = data["t"]
        if isinstance(t, bool) or not isinstance(t, int | float) or not math.isfinite(t):
            raise EnvelopeError("t: must be a finite number (seconds)")
        nonce, sig, body = data["nonce"], data["sig"], data["body"]
        if not isinstance(nonce, str) or not NONCE_RE.match(nonce):
            raise EnvelopeError("nonce: must be 32 lower-case hex digits")
        if not isinstance(sig, str) or not SIG_RE.match(sig):
            raise EnvelopeError("sig: must be 128 lower-case hex digits")
        if not isinstance(body, dict):
            raise EnvelopeError("body: must be a JSON object")
        certificate, key = self._sender_key(data["cert"], now)
        sender = body.get("from")
        if sender != certificate.marker or isinstance(sender, bool):
            raise SignatureError(
                f"body.from: {sender!r} is not robot {certificate.marker}, whose certificate "
                "signed it"
            )
        try:
            signed = canonical_bytes(body, t, nonce)
        except ValueError as error:  # NaN or infinity inside the body
            raise EnvelopeError(f"body: not canonical JSON ({error})") from None
        if not verify_hex(key, sig, signed):
            raise SignatureError(
                f"sig: not robot {certificate.marker}'s signature (tampered, or another key)"
            )
        return Opened(body, float(t), nonce, certificate.marker)


class ReplayGuard:
    """Refuses stale messages and repeated nonces (nonces are kept for twice the window)."""

    def __init__(
        self, window_s: float = DEFAULT_REPLAY_WINDOW_S, max_nonces: int = 100_000
    ) -> None:
        if window_s <= 0.0:
            raise ValueError(f"replay window {window_s} s must be > 0")
        self.window_s = window_s
        self.max_nonces = max_nonces
        self._seen: OrderedDict[str, float] = OrderedDict()

    def check(self, t: float, nonce: str, now: float) -> None:
        """Raise ReplayError if a message of time t is stale or its nonce was seen; else
        remember the nonce."""
        if abs(now - t) > self.window_s:
            raise ReplayError(
                f"t: {t - now:+.1f} s from the receiver's clock, outside "
                f"+-{self.window_s:g} s (replayed, or a clock is wrong)"
            )
        horizon = now - 2.0 * self.window_s
        while self._seen and (
            next(iter(self._seen.values())) < horizon or len(self._seen) >= self.max_nonces
        ):
            self._seen.popitem(last=False)
        if nonce in self._seen:
            raise ReplayError("nonce: already seen (a replayed or duplicated message)")
        self._seen[nonce] = now


def encode(envelope: dict[str, Any]) -> bytes:
    """An envelope as compact UTF-8 JSON."""
    return json.dumps(envelope, separators=(",", ":"), allow_nan=False).encode("utf-8")


def decode(data: bytes) -> Any:
    """JSON from bytes; EnvelopeError when it is not JSON."""
    try:
        return json.loads(data.decode("utf-8"))
    except (UnicodeDecodeError, ValueError, RecursionError) as error:
        raise EnvelopeError(f"not JSON: {str(error)[:80]}") from None
