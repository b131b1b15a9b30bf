"""The mating server's tables in the arena database (schema: arena.server.store migration 2).

Its own SQLite connection to the same WAL database: offers, completed pairs (matings) and
offspring. Storing an offer is one transaction; storing a pair's result (the mating row and
the child) is another, so a crash in between leaves two stored halves and no result, which
`complete_pairs` finds again after a restart.
"""

from __future__ import annotations

import json
import sqlite3
import threading
from dataclasses import dataclass
from pathlib import Path

from arena.server.store import DATABASE_NAME, Store, StoreError


@dataclass(frozen=True)
class OfferRow:
    """One robot's stored half of a pair."""

    pair: str
    robot: int
    partner: int
    name: str
    fitness: float | None
    genome: str
    heritage: str | None
    received_t: float


@dataclass(frozen=True)
class MatingRow:
    """A pair's result: a child (status born) or none (status no_child) and why."""

    pair: str
    parent_a: int
    parent_b: int
    status: str
    reason: str
    seed: int
    offspring: int | None
    completed_t: float


@dataclass(frozen=True)
class OffspringRow:
    """A child genome (canonical JSON text, lineage inside) and where it came from."""

    id: int
    pair: str
    name: str
    genome: str
    parent_a: int
    parent_b: int
    seed: int
    operations: tuple[str, ...]
    generation: int
    created_t: float


@dataclass(frozen=True)
class NewChild:
    """A child about to be stored."""

    name: str
    genome: str
    operations: tuple[str, ...]
    generation: int


_OFFER = "pair, robot, partner, name, fitness, genome, heritage, received_t"
_MATING = "pair, parent_a, parent_b, status, reason, seed, offspring, completed_t"
_OFFSPRING = "id, pair, name, genome, parent_a, parent_b, seed, operations, generation, created_t"


def _offspring(row: tuple[object, ...]) -> OffspringRow:
    ops = json.loads(str(row[7]))
    return OffspringRow(
        int(str(row[0])),
        str(row[1]),
        str(row[2]),
        str(row[3]),
        int(str(row[4])),
        int(str(row[5])),
        int(str(row[6])),
        tuple(str(op) for op in ops),
        int(str(row[8])),
        float(str(row[9])),
    )


class MatingStore:
    """Offers, matings and offspring; safe to share between threads."""

    def __init__(self, data_dir: Path) -> None:
        """Open the arena database in data_dir (migrating it first if needed)."""
        Store(data_dir).close()  # creates and migrates the schema
        try:
            self._db = sqlite3.connect(
                data_dir / DATABASE_NAME, check_same_thread=False, isolation_level=None, timeout=10
            )
            self._db.execute("PRAGMA journal_mode=WAL")
            self._db.execute("PRAGMA synchronous=NORMAL")
        except sqlite3.Error as exc:
            raise StoreError(f"{data_dir}: cannot open the arena database: {exc}") from exc
        self._lock = threading.Lock()

    def close(self) -> None:
        """Close the connection."""
        with self._lock:
            self._db.close()

    def add_offer(self, offer: OfferRow) -> tuple[OfferRow | None, OfferRow | None]:
        """Store an offer unless (pair, robot) is stored; (the stored one if it was, the other
        half if present), in one transaction."""
        with self._lock:
            self._db.execute("BEGIN IMMEDIATE")
            try:
                rows = self._db.execute(
                    f"SELECT {_OFFER} FROM mating_offers WHERE pair = ?", (offer.pair,)
                ).fetchall()
                halves = {int(r[1]): OfferRow(*r) for r in rows}
                existing = halves.get(offer.robot)
                if existing is None:
                    self._db.execute(
                        f"INSERT INTO mating_offers ({_OFFER}) VALUES (?, ?, ?, ?, ?, ?, ?, ?)",
                        (
                            offer.pair,
                            offer.robot,
                            offer.partner,
                            offer.name,
                            offer.fitness,
                            offer.genome,
                            offer.heritage,
                            offer.received_t,
                        ),
                    )
                self._db.execute("COMMIT")
            except sqlite3.Error:
                self._db.execute("ROLLBACK")
                raise
        return existing, halves.get(offer.partner)

    def halves(self, pair: str) -> list[OfferRow]:
        """The stored halves of a pair, by robot."""
        with self._lock:
            rows = self._db.execute(
                f"SELECT {_OFFER} FROM mating_offers WHERE pair = ? ORDER BY robot", (pair,)
            ).fetchall()
        return [OfferRow(*r) for r in rows]

    def mating(self, pair: str) -> MatingRow | None:
        """A pair's result, if it has one."""
        with self._lock:
            row = self._db.execute(
                f"SELECT {_MATING} FROM matings WHERE pair = ?", (pair,)
            ).fetchone()
        return None if row is None else MatingRow(*row)

    def complete_pairs(self) -> list[str]:
        """Pairs with both halves stored and no result yet, oldest first."""
        with self._lock:
            rows = self._db.execute(
                "SELECT o.pair FROM mating_offers o LEFT JOIN matings m ON m.pair = o.pair "
                "WHERE m.pair IS NULL GROUP BY o.pair HAVING COUNT(*) = 2 "
                "ORDER BY MAX(o.received_t)"
            ).fetchall()
        return [str(r[0]) for r in rows]

    def waiting_halves(self) -> int:
        """Offers whose partner's half has not arrived."""
        with self._lock:
            row = self._db.execute(
                "SELECT COUNT(*) FROM (SELECT pair FROM mating_offers GROUP BY pair "
                "HAVING COUNT(*) = 1)"
            ).fetchone()
        return int(row[0])

    def record(
        self,
        pair: str,
        parents: tuple[int, int],
        seed: int,
        child: NewChild | None,
        reason: str,
        now: float,
    ) -> MatingRow:
        """Store a pair's result (and its child) in one transaction; an existing result wins."""
        with self._lock:
            self._db.execute("BEGIN IMMEDIATE")
            try:
                row = self._db.execute(
                    f"SELECT {_MATING} FROM matings WHERE pair = ?", (pair,)
                ).fetchone()
                if row is not None:
                    self._db.execute("COMMIT")
                    return MatingRow(*row)
                child_id = None
                if child is not None:
                    cursor = self._db.execute(
                        f"INSERT INTO offspring ({_OFFSPRING.removeprefix('id, ')}) "
                        "VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?)",
                        (
                            pair,
                            child.name,
                            child.genome,
                            parents[0],
                            parents[1],
                            seed,
                            json.dumps(list(child.operations)),
                            child.generation,
                            now,
                        ),
                    )
                    child_id = cursor.lastrowid
                status = "born" if child is not None else "no_child"
                result = MatingRow(
                    pair, parents[0], parents[1], status, reason, seed, child_id, now
                )
                self._db.execute(
                    f"INSERT INTO matings ({_MATING}) VALUES (?, ?, ?, ?, ?, ?, ?, ?)",
                    (pair, parents[0], parents[1], status, reason, seed, child_id, now),
                )
                self._db.execute("COMMIT")
            except sqlite3.Error:
                self._db.execute("ROLLBACK")
                raise
        return result

    def offspring(self, child_id: int) -> OffspringRow | None:
        """One child."""
        with self._lock:
            row = self._db.execute(
                f"SELECT {_OFFSPRING} FROM offspring WHERE id = ?", (child_id,)
            ).fetchone()
        return None if row is None else _offspring(row)

    def all_offspring(self) -> list[OffspringRow]:
        """Every child, oldest first."""
        with self._lock:
            rows = self._db.execute(f"SELECT {_OFFSPRING} FROM offspring ORDER BY id").fetchall()
        return [_offspring(r) for r in rows]

    def setting(self, key: str) -> str | None:
        """A stored setting."""
        with self._lock:
            row = self._db.execute("SELECT value FROM settings WHERE key = ?", (key,)).fetchone()
        return None if row is None else str(row[0])

    def set_setting(self, key: str, value: str) -> None:
        """Store a setting."""
        with self._lock:
            self._db.execute(
                "INSERT INTO settings (key, value) VALUES (?, ?) "
                "ON CONFLICT(key) DO UPDATE SET value = excluded.value",
                (key, value),
            )
