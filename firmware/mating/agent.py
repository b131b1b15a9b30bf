"""The mating agent of `firmware run`: handshake rounds and the upload, off the tick thread.

The tick loop calls `begin_round` while the robot is fertile and the agent is idle, `cancel`
when fertility lapses, and drains `events`: "agreed" (-> life state mating), "no_partner"
(the round timed out; a new one starts while still fertile), "uploaded" / "refused" (the
server acknowledged or refused the genome; -> cooldown). `run_round` is the handshake loop
itself, usable on its own (tests, benchmarks, the twin).
"""

from __future__ import annotations

import dataclasses
import logging
import queue
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from firmware.config import RobotConfig
from firmware.mating.credentials import MatingCredentials
from firmware.mating.handshake import Agreement, Handshake, HandshakeTiming, Outcome
from firmware.mating.offers import Offer, OfferClient, UploadResult
from firmware.mating.selection import PeerInfo, selector_for
from firmware.mating.transport import Address, UdpTransport, parse_peer
from genome.body import Body
from genome.formats import read_genome
from genome.formats.canonical_json import write_json
from genome.formats.common import GenomeFileError
from genome.formats.robogen_text import parse_robogen, write_robogen
from genome.genome import Genome

STEP_S = 0.02


def run_round(
    handshake: Handshake,
    transport: UdpTransport,
    clock: Callable[[], float] = time.monotonic,
    stop: threading.Event | None = None,
    on_outcome: Callable[[Outcome], None] | None = None,
) -> Outcome:
    """Run one handshake over a transport until it ends (lingering to help the partner).

    `stop` cancels the round while no partner is in sight (seeking or proposing); once
    reserved for a proposer the round finishes, so the partner is never left half-agreed.
    on_outcome is called as soon as the outcome is known, before the linger.
    """
    told = False
    while True:
        now = clock()
        for message in handshake.poll(now):
            transport.send(message)
        outcome = handshake.outcome
        if outcome is not None:
            if not told and on_outcome is not None:
                on_outcome(outcome)
                told = True
            if not handshake.lingering(now):
                return outcome
        elif stop is not None and stop.is_set() and handshake.phase in ("seeking", "proposing"):
            for message in handshake.cancel(now):
                transport.send(message)
            return Outcome(None, "cancelled", now)
        for message in transport.receive(STEP_S):
            handshake.receive(message, clock())


def read_body_text(text: str) -> Body | None:
    """A peer's body from the RoboGen text of its hello (None when it does not parse)."""
    try:
        return parse_robogen(text, "hello").genome.body
    except GenomeFileError:
        return None


@dataclass(frozen=True)
class MatingEvent:
    """What the agent reports to the tick loop."""

    kind: str  # agreed | no_partner | uploaded | refused
    agreement: Agreement | None = None
    detail: str = ""
    upload: UploadResult | None = None


@dataclass(frozen=True)
class Snapshot:
    """What the robot offers at the start of a round: best fitness, learned brain, heritage."""

    fitness: float | None = None
    brain: dict[str, Any] | None = None
    heritage: dict[str, Any] | None = None


def transport_addresses(config: RobotConfig) -> tuple[Address, list[Address]]:
    """Where the handshake socket binds and where it sends (the peers, or the broadcast)."""
    mating = config.mating
    if mating.peers:
        return ("0.0.0.0", mating.port), [parse_peer(p) for p in mating.peers]
    return ("", mating.port), [(mating.broadcast_address, mating.port)]


class MatingAgent:
    """One robot's handshake rounds and uploads, on a worker thread."""

    def __init__(
        self,
        config: RobotConfig,
        genome: Genome,
        logger: logging.Logger,
        credentials: MatingCredentials,
        transport: UdpTransport | None = None,
        client: OfferClient | None = None,
        timing: HandshakeTiming | None = None,
        seed: int | None = None,
    ) -> None:
        self.config = config
        self.genome = genome
        self.logger = logger
        self.credentials = credentials
        mating = config.mating
        if transport is None:
            bind, targets = transport_addresses(config)
            transport = UdpTransport(
                credentials.key, credentials.authority, bind, targets, mating.replay_window_s
            )
        self.transport = transport
        url = mating.server_url or config.tracking.url
        self.client = client or OfferClient(url, credentials.key)
        self.timing = timing or HandshakeTiming(round_timeout_s=mating.round_timeout_s)
        self.selector = selector_for(
            mating.selection, mating.min_partner_fitness, mating.max_tree_distance
        )
        self.body_text = write_robogen(Genome(genome.body))
        self.events: queue.Queue[MatingEvent] = queue.Queue()
        self._rng = np.random.default_rng(seed)
        self._stop = threading.Event()
        self._closing = threading.Event()
        self._thread: threading.Thread | None = None

    @property
    def busy(self) -> bool:
        """Whether a round (or its upload) is running."""
        return self._thread is not None and self._thread.is_alive()

    def begin_round(self, snapshot: Snapshot) -> bool:
        """Start a round unless one is running; False when busy."""
        if self.busy or self._closing.is_set():
            return False
        self._stop.clear()
        self._thread = threading.Thread(
            target=self._round, args=(snapshot,), name="mating", daemon=True
        )
        self._thread.start()
        return True

    def cancel(self) -> None:
        """Stop the running round if it has no partner in sight yet."""
        self._stop.set()

    def _certified(self) -> bool:
        """Give the transport a valid certificate; False (event no_partner) without one."""
        certificate = self.credentials.certificate()
        if certificate is None:
            reason = f"no certificate from the arena: {self.credentials.why_none()}"
            self.logger.warning("mating round: %s", reason)
            self.events.put(MatingEvent("no_partner", detail=reason))
            return False
        self.transport.certificate = certificate
        return True

    def _round(self, snapshot: Snapshot) -> None:
        if not self._certified():
            return
        me = PeerInfo(self.config.marker_id, self.config.name, snapshot.fitness, self.genome.body)
        handshake = Handshake(
            me,
            time.monotonic(),
            self._rng,
            self.selector,
            self.timing,
            self.body_text,
            read_body_text,
        )
        agreed: list[Agreement] = []

        def told(outcome: Outcome) -> None:
            if outcome.agreement is None:
                return
            agreed.append(outcome.agreement)
            self.events.put(MatingEvent("agreed", outcome.agreement))

        try:
            outcome = run_round(handshake, self.transport, stop=self._stop, on_outcome=told)
        except OSError as error:
            self.logger.error("mating round: network error: %s", error)
            self.events.put(MatingEvent("no_partner", detail=f"network error: {error}"))
            return
        if outcome.agreement is None:
            self.events.put(MatingEvent("no_partner", detail=outcome.reason))
            return
        self._upload(outcome.agreement, snapshot)

    def _upload(self, agreement: Agreement, snapshot: Snapshot) -> None:
        genome = self.genome
        if self.config.mating.inheritance == "lamarckian" and snapshot.brain is not None:
            genome = dataclasses.replace(genome, brain=snapshot.brain)
        offer = Offer(
            agreement.pair,
            self.config.marker_id,
            agreement.partner,
            self.config.name,
            write_json(genome),
            snapshot.fitness,
            snapshot.heritage if self.config.mating.inheritance == "lamarckian" else None,
        )
        result = self.client.upload(offer, self._closing)
        kind = "uploaded" if result.acknowledged else "refused"
        detail = f"HTTP {result.status} after {result.attempts} attempt(s)"
        if result.error:
            detail += f": {result.error}"
        self.events.put(MatingEvent(kind, agreement, detail, result))

    def close(self, timeout_s: float = 2.0) -> None:
        """Stop rounds and uploads, close the socket."""
        self._closing.set()
        self._stop.set()
        if self._thread is not None:
            self._thread.join(timeout_s)
        self.transport.close()


def load_own_genome(config: RobotConfig) -> Genome | None:
    """The robot's own genome from mating.genome (None when not configured)."""
    if config.mating.genome is None:
        return None
    return read_genome(config.mating.genome, check=False)
