"""Which gait to play next, and for how long, to reach a point on the floor soonest.

The robot knows its pose (the arena's tracker) and, for each gait of its repertoire, the twist
it makes. A move is a gait played for a whole number of gait cycles (at least
`min_cycles`, at most a window). The planner looks one move ahead: it predicts where each
move ends (an arc of the gait's twist) and adds the move's time to an estimate of the time
still needed from there, `time_to_go`: turn with a turning gait until a walking gait
points at the target (charged for walking back what the turning gait walked), then walk it
straight there, or walk a gait that points less than 90 degrees off at the speed it makes
towards the target. Turning gaits and walking gaits need not be different gaits: a gait that
walks in an arc does both.
This is the greedy, one-step form of the repertoire-based planning of Cully & Mouret (2016,
Evolutionary Computation 24(1)) and Chatzilygeroudis et al. (2018, Robotics and Autonomous
Systems 100): a repertoire of measured behaviours chosen by where they take the robot.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from firmware.navigation.pose import Pose
from firmware.navigation.repertoire import Repertoire

# Moves whose estimates differ by less than this (s) are as good as each other.
TIE_S = 1.0
# A move must bring the estimated time to go down by at least this share of its own time.
PROGRESS_SHARE = 0.25
# The fastest turning gaits of each sense the estimate considers.
TURNERS = 5
# A walk on which the walking gait turns less than this (rad) counts as straight.
DRIFT_FREE_RAD = math.radians(30.0)


@dataclass(frozen=True)
class PlannerSettings:
    """What counts as walking and turning, and the shortest move."""

    min_speed_m_s: float = 0.0005  # a gait slower than 0.5 mm/s does not walk anywhere
    min_turn_rad_s: float = math.radians(0.02)  # 72 deg an hour: slower does not turn
    min_cycles: int = 2  # the shortest move: two gait cycles (a measurable heading change)


@dataclass(frozen=True)
class Move:
    """Play gait `gait` of the repertoire for `seconds`; the planner expects `expected`."""

    gait: int
    seconds: float
    expected: Pose
    time_to_go_s: float  # the estimate from the move's end

    @property
    def total_s(self) -> float:
        """The move's time plus the estimated time still needed after it."""
        return self.seconds + self.time_to_go_s


def time_to_go(
    repertoire: Repertoire, pose: Pose, x: float, y: float, settings: PlannerSettings
) -> float:
    """Estimated seconds from `pose` to (x, y): the best walking gait, after turning it to
    face the point with a turning gait of either sense, or walked as it points (at its
    speed's share towards the point); inf when no gait can get there. A turning gait walks
    too: the estimate charges the time to walk back what it walked while turning (as if it
    had walked away), so turning at 0.1 deg/s while walking 2 mm/s is not taken for turning
    on the spot; and a walking gait turns too: a walk on which it would turn more than
    DRIFT_FREE_RAD is charged for the turning of the other sense that holds its bearing."""
    gaits = repertoire.gaits
    least = settings.min_turn_rad_s
    turners = [(g.twist.turn_rad_s, g.twist.speed_m_s) for g in gaits]
    left = sorted(((r, v) for r, v in turners if r >= least), reverse=True)[:TURNERS]
    right = sorted(((-r, v) for r, v in turners if -r >= least), reverse=True)[:TURNERS]
    distance = pose.distance_to(x, y)
    bearing = pose.bearing_to(x, y)
    best = math.inf
    for gait in gaits:
        twist = gait.twist
        speed = twist.speed_m_s
        if speed < settings.min_speed_m_s:
            continue
        turn = math.remainder(bearing - twist.direction, math.tau)  # CCW needed, (-pi, pi]
        turning = _turn_time(turn, left, right, speed)
        walk = distance / speed
        best = min(best, turning + walk * _drift_factor(twist.turn_rad_s, walk, left, right, speed))
        towards = speed * math.cos(turn)
        if towards >= settings.min_speed_m_s:
            walk = distance / towards
            best = min(best, walk * _drift_factor(twist.turn_rad_s, walk, left, right, speed))
    return best


def _drift_factor(
    turn_rad_s: float,
    walk_s: float,
    left: list[tuple[float, float]],
    right: list[tuple[float, float]],
    walk_m_s: float,
) -> float:
    """How much longer a walk of `walk_s` takes when the walking gait turns at `turn_rad_s`:
    1 while it turns less than DRIFT_FREE_RAD on the way. Else the better of: interleaving a
    turner of the other sense that undoes the drift (charged as in `_turn_time`), or walking
    the arc (D = turn x walk_s of heading change covers the chord 2 sin(D/2)/D of its length;
    inf from D = pi on: a gait that curves one way comes back round, it cannot get farther
    than its circle's diameter)."""
    drift = abs(turn_rad_s) * walk_s
    if drift <= DRIFT_FREE_RAD:
        return 1.0
    arc = math.inf if drift >= math.pi else 0.5 * drift / math.sin(0.5 * drift)
    undoers = right if turn_rad_s > 0.0 else left
    undo = min(
        (1.0 + abs(turn_rad_s) / rate * (1.0 + speed / walk_m_s) for rate, speed in undoers),
        default=math.inf,
    )
    return min(arc, undo)


def _turn_time(
    turn: float,
    left: list[tuple[float, float]],
    right: list[tuple[float, float]],
    walk_m_s: float,
) -> float:
    """Seconds to turn by `turn` (rad, CCW) with one of the turners (rate rad/s, speed m/s)
    of each sense, plus walking back at `walk_m_s` what the turner walked meanwhile (the
    other sense goes the long way; inf when no gait turns)."""
    if turn == 0.0:
        return 0.0
    times = []
    for turners, needed in ((left, turn % math.tau), (right, (-turn) % math.tau)):
        for rate, speed in turners:
            times.append(needed / rate * (1.0 + speed / walk_m_s))
    return min(times, default=math.inf)


def _better(move: Move, best: Move) -> bool:
    """Sooner by more than TIE_S, or as soon and longer (fewer windows to measure)."""
    if move.total_s < best.total_s - TIE_S:
        return True
    return move.total_s <= best.total_s + TIE_S and move.seconds > best.seconds


def plan(
    repertoire: Repertoire,
    pose: Pose,
    x: float,
    y: float,
    cycle_s: float,
    window_s: float,
    settings: PlannerSettings | None = None,
) -> Move | None:
    """The move that gets to (x, y) soonest by the estimate among those that bring the estimate
    down by PROGRESS_SHARE of their time (else the one that brings it down most), or None when
    no move has a finite estimate (no gait walks, or none turns and none points there)."""
    settings = settings or PlannerSettings()
    if not (cycle_s > 0.0 and window_s > 0.0):
        raise ValueError(f"plan: cycle {cycle_s} s, window {window_s} s must be > 0")
    cycles = max(1, math.floor(window_s / cycle_s + 1e-9))
    durations = sorted(
        {min(k * cycle_s, window_s) for k in range(min(settings.min_cycles, cycles), cycles + 1)}
        | {window_s}
    )
    now = time_to_go(repertoire, pose, x, y, settings)
    best: Move | None = None
    closest: Move | None = None  # the most progress, whatever it costs
    for index, gait in enumerate(repertoire.gaits):
        for seconds in durations:
            end = pose.moved(gait.twist, seconds)
            after = time_to_go(repertoire, end, x, y, settings)
            if not math.isfinite(after):
                continue
            move = Move(index, seconds, end, after)
            if closest is None or after < closest.time_to_go_s:
                closest = move
            # Only moves that get on count: with an estimate that is not exact, standing
            # still can otherwise look as good as walking the long way round.
            if after > now - PROGRESS_SHARE * seconds:
                continue
            if best is None or _better(move, best):
                best = move
    return best or closest
