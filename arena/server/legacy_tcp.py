"""The 2016 binary tracking protocol (FACTS §7), served from the same tracker.

Every field is a 4-byte big-endian value. Requests: `1 id` START -> `err`;
`2 id type` FITNESS (1 displacement, 2 path) -> `float value, err`;
`3 id` POSITION -> `float x, float y, err`. err: 0 ok, 1 unknown robot, 2 no fix yet,
3 unknown fitness type. A connection may carry any number of requests; an unknown command
or a request cut short closes it. Units: metres by default; "normalised" answers positions
as x / size_x, y / size_y and distances divided by the arena's longer side.

The protocol has no keys. While the arena has keys it answers only for the robots
configured as legacy (others are "unknown robot"). Its resources are bounded: a listen
backlog of LISTEN_BACKLOG, at most MAX_CONNECTIONS served at once (more are closed at
once), IDLE_TIMEOUT_S between requests and REQUEST_TIMEOUT_S for a request's own bytes, so
a client trickling a byte at a time cannot hold a connection.
"""

from __future__ import annotations

import logging
import math
import socket
import socketserver
import struct
import threading
import time

from arena.server.config import ArenaGeometry
from arena.server.tracker import NoFixError, Tracker, UnknownRobotError

START, FITNESS, POSITION = 1, 2, 3
DISPLACEMENT, PATH = 1, 2
OK, ERR_UNKNOWN_ROBOT, ERR_NO_FIX, ERR_FITNESS_TYPE = 0, 1, 2, 3
IDLE_TIMEOUT_S = 60.0
REQUEST_TIMEOUT_S = 5.0  # a request is 8-12 bytes: all of it within this of its first byte
MAX_CONNECTIONS = 16
LISTEN_BACKLOG = 16
_INT = struct.Struct("!i")

log = logging.getLogger(__name__)


class _ConnectionClosedError(Exception):
    """The client closed the connection or sent something malformed."""


class LegacyProtocol:
    """The protocol's answers, independent of sockets."""

    def __init__(
        self,
        tracker: Tracker,
        arena: ArenaGeometry,
        units: str,
        markers: frozenset[int] | None = None,
    ) -> None:
        """Answers from tracker in metres or normalised floor units, for `markers` only
        (None: every robot, as in 2016)."""
        self._tracker = tracker
        self._arena = arena
        self._normalised = units == "normalised"
        self._markers = markers

    def _refused(self, marker: int) -> bool:
        if self._markers is None or marker in self._markers:
            return False
        log.warning("legacy TCP: marker %d is not a legacy robot of this keyed arena", marker)
        return True

    def _scale(self, metres: float) -> float:
        if self._normalised:
            return metres / max(self._arena.size_x, self._arena.size_y)
        return metres

    def start(self, marker: int) -> bytes:
        """START: restart the robot's window."""
        if self._refused(marker):
            return _INT.pack(ERR_UNKNOWN_ROBOT)
        try:
            self._tracker.start(marker)
        except UnknownRobotError:
            return _INT.pack(ERR_UNKNOWN_ROBOT)
        return _INT.pack(OK)

    def fitness(self, marker: int, kind: int) -> bytes:
        """FITNESS: the window's displacement (1) or path length (2)."""
        if self._refused(marker):
            return struct.pack("!fi", 0.0, ERR_UNKNOWN_ROBOT)
        if kind not in (DISPLACEMENT, PATH):
            return struct.pack("!fi", 0.0, ERR_FITNESS_TYPE)
        try:
            report, _ = self._tracker.fitness(marker)
        except UnknownRobotError:
            return struct.pack("!fi", 0.0, ERR_UNKNOWN_ROBOT)
        value = report.displacement if kind == DISPLACEMENT else report.path
        return struct.pack("!fi", self._scale(value), OK)

    def position(self, marker: int) -> bytes:
        """POSITION: the robot's latest x, y."""
        if self._refused(marker):
            return struct.pack("!ffi", 0.0, 0.0, ERR_UNKNOWN_ROBOT)
        try:
            sample = self._tracker.position(marker).sample
        except UnknownRobotError:
            return struct.pack("!ffi", 0.0, 0.0, ERR_UNKNOWN_ROBOT)
        except NoFixError:
            return struct.pack("!ffi", 0.0, 0.0, ERR_NO_FIX)
        x, y = sample.x, sample.y
        if self._normalised:
            x, y = x / self._arena.size_x, y / self._arena.size_y
        if not (math.isfinite(x) and math.isfinite(y)):
            return struct.pack("!ffi", 0.0, 0.0, ERR_NO_FIX)
        return struct.pack("!ffi", x, y, OK)


def _read_int(stream: socket.socket, deadline: float) -> int:
    """Four bytes, all before `deadline` (time.monotonic)."""
    data = b""
    while len(data) < 4:
        left = deadline - time.monotonic()
        if left <= 0.0:
            raise _ConnectionClosedError
        stream.settimeout(left)
        chunk = stream.recv(4 - len(data))
        if not chunk:
            raise _ConnectionClosedError
        data += chunk
    value: int = _INT.unpack(data)[0]
    return value


class _Handler(socketserver.BaseRequestHandler):
    server: LegacyTcpServer

    def handle(self) -> None:
        sock: socket.socket = self.request
        protocol = self.server.protocol
        if not self.server.slots.acquire(blocking=False):
            log.warning(
                "legacy TCP %s: %d connections open, closing", self.client_address, MAX_CONNECTIONS
            )
            return
        try:
            while True:
                sock.settimeout(IDLE_TIMEOUT_S)
                first = sock.recv(1, socket.MSG_PEEK)
                if not first:
                    return
                deadline = time.monotonic() + REQUEST_TIMEOUT_S
                command = _read_int(sock, deadline)
                is_request = command in (START, FITNESS, POSITION)
                marker = _read_int(sock, deadline) if is_request else None
                if marker is None:
                    log.info(
                        "legacy TCP %s: unknown command %d, closing", self.client_address, command
                    )
                    return
                if command == START:
                    reply = protocol.start(marker)
                elif command == FITNESS:
                    reply = protocol.fitness(marker, _read_int(sock, deadline))
                else:
                    reply = protocol.position(marker)
                sock.sendall(reply)
        except (_ConnectionClosedError, OSError):
            return
        finally:
            self.server.slots.release()


class LegacyTcpServer(socketserver.ThreadingTCPServer):
    """The threaded TCP server of the 2016 protocol."""

    daemon_threads = True
    allow_reuse_address = True
    request_queue_size = LISTEN_BACKLOG

    def __init__(self, address: tuple[str, int], protocol: LegacyProtocol) -> None:
        """Bind to address (port 0 picks a free one)."""
        self.protocol = protocol
        self.slots = threading.BoundedSemaphore(MAX_CONNECTIONS)
        super().__init__(address, _Handler)
        self._thread: threading.Thread | None = None

    @property
    def port(self) -> int:
        """The port it listens on."""
        port: int = self.server_address[1]
        return port

    def start(self) -> None:
        """Serve in a daemon thread."""
        self._thread = threading.Thread(
            target=self.serve_forever, name="arena-legacy-tcp", daemon=True
        )
        self._thread.start()

    def stop(self) -> None:
        """Stop serving (if started) and close the socket."""
        if self._thread is not None:
            self.shutdown()
            self._thread.join()
            self._thread = None
        self.server_close()
