"""The handshake over real UDP sockets on loopback, with 30 % loss; signed-envelope checks:
each robot signs with its own key and carries its arena certificate."""

from __future__ import annotations

import socket
import threading
import time
from typing import Any

import numpy as np
import pytest

from firmware.credentials import RobotKey, issue_certificate
from firmware.mating.agent import run_round
from firmware.mating.envelope import (
    EnvelopeError,
    EnvelopeOpener,
    ReplayError,
    ReplayGuard,
    SignatureError,
    decode,
    encode,
    seal,
)
from firmware.mating.handshake import Handshake, HandshakeTiming, Outcome
from firmware.mating.messages import Message
from firmware.mating.selection import PeerInfo
from firmware.mating.transport import UdpTransport
from tests.credentials import ARENA_PUBLIC, certified
from tests.waiting import SAFETY_TIMEOUT_S


def certified_transport(
    marker: int, bind: tuple[str, int], targets: list[tuple[str, int]], **options: Any
) -> UdpTransport:
    """A certified robot's transport."""
    key, certificate = certified(marker)
    return UdpTransport(key, ARENA_PUBLIC, bind, targets, certificate=certificate, **options)


def free_ports(n: int) -> list[int]:
    sockets = []
    for _ in range(n):
        s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        s.bind(("127.0.0.1", 0))
        sockets.append(s)
    ports = [s.getsockname()[1] for s in sockets]
    for s in sockets:
        s.close()
    return ports


def run_herd(ids: list[int], loss: float, seed: int) -> dict[int, Outcome]:
    """One round per robot, each on its own thread and socket, until every pair has formed.

    The round timeout is only a safety net: once the last possible pair has agreed, the odd
    robot out (if any) is cancelled, so no assertion depends on how fast threads ran (the
    timeout itself is tested on a virtual clock in test_mating_handshake).
    """
    ports = dict(zip(ids, free_ports(len(ids)), strict=True))
    outcomes: dict[int, Outcome] = {}
    errors: list[BaseException] = []
    transports = {
        i: certified_transport(
            i,
            ("127.0.0.1", ports[i]),
            [("127.0.0.1", p) for j, p in ports.items() if j != i],
            drop_probability=loss,
            duplicate_probability=0.1,
            rng=np.random.default_rng(seed * 31 + i),
        )
        for i in ids
    }
    timing = HandshakeTiming(round_timeout_s=SAFETY_TIMEOUT_S)
    stop = threading.Event()
    lock = threading.Lock()
    agreed: set[int] = set()

    def on_outcome(robot: int, outcome: Outcome) -> None:
        with lock:
            if outcome.agreement is not None:
                agreed.add(robot)
            if len(agreed) == 2 * (len(ids) // 2):
                stop.set()

    def robot(i: int) -> None:
        try:
            handshake = Handshake(
                PeerInfo(i), time.monotonic(), np.random.default_rng(seed * 7 + i), timing=timing
            )
            outcomes[i] = run_round(
                handshake, transports[i], stop=stop, on_outcome=lambda o: on_outcome(i, o)
            )
        except BaseException as error:  # reported by the test
            errors.append(error)

    threads = [threading.Thread(target=robot, args=(i,)) for i in ids]
    for thread in threads:
        thread.start()
    for thread in threads:
        thread.join(SAFETY_TIMEOUT_S + 30.0)
    for transport in transports.values():
        transport.close()
    assert not errors and not any(t.is_alive() for t in threads)
    return outcomes


@pytest.mark.parametrize(
    ("ids", "seed"),
    [
        ([2, 7], 0),
        ([2, 7], 1),
        ([5, 1, 3], 2),
        ([5, 1, 3], 3),
        ([9, 4, 6, 1, 8], 4),
        ([9, 4, 6, 1, 8], 5),
    ],
)
def test_robots_on_loopback_pair_up_with_30_percent_loss(ids: list[int], seed: int) -> None:
    outcomes = run_herd(ids, 0.3, seed)
    assert set(outcomes) == set(ids)
    agreed = {r: o.agreement for r, o in outcomes.items() if o.agreement is not None}
    for robot, agreement in agreed.items():
        mate = agreed[agreement.partner]
        assert mate.partner == robot and mate.pair == agreement.pair
    assert len(agreed) == 2 * (len(ids) // 2)
    odd = [r for r, o in outcomes.items() if o.agreement is None]
    assert [outcomes[r].reason for r in odd] == ["cancelled"] * (len(ids) % 2)


def test_broadcast_on_the_loopback_network() -> None:
    port = free_ports(1)[0]
    transports = [certified_transport(i, ("", port), [("127.255.255.255", port)]) for i in (1, 2)]
    try:
        transports[0].send(Message("hello", 1, state="seeking"))
        deadline = time.monotonic() + SAFETY_TIMEOUT_S
        got: list[Message] = []
        while not got and time.monotonic() < deadline:
            got = transports[1].receive(0.05)
    finally:
        for transport in transports:
            transport.close()
    assert [m.sender for m in got] == [1]


def test_the_transport_drops_unsigned_tampered_forged_and_replayed_datagrams() -> None:
    b_port = free_ports(1)[0]
    receiver = certified_transport(2, ("127.0.0.1", b_port), [])
    sender = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    key1, cert1 = certified(1)
    key3, cert3 = certified(3)
    rogue = RobotKey.generate()  # an arena nobody pinned
    now = time.time()
    try:
        body = Message("propose", 1, 2, "1-2-0123456789abcdef").to_json()
        good = seal(key1, cert1, body, now)
        tampered = dict(good, body={**body, "to": 3})
        for datagram in (
            encode(body),
            encode(tampered),
            encode(seal(key3, cert1, body, now)),  # robot 3 with robot 1's certificate
            encode(seal(key3, cert3, body, now)),  # robot 3 speaking as robot 1
            encode(seal(rogue, issue_certificate(rogue, 1, rogue.public_hex, now + 60), body, now)),
            encode(seal(key1, issue_certificate(rogue, 1, key1.public_hex, now + 60), body, now)),
            encode(good),
            encode(good),
            b"\xff not json",
        ):
            sender.sendto(datagram, ("127.0.0.1", b_port))
        messages: list[Message] = []
        deadline = time.monotonic() + SAFETY_TIMEOUT_S
        while len(messages) + sum(receiver.rejected.values()) < 9:  # wait for all nine
            assert time.monotonic() < deadline, "datagrams lost on loopback"
            messages += receiver.receive(0.1)
    finally:
        sender.close()
        receiver.close()
    assert len(messages) == 1 and messages[0].to == 2
    assert receiver.rejected["malformed"] == 2  # unsigned, not JSON: refused before parsing
    # tampered, another robot's key, from != certificate, two certificates of another arena
    assert receiver.rejected["SignatureError"] == 5
    assert receiver.rejected["ReplayError"] == 1


def test_envelopes_cover_body_time_and_nonce() -> None:
    key, certificate = certified(4)
    opener = EnvelopeOpener(ARENA_PUBLIC)
    envelope = seal(key, certificate, {"kind": "x", "from": 4, "n": [1, 2.5]}, 1000.0)
    now = time.time()
    opened = opener.open(decode(encode(envelope)), now)
    assert opened.body == {"kind": "x", "from": 4, "n": [1, 2.5]} and opened.t == 1000.0
    assert opened.sender == 4
    for field, value in (("t", 1000.5), ("nonce", "0" * 32), ("body", {"kind": "y", "from": 4})):
        with pytest.raises(SignatureError):
            opener.open({**envelope, field: value}, now)
    with pytest.raises(EnvelopeError, match="missing sig"):
        opener.open({k: v for k, v in envelope.items() if k != "sig"}, now)
    with pytest.raises(SignatureError, match="expired"):  # also once the certificate is known
        opener.open(envelope, certificate.not_after + 1.0)
    guard = ReplayGuard(window_s=30.0)
    guard.check(opened.t, opened.nonce, 1010.0)
    with pytest.raises(ReplayError, match="nonce"):
        guard.check(opened.t, opened.nonce, 1011.0)
    with pytest.raises(ReplayError, match="outside"):
        ReplayGuard(30.0).check(opened.t, opened.nonce, 1031.0)


class _FrozenClock:
    def __init__(self, t: float) -> None:
        self.t = t

    def __call__(self) -> float:
        return self.t


def test_a_flood_is_read_only_up_to_the_budget_of_each_second() -> None:
    port = free_ports(1)[0]
    clock = _FrozenClock(1000.25)
    receiver = certified_transport(2, ("127.0.0.1", port), [], clock=clock, budget_per_s=40)
    sender = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    try:
        for _ in range(100):  # well inside the socket's buffer: none is lost on loopback
            sender.sendto(b"\x00" * 255, ("127.0.0.1", port))
        deadline = time.monotonic() + SAFETY_TIMEOUT_S
        while not receiver.rejected["over_budget"]:
            assert time.monotonic() < deadline, "the budget was never reached"
            assert receiver.receive(0.01) == []
        assert receiver.rejected["malformed"] == 40  # the rest waited in the kernel
        clock.t += 1.0  # the next second: another 40
        while receiver.rejected["malformed"] < 80:
            assert time.monotonic() < deadline, "the next second's budget was not read"
            receiver.receive(0.01)
        assert receiver.rejected["malformed"] == 80
    finally:
        sender.close()
        receiver.close()


def test_each_sender_gets_a_few_verifications_a_second() -> None:
    port = free_ports(1)[0]
    clock = _FrozenClock(1000.0)
    receiver = certified_transport(2, ("127.0.0.1", port), [], clock=clock, sender_rate=5.0)
    sender = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    key, _ = certified(9)
    _, other = certified(9)
    try:
        body = Message("hello", 9).to_json()
        for _ in range(20):  # well-formed, signed with the wrong key: each costs a verification
            sender.sendto(encode(seal(key, other, body, time.time())), ("127.0.0.1", port))
        deadline = time.monotonic() + SAFETY_TIMEOUT_S
        while sum(receiver.rejected.values()) < 20:
            assert time.monotonic() < deadline, "datagrams lost on loopback"
            receiver.receive(0.05)
    finally:
        sender.close()
        receiver.close()
    assert receiver.rejected["SignatureError"] == 5 and receiver.rejected["rate_limited"] == 15
