"""A robot's credentials: key files, the arena's certificates, signed requests, the keeper."""

from __future__ import annotations

import io
import json
import stat
import subprocess
import sys
import time
from pathlib import Path

import pytest

from firmware.cli import main
from firmware.config import PathsConfig, config_for_body, write_config
from firmware.credentials import (
    Certificate,
    CertificateError,
    CredentialError,
    RequestSignatureError,
    RobotKey,
    generate_key_file,
    issue_certificate,
    load_key_file,
    read_signature,
    sign_request,
    verify_request,
)
from firmware.mating.credentials import CertificateKeeper
from firmware.tracking import TrackingClient
from genome.formats import read_zoo
from tests.credentials import ARENA, ARENA_PUBLIC, certified


def test_a_key_file_is_made_0600_and_never_replaced(tmp_path: Path) -> None:
    path = tmp_path / "etc" / "robot.key"
    key = generate_key_file(path)
    assert stat.S_IMODE(path.stat().st_mode) == 0o600
    assert path.read_text().startswith("-----BEGIN PRIVATE KEY-----")
    assert load_key_file(path).public_hex == key.public_hex
    with pytest.raises(CredentialError, match="a key is there already"):
        generate_key_file(path)
    assert load_key_file(path).public_hex == key.public_hex  # the old key is kept


def test_a_key_file_others_may_read_is_refused(tmp_path: Path) -> None:
    path = tmp_path / "robot.key"
    generate_key_file(path)
    path.chmod(0o644)
    with pytest.raises(CredentialError, match="mode 0644 lets others read"):
        load_key_file(path)
    with pytest.raises(CredentialError, match="no key file"):
        load_key_file(tmp_path / "missing.key")
    junk = tmp_path / "junk.key"
    junk.write_text("not a key")
    junk.chmod(0o600)
    with pytest.raises(CredentialError, match="not a PEM private key"):
        load_key_file(junk)


def test_certificates_check_the_arena_the_time_and_every_field() -> None:
    key, certificate = certified(3)
    now = time.time()
    assert certificate.verify(ARENA_PUBLIC, now) is not None
    again = Certificate.from_json(json.loads(json.dumps(certificate.to_json())))
    assert again == certificate
    with pytest.raises(CertificateError, match="expired"):
        certificate.verify(ARENA_PUBLIC, certificate.not_after + 1.0)
    rogue = RobotKey.generate()
    with pytest.raises(CertificateError, match="not signed by this arena"):
        issue_certificate(rogue, 3, key.public_hex, now + 60).verify(ARENA_PUBLIC, now)
    for field, value in (("marker", 4), ("public_key", rogue.public_hex), ("not_after", now + 9e6)):
        forged = Certificate.from_json({**certificate.to_json(), field: value})
        with pytest.raises(CertificateError, match="not signed by this arena"):
            forged.verify(ARENA_PUBLIC, now)
    with pytest.raises(CertificateError, match=r"cert\.public_key: must be 64"):
        Certificate.from_json({**certificate.to_json(), "public_key": "xy"}, "cert")


def test_a_signed_request_covers_method_target_body_time_nonce_and_marker() -> None:
    key = RobotKey.generate()
    public = key.public
    headers = sign_request(key, 3, "POST", "/api/robots/3/state", b'{"state":"fertile"}', 1e9)
    claim = read_signature(headers)
    assert claim is not None and claim.marker == 3 and claim.t == 1e9
    verify_request(claim, public, "POST", "/api/robots/3/state", b'{"state":"fertile"}')
    for method, target, body in (
        ("GET", "/api/robots/3/state", b'{"state":"fertile"}'),
        ("POST", "/api/robots/4/state", b'{"state":"fertile"}'),
        ("POST", "/api/robots/3/state", b'{"state":"mating"}'),
    ):
        with pytest.raises(RequestSignatureError, match="does not match"):
            verify_request(claim, public, method, target, body)
    for header, value in (("X-Tol-Time", "1000000001.000"), ("X-Tol-Robot", "4")):
        changed = read_signature({**headers, header: value})
        assert changed is not None
        with pytest.raises(RequestSignatureError, match="does not match"):
            verify_request(changed, public, "POST", "/api/robots/3/state", b'{"state":"fertile"}')
    with pytest.raises(RequestSignatureError, match="does not match"):
        verify_request(claim, RobotKey.generate().public, "POST", "/x", b"")
    assert read_signature({}) is None
    with pytest.raises(RequestSignatureError, match="X-Tol-Signature: missing"):
        read_signature({k: v for k, v in headers.items() if k != "X-Tol-Signature"})
    with pytest.raises(RequestSignatureError, match="X-Tol-Time: must be unix seconds"):
        read_signature({**headers, "X-Tol-Time": "inf"})


class _Arena:
    """A tracking client's stand-in: hands out certificates, counts the fetches."""

    def __init__(self, key: RobotKey, valid_s: float) -> None:
        self.key = key
        self.valid_s = valid_s
        self.fetches = 0
        self.up = True
        self.last_error: str | None = None

    def fetch_certificate(self, authority: object) -> Certificate | None:
        self.fetches += 1
        if not self.up:
            self.last_error = "GET /api/robots/3/certificate: connection refused"
            return None
        return issue_certificate(ARENA, 3, self.key.public_hex, time.time() + self.valid_s)


def test_the_keeper_caches_refreshes_and_backs_off() -> None:
    arena = _Arena(RobotKey.generate(), valid_s=7200.0)
    monotonic = [0.0]
    keeper = CertificateKeeper(
        arena,  # type: ignore[arg-type]
        ARENA_PUBLIC,
        clock=lambda: monotonic[0],
    )
    first = keeper()
    assert first is not None and keeper() is first and arena.fetches == 1
    arena.valid_s = 1800.0  # less than an hour left: fetched again at every round
    short = CertificateKeeper(arena, ARENA_PUBLIC, clock=lambda: monotonic[0])  # type: ignore[arg-type]
    short()
    short()
    assert arena.fetches == 3
    arena.up = False
    assert short() is not None  # the arena is down: the certificate it has still holds
    assert short() is not None and arena.fetches == 4  # no new attempt within 10 s
    monotonic[0] = 11.0
    short()
    assert arena.fetches == 5 and "connection refused" in short.last_error
    down = CertificateKeeper(arena, ARENA_PUBLIC, clock=lambda: monotonic[0])  # type: ignore[arg-type]
    assert down() is None


def test_keygen_makes_the_key_once_and_prints_the_registration(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    config = config_for_body(read_zoo("spider9").body, "spider9", 3)
    config = config.replace(paths=PathsConfig(key=tmp_path / "robot.key"))
    write_config(config, tmp_path / "robot.toml")
    assert main(["keygen", "--config", str(tmp_path / "robot.toml")], io.StringIO()) == 0
    out = capsys.readouterr().out
    public = load_key_file(tmp_path / "robot.key").public_hex
    assert "made a new key" in out and f'public_key = "{public}"' in out
    assert "marker = 3" in out and "arena_public_key" in out
    assert main(["keygen", "--config", str(tmp_path / "robot.toml")], io.StringIO()) == 0
    out = capsys.readouterr().out
    assert "already there" in out and public in out  # the same key, not a new one
    (tmp_path / "robot.key").chmod(0o640)
    assert main(["keygen", "--config", str(tmp_path / "robot.toml")], io.StringIO()) == 2
    assert "lets others read" in capsys.readouterr().err


def test_the_arena_prints_the_public_key_robots_pin(tmp_path: Path) -> None:
    command = [sys.executable, "-m", "arena", "keys", "--data", str(tmp_path / "data")]
    first = subprocess.run(command, capture_output=True, text=True, check=True).stdout
    again = subprocess.run(command, capture_output=True, text=True, check=True).stdout
    assert first == again and first.startswith('arena_public_key = "')
    signing = tmp_path / "data" / "arena-signing.key"
    assert stat.S_IMODE(signing.stat().st_mode) == 0o600
    assert load_key_file(signing).public_hex in first


def test_a_client_without_a_key_fetches_no_certificate() -> None:
    client = TrackingClient("http://127.0.0.1:9", 3, None, timeout_s=0.2, retries=0)
    assert client.fetch_certificate(ARENA_PUBLIC) is None
    assert "no robot key" in (client.last_error or "")
