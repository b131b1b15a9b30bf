"""Signed HTTP requests: a robot's Ed25519 signature over what the request does.

Headers: X-Tol-Robot (the marker id), X-Tol-Time (the sender's unix time, as sent),
X-Tol-Nonce (32 hex digits, fresh per request) and X-Tol-Signature (128 hex digits) over

    tol-request-v1\\n METHOD\\n PATH?QUERY\\n SHA-256(body) hex\\n TIME\\n NONCE\\n MARKER

so a captured request cannot be altered, sent for another robot, or (with the server's
nonce memory over its replay window) sent again. The key itself never travels.
"""

from __future__ import annotations

import hashlib
import math
import re
import secrets
from collections.abc import Mapping
from dataclasses import dataclass

from cryptography.hazmat.primitives.asymmetric.ed25519 import Ed25519PublicKey

from firmware.credentials.keys import RobotKey, verify_hex

DOMAIN = "tol-request-v1"
ROBOT_HEADER = "X-Tol-Robot"
TIME_HEADER = "X-Tol-Time"
NONCE_HEADER = "X-Tol-Nonce"
SIGNATURE_HEADER = "X-Tol-Signature"
NONCE_RE = re.compile(r"[0-9a-f]{32}")
MARKER_RE = re.compile(r"[0-9]{1,4}")
TIME_RE = re.compile(r"[0-9]{1,12}(\.[0-9]{1,9})?")


class RequestSignatureError(ValueError):
    """Signature headers that are missing, malformed or do not verify; names the header."""


def signed_text(method: str, target: str, body: bytes, t: str, nonce: str, marker: int) -> bytes:
    """The bytes a request's signature covers."""
    digest = hashlib.sha256(body).hexdigest()
    return "\n".join((DOMAIN, method.upper(), target, digest, t, nonce, str(marker))).encode(
        "utf-8"
    )


def sign_request(
    key: RobotKey, marker: int, method: str, target: str, body: bytes, now: float
) -> dict[str, str]:
    """The four headers that sign a request to target (its path and query) at time now."""
    t = f"{now:.3f}"
    nonce = secrets.token_hex(16)
    return {
        ROBOT_HEADER: str(marker),
        TIME_HEADER: t,
        NONCE_HEADER: nonce,
        SIGNATURE_HEADER: key.sign_hex(signed_text(method, target, body, t, nonce, marker)),
    }


@dataclass(frozen=True)
class SignedRequest:
    """What a request's signature headers claim, before it is verified."""

    marker: int
    t: float
    t_text: str
    nonce: str
    signature: str


def read_signature(headers: Mapping[str, str]) -> SignedRequest | None:
    """The signature headers of a request; None when it carries none."""
    values = {h: headers.get(h) for h in (ROBOT_HEADER, TIME_HEADER, NONCE_HEADER)}
    signature = headers.get(SIGNATURE_HEADER)
    if signature is None and all(v is None for v in values.values()):
        return None
    for header, value in (*values.items(), (SIGNATURE_HEADER, signature)):
        if value is None:
            raise RequestSignatureError(f"{header}: missing from a signed request")
    marker, t, nonce = values[ROBOT_HEADER], values[TIME_HEADER], values[NONCE_HEADER]
    assert marker is not None and t is not None and nonce is not None and signature is not None
    if MARKER_RE.fullmatch(marker) is None:
        raise RequestSignatureError(f"{ROBOT_HEADER}: must be a marker id (decimal digits)")
    if TIME_RE.fullmatch(t) is None or not math.isfinite(float(t)):
        raise RequestSignatureError(f"{TIME_HEADER}: must be unix seconds (digits[.digits])")
    if NONCE_RE.fullmatch(nonce) is None:
        raise RequestSignatureError(f"{NONCE_HEADER}: must be 32 lower-case hex digits")
    if len(signature) != 128:
        raise RequestSignatureError(f"{SIGNATURE_HEADER}: must be 128 lower-case hex digits")
    return SignedRequest(int(marker), float(t), t, nonce, signature)


def verify_request(
    claim: SignedRequest, key: Ed25519PublicKey, method: str, target: str, body: bytes
) -> None:
    """Raise RequestSignatureError unless the claim is key's signature of this request."""
    data = signed_text(method, target, body, claim.t_text, claim.nonce, claim.marker)
    if not verify_hex(key, claim.signature, data):
        raise RequestSignatureError(
            f"{SIGNATURE_HEADER}: does not match robot {claim.marker}'s key for "
            f"{method.upper()} {target} (altered, or signed with another key)"
        )
