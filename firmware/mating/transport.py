"""UDP transport of the handshake: signed envelopes, broadcast or fixed peers (see README.md)."""

from __future__ import annotations

import re
import select
import socket
import time
from collections import Counter
from collections.abc import Callable, Sequence

import numpy as np
from cryptography.hazmat.primitives.asymmetric.ed25519 import Ed25519PublicKey

from firmware.credentials import Certificate, RobotKey
from firmware.mating.envelope import (
    EnvelopeError,
    EnvelopeOpener,
    ReplayGuard,
    decode,
    encode,
    seal,
)
from firmware.mating.messages import Message, MessageError, message_from_json

MAX_DATAGRAM = 65_507
MAX_ENVELOPE_BYTES = 16_384  # a hello with a 50-part body's RoboGen text is under 4 KB
BUDGET_PER_S = 2_000  # datagrams read a second, junk included
SENDER_RATE = 50.0  # verifications a second per sender address (burst: as many)
_HEAD = b'{"v":2,"t":'
_SIG_TAIL = re.compile(rb',"sig":"[0-9a-f]{128}"\}')
_SIG_TAIL_BYTES = len(b',"sig":""}') + 128

Address = tuple[str, int]


def looks_signed(data: bytes) -> bool:
    """Whether a datagram has an envelope's shape (checked before any JSON is parsed)."""
    return (
        len(_HEAD) + _SIG_TAIL_BYTES <= len(data) <= MAX_ENVELOPE_BYTES
        and data.startswith(_HEAD)
        and _SIG_TAIL.fullmatch(data, len(data) - _SIG_TAIL_BYTES) is not None
    )


class SenderLimiter:
    """A token bucket per sender address: `rate` a second, up to `rate` at once."""

    def __init__(self, rate: float, max_senders: int = 4096) -> None:
        self.rate = rate
        self.max_senders = max_senders
        self._buckets: dict[str, tuple[float, float]] = {}

    def allow(self, sender: str, now: float) -> bool:
        tokens, then = self._buckets.get(sender, (self.rate, now))
        tokens = min(self.rate, tokens + (now - then) * self.rate)
        if len(self._buckets) >= self.max_senders and sender not in self._buckets:
            self._buckets.clear()  # a spoofed-address flood: forget, keep the bound
        if tokens < 1.0:
            self._buckets[sender] = (tokens, now)
            return False
        self._buckets[sender] = (tokens - 1.0, now)
        return True


def parse_peer(text: str) -> Address:
    """("host", port) from "host:port"."""
    host, _, port = text.rpartition(":")
    digits = port.isascii() and port.isdigit() and len(port) <= 5
    if not host or not digits or not 1 <= int(port) <= 65535:
        raise ValueError(f'peer {text!r} is not "host:port"')
    return host, int(port)


class UdpTransport:
    """One robot's UDP socket for the handshake.

    It signs with `key` and sends only once it has its `certificate` (the agent sets it when
    the arena has issued one); it accepts what robots certified by `authority` signed."""

    def __init__(
        self,
        key: RobotKey,
        authority: Ed25519PublicKey,
        bind: Address,
        targets: Sequence[Address],
        replay_window_s: float = 30.0,
        wall_clock: Callable[[], float] = time.time,
        drop_probability: float = 0.0,
        duplicate_probability: float = 0.0,
        rng: np.random.Generator | None = None,
        clock: Callable[[], float] = time.monotonic,
        budget_per_s: int = BUDGET_PER_S,
        sender_rate: float = SENDER_RATE,
        certificate: Certificate | None = None,
    ) -> None:
        if not 0.0 <= drop_probability < 1.0 or not 0.0 <= duplicate_probability <= 1.0:
            raise ValueError("drop_probability must be in [0, 1), duplicate_probability in [0, 1]")
        self.key = key
        self.certificate = certificate
        self.opener = EnvelopeOpener(authority)
        self.targets = list(targets)
        self.guard = ReplayGuard(replay_window_s)
        # Of the signatures' times, the replay window and certificate expiry (the twin: the
        # run's simulated wall clock, so a message's age does not depend on the machine's speed).
        self.wall_clock = wall_clock
        self.drop_probability = drop_probability
        self.duplicate_probability = duplicate_probability
        self._rng = rng if rng is not None else np.random.default_rng()
        self.rejected: Counter[str] = Counter()
        self.clock = clock  # of the read budget and the sender rates (the twin: simulation time)
        self.budget_per_s = budget_per_s
        self._second = (-1, 0)  # (whole second of the clock, datagrams read in it)
        self.senders = SenderLimiter(sender_rate)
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
        """Sign and send one message to every target (network errors are counted, not raised;
        without a certificate nothing is sent: peers would drop it)."""
        if self.certificate is None:
            self.rejected["no_certificate"] += 1
            return
        data = encode(seal(self.key, self.certificate, message.to_json(), self.wall_clock()))
        for target in self.targets:
            try:
                self.sock.sendto(data, target)
                self.sent += 1
            except OSError:
                self.rejected["send_error"] += 1

    def _allowance(self, now: float) -> int:
        """Datagrams that may still be read in this second of the clock."""
        second, read = self._second
        if int(now) != second:
            self._second = (int(now), 0)
            return self.budget_per_s
        return max(0, self.budget_per_s - read)

    def receive(self, timeout_s: float) -> list[Message]:
        """The authenticated messages that arrive within timeout_s (at least one wait)."""
        messages: list[Message] = []
        start = self.clock()
        allowance = self._allowance(start)
        if allowance == 0:  # this second's budget is spent: leave the rest to the kernel
            self.rejected["over_budget"] += 1
            time.sleep(max(0.0, min(timeout_s, int(start) + 1.0 - start)))
            return messages
        ready, _, _ = select.select([self.sock], [], [], max(0.0, timeout_s))
        read = 0
        while ready and read < allowance:
            try:
                data, sender = self.sock.recvfrom(MAX_DATAGRAM)
            except (BlockingIOError, InterruptedError):
                break
            except OSError:
                self.rejected["receive_error"] += 1
                break
            read += 1
            if not looks_signed(data):
                self.rejected["malformed"] += 1
                continue
            if not self.senders.allow(str(sender[0]), self.clock()):
                self.rejected["rate_limited"] += 1
                continue
            copies = 1
            if self.drop_probability and self._rng.random() < self.drop_probability:
                copies = 0
            elif self.duplicate_probability and self._rng.random() < self.duplicate_probability:
                copies = 2
            for _ in range(copies):
                message = self._accept(data)
                if message is not None:
                    messages.append(message)
        second, before = self._second
        self._second = (second, before + read)
        return messages

    def _accept(self, data: bytes) -> Message | None:
        try:
            now = self.wall_clock()
            opened = self.opener.open(decode(data), now)
            self.guard.check(opened.t, opened.nonce, now)
            message = message_from_json(opened.body)
        except (EnvelopeError, MessageError) as error:
            self.rejected[type(error).__name__] += 1
            return None
        self.received += 1
        return message

    def close(self) -> None:
        """Close the socket."""
        self.sock.close()
