"""UDP transport of the handshake: signed envelopes, broadcast or a fixed list of peers.

Every message goes to every target (the broadcast address, or each peer); receivers keep
what is addressed to them. Incoming datagrams that are not signed with the arena key, are
stale or repeat a nonce are dropped and counted (`rejected`). For tests and benchmarks the
transport can lose and duplicate incoming datagrams at random (`drop_probability`,
`duplicate_probability`, with a seeded generator), as a busy Wi-Fi does.
"""

from __future__ import annotations

import select
import socket
import time
from collections import Counter
from collections.abc import Callable, Sequence

import numpy as np

from firmware.mating.envelope import (
    EnvelopeError,
    ReplayGuard,
    decode,
    encode,
    open_envelope,
    seal,
)
from firmware.mating.messages import Message, MessageError, message_from_json

MAX_DATAGRAM = 65_507

Address = tuple[str, int]


def parse_peer(text: str) -> Address:
    """("host", port) from "host:port"."""
    host, _, port = text.rpartition(":")
    digits = port.isascii() and port.isdigit() and len(port) <= 5
    if not host or not digits or not 1 <= int(port) <= 65535:
        raise ValueError(f'peer {text!r} is not "host:port"')
    return host, int(port)


class UdpTransport:
    """One robot's UDP socket for the handshake."""

    def __init__(
        self,
        key: str,
        bind: Address,
        targets: Sequence[Address],
        replay_window_s: float = 30.0,
        wall_clock: Callable[[], float] = time.time,
        drop_probability: float = 0.0,
        duplicate_probability: float = 0.0,
        rng: np.random.Generator | None = None,
    ) -> None:
        if not key:
            raise ValueError("the mating handshake needs the arena key (arena_key in the config)")
        if not 0.0 <= drop_probability < 1.0 or not 0.0 <= duplicate_probability <= 1.0:
            raise ValueError("drop_probability must be in [0, 1), duplicate_probability in [0, 1]")
        self.key = key
        self.targets = list(targets)
        self.guard = ReplayGuard(replay_window_s)
        self._wall = wall_clock
        self.drop_probability = drop_probability
        self.duplicate_probability = duplicate_probability
        self._rng = rng if rng is not None else np.random.default_rng()
        self.rejected: Counter[str] = Counter()
        self.sent = 0
        self.received = 0
        self.sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        if hasattr(socket, "SO_REUSEPORT"):
            self.sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEPORT, 1)
        self.sock.setsockopt(socket.SOL_SOCKET, socket.SO_BROADCAST, 1)
        self.sock.bind(bind)
        self.sock.setblocking(False)

    @property
    def address(self) -> Address:
        """The address the socket is bound to."""
        host, port = self.sock.getsockname()[:2]
        return str(host), int(port)

    def send(self, message: Message) -> None:
        """Sign and send one message to every target (network errors are counted, not raised)."""
        data = encode(seal(self.key, message.to_json(), self._wall()))
        for target in self.targets:
            try:
                self.sock.sendto(data, target)
                self.sent += 1
            except OSError:
                self.rejected["send_error"] += 1

    def receive(self, timeout_s: float) -> list[Message]:
        """The authenticated messages that arrive within timeout_s (at least one wait)."""
        messages: list[Message] = []
        ready, _, _ = select.select([self.sock], [], [], max(0.0, timeout_s))
        while ready:
            try:
                data, _ = self.sock.recvfrom(MAX_DATAGRAM)
            except (BlockingIOError, InterruptedError):
                break
            except OSError:
                self.rejected["receive_error"] += 1
                break
            copies = 1
            if self.drop_probability and self._rng.random() < self.drop_probability:
                copies = 0
            elif self.duplicate_probability and self._rng.random() < self.duplicate_probability:
                copies = 2
            for _ in range(copies):
                message = self._accept(data)
                if message is not None:
                    messages.append(message)
        return messages

    def _accept(self, data: bytes) -> Message | None:
        try:
            opened = open_envelope(self.key, decode(data))
            self.guard.check(opened, self._wall())
            message = message_from_json(opened.body)
        except (EnvelopeError, MessageError) as error:
            self.rejected[type(error).__name__] += 1
            return None
        self.received += 1
        return message

    def close(self) -> None:
        """Close the socket."""
        self.sock.close()
