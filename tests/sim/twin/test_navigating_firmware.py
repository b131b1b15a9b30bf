"""A navigating robot's firmware on the twin: it learns, tries gaits backwards, then walks the
gaits it measured, each walk refining what the repertoire knows of its gait."""

from __future__ import annotations

import numpy as np

from firmware.config import NavigationConfig
from genome.formats import read_zoo
from sim.scenarios import add_driven, robot_config, run_world
from sim.twin.controllers import EvaluationRecord
from sim.world.scene import World


def test_the_twin_tells_a_navigating_robot_its_poses_and_the_mating_area() -> None:
    genome = read_zoo("spider9")
    config = robot_config(genome, "spider9", 1, algorithm="B", seed=3, evaluation_time_s=8.0)
    navigation = NavigationConfig(mode="repertoire", learn_windows=3, reversals=2)
    config = config.replace(navigation=navigation)
    records: list[EvaluationRecord] = []
    with World(arena=True) as world:
        driven = add_driven(
            world, genome, "spider9", config, True, np.random.default_rng(3), (0.8, 0.8), 0.0
        )
        assert driven.firmware is not None
        core = driven.firmware.twin.core
        run_world(
            world,
            [driven],
            120.0,
            on_evaluation=records.append,
            stop=lambda: len(records) >= 9,
        )
    navigator = core.navigator
    assert navigator is not None and navigator.target == (2.84, 2.06)
    learned = [g for g in navigator.repertoire.gaits if g.origin == "learned"]
    assert len(learned) == 3 and sum(g.reversal_tried for g in learned) == 2
    assert sum(g.origin == "reversed" for g in navigator.repertoire.gaits) == 2
    assert core.learner is not None and core.learner.state()["evaluations"] == 3
    # Windows 6 on are walks: each refines one gait's twist (plays beyond its first).
    assert len(records) >= 9 and all(r.reason == "ok" for r in records)
    assert sum(g.plays - 1 for g in navigator.repertoire.gaits) == len(records) - 5
