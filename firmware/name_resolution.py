"""Host names resolved within a time limit: `getaddrinfo` itself has none, and a robot whose
arena name (`arena.local`) cannot be resolved would wait ~20 s per request on it."""

from __future__ import annotations

import ipaddress
import socket
import threading
import time
from collections.abc import Callable
from concurrent.futures import Future
from typing import Any

Lookup = Callable[[str, int], str]


def system_lookup(host: str, port: int) -> str:
    """The first address the system resolver gives for host:port (TCP)."""
    infos: list[Any] = socket.getaddrinfo(host, port, type=socket.SOCK_STREAM)
    if not infos:
        raise OSError(f"{host}: no address")
    return str(infos[0][4][0])


def is_address(host: str) -> bool:
    try:
        ipaddress.ip_address(host)
    except ValueError:
        return False
    return True


class BoundedResolver:
    """Resolves a host name in a helper thread, waiting at most `timeout_s`; caches answers
    for `ttl_s`. A lookup that hangs is waited on again by later calls (never a second
    thread for the same name), so a dead name server costs one thread, not one per request."""

    def __init__(
        self,
        timeout_s: float,
        ttl_s: float = 60.0,
        lookup: Lookup = system_lookup,
        clock: Callable[[], float] = time.monotonic,
    ) -> None:
        self.timeout_s = timeout_s
        self.ttl_s = ttl_s
        self._lookup = lookup
        self._clock = clock
        self._lock = threading.Lock()
        self._cache: dict[tuple[str, int], tuple[str, float]] = {}
        self._pending: dict[tuple[str, int], Future[str]] = {}

    def resolve(self, host: str, port: int) -> str:
        """An address for host:port; OSError when there is none within the time limit."""
        if is_address(host):
            return host
        key = (host, port)
        with self._lock:
            cached = self._cache.get(key)
            if cached is not None and self._clock() - cached[1] < self.ttl_s:
                return cached[0]
            future = self._pending.get(key)
            if future is None:
                future = Future()
                self._pending[key] = future
                threading.Thread(
                    target=self._run, args=(key, future), name=f"resolve {host}", daemon=True
                ).start()
        try:
            address = future.result(timeout=self.timeout_s)
        except TimeoutError:
            raise OSError(f"cannot resolve {host} within {self.timeout_s:g} s") from None
        return address

    def _run(self, key: tuple[str, int], future: Future[str]) -> None:
        try:
            address = self._lookup(*key)
        except Exception as error:
            with self._lock:
                self._pending.pop(key, None)
            future.set_exception(OSError(f"cannot resolve {key[0]}: {error}"))
            return
        with self._lock:
            self._pending.pop(key, None)
            self._cache[key] = (address, self._clock())
        future.set_result(address)
