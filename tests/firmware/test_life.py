"""The life-state machine: fertility by light or fitness, mating, cooldown, the LED."""

from __future__ import annotations

import dataclasses

import pytest

from firmware.brains.base import SensorReadings
from firmware.config import MatingConfig, config_for_body
from firmware.hal.status_led import LifeLed
from firmware.life import LifeMachine, LifeSettings, LifeState
from firmware.runtime.core import RobotCore
from firmware.runtime.learners import make_learner
from genome.formats import read_genome


def test_light_at_the_threshold_makes_the_robot_fertile_and_the_led_yellow() -> None:
    life = LifeMachine(LifeSettings(light_threshold=0.85, fertile_hold_s=1.0))
    assert life.tick(0.0, 0.5, evaluating=True, best_fitness=None) is LifeState.EVALUATING
    assert life.tick(0.1, 0.5, evaluating=False, best_fitness=None) is LifeState.LEARNING
    assert life.tick(0.2, 0.85, evaluating=True, best_fitness=None) is LifeState.FERTILE
    assert life.state.led is LifeLed.FERTILE
    assert life.tick(0.9, 0.2, True, None) is LifeState.FERTILE  # held through a flicker
    assert life.tick(1.3, 0.2, True, None) is LifeState.EVALUATING


def test_fitness_fertility() -> None:
    life = LifeMachine(LifeSettings(fertility="fitness", fitness_threshold=2.0))
    assert life.tick(0.0, 1.0, True, 1.9) is LifeState.EVALUATING
    assert life.tick(0.1, 0.0, True, 2.0) is LifeState.FERTILE
    assert life.tick(10.0, 0.0, True, 2.0) is LifeState.FERTILE


def test_mating_then_cooldown_then_learning_again() -> None:
    life = LifeMachine(LifeSettings(cooldown_s=30.0, fertile_hold_s=0.0))
    life.tick(0.0, 0.9, True, None)
    assert life.agreed() and life.state is LifeState.MATING
    assert life.state.led is LifeLed.MATING
    assert life.tick(5.0, 0.0, True, None) is LifeState.MATING  # until the upload ends
    assert not life.agreed()
    life.mating_over(uploaded=True)
    assert life.state.value == "cooldown" and life.matings == 1
    assert life.state.led.value == "blue"
    assert life.tick(20.0, 0.95, True, None) is LifeState.COOLDOWN  # light ignored
    assert life.cooldown_left_s == pytest.approx(15.0)
    assert life.tick(35.1, 0.95, True, None) is LifeState.FERTILE
    assert life.tick(35.2, 0.1, False, None) is LifeState.LEARNING


def test_an_agreement_is_honoured_even_if_fertility_lapsed() -> None:
    life = LifeMachine(LifeSettings(fertile_hold_s=0.0))
    life.tick(0.0, 0.1, True, None)
    assert life.agreed() and life.state is LifeState.MATING
    life.mating_over(uploaded=False)
    assert life.state.value == "cooldown" and life.matings == 0


def test_settings_from_config_and_bad_settings() -> None:
    config = config_for_body(read_genome("spider9").body, "spider9", 3)
    config = dataclasses.replace(
        config, mating=MatingConfig(cooldown_evaluations=4, fertility="fitness")
    )
    settings = LifeSettings.from_config(config)
    assert settings.cooldown_s == 4 * config.evaluation_time_s
    assert settings.fertility == "fitness"
    with pytest.raises(ValueError, match="fertility"):
        LifeSettings(fertility="moon")


def test_the_core_shows_the_life_state_on_the_led() -> None:
    config = config_for_body(read_genome("spider9").body, "spider9", 3)
    core = RobotCore(config, make_learner(config))
    assert core.tick(0.02, SensorReadings(light=0.2)).led is LifeLed.EVALUATING
    assert core.tick(0.04, SensorReadings(light=0.9)).led is LifeLed.FERTILE
    core.life.agreed()
    assert core.tick(0.06, SensorReadings(light=0.9)).led is LifeLed.MATING
    core.life.mating_over(uploaded=True)
    assert core.tick(0.08, SensorReadings(light=0.9)).led is LifeLed.COOLDOWN
