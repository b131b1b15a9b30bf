"""Ed25519 key pairs in files: made with mode 0600, refused when others may read them.

A private key file is PKCS#8 PEM (`openssl pkey -in robot.key -pubout` reads it). Public
keys travel as 64 lower-case hex digits (the raw 32 bytes).
"""

from __future__ import annotations

import os
import re
import stat
from dataclasses import dataclass
from pathlib import Path

from cryptography.exceptions import InvalidSignature
from cryptography.hazmat.primitives import serialization
from cryptography.hazmat.primitives.asymmetric.ed25519 import Ed25519PrivateKey, Ed25519PublicKey

PUBLIC_KEY_RE = re.compile(r"[0-9a-f]{64}")
SIGNATURE_RE = re.compile(r"[0-9a-f]{128}")


class CredentialError(ValueError):
    """A key file or key that cannot be used; the message names it."""


def public_key_from_hex(text: object, where: str = "public key") -> Ed25519PublicKey:
    """An Ed25519 public key from 64 hex digits; CredentialError naming `where`."""
    if not isinstance(text, str) or PUBLIC_KEY_RE.fullmatch(text) is None:
        raise CredentialError(f"{where}: must be 64 lower-case hex digits (an Ed25519 key)")
    return Ed25519PublicKey.from_public_bytes(bytes.fromhex(text))


def public_hex(key: Ed25519PublicKey) -> str:
    """64 hex digits of a public key."""
    raw = key.public_bytes(serialization.Encoding.Raw, serialization.PublicFormat.Raw)
    return raw.hex()


def verify_hex(key: Ed25519PublicKey, signature: str, data: bytes) -> bool:
    """Whether signature (128 hex digits) is key's signature of data."""
    if SIGNATURE_RE.fullmatch(signature) is None:
        return False
    try:
        key.verify(bytes.fromhex(signature), data)
    except InvalidSignature:
        return False
    return True


@dataclass(frozen=True)
class RobotKey:
    """A private key and the name of the file it came from (for messages)."""

    private: Ed25519PrivateKey
    source: str = "<memory>"

    @classmethod
    def generate(cls) -> RobotKey:
        """A fresh key in memory (tests, the twin's robots before their files are written)."""
        return cls(Ed25519PrivateKey.generate())

    @property
    def public(self) -> Ed25519PublicKey:
        """The public half (what checks this key's signatures)."""
        return self.private.public_key()

    @property
    def public_hex(self) -> str:
        """The public key as 64 hex digits (what the arena registers)."""
        return public_hex(self.public)

    def sign_hex(self, data: bytes) -> str:
        """The signature of data, 128 hex digits."""
        return self.private.sign(data).hex()


def _pem(key: Ed25519PrivateKey) -> bytes:
    return key.private_bytes(
        serialization.Encoding.PEM,
        serialization.PrivateFormat.PKCS8,
        serialization.NoEncryption(),
    )


def generate_key_file(path: Path, overwrite: bool = False) -> RobotKey:
    """Make a new key pair in path, mode 0600 from its creation; refuses to replace a key."""
    key = RobotKey(Ed25519PrivateKey.generate(), str(path))
    path.parent.mkdir(parents=True, exist_ok=True)
    flags = os.O_WRONLY | os.O_CREAT | (os.O_TRUNC if overwrite else os.O_EXCL)
    try:
        fd = os.open(path, flags, 0o600)
    except FileExistsError:
        raise CredentialError(
            f"{path}: a key is there already (the arena knows its public key; remove the "
            "file first to make a new one, then register the new key)"
        ) from None
    with os.fdopen(fd, "wb") as handle:
        os.fchmod(handle.fileno(), 0o600)
        handle.write(_pem(key.private))
    return key


def load_key_file(path: Path) -> RobotKey:
    """The private key in path; CredentialError when missing, readable by others or not a key."""
    try:
        mode = path.stat().st_mode
        data = path.read_bytes()
    except FileNotFoundError:
        raise CredentialError(
            f"{path}: no key file (make one with `tol-firmware keygen`)"
        ) from None
    except OSError as error:
        raise CredentialError(f"{path}: cannot read the key file: {error.strerror}") from None
    if mode & (stat.S_IRWXG | stat.S_IRWXO):
        raise CredentialError(
            f"{path}: mode {stat.S_IMODE(mode):04o} lets others read the robot's private key "
            f"(chmod 600 {path})"
        )
    try:
        private = serialization.load_pem_private_key(data, password=None)
    except (ValueError, TypeError) as error:
        raise CredentialError(f"{path}: not a PEM private key ({error})") from None
    if not isinstance(private, Ed25519PrivateKey):
        raise CredentialError(f"{path}: not an Ed25519 key")
    return RobotKey(private, str(path))


def load_key_if_present(path: Path) -> RobotKey | None:
    """The key in path, None when there is no file (CredentialError when it is unusable)."""
    if not path.exists():
        return None
    return load_key_file(path)
