"""The 2016 binary TCP protocol: START, FITNESS, POSITION and malformed requests."""

from __future__ import annotations

import contextlib
import socket
import struct
import time
from collections.abc import Iterator
from dataclasses import replace
from pathlib import Path

import pytest

from arena.server import legacy_tcp
from arena.server.config import ConfigError, ServerConfig, parse_config
from arena.server.legacy_tcp import LegacyProtocol, LegacyTcpServer
from arena.server.tracker import Tracker
from arena.server.trails import TrailParams
from arena.vision.pose_filter import Fix
from tests.waiting import SAFETY_TIMEOUT_S, wait_until


def make_server(units: str = "metres") -> tuple[LegacyTcpServer, Tracker]:
    config = replace(ServerConfig(), trail=TrailParams(smoothing_s=0.0, deadband_m=0.0))
    tracker = Tracker(config, None)
    server = LegacyTcpServer(("127.0.0.1", 0), LegacyProtocol(tracker, config.arena, units))
    server.start()
    return server, tracker


@pytest.fixture
def served() -> Iterator[tuple[LegacyTcpServer, Tracker]]:
    server, tracker = make_server()
    yield server, tracker
    server.stop()


def connect(server: LegacyTcpServer) -> socket.socket:
    return socket.create_connection(("127.0.0.1", server.port), timeout=SAFETY_TIMEOUT_S)


def ask(sock: socket.socket, *fields: int, reply: str) -> tuple[float | int, ...]:
    sock.sendall(struct.pack(f"!{len(fields)}i", *fields))
    size = struct.calcsize(reply)
    data = b""
    while len(data) < size:
        chunk = sock.recv(size - len(data))
        assert chunk, "server closed the connection"
        data += chunk
    return struct.unpack(reply, data)


def test_start_fitness_position_on_one_connection(served: tuple[LegacyTcpServer, Tracker]) -> None:
    server, tracker = served
    with connect(server) as sock:
        assert ask(sock, 1, 4, reply="!i") == (1,)  # unknown robot
        assert ask(sock, 3, 4, reply="!ffi") == (0.0, 0.0, 1)
        tracker.ingest([Fix(4, 1.0, 0.5, 0.0, 0.0)])
        assert ask(sock, 1, 4, reply="!i") == (0,)
        tracker.ingest([Fix(4, 1.3, 0.5, 0.0, 1.0), Fix(4, 1.3, 0.9, 0.0, 2.0)])
        displacement, err = ask(sock, 2, 4, 1, reply="!fi")
        assert err == 0 and displacement == pytest.approx(0.5)
        path, err = ask(sock, 2, 4, 2, reply="!fi")
        assert err == 0 and path == pytest.approx(0.7)
        assert ask(sock, 2, 4, 7, reply="!fi") == (0.0, 3)  # no such fitness type
        x, y, err = ask(sock, 3, 4, reply="!ffi")
        assert err == 0 and (x, y) == pytest.approx((1.3, 0.9))
        assert ask(sock, 1, 4, reply="!i") == (0,)
        assert ask(sock, 2, 4, 2, reply="!fi") == (0.0, 0)  # the window restarted


def test_a_known_robot_without_a_fix_answers_err_2(served: tuple[LegacyTcpServer, Tracker]) -> None:
    server, tracker = served
    tracker.register(8, "babyB", None)
    with connect(server) as sock:
        assert ask(sock, 3, 8, reply="!ffi") == (0.0, 0.0, 2)
        assert ask(sock, 2, 8, 1, reply="!fi") == (0.0, 0)


@pytest.mark.parametrize(
    "request_bytes",
    [struct.pack("!ii", 9, 4), struct.pack("!i", -1), b"\x00\x00", struct.pack("!ii", 2, 4)],
)
def test_malformed_requests_close_the_connection_and_the_server_lives_on(
    served: tuple[LegacyTcpServer, Tracker], request_bytes: bytes
) -> None:
    server, tracker = served
    tracker.ingest([Fix(4, 1.0, 0.5, 0.0, 0.0)])
    with connect(server) as sock:
        sock.sendall(request_bytes)
        # The server may already have closed on a bad command word: then shutdown fails.
        with contextlib.suppress(OSError):
            sock.shutdown(socket.SHUT_WR)
        try:
            answer = sock.recv(16)
        except ConnectionResetError:
            answer = b""
        assert answer == b""
    with connect(server) as sock:
        assert ask(sock, 3, 4, reply="!ffi") == (1.0, 0.5, 0)


def test_normalised_units_divide_by_the_arena_size() -> None:
    server, tracker = make_server("normalised")
    try:
        tracker.ingest([Fix(4, 1.5, 1.1, 0.0, 0.0)])
        tracker.start(4)
        tracker.ingest([Fix(4, 2.1, 1.1, 0.0, 1.0)])
        with connect(server) as sock:
            x, y, err = ask(sock, 3, 4, reply="!ffi")
            assert err == 0 and (x, y) == pytest.approx((2.1 / 3.0, 0.5))
            displacement, err = ask(sock, 2, 4, 1, reply="!fi")
            assert displacement == pytest.approx(0.6 / 3.0)
    finally:
        server.stop()


def test_the_2016_protocol_is_off_unless_asked_for(tmp_path: Path) -> None:
    assert ServerConfig().legacy_port is None
    assert parse_config({}, "arena.toml", tmp_path).legacy_port is None
    asked = parse_config({"server": {"legacy_tcp_port": 7890}}, "arena.toml", tmp_path)
    assert asked.legacy_port == 7890


def test_a_keyed_arena_answers_only_its_legacy_robots(tmp_path: Path) -> None:
    data = {
        "auth": {"tracker_key": "secret"},
        "robots": [{"marker": 4, "legacy": True}, {"marker": 5, "public_key": "ab" * 32}],
    }
    config = parse_config(data, "arena.toml", tmp_path)
    assert config.legacy_markers() == frozenset({4})
    assert ServerConfig().legacy_markers() is None  # no keys: every robot, as in 2016
    with pytest.raises(ConfigError, match=r"robots\[0\]\.legacy: expected true or false"):
        parse_config({"robots": [{"marker": 4, "legacy": "yes"}]}, "arena.toml", tmp_path)
    tracker = Tracker(replace(config, trail=TrailParams(smoothing_s=0.0, deadband_m=0.0)), None)
    server = LegacyTcpServer(
        ("127.0.0.1", 0), LegacyProtocol(tracker, config.arena, "metres", config.legacy_markers())
    )
    server.start()
    try:
        tracker.ingest([Fix(4, 1.0, 0.5, 0.0, 0.0), Fix(5, 2.0, 0.5, 0.0, 0.0)])
        with connect(server) as sock:
            assert ask(sock, 1, 4, reply="!i") == (0,)  # the legacy robot
            assert ask(sock, 1, 5, reply="!i") == (1,)  # a keyed robot: unknown here
            assert ask(sock, 3, 5, reply="!ffi") == (0.0, 0.0, 1)
            assert ask(sock, 2, 5, 1, reply="!fi") == (0.0, 1)
    finally:
        server.stop()


def _closed(sock: socket.socket) -> bool:
    try:
        return sock.recv(1) == b""
    except ConnectionResetError:
        return True


def test_a_trickling_client_is_cut_off(
    served: tuple[LegacyTcpServer, Tracker], monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setattr(legacy_tcp, "REQUEST_TIMEOUT_S", 0.2)
    server, _ = served
    with connect(server) as sock:
        # A START a byte every 0.5 s: before, each byte renewed a 60 s timeout and the request
        # was answered; now the request must be whole 0.2 s after its first byte.
        try:
            for byte in struct.pack("!ii", 1, 4):
                sock.sendall(bytes([byte]))
                time.sleep(0.5)
        except (BrokenPipeError, ConnectionResetError):
            pass  # the server hung up mid-request: what this test wants
        assert _closed(sock)


def test_connections_beyond_the_limit_are_closed_at_once(
    served: tuple[LegacyTcpServer, Tracker],
) -> None:
    server, _ = served
    with contextlib.ExitStack() as stack:
        held = [stack.enter_context(connect(server)) for _ in range(legacy_tcp.MAX_CONNECTIONS)]
        for sock in held:
            assert ask(sock, 3, 4, reply="!ffi") == (0.0, 0.0, 1)  # each holds a slot now
        with connect(server) as extra:
            assert _closed(extra)
        held[0].close()

        def served_again() -> bool:
            with connect(server) as sock:
                try:
                    return ask(sock, 3, 4, reply="!ffi") == (0.0, 0.0, 1)
                except (AssertionError, ConnectionResetError):
                    return False

        wait_until(served_again, "a free slot after one connection closed")
