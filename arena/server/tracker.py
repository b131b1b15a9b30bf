"""The live tracker: every robot's trail, identity and life state, shared by all servers.

Thread-safe. Every change is applied in memory at once, under the tracker's lock; no store
I/O happens under it, so a locked database never stalls the readers. A robot's changes
(identity, life state, window opened or its start seen) are queued in order and written just
after by the thread that made them (the request), or by the next flush if the store refused;
trail totals and downsampled fixes reach the store in one transaction every flush interval
(and on close).
"""

from __future__ import annotations

import logging
import math
import threading
import time
from collections import deque
from collections.abc import Callable, Iterable
from dataclasses import dataclass

from arena.server.config import ServerConfig
from arena.server.store import ClosedWindow, EvaluationRow, Store
from arena.server.trails import (
    DirectedFitness,
    FitnessReport,
    Sample,
    Trail,
    TrailState,
    Window,
)
from arena.vision.pose_filter import Fix
from firmware.navigation.pose import Pose

LIFE_STATES = ("learning", "evaluating", "fertile", "mating", "cooldown")

log = logging.getLogger(__name__)


class UnknownRobotError(LookupError):
    """No robot with this marker has been configured, registered or seen."""

    def __init__(self, marker: int) -> None:
        super().__init__(f"marker {marker}: unknown robot")
        self.marker = marker


class NoFixError(LookupError):
    """The robot is known but the camera has not seen it yet."""

    def __init__(self, marker: int) -> None:
        super().__init__(f"marker {marker}: no position fix yet")
        self.marker = marker


@dataclass(frozen=True)
class Position:
    """A robot's latest smoothed position and how old it is (s)."""

    marker: int
    sample: Sample
    age: float


@dataclass(frozen=True)
class RobotView:
    """What the dashboard and /api/robots show about one robot."""

    marker: int
    name: str | None
    state: str | None
    state_t: float | None
    position: Position | None
    report: FitnessReport


@dataclass(frozen=True)
class Evaluations:
    """A robot's evaluation windows over its life: the closed ones as stored, and the open one.

    `total` counts every window the robot has had; `closed` are the newest that were asked
    for, oldest first; `open` is the current window's fitness so far (None if it is not
    among those asked for).
    """

    total: int
    closed: tuple[EvaluationRow, ...]
    open: FitnessReport | None


_Write = Callable[[Store], object]


@dataclass(eq=False)
class _WindowRow:
    """An evaluation window's row in the store; id is None until the row is written."""

    id: int | None = None


@dataclass
class _Robot:
    trail: Trail
    name: str | None = None
    public_key: str | None = None
    state: str | None = None
    state_t: float | None = None
    stored_t: float = -math.inf
    evaluation: _WindowRow | None = None


class Tracker:
    """Trails of all robots, fed by fix sources, queried by the HTTP and TCP servers."""

    def __init__(
        self, config: ServerConfig, store: Store | None, clock: Callable[[], float] | None = None
    ) -> None:
        """A tracker restored from the store; clock None means "now is the newest fix time"."""
        self.config = config
        self._store = store
        self._lock = threading.RLock()
        self._robots: dict[int, _Robot] = {}
        self._dirty: set[int] = set()
        self._pending: list[tuple[int, Sample]] = []
        self._writes: deque[_Write] = deque()  # store writes to do, in order
        self._writing = threading.Lock()  # one thread writes them at a time (taken before _lock)
        self._clock = clock
        self._fix_time = 0.0
        if store is not None:
            self._restore(store)

    def now(self) -> float:
        """The tracker's clock (seconds)."""
        return self._clock() if self._clock is not None else self._fix_time

    def _restore(self, store: Store) -> None:
        params = self.config.trail
        for row in store.robots():
            open_row = store.open_evaluation(row.marker)
            window = open_row.window if open_row else Window(row.created_t, path=row.path)
            points: tuple[tuple[float, float, float], ...] = ()
            history: tuple[Sample, ...] = ()
            if row.last is not None:
                samples = store.fixes(
                    row.marker, min(window.t, row.last.t - params.online_window_s)
                )
                points = tuple((s.t, s.x, s.y) for s in samples if s.t > window.t)
                if window.x is not None and window.y is not None:
                    points = ((window.t, window.x, window.y), *points)
                history = tuple(
                    s for s in samples if s.t >= row.last.t - params.online_window_s - 1.0
                )
                if not history or history[-1].t < row.last.t:
                    history = (*history, row.last)
                self._fix_time = max(self._fix_time, row.last.t)
            state = TrailState(row.path, row.anchor, window, row.last, points, history)
            self._robots[row.marker] = _Robot(
                Trail.restore(params, state),
                row.name,
                row.public_key,
                row.state,
                row.state_t,
                row.last.t if row.last else -math.inf,
                _WindowRow(open_row.id) if open_row else None,
            )
        log.info("restored %d robots from %s", len(self._robots), store.path)

    def register(self, marker: int, name: str | None, public_key: str | None) -> None:
        """Make a robot known (configured or registered by an admin) with its name and public
        key (None keeps what is known)."""
        with self._lock:
            robot = self._robots.get(marker)
            if robot is None:
                robot = self._new_robot(marker)
            if name is not None:
                robot.name = name
            if public_key is not None:
                robot.public_key = public_key
            now = self.now()
            self._queue(lambda store: store.set_identity(marker, name, public_key, now))
        self._write_queued()

    def _new_robot(self, marker: int) -> _Robot:
        robot = _Robot(Trail(self.config.trail, self.now()))
        self._robots[marker] = robot
        self._open_row(marker, robot, None)
        return robot

    def _queue(self, write: _Write) -> None:
        """Queue a store write behind the earlier ones (the caller holds the lock)."""
        if self._store is not None:
            self._writes.append(write)

    def _open_row(self, marker: int, robot: _Robot, closing: ClosedWindow | None) -> None:
        """Queue closing the robot's window row and opening one for its new window."""
        if self._store is None:
            return
        row, window = _WindowRow(), robot.trail.window
        robot.evaluation = row

        def write(store: Store) -> None:
            row.id = store.open_window(marker, window, closing).id

        self._queue(write)

    def _fill_row(self, robot: _Robot) -> None:
        """Queue writing the window's start, now that the robot has been seen in it."""
        row, window = robot.evaluation, robot.trail.window
        if row is None:
            return

        def write(store: Store) -> None:
            assert row.id is not None, "the row's own open_window is queued before this"
            store.fill_window_start(row.id, window)

        self._queue(write)

    def _write_queued(self) -> None:
        """Do the queued store writes in order, outside the lock; one that fails stays first.

        Raises what the store raised (sqlite3.OperationalError when it is locked: the API
        answers 503 with Retry-After); the next call, or the next flush, writes it again.
        """
        if self._store is None:
            return
        with self._writing:  # only the holder pops, so the first write stays put meanwhile
            while True:
                with self._lock:
                    if not self._writes:
                        return
                    write = self._writes[0]
                write(self._store)
                with self._lock:
                    self._writes.popleft()

    def _robot(self, marker: int) -> _Robot:
        robot = self._robots.get(marker)
        if robot is None:
            raise UnknownRobotError(marker)
        return robot

    def known(self, marker: int) -> bool:
        """Whether this marker belongs to a known robot."""
        with self._lock:
            return marker in self._robots

    def state(self, marker: int) -> str | None:
        """The robot's last reported life state (None: never reported); UnknownRobotError."""
        with self._lock:
            return self._robot(marker).state

    def public_key(self, marker: int) -> str | None:
        """The robot's registered public key (64 hex digits), if it has one."""
        with self._lock:
            robot = self._robots.get(marker)
            return robot.public_key if robot else None

    def any_public_key(self) -> bool:
        """Whether any robot has a registered public key (then every robot must sign)."""
        with self._lock:
            return any(r.public_key is not None for r in self._robots.values())

    def revoke(self, marker: int) -> bool:
        """Forget the robot's public key (it must be registered again); False if it had none."""
        with self._lock:
            robot = self._robot(marker)
            had = robot.public_key is not None
            robot.public_key = None
            self._queue(lambda store: store.clear_public_key(marker))
        self._write_queued()
        return had

    def ingest(self, fixes: Iterable[Fix]) -> tuple[int, int]:
        """Apply fixes (any markers, any order); returns (accepted, ignored as out of order)."""
        accepted = ignored = 0
        period = 1.0 / self.config.store_fix_hz
        with self._lock:
            for fix in sorted(fixes, key=lambda f: f.t):
                robot = self._robots.get(fix.marker)
                if robot is None:
                    robot = self._new_robot(fix.marker)
                pending_start = robot.trail.window.x is None
                sample = robot.trail.add(fix)
                if sample is None:
                    ignored += 1
                    continue
                accepted += 1
                self._fix_time = max(self._fix_time, fix.t)
                self._dirty.add(fix.marker)
                if pending_start:
                    self._fill_row(robot)
                if sample.t - robot.stored_t >= period:
                    robot.stored_t = sample.t
                    self._pending.append((fix.marker, sample))
        return accepted, ignored

    def start(self, marker: int) -> Window:
        """Restart the robot's evaluation window now; the closing window's fitness is stored."""
        with self._lock:
            robot = self._robot(marker)
            now = self.now()
            closing = _closed(now, robot.trail.report(now))
            window = robot.trail.start(now)
            self._open_row(marker, robot, closing)
        self._write_queued()
        return window

    def position(self, marker: int) -> Position:
        """The robot's latest smoothed position."""
        with self._lock:
            last = self._robot(marker).trail.last
            if last is None:
                raise NoFixError(marker)
            return Position(marker, last, max(0.0, self.now() - last.t))

    def fitness(
        self, marker: int, target: float | None = None
    ) -> tuple[FitnessReport, DirectedFitness | None]:
        """The window's fitness now, and eq. 6.5 towards target (rad) if one is given."""
        with self._lock:
            trail = self._robot(marker).trail
            report = trail.report(self.now())
            return report, None if target is None else trail.directed(target)

    def evaluations(self, marker: int, limit: int) -> Evaluations:
        """The robot's newest `limit` windows from the store, the open one as it stands now."""
        if self._store is None:
            return Evaluations(1, (), self.fitness(marker)[0])
        self._write_queued()  # the store then holds every change made before this call
        rows = self._store.evaluations(marker, limit=limit)
        total = self._store.count_evaluations(marker)
        with self._lock:
            robot = self._robot(marker)
            report = robot.trail.report(self.now())
            current = robot.evaluation.id if robot.evaluation else None
        closed = tuple(r for r in rows if r.end_t is not None)
        # the report is the newest row's unless a start came in since the rows were read
        open_now = report if rows and rows[-1].id == current else None
        return Evaluations(total, closed, open_now)

    def poses(self, marker: int) -> tuple[Pose | None, Pose | None]:
        """The robot's window start pose and latest smoothed pose."""
        with self._lock:
            return self._robot(marker).trail.poses()

    def window(self, marker: int) -> Window:
        """The robot's current evaluation window."""
        with self._lock:
            return self._robot(marker).trail.window

    def trail(self, marker: int) -> list[tuple[float, float, float]]:
        """The robot's trail points (t, x, y) since its window started."""
        with self._lock:
            return self._robot(marker).trail.points()

    def set_state(self, marker: int, state: str) -> float:
        """Record the robot's reported life state; returns the time it was recorded."""
        if state not in LIFE_STATES:
            raise ValueError(f"state must be one of {', '.join(LIFE_STATES)}")
        with self._lock:
            robot = self._robot(marker)
            now = self.now()
            robot.state, robot.state_t = state, now
            self._queue(lambda store: store.set_state(marker, state, now))
        self._write_queued()
        return now

    def robots(self) -> list[RobotView]:
        """Every known robot, by marker."""
        with self._lock:
            now = self.now()
            views = []
            for marker in sorted(self._robots):
                robot = self._robots[marker]
                last = robot.trail.last
                position = None if last is None else Position(marker, last, max(0.0, now - last.t))
                views.append(
                    RobotView(
                        marker,
                        robot.name,
                        robot.state,
                        robot.state_t,
                        position,
                        robot.trail.report(now),
                    )
                )
            return views

    def flush(self) -> None:
        """Write the queued changes, then trail totals and downsampled fixes, to the store."""
        if self._store is None:
            return
        self._write_queued()
        with self._lock:
            rows = []
            for marker in sorted(self._dirty):
                state = self._robots[marker].trail.state()
                rows.append((marker, state.path, state.anchor, state.last))
            fixes, self._pending = self._pending, []
            self._dirty.clear()
        if not (rows or fixes):
            return
        try:
            self._store.write_trails(rows, fixes)
        except Exception:
            with self._lock:  # nothing is dropped: the next flush writes it all again
                self._dirty.update(marker for marker, *_ in rows)
                self._pending[:0] = fixes
            raise


class Flusher:
    """A daemon thread that flushes the tracker to its store at a fixed interval."""

    def __init__(self, tracker: Tracker, interval_s: float) -> None:
        """A flusher (not started) for tracker."""
        self._tracker = tracker
        self._interval = interval_s
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, name="arena-store-flush", daemon=True)

    def start(self) -> None:
        """Start flushing."""
        self._thread.start()

    def _run(self) -> None:
        while not self._stop.wait(self._interval):
            try:
                self._tracker.flush()
            except Exception:
                log.exception("writing to the store failed; will retry")

    def stop(self) -> None:
        """Stop the thread and do a last flush."""
        self._stop.set()
        if self._thread.is_alive():
            self._thread.join()
        self._tracker.flush()


def _closed(now: float, report: FitnessReport) -> ClosedWindow:
    """The values stored for a window that closes at `now` with this fitness."""
    return ClosedWindow(
        now,
        report.displacement,
        report.path,
        report.duration,
        report.speed,
        report.online.fitness,
        report.valid,
        report.reason,
    )


def wall_clock() -> float:
    """Seconds since the epoch: the clock of live camera fixes."""
    return time.time()
