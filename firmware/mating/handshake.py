"""The 3-way handshake of Algorithm 2 as a pure state machine (no sockets, no clock; README.md)."""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from firmware.mating.messages import Message
from firmware.mating.selection import MateSelector, PeerInfo, accept_anyone
from genome.body import Body

STATE_OF_PHASE = {
    "seeking": "seeking",
    "proposing": "proposing",
    "reserved": "reserved",
    "committed": "mating",
}


@dataclass(frozen=True)
class HandshakeTiming:
    """Intervals and timeouts of the handshake (seconds)."""

    hello_interval_s: float = 0.5
    retransmit_s: float = 0.15
    peer_ttl_s: float = 1.6
    propose_timeout_s: float = 1.2
    reserve_timeout_s: float = 2.5
    backoff_s: float = 1.0
    round_timeout_s: float = 20.0
    linger_s: float = 3.0

    def __post_init__(self) -> None:
        for name, value in self.__dict__.items():
            if not math.isfinite(value) or value <= 0.0:
                raise ValueError(f"HandshakeTiming.{name} = {value} must be > 0")
        if self.propose_timeout_s >= self.reserve_timeout_s:
            raise ValueError("HandshakeTiming: propose_timeout_s must be < reserve_timeout_s")


@dataclass(frozen=True)
class Agreement:
    """Two robots agreed to mate: my partner, our pair id, and whether I proposed."""

    partner: int
    pair: str
    proposer: bool


@dataclass(frozen=True)
class Outcome:
    """How a round ended: an agreement, or None and why not; at handshake time at_s."""

    agreement: Agreement | None
    reason: str
    at_s: float


@dataclass
class _Peer:
    info: PeerInfo
    state: str
    pair: str | None
    seen_s: float
    body_text: str | None = None


@dataclass
class _Link:
    """The peer I am proposing to / reserved for / committed with, and since when."""

    robot: int
    pair: str
    since_s: float
    last_sent_s: float = -math.inf


BodyReader = Callable[[str], Body | None]


def _no_bodies(text: str) -> Body | None:
    return None


@dataclass
class Handshake:
    """One robot's side of one mating round; feed it messages, poll it for what to send."""

    me: PeerInfo
    started_s: float
    rng: np.random.Generator
    selector: MateSelector = accept_anyone
    timing: HandshakeTiming = field(default_factory=HandshakeTiming)
    body_text: str | None = None
    read_body: BodyReader = _no_bodies

    def __post_init__(self) -> None:
        self.phase = "seeking"
        self.outcome: Outcome | None = None
        self._link: _Link | None = None
        self._peers: dict[int, _Peer] = {}
        self._backoff: dict[int, float] = {}
        self._accepted: dict[str, int] = {}  # pairs I accepted -> proposer (for late commits)
        self._last_hello = -math.inf
        self._out: list[Message] = []

    # --- what others see -----------------------------------------------------------------

    @property
    def robot(self) -> int:
        """My marker id."""
        return self.me.robot

    def _send(self, kind: str, to: int, pair: str) -> None:
        self._out.append(Message(kind, self.robot, to, pair))

    def _hello(self) -> Message:
        pair = self._link.pair if self._link is not None else None
        return Message(
            "hello",
            self.robot,
            None,
            pair,
            STATE_OF_PHASE[self.phase],
            self.me.name,
            self.me.fitness,
            self.body_text,
        )

    def lingering(self, now: float) -> bool:
        """Whether the handshake still has something to say (the proposer's commits)."""
        if self.phase != "committed" or self._link is None:
            return False
        return now - self._link.since_s < self.timing.linger_s

    # --- transitions ---------------------------------------------------------------------

    def _commit(self, now: float, proposer: bool) -> None:
        assert self._link is not None
        self.phase = "committed"
        self._link = _Link(self._link.robot, self._link.pair, now)
        agreement = Agreement(self._link.robot, self._link.pair, proposer)
        self.outcome = Outcome(agreement, "agreed", now)
        self._last_hello = -math.inf  # tell everyone at once that I am taken
        if proposer:
            self._send("commit", self._link.robot, self._link.pair)
            self._link.last_sent_s = now

    def _seek(self, now: float, backoff_from: int | None = None) -> None:
        if backoff_from is not None:
            self._backoff[backoff_from] = now + self.timing.backoff_s
        self.phase = "seeking"
        self._link = None

    def _reserve(self, proposer: int, pair: str, now: float) -> None:
        self.phase = "reserved"
        self._link = _Link(proposer, pair, now, now)
        self._accepted[pair] = proposer
        self._send("accept", proposer, pair)

    def _willing(self, robot: int) -> bool:
        peer = self._peers.get(robot)
        info = peer.info if peer is not None else PeerInfo(robot)
        return bool(self.selector(self.me, info))

    def _candidate(self, now: float) -> int | None:
        best = None
        for robot, peer in self._peers.items():
            if (
                robot > self.robot
                and now - peer.seen_s <= self.timing.peer_ttl_s
                and peer.state in ("seeking", "proposing")
                and self._backoff.get(robot, -math.inf) <= now
                and (best is None or robot < best)
                and self._willing(robot)
            ):
                best = robot
        return best

    def _new_pair(self, target: int) -> str:
        return f"{self.robot}-{target}-{int(self.rng.integers(0, 2**63)):016x}"

    # --- input ---------------------------------------------------------------------------

    def receive(self, message: Message, now: float) -> None:
        """Take one (authenticated) message from the network."""
        if message.sender == self.robot or self.phase == "over":
            return
        if message.kind == "hello":
            self._on_hello(message, now)
            return
        if message.to != self.robot or message.pair is None:
            return
        handler = {
            "propose": self._on_propose,
            "accept": self._on_accept,
            "commit": self._on_commit,
            "abort": self._on_abort,
        }[message.kind]
        handler(message.sender, message.pair, now)

    def _on_hello(self, message: Message, now: float) -> None:
        old = self._peers.get(message.sender)
        body = old.info.body if old is not None and old.body_text == message.body_text else None
        if body is None and message.body_text is not None:
            body = self.read_body(message.body_text)
        info = PeerInfo(message.sender, message.name, message.fitness, body)
        self._peers[message.sender] = _Peer(
            info, message.state, message.pair, now, message.body_text
        )
        link = self._link
        if link is None or link.robot != message.sender:
            return
        if self.phase == "reserved" and message.state == "mating" and message.pair == link.pair:
            self._commit(now, proposer=False)
        elif self.phase == "proposing":
            if message.state == "reserved" and message.pair == link.pair:
                self._commit(now, proposer=True)
            elif message.state in ("reserved", "mating"):
                self._send("abort", link.robot, link.pair)
                self._seek(now, backoff_from=link.robot)

    def _on_propose(self, sender: int, pair: str, now: float) -> None:
        link = self._link
        if self.phase == "committed" or self.phase == "reserved":
            assert link is not None
            if pair == link.pair and self.phase == "reserved":
                self._send("accept", sender, pair)
                link.last_sent_s = now
            elif pair != link.pair:
                self._send("abort", sender, pair)
            return
        if sender > self.robot or not self._willing(sender):
            self._send("abort", sender, pair)
            return
        if self.phase == "proposing" and link is not None:
            self._send("abort", link.robot, link.pair)  # a lower robot's proposal wins
        self._reserve(sender, pair, now)

    def _on_accept(self, sender: int, pair: str, now: float) -> None:
        link = self._link
        if link is not None and link.pair == pair and link.robot == sender:
            if self.phase == "proposing":
                self._commit(now, proposer=True)
                return
            if self.phase == "committed":
                self._send("commit", sender, pair)
                return
        self._send("abort", sender, pair)

    def _on_commit(self, sender: int, pair: str, now: float) -> None:
        link = self._link
        if link is not None and link.pair == pair and link.robot == sender:
            if self.phase == "reserved":
                self._commit(now, proposer=False)
            return
        if self.phase == "seeking" and self._accepted.get(pair) == sender:
            self._link = _Link(sender, pair, now)  # a late commit for a pair I accepted
            self._commit(now, proposer=False)
            return
        self._send("abort", sender, pair)

    def _on_abort(self, sender: int, pair: str, now: float) -> None:
        link = self._link
        if link is None or link.pair != pair or link.robot != sender:
            return
        if self.phase == "proposing":
            self._seek(now, backoff_from=sender)
        elif self.phase == "reserved":
            self._seek(now)

    def cancel(self, now: float) -> list[Message]:
        """End a round that has no partner in sight (seeking or proposing); what to send."""
        if self.phase in ("seeking", "proposing"):
            if self.phase == "proposing" and self._link is not None:
                self._send("abort", self._link.robot, self._link.pair)
            self.phase = "over"
            self._link = None
            self.outcome = Outcome(None, "cancelled", now)
        out, self._out = self._out, []
        return out

    # --- output --------------------------------------------------------------------------

    def poll(self, now: float) -> list[Message]:
        """Advance to time now; the messages to broadcast (replies, resends, hellos)."""
        t = self.timing
        link = self._link
        if self.phase == "proposing" and link is not None:
            if now - link.since_s > t.propose_timeout_s:
                self._send("abort", link.robot, link.pair)
                self._seek(now, backoff_from=link.robot)
            elif now - link.last_sent_s >= t.retransmit_s:
                self._send("propose", link.robot, link.pair)
                link.last_sent_s = now
        elif self.phase == "reserved" and link is not None:
            if now - link.since_s > t.reserve_timeout_s:
                self._seek(now)
            elif now - link.last_sent_s >= t.retransmit_s:
                self._send("accept", link.robot, link.pair)
                link.last_sent_s = now
        elif self.phase == "committed" and link is not None:
            agreement = self.outcome.agreement if self.outcome is not None else None
            if (
                agreement is not None
                and agreement.proposer
                and self.lingering(now)
                and now - link.last_sent_s >= t.retransmit_s
            ):
                self._send("commit", link.robot, link.pair)
                link.last_sent_s = now
        if self.phase == "seeking":
            if now - self.started_s >= t.round_timeout_s:
                self.phase = "over"
                self.outcome = Outcome(None, f"no partner within {t.round_timeout_s:g} s", now)
            else:
                target = self._candidate(now)
                if target is not None:
                    pair = self._new_pair(target)
                    self.phase = "proposing"
                    self._link = _Link(target, pair, now, now)
                    self._send("propose", target, pair)
        if self.phase != "over" and now - self._last_hello >= t.hello_interval_s:
            self._out.append(self._hello())
            self._last_hello = now
        out, self._out = self._out, []
        return out
