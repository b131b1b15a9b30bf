"""The arena's certificate of a robot: "marker M's public key is K until time T", signed.

Wire form (JSON object): {"v": 1, "marker": M, "public_key": <64 hex>, "not_after": <unix
s>, "sig": <128 hex>}. The arena's Ed25519 signature covers `tol-certificate-v1\\n` + the
canonical JSON of {"marker", "not_after", "public_key"}. Robots pin the arena's public key
(robot.toml `arena_public_key`), so a certificate needs no trust in the network it came over.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from typing import Any

from cryptography.hazmat.primitives.asymmetric.ed25519 import Ed25519PublicKey

from firmware.credentials.keys import (
    SIGNATURE_RE,
    CredentialError,
    RobotKey,
    public_key_from_hex,
    verify_hex,
)

CERTIFICATE_VERSION = 1
DOMAIN = b"tol-certificate-v1\n"
MAX_MARKER = 1023


class CertificateError(CredentialError):
    """A certificate that is malformed, not the arena's, expired or not this robot's."""


def _signed_bytes(marker: int, public_key: str, not_after: float) -> bytes:
    text = json.dumps(
        {"marker": marker, "not_after": not_after, "public_key": public_key},
        sort_keys=True,
        separators=(",", ":"),
    )
    return DOMAIN + text.encode("ascii")


@dataclass(frozen=True)
class Certificate:
    """A robot's certificate as signed by an arena."""

    marker: int
    public_key: str
    not_after: float
    sig: str

    def to_json(self) -> dict[str, Any]:
        """The wire form."""
        return {
            "v": CERTIFICATE_VERSION,
            "marker": self.marker,
            "public_key": self.public_key,
            "not_after": self.not_after,
            "sig": self.sig,
        }

    @classmethod
    def from_json(cls, data: Any, where: str = "certificate") -> Certificate:
        """Read the wire form (not its signature: see verify); CertificateError naming where."""
        if not isinstance(data, dict):
            raise CertificateError(f"{where}: expected a JSON object")
        if data.get("v") != CERTIFICATE_VERSION:
            raise CertificateError(f"{where}.v: must be {CERTIFICATE_VERSION}")
        marker, not_after, sig = data.get("marker"), data.get("not_after"), data.get("sig")
        if isinstance(marker, bool) or not isinstance(marker, int) or not 0 <= marker <= MAX_MARKER:
            raise CertificateError(f"{where}.marker: must be a marker id 0..{MAX_MARKER}")
        if (
            isinstance(not_after, bool)
            or not isinstance(not_after, int | float)
            or not math.isfinite(not_after)
        ):
            raise CertificateError(f"{where}.not_after: must be a time (unix seconds)")
        if not isinstance(sig, str) or SIGNATURE_RE.fullmatch(sig) is None:
            raise CertificateError(f"{where}.sig: must be 128 lower-case hex digits")
        public_key = data.get("public_key")
        try:
            public_key_from_hex(public_key, f"{where}.public_key")
        except CredentialError as error:
            raise CertificateError(str(error)) from None
        assert isinstance(public_key, str)
        return cls(marker, public_key, float(not_after), sig)

    def verify(self, authority: Ed25519PublicKey, now: float) -> Ed25519PublicKey:
        """The robot's public key once the arena's signature and the time check out."""
        data = _signed_bytes(self.marker, self.public_key, self.not_after)
        if not verify_hex(authority, self.sig, data):
            raise CertificateError(
                f"certificate of robot {self.marker}: not signed by this arena's key"
            )
        if now > self.not_after:
            raise CertificateError(
                f"certificate of robot {self.marker}: expired {now - self.not_after:.0f} s ago"
            )
        return public_key_from_hex(self.public_key)


def issue_certificate(
    authority: RobotKey, marker: int, public_key: str, not_after: float
) -> Certificate:
    """The arena's signed statement that marker's key is public_key until not_after."""
    public_key_from_hex(public_key)
    sig = authority.sign_hex(_signed_bytes(marker, public_key, not_after))
    return Certificate(marker, public_key, float(not_after), sig)
