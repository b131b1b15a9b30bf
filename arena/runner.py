"""A whole arena server in one object: waitress HTTP, the legacy TCP server, the camera pump."""

from __future__ import annotations

import logging
import threading
from typing import Any

import waitress
from waitress import wasyncore

from arena.app import MAX_BODY_BYTES, create_app, mating_of
from arena.mating.service import MatingService
from arena.server.config import ServerConfig
from arena.server.legacy_tcp import LegacyProtocol, LegacyTcpServer
from arena.server.service import ArenaService
from arena.server.sources import CameraUnavailableError, SourcePump, open_camera

log = logging.getLogger("arena.serve")


class ServeError(Exception):
    """A server part could not start (port in use, camera unavailable); the message says which."""


# waitress's connection handling for a shared lab network. Its defaults let 100 idle or
# half-sent connections lock every robot out for 120 s and buffer a 1 GiB body to a temporary
# file before the app's 2 MB limit saw it. Idle connections hold no worker thread (only a
# socket in waitress's poll loop), so many are cheap; a complete request gets a thread.
HTTP_LIMITS: dict[str, Any] = {
    "connection_limit": 1000,
    "asyncore_use_poll": True,  # poll(): no FD_SETSIZE (1024) ceiling as with select()
    "channel_timeout": 30,  # seconds a connection may sit without sending a whole request
    "cleanup_interval": 5,
    "max_request_body_size": MAX_BODY_BYTES,  # refused (413) from Content-Length, unread
    "max_request_header_size": 64 * 1024,
}


class ArenaServer:
    """The arena server bound to its ports (port 0 picks a free one), not yet serving."""

    def __init__(self, config: ServerConfig) -> None:
        """Open the store, bind HTTP and legacy TCP, start the camera if one is configured."""
        self.service = ArenaService(config)
        self.app = create_app(config, self.service)  # opens the mating server
        self.mating: MatingService | None = mating_of(self.app)
        self.legacy: LegacyTcpServer | None = None
        self.camera: SourcePump | None = None
        part = f"{config.host}:{config.port} (HTTP)"
        try:
            self.http: Any = waitress.create_server(
                self.app, host=config.host, port=config.port, threads=config.threads, **HTTP_LIMITS
            )
            if config.legacy_port is not None:
                part = f"{config.host}:{config.legacy_port} (legacy TCP)"
                protocol = LegacyProtocol(
                    self.service.tracker,
                    config.arena,
                    config.legacy_units,
                    config.legacy_markers(),
                )
                self.legacy = LegacyTcpServer((config.host, config.legacy_port), protocol)
            if config.camera is not None:
                self.camera = SourcePump(open_camera(config.camera), self.service.tracker)
        except OSError as exc:
            self.close()
            reason = (exc.strerror or str(exc)).lower()
            raise ServeError(f"cannot listen on {part}: {reason}") from exc
        except CameraUnavailableError as exc:
            self.close()
            raise ServeError(str(exc)) from exc

    @property
    def port(self) -> int:
        """The HTTP port."""
        port = int(self.http.effective_port)
        return port

    def serve_forever(self) -> None:
        """Start the legacy server and the camera, then serve HTTP in this thread."""
        config = self.service.config
        if self.legacy is not None:
            self.legacy.start()
            log.info("2016 TCP protocol on %s:%d", config.host, self.legacy.port)
        if self.camera is not None:
            self.camera.start()
            log.info("tracking camera %s", config.camera.source if config.camera else "")
        log.info(
            "arena server on http://%s:%d/ (data in %s)", config.host, self.port, config.data_dir
        )
        self.http.run()

    def serve_in_thread(self) -> threading.Thread:
        """Serve in a daemon thread (for the twin, tests and benchmarks); close() stops it."""
        thread = threading.Thread(target=self.serve_forever, name="arena-http", daemon=True)
        self._thread = thread
        thread.start()
        return thread

    def close(self) -> None:
        """Stop everything and flush the store."""
        if self.camera is not None:
            self.camera.stop()
        if self.legacy is not None:
            self.legacy.stop()
        http = getattr(self, "http", None)
        thread = getattr(self, "_thread", None)
        if http is not None and thread is not None and thread.is_alive():
            # Close waitress's sockets from inside its own loop (closing them from here makes
            # its select() fail on a dead descriptor); the loop ends when its map is empty.
            http.trigger.pull_trigger(lambda: wasyncore.close_all(http._map))
            thread.join(5.0)
        elif http is not None:
            http.close()
        self.service.close()
