"""The arena's side of the credentials: config, store, registration, certificates, files."""

from __future__ import annotations

import sqlite3
import stat
import time
from pathlib import Path

import pytest

from arena.app import create_app, service_of
from arena.server.config import ConfigError, ServerConfig, load_config, parse_config
from arena.server.store import DATABASE_NAME, MIGRATIONS
from firmware.credentials import Certificate, RobotKey, load_key_file
from tests.arena.server_fixtures import ADMIN, ROBOT3_KEY, keyed_config, robot_post


@pytest.mark.parametrize(
    ("data", "message"),
    [
        ({"auth": {"arena_key": "s"}}, r"auth\.arena_key: robots no longer share"),
        ({"robots": [{"marker": 3, "key": "k3"}]}, r"robots\[0\]\.key: robots have their own"),
        (
            {"robots": [{"marker": 3, "public_key": "k3"}]},
            r"robots\[0\]\.public_key: expected 64 lower-case hex",
        ),
        (
            {"auth": {"certificate_hours": 0}},
            "auth.certificate_hours: expected a finite number >= 0.01",
        ),
    ],
)
def test_shared_and_malformed_keys_are_refused_by_name(
    data: dict[str, object], message: str
) -> None:
    with pytest.raises(ConfigError, match=message):
        parse_config(data, "arena.toml", Path("."))


def test_an_arena_toml_with_keys_must_be_private(tmp_path: Path) -> None:
    path = tmp_path / "arena.toml"
    path.write_text('[auth]\nadmin_key = "secret"\n')
    path.chmod(0o644)
    with pytest.raises(ConfigError, match=r"mode 0644 lets others read them \(chmod 600"):
        load_config(path)
    path.chmod(0o600)
    assert load_config(path).admin_key == "secret"
    path.write_text(f'[[robots]]\nmarker = 3\npublic_key = "{ROBOT3_KEY.public_hex}"\n')
    path.chmod(0o644)  # public keys only: nothing to hide
    assert load_config(path).robots[0].public_key == ROBOT3_KEY.public_hex


def test_the_store_keeps_public_keys_only_and_drops_the_old_key_hashes(tmp_path: Path) -> None:
    database = sqlite3.connect(tmp_path / DATABASE_NAME)
    for migration in MIGRATIONS[:3]:
        database.executescript(migration)
    database.executescript(
        "INSERT INTO robots (marker, name, key_hash, created_t) VALUES (7, 'old', 'ab12', 0);"
        "PRAGMA user_version = 3;"
    )
    database.close()
    app = create_app(keyed_config(tmp_path))
    client = app.test_client()
    try:
        assert service_of(app).tracker.public_key(7) is None
        seven = RobotKey.generate()
        body = {"public_key": seven.public_hex}
        assert client.put("/api/robots/7", json=body, headers=ADMIN).status_code == 200
        assert robot_post(client, "/api/tracking/7/start", key=seven, marker=7).status_code == 200
    finally:
        service_of(app).close()
    stored = sqlite3.connect(tmp_path / DATABASE_NAME).execute(
        "SELECT marker, key_hash, public_key FROM robots ORDER BY marker"
    )
    rows = {marker: (key_hash, public_key) for marker, key_hash, public_key in stored}
    assert rows[7] == (None, seven.public_hex)  # no secret in arena.sqlite3
    assert rows[3] == (None, ROBOT3_KEY.public_hex)


def test_registration_and_revocation_survive_a_restart(tmp_path: Path) -> None:
    nine = RobotKey.generate()
    first = create_app(keyed_config(tmp_path))
    client = first.test_client()
    body = {"name": "babyA", "public_key": nine.public_hex}
    assert client.put("/api/robots/9", json=body, headers=ADMIN).status_code == 200
    assert client.delete("/api/robots/3/public_key", headers=ADMIN).status_code == 200
    service_of(first).close()
    again = create_app(ServerConfig(data_dir=tmp_path, admin_key="admin-secret"))
    client = again.test_client()
    try:
        assert robot_post(client, "/api/tracking/9/start", key=nine, marker=9).status_code == 200
        assert robot_post(client, "/api/tracking/3/start").status_code == 403  # revoked
        certificate = Certificate.from_json(client.get("/api/robots/9/certificate").get_json())
        authority = service_of(again).authority
        assert certificate.verify(authority.key.public, time.time())
        assert certificate.marker == 9 and certificate.public_key == nine.public_hex
        lifetime = certificate.not_after - time.time()
        assert 23.9 * 3600 < lifetime <= 24 * 3600  # [auth] certificate_hours, default 24
    finally:
        service_of(again).close()


def test_the_signing_and_admin_keys_are_private_files_kept_across_restarts(
    tmp_path: Path,
) -> None:
    first = create_app(ServerConfig(data_dir=tmp_path))
    public = service_of(first).authority.public_hex
    service_of(first).close()
    for name in ("arena-signing.key", "admin-key"):
        assert stat.S_IMODE((tmp_path / name).stat().st_mode) == 0o600, name
    assert load_key_file(tmp_path / "arena-signing.key").public_hex == public
    again = create_app(ServerConfig(data_dir=tmp_path))
    try:
        assert service_of(again).authority.public_hex == public  # robots keep their pin
    finally:
        service_of(again).close()


def test_an_open_arena_serves_unsigned_robots_until_one_registers_a_key(tmp_path: Path) -> None:
    app = create_app(ServerConfig(data_dir=tmp_path, admin_key="admin"))
    client = app.test_client()
    admin = {"X-Arena-Key": "admin"}
    try:
        client.put("/api/robots/4", json={"name": "bench"}, headers=admin)
        assert client.post("/api/tracking/4/start").status_code == 200  # a bench, no keys
        six = RobotKey.generate()
        client.put("/api/robots/6", json={"public_key": six.public_hex}, headers=admin)
        assert client.post("/api/tracking/4/start").status_code == 401  # keyed from now on
        assert robot_post(client, "/api/tracking/6/start", key=six, marker=6).status_code == 200
    finally:
        service_of(app).close()
