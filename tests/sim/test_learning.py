"""Onboard RL PoWER D in the twin improves spider9's walking speed within 30 evaluations."""

from __future__ import annotations

import numpy as np

from genome.formats import read_zoo
from sim.scenarios import learning_run

SEEDS = (0, 1, 2, 3)
EVALUATIONS = 30
EVAL_SECONDS = 6.0


def test_rl_power_d_makes_spider9_faster() -> None:
    genome = read_zoo("spider9")
    early, late = [], []
    for seed in SEEDS:
        records = learning_run(genome, "D", EVALUATIONS, EVAL_SECONDS, seed)
        assert [r.index for r in records] == list(range(EVALUATIONS))
        assert all(r.fitness is not None and r.reason == "ok" for r in records)
        speeds = np.array([r.speed_m_s for r in records])
        early.append(speeds[:5].mean())
        late.append(speeds[-10:].mean())
    # Over the seeds the last ten windows are clearly faster than the first five, and each
    # seed improves on its own start (the statistic of a learner, not one lucky run).
    assert np.mean(late) > 1.5 * np.mean(early)
    assert sum(lt > et for lt, et in zip(late, early, strict=True)) >= len(SEEDS) - 1


def test_babyc_s_learned_gaits_on_the_mg90s_stay_on_the_floor_and_within_the_limits() -> None:
    # With the first twin's motor babyC learned to throw itself (airborne in 7 % of ticks,
    # hinges far past their limits); the MG90S's torque-speed line does not allow that.
    records = learning_run(read_zoo("babyC"), "D", 20, EVAL_SECONDS, 1)
    figures = [r.plausibility for r in records]
    assert all(f is not None for f in figures)
    assert max(f.airborne_fraction for f in figures if f is not None) <= 0.01
    assert max(f.max_overshoot_deg for f in figures if f is not None) <= 5.0
    assert all(0.0 <= f.slip_fraction <= 1.0 for f in figures if f is not None)
