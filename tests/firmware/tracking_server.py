"""A small loopback tracking server with the two endpoints the robot uses (for tests)."""

from __future__ import annotations

import json
import threading
import time
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer
from typing import Any

from firmware.credentials import (
    RequestSignatureError,
    RobotKey,
    read_signature,
    verify_request,
)


class FakeTracker:
    """POST /api/tracking/<m>/start, GET /api/tracking/<m>/fitness (arena field names);
    with a robot key, only requests that key signed are answered (others: 401)."""

    def __init__(
        self, key: RobotKey | None = None, speed_m_s: float = 0.02, fail_fitness: int = 0
    ) -> None:
        self.key = key
        self.speed = speed_m_s
        self.fail_fitness = fail_fitness  # answer the first n fitness requests with HTTP 503
        self.starts: dict[str, float] = {}
        self.requests: list[tuple[str, str, str | None]] = []
        tracker = self

        class Handler(BaseHTTPRequestHandler):
            def log_message(self, *args: Any) -> None:
                pass

            def _answer(self, status: int, body: dict[str, Any]) -> None:
                data = json.dumps(body).encode()
                self.send_response(status)
                self.send_header("Content-Type", "application/json")
                self.send_header("Content-Length", str(len(data)))
                self.end_headers()
                self.wfile.write(data)

            def _signer(self, method: str, body: bytes) -> str | None:
                """The marker that signed the request ("" = unsigned, None = bad)."""
                try:
                    claim = read_signature(dict(self.headers.items()))
                    if claim is None:
                        return ""
                    if tracker.key is not None:
                        public = tracker.key.public
                        verify_request(claim, public, method, self.path, body)
                except RequestSignatureError:
                    return None
                return str(claim.marker)

            def _route(self, method: str) -> None:
                length = int(self.headers.get("Content-Length", 0))
                body = self.rfile.read(length) if method == "POST" else b""
                signer = self._signer(method, body)
                tracker.requests.append((method, self.path, signer))
                parts = self.path.strip("/").split("/")
                if len(parts) != 4 or parts[:2] != ["api", "tracking"]:
                    self._answer(404, {"error": "no such endpoint"})
                    return
                if tracker.key is not None and signer != parts[2]:
                    self._answer(401, {"error": "not signed by this robot's key"})
                    return
                marker, action = parts[2], parts[3]
                if method == "POST" and action == "start":
                    tracker.starts[marker] = time.monotonic()
                    self._answer(200, {"marker": int(marker), "started": True})
                elif method == "GET" and action == "fitness":
                    if tracker.fail_fitness > 0:
                        tracker.fail_fitness -= 1
                        self._answer(503, {"error": "busy"})
                        return
                    if marker not in tracker.starts:
                        self._answer(404, {"error": "marker not seen"})
                        return
                    duration = time.monotonic() - tracker.starts[marker]
                    distance = tracker.speed * duration
                    self._answer(
                        200,
                        {"duration": duration, "displacement": distance, "path": 1.5 * distance},
                    )
                else:
                    self._answer(405, {"error": "method not allowed"})

            def do_GET(self) -> None:
                self._route("GET")

            def do_POST(self) -> None:
                self._route("POST")

        self.server = ThreadingHTTPServer(("127.0.0.1", 0), Handler)
        self.url = f"http://127.0.0.1:{self.server.server_address[1]}"
        self._thread = threading.Thread(target=self.server.serve_forever, daemon=True)

    def __enter__(self) -> FakeTracker:
        self._thread.start()
        return self

    def __exit__(self, *exc: object) -> None:
        self.server.shutdown()
        self.server.server_close()
