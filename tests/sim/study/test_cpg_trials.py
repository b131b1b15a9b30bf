"""Isolated CPG trials and the HyperNEAT learning loop the CPG studies share."""

from __future__ import annotations

import math

import pytest

from firmware.brains.cppn import CPPN
from firmware.brains.sine import SineBrain, SinePolicy
from firmware.learning.hyperneat import HyperNEAT
from genome.formats import read_genome
from sim.study.cpg_trials import (
    PLAUSIBILITY_KEYS,
    Trajectory,
    TrialSettings,
    cpg_trial,
    directed,
    learn_cpg,
    online_fitness,
    run_trial,
    servo_summary,
    speed_fitness,
)
from sim.world.servo_models import SERVO_MODELS

SHORT = TrialSettings(evaluation_s=2.0, settle_s=0.5)


def _sane(figures: dict[str, float | None]) -> bool:
    """The four plausibility fields, each within its range."""
    assert set(figures) >= set(PLAUSIBILITY_KEYS)
    airborne, slip = figures["airborne_fraction"], figures["slip_fraction"]
    height, overshoot = figures["max_core_height_m"], figures["max_overshoot_deg"]
    assert airborne is not None and slip is not None
    assert height is not None and overshoot is not None
    return 0.0 <= airborne <= 1.0 and 0.0 <= slip <= 1.0 and height > 0.0 and overshoot >= 0.0


def test_a_trial_is_a_pure_function_of_body_brain_and_settings() -> None:
    body = read_genome("spider9").body
    cppn = CPPN.from_json(HyperNEAT(7).ask())
    first = cpg_trial(body, cppn, SHORT)
    cpg_trial(read_genome("snake5").body, CPPN.from_json(HyperNEAT(8).ask()), SHORT)
    again = cpg_trial(body, cppn, SHORT)
    assert first.ok
    assert first.points == again.points
    assert len(first.points) == 2 * 10 + 1  # 10 Hz over 2 s, both ends
    assert first.duration_s == pytest.approx(2.0)


def test_a_sine_gait_moves_the_core_and_the_measures_agree() -> None:
    body = read_genome("spider9").body
    brain = SineBrain(SinePolicy.travelling_wave(len(body.active_hinges()), 0.6, 1.0))
    trajectory = run_trial(body, brain, TrialSettings(evaluation_s=4.0))
    assert trajectory.ok
    assert trajectory.path_m >= trajectory.distance_m > 0.0
    assert speed_fitness(trajectory) == pytest.approx(trajectory.distance_m / 4.0)
    assert online_fitness(trajectory) == pytest.approx(
        trajectory.path_m + 5.0 * trajectory.distance_m
    )
    # The evaluation's plausibility figures: a walking spider touches the floor.
    assert trajectory.plausibility is not None
    assert _sane(trajectory.plausibility_fields())
    assert trajectory.plausibility.airborne_fraction < 0.5


def test_trials_run_on_the_named_servo_model() -> None:
    revolve = TrialSettings.on("revolve", 1.0, settle_s=0.2)
    assert revolve.physics.servo == "revolve" and SHORT.physics.servo == "mg90s"
    body = read_genome("spider9").body
    brain = SineBrain(SinePolicy.travelling_wave(len(body.active_hinges()), 0.6, 1.0))
    on_revolve = run_trial(body, brain, revolve)
    on_mg90s = run_trial(body, brain, TrialSettings.on("mg90s", 1.0, settle_s=0.2))
    assert on_revolve.ok and on_mg90s.ok and on_revolve.points != on_mg90s.points
    with pytest.raises(ValueError, match="servo model 'sg90'"):
        TrialSettings.on("sg90", 1.0)
    # A trajectory made without a trial has no figures: the record fields are None.
    assert Trajectory((0.0,), ((0.0, 0.0),)).plausibility_fields() == dict.fromkeys(
        PLAUSIBILITY_KEYS
    )


def test_directed_fitness_rewards_the_target_direction_and_punishes_the_opposite() -> None:
    line = Trajectory((0.0, 1.0, 2.0), ((0.0, 0.0), (0.1, 0.0), (0.2, 0.0)))
    ahead = directed(0.0)(line)
    behind = directed(math.pi)(line)
    sideways = directed(math.pi / 2)(line)
    assert ahead is not None and behind is not None and sideways is not None
    assert ahead == pytest.approx(0.2)
    assert behind < 0.0 < ahead
    assert abs(sideways) < ahead
    assert directed(0.0)(Trajectory((0.0,), ((0.0, 0.0),), "blew up")) is None


def test_learning_records_every_evaluation_and_keeps_the_best() -> None:
    body = read_genome("snake5").body
    run = learn_cpg(body, HyperNEAT(3), 12, speed_fitness, SHORT)
    assert [r["evaluation"] for r in run.records] == list(range(1, 13))
    assert run.learner.evaluations == 12
    assert run.learner.generation == 1  # population 10: one generation bred
    bests = [r["best_fitness"] for r in run.records]
    assert bests == sorted(bests)
    assert run.best_fitness == max(r["fitness"] for r in run.records)
    assert run.best_cppn is not None and run.best_trajectory is not None
    assert all(_sane(r) for r in run.records)  # every evaluation's plausibility figures
    replay = cpg_trial(body, CPPN.from_json(run.best_cppn), SHORT)
    assert speed_fitness(replay) == pytest.approx(run.best_fitness)


@pytest.mark.parametrize("name", sorted(SERVO_MODELS))
def test_servo_summary_names_the_model_in_one_clause(name: str) -> None:
    """Reports write "Servo model: {summary}. Gait: ...", so a summary has no full stop."""
    summary = servo_summary(name)
    assert summary.startswith(f"`{name}`: ")
    assert len(summary) > len(name) + 6
    assert not summary.endswith(".")
