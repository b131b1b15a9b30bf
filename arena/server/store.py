"""The arena's SQLite store (WAL): robots, downsampled fixes and evaluation windows.

The schema is versioned with PRAGMA user_version; MIGRATIONS[i] takes version i to i + 1,
so later features (mating, offspring) append a migration and never edit an old one.
"""

from __future__ import annotations

import sqlite3
import threading
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path

from arena.server.trails import Sample, Window

DATABASE_NAME = "arena.sqlite3"
BUSY_TIMEOUT_S = 5.0  # sqlite3's default

MIGRATIONS: tuple[str, ...] = (
    """
    CREATE TABLE robots (
        marker INTEGER PRIMARY KEY,
        name TEXT,
        key_hash TEXT,
        state TEXT,
        state_t REAL,
        path REAL NOT NULL DEFAULT 0,
        anchor_x REAL,
        anchor_y REAL,
        last_t REAL,
        last_x REAL,
        last_y REAL,
        last_heading REAL,
        created_t REAL NOT NULL
    );
    CREATE TABLE fixes (
        marker INTEGER NOT NULL REFERENCES robots(marker),
        t REAL NOT NULL,
        x REAL NOT NULL,
        y REAL NOT NULL,
        heading REAL NOT NULL,
        path REAL NOT NULL
    );
    CREATE INDEX fixes_by_marker_time ON fixes (marker, t);
    CREATE TABLE evaluations (
        id INTEGER PRIMARY KEY AUTOINCREMENT,
        marker INTEGER NOT NULL REFERENCES robots(marker),
        start_t REAL NOT NULL,
        start_x REAL,
        start_y REAL,
        start_heading REAL,
        start_path REAL NOT NULL,
        end_t REAL,
        displacement REAL,
        path REAL,
        duration REAL,
        speed REAL,
        online REAL
    );
    CREATE INDEX evaluations_by_marker ON evaluations (marker, start_t);
    """,
    # 1 -> 2: the mating server (arena.mating.store): offers, completed pairs, offspring.
    """
    CREATE TABLE mating_offers (
        pair TEXT NOT NULL,
        robot INTEGER NOT NULL,
        partner INTEGER NOT NULL,
        name TEXT NOT NULL,
        fitness REAL,
        genome TEXT NOT NULL,
        heritage TEXT,
        received_t REAL NOT NULL,
        PRIMARY KEY (pair, robot)
    );
    CREATE TABLE offspring (
        id INTEGER PRIMARY KEY AUTOINCREMENT,
        pair TEXT NOT NULL UNIQUE,
        name TEXT NOT NULL,
        genome TEXT NOT NULL,
        parent_a INTEGER NOT NULL,
        parent_b INTEGER NOT NULL,
        seed INTEGER NOT NULL,
        operations TEXT NOT NULL,
        generation INTEGER NOT NULL,
        created_t REAL NOT NULL
    );
    CREATE TABLE matings (
        pair TEXT PRIMARY KEY,
        parent_a INTEGER NOT NULL,
        parent_b INTEGER NOT NULL,
        status TEXT NOT NULL,
        reason TEXT NOT NULL,
        seed INTEGER NOT NULL,
        offspring INTEGER REFERENCES offspring(id),
        completed_t REAL NOT NULL
    );
    CREATE TABLE settings (
        key TEXT PRIMARY KEY,
        value TEXT NOT NULL
    );
    """,
    # 2 -> 3: whether a closed window could be scored, and why not (NULL: closed before 3).
    """
    ALTER TABLE evaluations ADD COLUMN valid INTEGER;
    ALTER TABLE evaluations ADD COLUMN reason TEXT;
    """,
    # 3 -> 4: robots are known by their Ed25519 public keys; the hashes of the shared-secret
    # keys of before are dropped (those keys no longer open anything).
    """
    ALTER TABLE robots ADD COLUMN public_key TEXT;
    UPDATE robots SET key_hash = NULL;
    """,
)


class StoreError(Exception):
    """The data folder or its database cannot be used."""


@dataclass(frozen=True)
class RobotRow:
    """A robot as stored: identity, life state, trail totals and last fix."""

    marker: int
    name: str | None
    public_key: str | None
    state: str | None
    state_t: float | None
    path: float
    anchor: tuple[float, float] | None
    last: Sample | None
    created_t: float


@dataclass(frozen=True)
class EvaluationRow:
    """An evaluation window; end_t is None while it is open, valid None if closed before v3."""

    id: int
    marker: int
    window: Window
    end_t: float | None
    displacement: float | None
    path: float | None
    duration: float | None
    speed: float | None
    online: float | None
    valid: bool | None = None
    reason: str | None = None


@dataclass(frozen=True)
class ClosedWindow:
    """The fitness values written when a window closes."""

    end_t: float
    displacement: float
    path: float
    duration: float
    speed: float
    online: float
    valid: bool
    reason: str | None


class Store:
    """One SQLite database in a data folder; safe to share between threads."""

    def __init__(self, data_dir: Path, busy_timeout_s: float = BUSY_TIMEOUT_S) -> None:
        """Open (creating and migrating if needed) the database in data_dir.

        A write waits up to busy_timeout_s for another connection's lock, then raises
        sqlite3.OperationalError ("database is locked").
        """
        try:
            data_dir.mkdir(parents=True, exist_ok=True)
            self.path = data_dir / DATABASE_NAME
            self._db = sqlite3.connect(
                self.path, timeout=busy_timeout_s, check_same_thread=False, isolation_level=None
            )
            self._db.execute("PRAGMA journal_mode=WAL")
            self._db.execute("PRAGMA synchronous=NORMAL")
            self._db.execute("PRAGMA foreign_keys=ON")
        except (OSError, sqlite3.Error) as exc:
            raise StoreError(f"{data_dir}: cannot open the arena database: {exc}") from exc
        self._lock = threading.Lock()
        self._migrate()

    @property
    def version(self) -> int:
        """The schema version of the open database."""
        with self._lock:
            row = self._db.execute("PRAGMA user_version").fetchone()
        return int(row[0])

    def _migrate(self) -> None:
        current = self.version
        if current > len(MIGRATIONS):
            raise StoreError(
                f"{self.path}: schema version {current} is newer than this program "
                f"({len(MIGRATIONS)})"
            )
        with self._lock:
            for version in range(current, len(MIGRATIONS)):
                try:
                    self._db.execute("BEGIN IMMEDIATE")
                    for statement in MIGRATIONS[version].split(";"):
                        if statement.strip():
                            self._db.execute(statement)
                    self._db.execute(f"PRAGMA user_version = {version + 1}")
                    self._db.execute("COMMIT")
                except sqlite3.Error as exc:
                    self._db.execute("ROLLBACK")
                    raise StoreError(
                        f"{self.path}: migration to version {version + 1}: {exc}"
                    ) from exc

    def close(self) -> None:
        """Close the database."""
        with self._lock:
            self._db.close()

    def ensure_robot(self, marker: int, now: float) -> None:
        """Create the robot's row if it does not exist yet."""
        with self._lock:
            self._db.execute(
                "INSERT OR IGNORE INTO robots (marker, created_t) VALUES (?, ?)", (marker, now)
            )

    def set_identity(
        self, marker: int, name: str | None, public_key: str | None, now: float
    ) -> None:
        """Set a robot's name and public key (None keeps the stored value)."""
        with self._lock:
            self._db.execute("BEGIN")
            try:
                self._db.execute(
                    "INSERT OR IGNORE INTO robots (marker, created_t) VALUES (?, ?)", (marker, now)
                )
                self._db.execute(
                    "UPDATE robots SET name = COALESCE(?, name), "
                    "public_key = COALESCE(?, public_key) WHERE marker = ?",
                    (name, public_key, marker),
                )
                self._db.execute("COMMIT")
            except sqlite3.Error:
                self._db.execute("ROLLBACK")  # else the open transaction refuses every retry
                raise

    def clear_public_key(self, marker: int) -> None:
        """Forget a robot's public key (revoked)."""
        with self._lock:
            self._db.execute("UPDATE robots SET public_key = NULL WHERE marker = ?", (marker,))

    def set_state(self, marker: int, state: str, t: float) -> None:
        """Record a robot's reported life state."""
        with self._lock:
            self._db.execute(
                "UPDATE robots SET state = ?, state_t = ? WHERE marker = ?", (state, t, marker)
            )

    def write_trails(
        self,
        robots: Iterable[tuple[int, float, tuple[float, float] | None, Sample | None]],
        fixes: Sequence[tuple[int, Sample]],
    ) -> None:
        """In one transaction: each robot's trail totals and last sample, and new fix rows."""
        with self._lock:
            self._db.execute("BEGIN")
            try:
                for marker, path, anchor, last in robots:
                    self._db.execute(
                        "INSERT OR IGNORE INTO robots (marker, created_t) VALUES (?, ?)",
                        (marker, last.t if last else 0.0),
                    )
                    self._db.execute(
                        "UPDATE robots SET path = ?, anchor_x = ?, anchor_y = ?, last_t = ?, "
                        "last_x = ?, last_y = ?, last_heading = ? WHERE marker = ?",
                        (
                            path,
                            anchor[0] if anchor else None,
                            anchor[1] if anchor else None,
                            last.t if last else None,
                            last.x if last else None,
                            last.y if last else None,
                            last.heading if last else None,
                            marker,
                        ),
                    )
                self._db.executemany(
                    "INSERT INTO fixes (marker, t, x, y, heading, path) VALUES (?, ?, ?, ?, ?, ?)",
                    [(m, s.t, s.x, s.y, s.heading, s.path) for m, s in fixes],
                )
                self._db.execute("COMMIT")
            except sqlite3.Error:
                self._db.execute("ROLLBACK")
                raise

    def open_window(
        self, marker: int, window: Window, closing: ClosedWindow | None
    ) -> EvaluationRow:
        """Close the robot's open window (with its fitness) and open a new one, atomically."""
        with self._lock:
            self._db.execute("BEGIN")
            try:
                self._db.execute(
                    "INSERT OR IGNORE INTO robots (marker, created_t) VALUES (?, ?)",
                    (marker, window.t),
                )
                if closing is not None:
                    self._db.execute(
                        "UPDATE evaluations SET end_t = ?, displacement = ?, path = ?, "
                        "duration = ?, speed = ?, online = ?, valid = ?, reason = ? "
                        "WHERE marker = ? AND end_t IS NULL",
                        (
                            closing.end_t,
                            closing.displacement,
                            closing.path,
                            closing.duration,
                            closing.speed,
                            closing.online,
                            int(closing.valid),
                            closing.reason,
                            marker,
                        ),
                    )
                cursor = self._db.execute(
                    "INSERT INTO evaluations (marker, start_t, start_x, start_y, start_heading, "
                    "start_path) VALUES (?, ?, ?, ?, ?, ?)",
                    (marker, window.t, window.x, window.y, window.heading, window.path),
                )
                self._db.execute("COMMIT")
            except sqlite3.Error:
                self._db.execute("ROLLBACK")
                raise
        row_id = cursor.lastrowid
        assert row_id is not None
        return EvaluationRow(row_id, marker, window, None, None, None, None, None, None)

    def fill_window_start(self, evaluation: int, window: Window) -> None:
        """Set a window's start position once the robot is first seen in it."""
        with self._lock:
            self._db.execute(
                "UPDATE evaluations SET start_x = ?, start_y = ?, start_heading = ?, "
                "start_path = ? WHERE id = ?",
                (window.x, window.y, window.heading, window.path, evaluation),
            )

    def robots(self) -> list[RobotRow]:
        """Every stored robot, by marker."""
        with self._lock:
            rows = self._db.execute(
                "SELECT marker, name, public_key, state, state_t, path, anchor_x, anchor_y, "
                "last_t, last_x, last_y, last_heading, created_t FROM robots ORDER BY marker"
            ).fetchall()
        result = []
        for r in rows:
            anchor = (r[6], r[7]) if r[6] is not None else None
            last = Sample(r[8], r[9], r[10], r[11], r[5]) if r[8] is not None else None
            result.append(RobotRow(r[0], r[1], r[2], r[3], r[4], r[5], anchor, last, r[12]))
        return result

    def open_evaluation(self, marker: int) -> EvaluationRow | None:
        """The robot's open evaluation window, if any."""
        rows = self.evaluations(marker, open_only=True)
        return rows[-1] if rows else None

    def evaluations(
        self, marker: int, open_only: bool = False, limit: int | None = None
    ) -> list[EvaluationRow]:
        """The robot's evaluation windows (the newest `limit` of them), oldest first."""
        query = (
            "SELECT id, marker, start_t, start_x, start_y, start_heading, start_path, end_t, "
            "displacement, path, duration, speed, online, valid, reason FROM evaluations "
            "WHERE marker = ?"
        )
        if open_only:
            query += " AND end_t IS NULL"
        with self._lock:
            rows = self._db.execute(
                query + " ORDER BY id DESC LIMIT ?", (marker, -1 if limit is None else limit)
            ).fetchall()
        return [
            EvaluationRow(
                r[0],
                r[1],
                Window(r[2], r[3], r[4], r[5], r[6]),
                r[7],
                r[8],
                r[9],
                r[10],
                r[11],
                r[12],
                None if r[13] is None else bool(r[13]),
                r[14],
            )
            for r in reversed(rows)
        ]

    def count_evaluations(self, marker: int) -> int:
        """How many evaluation windows the robot has had, the open one included."""
        with self._lock:
            row = self._db.execute(
                "SELECT COUNT(*) FROM evaluations WHERE marker = ?", (marker,)
            ).fetchone()
        return int(row[0])

    def fixes(self, marker: int, since: float) -> list[Sample]:
        """The robot's stored samples at or after time since, oldest first."""
        with self._lock:
            rows = self._db.execute(
                "SELECT t, x, y, heading, path FROM fixes WHERE marker = ? AND t >= ? ORDER BY t",
                (marker, since),
            ).fetchall()
        return [Sample(*r) for r in rows]
