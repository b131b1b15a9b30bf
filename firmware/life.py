"""The robot's life as a pure state machine: learning, evaluating, fertile, mating, cooldown."""

from __future__ import annotations

import math
from dataclasses import dataclass
from enum import Enum

from firmware.config import DEFAULT_LIGHT_HYSTERESIS, DEFAULT_WAIT_FOR_MATE_S, RobotConfig
from firmware.hal.status_led import LifeLed

DEFAULT_FERTILE_HOLD_S = 2.0


class LifeState(Enum):
    """A robot's life state, valued by the name the arena's API uses."""

    LEARNING = "learning"
    EVALUATING = "evaluating"
    FERTILE = "fertile"
    MATING = "mating"
    COOLDOWN = "cooldown"

    @property
    def led(self) -> LifeLed:
        """The status LED colour of this state."""
        return LifeLed[self.name]


@dataclass(frozen=True)
class LifeSettings:
    """When a robot is fertile and how long it cools down after mating."""

    fertility: str = "light"
    light_threshold: float = 0.85
    light_hysteresis: float = DEFAULT_LIGHT_HYSTERESIS
    fitness_threshold: float = 0.0
    fertile_hold_s: float = DEFAULT_FERTILE_HOLD_S
    cooldown_s: float = 300.0
    wait_for_mate_s: float = DEFAULT_WAIT_FOR_MATE_S

    def __post_init__(self) -> None:
        if self.fertility not in ("light", "fitness"):
            raise ValueError(f"fertility {self.fertility!r} is not one of light, fitness")
        for name in ("fertile_hold_s", "cooldown_s", "wait_for_mate_s", "light_hysteresis"):
            value = getattr(self, name)
            if not math.isfinite(value) or value < 0.0:
                raise ValueError(f"LifeSettings.{name} = {value} must be >= 0")

    @classmethod
    def from_config(cls, config: RobotConfig) -> LifeSettings:
        """The settings of a robot config (cooldown: cooldown_evaluations evaluation times)."""
        mating = config.mating
        return cls(
            fertility=mating.fertility,
            light_threshold=config.light_threshold,
            fitness_threshold=mating.fitness_threshold,
            cooldown_s=mating.cooldown_evaluations * config.evaluation_time_s,
            wait_for_mate_s=mating.wait_for_mate_s,
            light_hysteresis=mating.light_hysteresis,
        )


class LifeMachine:
    """One robot's life state, advanced by `tick` and by the mating agent's reports."""

    def __init__(self, settings: LifeSettings | None = None) -> None:
        self.settings = settings or LifeSettings()
        self.state = LifeState.LEARNING
        self.matings = 0
        self._fertile_until = -math.inf
        self._cooldown_until = -math.inf
        self._fertile_since = math.inf
        self._t = -math.inf

    def fertile_condition(self, light: float | None, best_fitness: float | None) -> bool:
        """Whether the fertility test passes on these readings."""
        s = self.settings
        if s.fertility == "fitness":
            return best_fitness is not None and best_fitness >= s.fitness_threshold
        if light is None:
            return False
        if self.state is LifeState.FERTILE:
            return light >= s.light_threshold - s.light_hysteresis
        return light >= s.light_threshold

    def tick(
        self, t: float, light: float | None, evaluating: bool, best_fitness: float | None
    ) -> LifeState:
        """Advance to time t (s) with the current light level and learner state."""
        self._t = t
        if self.state is LifeState.MATING:
            return self.state
        if self.state is LifeState.COOLDOWN and t < self._cooldown_until:
            return self.state
        fertile = self.fertile_condition(light, best_fitness)
        if fertile:
            self._fertile_until = t + self.settings.fertile_hold_s
        if fertile or t < self._fertile_until:
            if self.state is not LifeState.FERTILE:
                self._fertile_since = t
            self.state = LifeState.FERTILE
        else:
            self.state = LifeState.EVALUATING if evaluating else LifeState.LEARNING
        return self.state

    @property
    def waiting(self) -> bool:
        """Whether the robot stands still for a mate (fertile within its wait, or mating)."""
        if self.state is LifeState.MATING:
            return True
        return (
            self.state is LifeState.FERTILE
            and self._t - self._fertile_since < self.settings.wait_for_mate_s
        )

    def agreed(self) -> bool:
        """A partner agreed: -> mating (kept even if fertility lapsed during the handshake:
        the partner uploads its half either way). False when already mating or cooling down."""
        if self.state in (LifeState.MATING, LifeState.COOLDOWN):
            return False
        self.state = LifeState.MATING
        return True

    def mating_over(self, uploaded: bool) -> None:
        """The genome upload ended (acknowledged, or refused for good): mating -> cooldown."""
        if self.state is not LifeState.MATING:
            return
        if uploaded:
            self.matings += 1
        self.state = LifeState.COOLDOWN
        self._cooldown_until = self._t + self.settings.cooldown_s
        self._fertile_until = -math.inf

    @property
    def cooldown_left_s(self) -> float:
        """Seconds of cooldown left at the last tick (0 outside the cooldown)."""
        if self.state is not LifeState.COOLDOWN:
            return 0.0
        return max(0.0, self._cooldown_until - self._t)
