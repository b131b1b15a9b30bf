"""The firmware's mating agent, stepped in simulation time instead of on a wall-clock thread.

On the robot, `MatingAgent` runs each round (`run_round`: poll the handshake, send, receive for
20 ms) on a thread with `time.monotonic`. In the twin the robots' time is simulation time, so
`SimTimeMatingAgent` keeps the agent as it is (its signed UDP transport on loopback, its
handshake, mate selection, events, and its `_upload` to the arena's mating server with
retries) and only replaces the thread: `step(now)` does one pass of the round's loop at the
simulation time `now`, once per control tick (the firmware's 20 ms step). The firmware's own
`mating_step` (firmware.runtime.service) then drives it from the life state unchanged.

The transport's clocks all count simulation time: its read budget and per-sender rates, and
its wall clock (the signatures' times, the 30 s replay window, certificate expiry), which is
the run's epoch plus the simulation time. With the real wall clock a robot that starts a
round judged the hellos waiting in its socket by their real age, so which it accepted
depended on how fast the machine ran the twin (seed 7: the spider's first round accepted 50
of them in one run and 24 in another at the same simulation time, and the parents agreed at
1355.50 s in some runs and 1355.14 s in others). The epoch is a whole second shared by the
run's robots, so message ages are differences of simulation times, rounded alike in every run.
"""

from __future__ import annotations

import logging

from firmware.config import RobotConfig
from firmware.mating.agent import MatingAgent, MatingEvent, Snapshot, read_body_text
from firmware.mating.credentials import MatingCredentials
from firmware.mating.handshake import Agreement, Handshake
from firmware.mating.selection import PeerInfo
from genome.genome import Genome


class SimTimeMatingAgent(MatingAgent):
    """A MatingAgent whose rounds advance by `step(now)` (simulation time), with no thread."""

    def __init__(
        self,
        config: RobotConfig,
        genome: Genome,
        logger: logging.Logger,
        credentials: MatingCredentials,
        seed: int,
        wall_epoch: int,
    ) -> None:
        super().__init__(config, genome, logger, credentials, seed=seed)
        self.now = 0.0
        # Simulation seconds for every clock of the transport, so how fast the machine runs
        # the twin cannot change which messages are read or accepted.
        self.transport.clock = lambda: self.now
        self.transport.wall_clock = lambda: wall_epoch + self.now
        self._handshake: Handshake | None = None
        self._snapshot = Snapshot()
        self._told = False

    @property
    def busy(self) -> bool:
        """Whether a round is running."""
        return self._handshake is not None

    def begin_round(self, snapshot: Snapshot) -> bool:
        """Start a round at the current simulation time unless one is running."""
        if self.busy or self._closing.is_set():
            return False
        self._stop.clear()
        if not self._certified():
            return True  # the round ended at once (event no_partner), as a thread's would
        me = PeerInfo(self.config.marker_id, self.config.name, snapshot.fitness, self.genome.body)
        self._handshake = Handshake(
            me, self.now, self._rng, self.selector, self.timing, self.body_text, read_body_text
        )
        self._snapshot = snapshot
        self._told = False
        return True

    def step(self, now: float) -> Agreement | None:
        """One pass of the round loop at simulation time `now`; the agreement when uploaded."""
        self.now = now
        handshake = self._handshake
        if handshake is None:
            return None
        try:
            for message in handshake.poll(now):
                self.transport.send(message)
            outcome = handshake.outcome
            if outcome is not None:
                if not self._told and outcome.agreement is not None:
                    self.events.put(MatingEvent("agreed", outcome.agreement))
                self._told = True
                if not handshake.lingering(now):
                    self._handshake = None
                    if outcome.agreement is None:
                        self.events.put(MatingEvent("no_partner", detail=outcome.reason))
                        return None
                    self._upload(outcome.agreement, self._snapshot)
                    return outcome.agreement
            elif self._stop.is_set() and handshake.phase in ("seeking", "proposing"):
                for message in handshake.cancel(now):
                    self.transport.send(message)
                self._handshake = None
                self.events.put(MatingEvent("no_partner", detail="cancelled"))
                return None
            for message in self.transport.receive(0.0):
                handshake.receive(message, now)
        except OSError as error:
            self.logger.error("mating round: network error: %s", error)
            self._handshake = None
            self.events.put(MatingEvent("no_partner", detail=f"network error: {error}"))
        return None

    def close(self, timeout_s: float = 2.0) -> None:
        """Stop rounds and close the socket."""
        self._closing.set()
        self._stop.set()
        self._handshake = None
        self.transport.close()
