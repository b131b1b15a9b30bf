"""RL PoWER reward (eq. 4.2) and the weighted fitness mix."""

from __future__ import annotations

import pytest

from firmware.learning.fitness import (
    ONLINE_LOCOMOTION,
    ROBOT_BABY,
    FitnessWeights,
    light_gain,
    rlpower_reward,
    speed_m_s,
)


def test_speed_is_straight_line_distance_over_time() -> None:
    assert speed_m_s(3.0, -4.0, 10.0) == pytest.approx(0.5)
    assert speed_m_s(0.0, 0.0, 1.0) == 0.0


def test_reward_is_speed_in_cm_per_s_to_the_sixth() -> None:
    # 3 cm and 4 cm -> 5 cm in 1 s -> 5 cm/s -> 5^6 = 15625.
    assert rlpower_reward(0.03, 0.04, 1.0) == pytest.approx(15625.0)
    # 30 cm in 30 s is 1 cm/s -> reward 1.
    assert rlpower_reward(0.0, 0.30, 30.0) == pytest.approx(1.0)
    # Doubling the speed multiplies the reward by 2^6.
    assert rlpower_reward(0.0, 0.6, 30.0) == pytest.approx(64.0)


def test_bad_durations_and_distances_are_errors() -> None:
    with pytest.raises(ValueError, match="dt_s"):
        rlpower_reward(0.1, 0.1, 0.0)
    with pytest.raises(ValueError, match="dx_m"):
        speed_m_s(float("nan"), 0.0, 1.0)


def test_robot_baby_mix() -> None:
    assert (ROBOT_BABY.path, ROBOT_BABY.displacement, ROBOT_BABY.light) == (1.0, 5.0, 2.0)
    # 1 * 2.0 + 5 * 1.0 + 2 * 0.5 = 8.0
    assert ROBOT_BABY.score(2.0, 1.0, 0.5) == pytest.approx(8.0)
    # Eq. 3.1: v + 5 s, light ignored.
    assert ONLINE_LOCOMOTION.score(2.0, 1.0, 0.5) == pytest.approx(7.0)
    assert FitnessWeights(path=0.0, displacement=1.0, light=0.0).score(3.0, 0.25) == 0.25


def test_mix_rejects_impossible_measurements() -> None:
    with pytest.raises(ValueError, match="light"):
        ROBOT_BABY.score(1.0, 1.0, 1.5)
    with pytest.raises(ValueError, match="path_m"):
        ROBOT_BABY.score(-1.0, 0.0)
    with pytest.raises(ValueError, match="weight path"):
        FitnessWeights(path=float("inf"))


def test_light_gain_rewards_getting_brighter_only() -> None:
    assert light_gain(0.3, 0.5) == pytest.approx(0.2)
    assert light_gain(0.5, 0.3) == 0.0  # walking away scores like standing (reward >= 0)
    gain = FitnessWeights(light=30.0, light_term="gain")
    assert gain.score(0.2, 0.1, light_gain(0.30, 0.35)) == pytest.approx(0.2 + 0.5 + 1.5)
    with pytest.raises(ValueError, match="light_term 'peak'"):
        FitnessWeights(light_term="peak")
    with pytest.raises(ValueError, match="second_half_mean"):
        light_gain(0.2, 1.2)
