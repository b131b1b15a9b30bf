"""Lifetime learners: ask for a policy, tell its fitness, checkpoint as JSON."""

from firmware.learning.base import Learner
from firmware.learning.es import ESConfig, MuPlusOneES, SplineEncoding
from firmware.learning.fitness import (
    ONLINE_LOCOMOTION,
    ROBOT_BABY,
    FitnessWeights,
    rlpower_reward,
    speed_m_s,
)
from firmware.learning.hyperneat import HyperNEAT
from firmware.learning.hyperneat_settings import HyperNEATSettings
from firmware.learning.rlpower import RLPower, RLPowerConfig
from firmware.learning.seeding import seed_from_parents, seed_learner

__all__ = [
    "ONLINE_LOCOMOTION",
    "ROBOT_BABY",
    "ESConfig",
    "FitnessWeights",
    "HyperNEAT",
    "HyperNEATSettings",
    "Learner",
    "MuPlusOneES",
    "RLPower",
    "RLPowerConfig",
    "SplineEncoding",
    "rlpower_reward",
    "seed_from_parents",
    "seed_learner",
    "speed_m_s",
]
