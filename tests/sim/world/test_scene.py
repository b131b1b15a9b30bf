"""Worlds and robots: zoo robots stand and walk, blow-ups are reported, runs are deterministic."""

from __future__ import annotations

import numpy as np
import pybullet as pb
import pytest

from arena.floor_plan import ARENA_SIZE_M
from genome import zoo
from genome.formats import read_zoo
from genome.variation import random_genome
from sim.scenarios import add_driven, brain_genome, learning_run, robot_config, run_world
from sim.sweep import OVERSHOOT_LIMIT_DEG, random_policy_run
from sim.world.scene import World
from sim.world.stability import SimulationError


@pytest.mark.parametrize("name", zoo.names())
def test_zoo_robot_stands_and_a_sine_brain_moves_it(name: str) -> None:
    genome = read_zoo(name)
    with World() as world:
        config = robot_config(
            genome, name, 1, brain=brain_genome("sine", genome, np.random.default_rng(0))
        )
        driven = add_driven(world, genome, name, config, True, np.random.default_rng(0))
        run_world(world, [driven], 1.0)
        start, _ = driven.robot.core_frame()
        run_world(world, [driven], 5.0)
        end, rotation = driven.robot.core_frame()
    assert rotation[2, 2] > 0.7, "the core tipped over"
    assert 0.01 < end[2] < 0.2
    assert np.hypot(*(end - start)[:2]) > 0.005, "the sine brain did not move the robot"


def test_a_limp_robot_rests_on_the_floor() -> None:
    with World() as world:
        robot = world.add_robot(read_zoo("spider9").body, "spider9")
        for _ in range(100):
            world.step()
        centre, rotation = robot.core_frame()
        _, _, velocity, _ = robot.core_motion()
    assert centre[2] == pytest.approx(0.0275 - 0.0005, abs=0.002)
    assert rotation[2, 2] == pytest.approx(1.0, abs=1e-3)
    assert np.linalg.norm(velocity) < 1e-3


def test_random_bodies_do_not_blow_up_or_overshoot_under_random_policies() -> None:
    outcomes = [
        random_policy_run(random_genome(seed), f"random-{seed}", 10.0, seed) for seed in range(20)
    ]
    assert [p for p, _ in outcomes if p is not None] == []
    assert max(overshoot for _, overshoot in outcomes) < OVERSHOOT_LIMIT_DEG


def test_a_blow_up_names_the_robot_and_the_time() -> None:
    with World() as world:
        robot = world.add_robot(read_zoo("gecko7").body, "gecko7")
        for _ in range(10):
            world.step()
        pb.resetBaseVelocity(
            robot.body_id, (0.0, 0.0, 50.0), (0, 0, 0), physicsClientId=world.client
        )
        with pytest.raises(SimulationError) as caught:
            for _ in range(10):
                world.step()
    assert caught.value.robot == "gecko7"
    assert caught.value.t == pytest.approx(0.22)
    assert "gecko7" in str(caught.value) and "t=0.220" in str(caught.value)


def test_several_robots_share_the_arena() -> None:
    genome = read_zoo("spider9")
    with World(arena=True) as world:
        robots = [
            world.add_robot(genome.body, f"s{i}", (0.5 + 0.6 * i, 0.5), 0.0, i) for i in range(3)
        ]
        for _ in range(50):
            world.step()
        fixes = [r.fix(world.time) for r in robots]
    assert [f.marker for f in fixes] == [0, 1, 2]
    for i, fix in enumerate(fixes):
        assert fix.x == pytest.approx(0.5 + 0.6 * i, abs=0.01)
        assert 0 < fix.x < ARENA_SIZE_M[0] and 0 < fix.y < ARENA_SIZE_M[1]


def test_the_same_seed_gives_the_same_run() -> None:
    genome = read_zoo("spider9")
    runs = [learning_run(genome, "D", 3, 2.0, seed=5) for _ in range(2)]
    other = learning_run(genome, "D", 3, 2.0, seed=6)
    assert runs[0] == runs[1]
    assert [r.fitness for r in other] != [r.fitness for r in runs[0]]
