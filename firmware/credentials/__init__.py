"""A robot's credentials: its Ed25519 key pair, the arena's certificate, signed requests.

Every robot has its own key pair, made on the robot (`tol-firmware keygen`) or where its SD
card is prepared; the private key never leaves the robot's key file (mode 0600). The arena
knows only public keys. It signs a certificate for each registered robot (marker id ->
public key, until a time), which robots carry in their mating messages, so a peer checks
another robot's messages with the arena's public key alone. See docs/security.md.
"""

from firmware.credentials.certificate import Certificate, CertificateError, issue_certificate
from firmware.credentials.keys import (
    CredentialError,
    RobotKey,
    generate_key_file,
    load_key_file,
    load_key_if_present,
    public_key_from_hex,
)
from firmware.credentials.signed_requests import (
    NONCE_HEADER,
    ROBOT_HEADER,
    SIGNATURE_HEADER,
    TIME_HEADER,
    RequestSignatureError,
    SignedRequest,
    read_signature,
    sign_request,
    verify_request,
)

__all__ = [
    "NONCE_HEADER",
    "ROBOT_HEADER",
    "SIGNATURE_HEADER",
    "TIME_HEADER",
    "Certificate",
    "CertificateError",
    "CredentialError",
    "RequestSignatureError",
    "RobotKey",
    "SignedRequest",
    "generate_key_file",
    "issue_certificate",
    "load_key_file",
    "load_key_if_present",
    "public_key_from_hex",
    "read_signature",
    "sign_request",
    "verify_request",
]
