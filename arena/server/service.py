"""The arena server's parts wired together: store, tracker, keys and the store flusher."""

from __future__ import annotations

import logging
import time
from collections.abc import Callable
from typing import Protocol

from arena.server.auth import Keys, RequestVerifier, load_or_create_admin_key
from arena.server.authority import ArenaAuthority
from arena.server.config import ServerConfig
from arena.server.store import Store
from arena.server.tracker import Flusher, Tracker, UnknownRobotError, wall_clock

log = logging.getLogger(__name__)
FERTILE_STATES = ("fertile", "mating")


class Closeable(Protocol):
    """A part opened on the arena's data folder that closes with the service."""

    def close(self) -> None:
        """Write what is pending and let go of the files."""
        ...


class ArenaService:
    """One arena: its store in config.data_dir, the live tracker, and who holds which key."""

    def __init__(self, config: ServerConfig) -> None:
        """Open the store, restore the tracker from it and start flushing."""
        self.config = config
        self.store = Store(config.data_dir)
        clock = wall_clock if config.time_source == "wall" else None
        self.tracker = Tracker(config, self.store, clock)
        self.keys = Keys(
            load_or_create_admin_key(config.admin_key, config.data_dir), config.tracker_key
        )
        self.authority = ArenaAuthority.in_folder(config.data_dir, config.certificate_hours)
        self.verifier = RequestVerifier()
        # Signatures and certificates are dated by the real clock, as robots date them.
        self.wall: Callable[[], float] = time.time
        for robot in config.robots:
            self.tracker.register(robot.marker, robot.name, robot.public_key)
        self._flusher = Flusher(self.tracker, config.flush_interval_s)
        self._flusher.start()
        self._parts: list[Closeable] = []
        self._closed = False
        if self.robots_open:
            log.warning(
                "no tracker key and no robot public keys: robot endpoints are open "
                "(mating offers still need a signing robot)"
            )

    @property
    def robots_open(self) -> bool:
        """Whether robots may call their endpoints unsigned: only in an arena with no tracker
        key and no registered public key (a bench or a 2016 setup)."""
        return self.config.tracker_key is None and not self.tracker.any_public_key()

    def mating_eligibility(self, marker: int) -> tuple[int, str] | None:
        """Offers come only from robots this arena knows that have reported fertility (its
        `fertile` or, once agreed, `mating` state); 425 asks a robot whose report is still
        on its way to retry."""
        try:
            state = self.tracker.state(marker)
        except UnknownRobotError:
            return 403, f"robot {marker} is not known to this arena (configure or register it)"
        if state not in FERTILE_STATES:
            return 425, f"robot {marker} has not reported fertility (its last state: {state})"
        return None

    def close_with(self, part: Closeable) -> None:
        """Close `part` (the mating server) with this service, before the store."""
        self._parts.append(part)

    def close(self) -> None:
        """Write everything to the store and close it (idempotent)."""
        if self._closed:
            return
        self._closed = True
        self._flusher.stop()
        for part in self._parts:
            part.close()
        self.store.close()
