"""The gaits a robot has played, each with the motion it was measured to make.

Every window the robot walks adds what the arena saw: the gait (its brain genome) and the
twist that took the window's start pose to its end pose. A gait played again refines its
twist (a running mean over its first plays, then an exponential one, so a changed floor or a
worn servo shows). The planner (firmware.navigation.planner) picks from these.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import Any, Literal

from firmware.navigation.pose import Twist

# A gait's twist moves at least this far towards a new measurement (1/n for the first plays).
MIN_UPDATE_WEIGHT = 1.0 / 3.0


Origin = Literal["learned", "reversed", "heading"]
ORIGINS: tuple[Origin, ...] = ("learned", "reversed", "heading")


@dataclass(frozen=True)
class Gait:
    """One played gait: its brain genome, measured twist, plays and seconds measured; where it
    came from (a learning window, a learned gait played backwards, or a heading phase's
    window) and whether its backwards version has been tried."""

    genome: dict[str, Any]
    twist: Twist
    plays: int
    seconds: float
    origin: Origin = "learned"
    reversal_tried: bool = False

    def to_json(self) -> dict[str, Any]:
        """Its checkpoint JSON."""
        return {
            "genome": self.genome,
            "twist": self.twist.to_json(),
            "plays": self.plays,
            "seconds": self.seconds,
            "origin": self.origin,
            "reversal_tried": self.reversal_tried,
        }

    @classmethod
    def from_json(cls, value: Any, where: str) -> Gait:
        """A gait from its checkpoint JSON; ValueError naming `where` when it is not one."""
        if not isinstance(value, dict) or not isinstance(value.get("genome"), dict):
            raise ValueError(f"{where}: not a gait (needs a genome object)")
        twist = value.get("twist")
        plays, seconds = value.get("plays"), value.get("seconds")
        if (
            not isinstance(twist, list)
            or len(twist) != 3
            or not all(isinstance(v, int | float) and math.isfinite(v) for v in twist)
        ):
            raise ValueError(f"{where}.twist: expected [forward, left, turn], got {twist!r}")
        if not isinstance(plays, int) or plays < 1:
            raise ValueError(f"{where}.plays: expected an integer >= 1, got {plays!r}")
        if not isinstance(seconds, int | float) or not seconds > 0.0:
            raise ValueError(f"{where}.seconds: expected a number > 0, got {seconds!r}")
        origin = value.get("origin", "learned")
        if origin not in ORIGINS:
            raise ValueError(f"{where}.origin: expected {' or '.join(ORIGINS)}, got {origin!r}")
        return cls(
            value["genome"],
            Twist(*(float(v) for v in twist)),
            plays,
            float(seconds),
            origin,
            bool(value.get("reversal_tried", False)),
        )


class Repertoire:
    """The gaits played so far, at most `capacity` of them."""

    def __init__(self, capacity: int, gaits: list[Gait] | None = None) -> None:
        if capacity < 2:
            raise ValueError(f"Repertoire: capacity {capacity} must be at least 2")
        self.capacity = capacity
        self.gaits: list[Gait] = list(gaits or [])

    def __len__(self) -> int:
        return len(self.gaits)

    def add(
        self, genome: dict[str, Any], twist: Twist, seconds: float, origin: Origin = "learned"
    ) -> int:
        """A newly played gait; its index. When full, the least useful gait makes room."""
        self.gaits.append(Gait(genome, twist, 1, seconds, origin))
        if len(self.gaits) > self.capacity:
            del self.gaits[self._least_useful()]
        return len(self.gaits) - 1

    def update(self, index: int, twist: Twist, seconds: float) -> None:
        """Gait `index` was played again and made `twist`."""
        gait = self.gaits[index]
        weight = max(1.0 / (gait.plays + 1), MIN_UPDATE_WEIGHT)
        self.gaits[index] = replace(
            gait,
            twist=gait.twist.blended(twist, weight),
            plays=gait.plays + 1,
            seconds=gait.seconds + seconds,
        )

    def to_reverse(self, count: int) -> list[int]:
        """Up to `count` learned gaits not yet tried backwards: the fastest and the
        fastest-turning by turns (a gait walked backwards mostly walks the other way and turns
        the other way: the repertoire gets the directions and the turning sense it lacks)."""
        untried = [
            i for i, g in enumerate(self.gaits) if g.origin == "learned" and not g.reversal_tried
        ]
        fast = sorted(untried, key=lambda i: -self.gaits[i].twist.speed_m_s)
        turning = sorted(untried, key=lambda i: -abs(self.gaits[i].twist.turn_rad_s))
        chosen: list[int] = []
        for pair in zip(fast, turning, strict=True):
            for index in pair:
                if index not in chosen and len(chosen) < count:
                    chosen.append(index)
        return chosen

    def mark_reversal_tried(self, index: int) -> None:
        """Gait `index`'s backwards version is queued or played."""
        self.gaits[index] = replace(self.gaits[index], reversal_tried=True)

    def _least_useful(self) -> int:
        """The gait that is neither fast nor turning, relative to the best of each."""
        fastest = max(g.twist.speed_m_s for g in self.gaits) or 1.0
        turniest = max(abs(g.twist.turn_rad_s) for g in self.gaits) or 1.0
        scores = [
            max(g.twist.speed_m_s / fastest, abs(g.twist.turn_rad_s) / turniest) for g in self.gaits
        ]
        return min(range(len(scores)), key=scores.__getitem__)

    def to_json(self) -> list[dict[str, Any]]:
        """Its checkpoint JSON."""
        return [g.to_json() for g in self.gaits]

    @classmethod
    def from_json(cls, value: Any, capacity: int, where: str) -> Repertoire:
        """A repertoire from its checkpoint JSON (ValueError naming the place)."""
        if not isinstance(value, list):
            raise ValueError(f"{where}: expected a list of gaits")
        gaits = [Gait.from_json(g, f"{where}[{i}]") for i, g in enumerate(value)]
        return cls(max(capacity, len(gaits)), gaits)
