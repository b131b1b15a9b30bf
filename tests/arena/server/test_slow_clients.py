"""Slow and greedy clients on the lab network cannot lock robots out of the real server."""

from __future__ import annotations

import contextlib
import json
import socket
import urllib.request
from pathlib import Path

from arena.app import MAX_BODY_BYTES
from arena.runner import ArenaServer
from tests.arena.server_fixtures import keyed_config
from tests.waiting import SAFETY_TIMEOUT_S

HALF_OPEN = 200  # before: waitress's 100-connection limit locked the API at 110


def _robot_request(port: int) -> int:
    with urllib.request.urlopen(
        f"http://127.0.0.1:{port}/api/robots", timeout=SAFETY_TIMEOUT_S
    ) as response:
        json.load(response)
        return int(response.status)


def test_a_robot_is_answered_past_200_half_open_connections(tmp_path: Path) -> None:
    server = ArenaServer(keyed_config(tmp_path / "data"))
    server.serve_in_thread()
    try:
        with contextlib.ExitStack() as stack:
            for _ in range(HALF_OPEN):
                sock = stack.enter_context(
                    socket.create_connection(("127.0.0.1", server.port), SAFETY_TIMEOUT_S)
                )
                sock.sendall(b"GET /api/robots HTTP/1.1\r\nHost: arena\r\n")  # never finished
            assert _robot_request(server.port) == 200
    finally:
        server.close()


def test_a_body_over_the_limit_is_refused_before_it_is_sent(tmp_path: Path) -> None:
    server = ArenaServer(keyed_config(tmp_path / "data"))
    server.serve_in_thread()
    try:
        with socket.create_connection(("127.0.0.1", server.port), SAFETY_TIMEOUT_S) as sock:
            size = 100 * 1024 * 1024
            assert size > MAX_BODY_BYTES
            sock.sendall(
                b"POST /api/tracking/fixes HTTP/1.1\r\nHost: arena\r\n"
                b"Content-Type: application/json\r\n" + f"Content-Length: {size}\r\n\r\n".encode()
            )  # the headers only: the answer must not wait for 100 MB
            answer = sock.recv(4096)
        assert answer.startswith(b"HTTP/1.1 413"), answer[:80]
    finally:
        server.close()
