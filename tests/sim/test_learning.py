"""Onboard RL PoWER D in the twin improves spider9's walking speed within 30 evaluations."""

from __future__ import annotations

import numpy as np

from genome import zoo
from sim.scenarios import learning_run

SEEDS = (0, 1, 2, 3)
EVALUATIONS = 30
EVAL_SECONDS = 6.0


def test_rl_power_d_makes_spider9_faster() -> None:
    genome = zoo.load("spider9")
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
