"""Brains and learners made from a robot config (and resumed from a checkpointed state)."""

from __future__ import annotations

from dataclasses import replace
from typing import Any

import numpy as np

from firmware.brains.base import Brain
from firmware.brains.cpg import CPGBrain
from firmware.brains.sine import SineBrain, SinePolicy
from firmware.brains.spline import DEFAULT_CACHE_SIZE, SplineBrain, SplinePolicy
from firmware.config import ConfigError, RobotConfig
from firmware.learning.base import Learner
from firmware.learning.es import ESConfig, MuPlusOneES
from firmware.learning.rlpower import RLPower, RLPowerConfig

SPLINE_BRAIN_PARAMS = ("cache_size", "interpolate")
HEADING_STREAM = 1  # heading learners' seeds: SeedSequence([learner seed, this, phase])
DEFAULT_ES_SPLINE_SIZE = 10


def rlpower_config(params: dict[str, Any], gait_period_s: float) -> RLPowerConfig:
    """RL PoWER settings: the config's params over the proof-of-concept defaults (Table 5.3),
    proposing splines of the brain's gait period."""
    if "period_s" in params:
        raise ConfigError("learner.params.period_s: the gait period is brain.gait_period_s")
    defaults = RLPowerConfig.proof_of_concept("B").to_json()
    return RLPowerConfig.from_json(
        {**defaults, **params, "period_s": gait_period_s}, "learner.params"
    )


def make_brain(config: RobotConfig, genome: dict[str, Any]) -> Brain:
    """The brain that plays a brain genome (a learner's proposal or the config's own)."""
    kind = genome.get("kind")
    params = config.brain.params
    try:
        if kind == "spline":
            unknown = (
                sorted(set(params) - set(SPLINE_BRAIN_PARAMS))
                if config.learner.algorithm != "none"
                else []
            )
            if unknown:
                raise ConfigError(f"brain.params.{unknown[0]}: not a spline brain setting")
            cache = params.get("cache_size", DEFAULT_CACHE_SIZE)
            interpolate = params.get("interpolate", False)
            brain: Brain = SplineBrain(
                SplinePolicy.from_json(genome), cache_size=cache, interpolate=bool(interpolate)
            )
        elif kind == "sine":
            brain = SineBrain(SinePolicy.from_json(genome))
        elif kind == "cpg":
            brain = CPGBrain.from_json(genome)
        else:
            raise ConfigError(f"brain.kind: {kind!r} cannot run on the robot (spline, sine, cpg)")
    except ValueError as error:
        if isinstance(error, ConfigError):
            raise
        raise ConfigError(f"brain: {error}") from None
    if brain.hinge_count != config.hinge_count:
        raise ConfigError(
            f"brain: drives {brain.hinge_count} hinges, hardware.servos has {config.hinge_count}"
        )
    return brain


def make_learner(
    config: RobotConfig,
    state: dict[str, Any] | None = None,
    where: str = "checkpoint.learner",
    initial: dict[str, Any] | None = None,
) -> Learner | None:
    """The config's learner, fresh or resumed from `state` (saved at `where`); None for
    `algorithm = "none"`. A fresh RL PoWER learner starts from the spline genome `initial`
    when given (the ES draws its own)."""
    learner = config.learner
    if learner.algorithm != "none" and config.brain.kind != "spline":
        raise ConfigError(
            f"brain.kind: the {learner.algorithm} learner proposes spline brains, "
            f"not {config.brain.kind!r}"
        )
    try:
        if learner.algorithm == "rlpower":
            settings = rlpower_config(learner.params, config.brain.gait_period_s)
            if state is not None:
                resumed = RLPower.from_state(state, where)
                if resumed.config != settings:
                    raise ConfigError(f"{where}.config: differs from learner.params of the config")
                return resumed
            start = None if initial is None else SplinePolicy.from_json(initial, "initial gait")
            return RLPower(config.hinge_count, learner.seed, settings, start)
        if learner.algorithm == "es":
            params = dict(learner.params)
            size = params.pop("spline_size", DEFAULT_ES_SPLINE_SIZE)
            settings_es = ESConfig.from_json(params, "learner.params")
            if state is not None:
                return MuPlusOneES.from_state(state, where=where)
            return MuPlusOneES.for_splines(
                config.hinge_count,
                size,
                learner.seed,
                settings_es,
                period_s=config.brain.gait_period_s,
            )
    except ConfigError:
        raise
    except (TypeError, ValueError) as error:
        raise ConfigError(str(error)) from None
    return None


def heading_learner(
    config: RobotConfig,
    number: int,
    state: dict[str, Any] | None,
    initial: dict[str, Any] | None = None,
) -> Learner:
    """The learner of the navigator's heading phase `number`: the config's learner with a
    seed of its own, resumed from `state` or fresh from the gait `initial`."""
    sequence = np.random.SeedSequence([config.learner.seed, HEADING_STREAM, number])
    seed = int(sequence.generate_state(1)[0])
    heading_config = replace(config, learner=replace(config.learner, seed=seed))
    where = "checkpoint.navigation.heading.learner"
    learner = make_learner(heading_config, state, where, initial)
    if learner is None:
        raise ConfigError("navigation.headings: heading phases need a learner")
    return learner


def initial_genome(config: RobotConfig, learner: Learner | None) -> dict[str, Any]:
    """The brain genome to play first: the learner's proposal, or the config's brain."""
    if learner is not None:
        return learner.ask()
    return {"kind": config.brain.kind, **config.brain.params}
