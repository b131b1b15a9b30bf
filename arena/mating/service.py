"""The mating server: takes robots' offers, pairs the two halves, makes and stores the child.

An offer (firmware.mating.offers) comes in a request signed by the offering robot's own key
(the API checks it: arena.server.api.context), names that robot, has its genome parsed and
held to the hardware limits, then stored. When a pair's second half arrives both must name
each other; the child is then made with genome.variation.reproduce, parent A being the lower
robot id and the seed derived from the pair id (so the same pair always makes the same
child, in whichever order the halves came), checked against the limits again and stored with
the pair's result in one transaction. With reproduction stopped (the kill switch, persisted)
offers are still stored but no child is made; starting again makes the children of every
complete pair. So does a restart.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import logging
import math
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from arena.mating.store import MatingRow, MatingStore, NewChild, OfferRow, OffspringRow
from firmware.mating.messages import MAX_NAME, MAX_ROBOT, pair_robots
from genome.formats.canonical_json import parse_json, write_json
from genome.formats.common import GenomeFileError
from genome.genome import Genome
from genome.validation import DEFAULT_LIMITS, Limits, body_errors
from genome.variation import VariationConfig, reproduce

log = logging.getLogger(__name__)

REPRODUCTION_KEY = "reproduction"
MAX_GENOME_TEXT = 1_000_000


class OfferRefusedError(Exception):
    """An offer the server does not take: HTTP status and the reason."""

    def __init__(self, status: int, message: str) -> None:
        super().__init__(message)
        self.status = status
        self.message = message


# Whether a robot may offer now: None, or the (HTTP status, reason) of the refusal.
Eligibility = Callable[[int], tuple[int, str] | None]


@dataclass(frozen=True)
class OfferAnswer:
    """What the server tells the robot: HTTP status and the pair's state."""

    http_status: int
    pair: str
    robot: int
    status: str  # waiting | held | born | no_child
    duplicate: bool
    offspring: int | None = None
    reason: str = ""

    def to_json(self) -> dict[str, Any]:
        """The answer's JSON body."""
        return {
            "pair": self.pair,
            "robot": self.robot,
            "status": self.status,
            "duplicate": self.duplicate,
            "offspring": self.offspring,
            "reason": self.reason,
        }


def pair_seed(pair: str) -> int:
    """The variation seed of a pair: the first 63 bits of SHA-256 of its id."""
    return int.from_bytes(hashlib.sha256(pair.encode("utf-8")).digest()[:8], "big") >> 1


def _field(body: dict[str, Any], key: str) -> Any:
    if key not in body:
        raise OfferRefusedError(400, f"body.{key}: missing")
    return body[key]


def _robot(body: dict[str, Any], key: str) -> int:
    value = _field(body, key)
    if isinstance(value, bool) or not isinstance(value, int) or not 0 <= value <= MAX_ROBOT:
        raise OfferRefusedError(400, f"body.{key}: must be a marker id 0..{MAX_ROBOT}")
    return value


class MatingService:
    """The arena's mating server over its store; thread-safe."""

    def __init__(
        self,
        data_dir: Path,
        limits: Limits = DEFAULT_LIMITS,
        clock: Callable[[], float] = time.time,
        eligibility: Eligibility | None = None,
    ) -> None:
        """Open the store and make the children of pairs completed before a crash."""
        self.store = MatingStore(data_dir)
        self.eligibility = eligibility
        self.data_dir = data_dir
        self.limits = limits
        self.variation = VariationConfig(limits=limits)
        self._clock = clock
        self._making = threading.Lock()
        self.complete_pending()

    def close(self) -> None:
        """Close the store."""
        self.store.close()

    # --- the kill switch -----------------------------------------------------------------

    @property
    def running(self) -> bool:
        """Whether children are made (False after stop until start)."""
        return self.store.setting(REPRODUCTION_KEY) != "stopped"

    def stop(self) -> None:
        """Stop reproduction: offers are kept, no child is made."""
        self.store.set_setting(REPRODUCTION_KEY, "stopped")
        log.warning("reproduction stopped (kill switch)")

    def start(self) -> list[MatingRow]:
        """Start reproduction again; the results of the pairs completed meanwhile."""
        self.store.set_setting(REPRODUCTION_KEY, "running")
        log.info("reproduction started")
        return self.complete_pending()

    def status(self) -> dict[str, Any]:
        """The kill switch and how many pairs wait."""
        return {
            "running": self.running,
            "waiting_halves": self.store.waiting_halves(),
            "held_pairs": len(self.store.complete_pairs()),
            "offspring": len(self.store.all_offspring()),
        }

    # --- offers --------------------------------------------------------------------------

    def _read_offer(self, body: dict[str, Any]) -> tuple[OfferRow, Genome]:
        if body.get("kind") != "offer":
            raise OfferRefusedError(400, 'body.kind: must be "offer"')
        pair = _field(body, "pair")
        robots = pair_robots(pair) if isinstance(pair, str) else None
        if robots is None:
            raise OfferRefusedError(
                400, "body.pair: must look like '<proposer>-<acceptor>-<16 hex>'"
            )
        robot, partner = _robot(body, "robot"), _robot(body, "partner")
        if {robot, partner} != set(robots) or robot == partner:
            raise OfferRefusedError(
                400, f"body.pair: {pair} does not name robot {robot} and partner {partner}"
            )
        name = body.get("name", "")
        if not isinstance(name, str) or len(name) > MAX_NAME:
            raise OfferRefusedError(400, f"body.name: a string of at most {MAX_NAME} characters")
        fitness = body.get("fitness")
        if fitness is not None and (
            isinstance(fitness, bool)
            or not isinstance(fitness, int | float)
            or not math.isfinite(fitness)
        ):
            raise OfferRefusedError(400, "body.fitness: a finite number or null")
        text = _field(body, "genome")
        if not isinstance(text, str) or len(text) > MAX_GENOME_TEXT:
            raise OfferRefusedError(400, "body.genome: the canonical JSON genome as a string")
        heritage = body.get("heritage")
        if heritage is not None:
            from firmware.learning.seeding import heritage_from_json

            try:
                heritage_from_json(heritage, "body.heritage")
            except ValueError as exc:
                raise OfferRefusedError(422, str(exc)) from None
        source = f"offer {pair} robot {robot} genome"
        try:
            parsed = parse_json(text, source)
        except GenomeFileError as exc:
            raise OfferRefusedError(422, str(exc)) from None
        genome = parsed.genome
        errors = body_errors(genome.body, self.limits)
        if errors:
            line = parsed.line_of.get(errors[0].part_id) if errors[0].part_id else None
            raise OfferRefusedError(422, str(GenomeFileError(source, line, str(errors[0]))))
        row = OfferRow(
            pair,
            robot,
            partner,
            name or f"robot{robot}",
            None if fitness is None else float(fitness),
            text,
            None if heritage is None else json.dumps(heritage, separators=(",", ":")),
            self._clock(),
        )
        return row, genome

    def offer(self, body: Any, signer: int) -> OfferAnswer:
        """Take one offer (the parsed JSON body of a request that robot `signer`'s key signed:
        the API checks the signature); OfferRefusedError if not."""
        if not isinstance(body, dict):
            raise OfferRefusedError(400, "body: must be a JSON object")
        row, _ = self._read_offer(body)
        if row.robot != signer:
            raise OfferRefusedError(
                403, f"body.robot: {row.robot} is not robot {signer}, whose key signed the offer"
            )
        if self.eligibility is not None and not any(
            h.robot == row.robot for h in self.store.halves(row.pair)
        ):  # a new half (a repeated one is answered as before, whatever the robot does now)
            refusal = self.eligibility(row.robot)
            if refusal is not None:
                raise OfferRefusedError(*refusal)
        existing, other = self.store.add_offer(row)
        if existing is not None and existing.genome != row.genome:
            raise OfferRefusedError(
                409, f"pair {row.pair}: robot {row.robot} already offered a different genome"
            )
        duplicate = existing is not None
        if other is None:
            return OfferAnswer(
                202 if not duplicate else 200, row.pair, row.robot, "waiting", duplicate
            )
        if other.partner != row.robot:
            raise OfferRefusedError(
                409, f"pair {row.pair}: the other half names robot {other.partner}"
            )
        result = self.store.mating(row.pair)
        if result is None and self.running:
            result = self._make(row.pair)
        if result is None:
            return OfferAnswer(
                202 if not duplicate else 200,
                row.pair,
                row.robot,
                "held",
                duplicate,
                reason="reproduction is stopped",
            )
        status = 200 if duplicate or result.status != "born" else 201
        return OfferAnswer(
            status, row.pair, row.robot, result.status, duplicate, result.offspring, result.reason
        )

    # --- children ------------------------------------------------------------------------

    def _parent(self, half: OfferRow) -> Genome:
        genome = parse_json(half.genome, f"pair {half.pair} robot {half.robot}").genome
        return genome if genome.name is not None else dataclasses.replace(genome, name=half.name)

    def _make(self, pair: str) -> MatingRow | None:
        """Make and store the child of a complete pair (None when stopped or incomplete)."""
        with self._making:
            done = self.store.mating(pair)
            if done is not None:
                return done
            if not self.running:
                return None
            halves = self.store.halves(pair)
            if len(halves) != 2 or halves[0].partner != halves[1].robot:
                return None
            a, b = halves  # by robot id: parent A is the lower one
            seed = pair_seed(pair)
            result = reproduce(
                self._parent(a), self._parent(b), seed, self.variation, f"child-{pair[-16:-8]}"
            )
            child = None
            reason = result.reason
            if result.child is not None:
                errors = body_errors(result.child.body, self.limits)
                if errors:
                    reason = f"the child breaks the hardware limits: {errors[0]}"
                else:
                    genome = result.child
                    child = NewChild(
                        genome.name or pair,
                        write_json(genome),
                        result.operations,
                        genome.lineage.generation,
                    )
            row = self.store.record(pair, (a.robot, b.robot), seed, child, reason, self._clock())
            log.info("pair %s: %s (%s)", pair, row.status, row.reason)
            return row

    def complete_pending(self) -> list[MatingRow]:
        """Make the children of every complete pair without a result (unless stopped)."""
        made: list[MatingRow] = []
        if not self.running:
            return made
        for pair in self.store.complete_pairs():
            row = self._make(pair)
            if row is not None:
                made.append(row)
        return made

    # --- reading -------------------------------------------------------------------------

    def offspring(self) -> list[OffspringRow]:
        """Every child, oldest first."""
        return self.store.all_offspring()

    def child(self, child_id: int) -> tuple[OffspringRow, list[OfferRow]] | None:
        """A child and its parents' offers."""
        row = self.store.offspring(child_id)
        if row is None:
            return None
        return row, self.store.halves(row.pair)
