"""What a learned gait does when played backwards in time: the navigator's `reversals`.

Run: .venv/bin/python bench/reversal_bench.py [--robot listing-gecko] [--seed 1]
     [--evaluations 20]

One robot on an open plane (the twin, the mg90s servo, the 4 s gait) learns online with RL
PoWER B and eq. 5.3 for `--evaluations` windows of 30 s, as a navigating robot's first
learning phase does. Then its three fastest and three fastest-turning gaits are each played
for a window forwards and a window backwards (`firmware.brains.spline.time_reversed`), and
the speed (mm/s), the direction of the walk in the robot's own frame at the window's start
(deg) and the turning rate (deg/s) of both are printed. The figures depend only on the seed.
"""

from __future__ import annotations

import argparse
import json
import math
from typing import Any

from firmware.brains.spline import SplineBrain, SplinePolicy, time_reversed
from firmware.learning.fitness import rlpower_reward
from firmware.learning.rlpower import RLPower
from firmware.navigation.pose import Pose, Twist
from firmware.runtime.learners import rlpower_config
from genome.formats import read_genome
from sim.world.physics import PhysicsSettings
from sim.world.robot import SimRobot
from sim.world.scene import World

WINDOW_S = 30.0
GAIT_PERIOD_S = 4.0


def _pose(robot: SimRobot) -> Pose:
    centre, rotation = robot.core_frame()
    return Pose(float(centre[0]), float(centre[1]), math.atan2(rotation[1, 0], rotation[0, 0]))


def _play(world: World, robot: SimRobot, genome: dict[str, Any]) -> Twist:
    brain = SplineBrain(SplinePolicy.from_json(genome))
    period = world.settings.control_period_s
    start = _pose(robot)
    for _ in range(round(WINDOW_S * world.settings.control_hz)):
        robot.set_targets(brain.step(world.time, period).tolist())
        world.step()
    return Twist.between(start, _pose(robot), WINDOW_S)


def _figures(twist: Twist) -> dict[str, float]:
    return {
        "speed_mm_s": round(1000.0 * twist.speed_m_s, 2),
        "direction_deg": round(math.degrees(twist.direction)),
        "turn_deg_s": round(math.degrees(twist.turn_rad_s), 2),
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--robot", default="listing-gecko")
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--evaluations", type=int, default=20)
    args = parser.parse_args()
    genome = read_genome(args.robot)
    hinges = len(genome.body.active_hinges())
    learner = RLPower(hinges, args.seed, rlpower_config({"variant": "B"}, GAIT_PERIOD_S))
    played: list[tuple[Twist, dict[str, Any]]] = []
    rows: list[dict[str, Any]] = []
    with World(settings=PhysicsSettings()) as world:
        robot = world.add_robot(genome.body, args.robot)
        for _ in range(50):
            robot.set_targets([0.0] * hinges)
            world.step()
        for _ in range(args.evaluations):
            genome_json = learner.ask()
            start = _pose(robot)
            twist = _play(world, robot, genome_json)
            end = start.moved(twist, WINDOW_S)
            learner.tell(rlpower_reward(end.x - start.x, end.y - start.y, WINDOW_S))
            played.append((twist, genome_json))
        fastest = sorted(played, key=lambda p: -p[0].speed_m_s)[:3]
        turning = sorted(played, key=lambda p: -abs(p[0].turn_rad_s))[:3]
        for which, (_, gait) in [("fast", p) for p in fastest] + [("turn", p) for p in turning]:
            forwards = _figures(_play(world, robot, gait))
            backwards = _figures(_play(world, robot, time_reversed(gait)))
            rows.append({"chosen": which, "forwards": forwards, "backwards": backwards})
            f, b = forwards, backwards
            print(
                f"{which}: forwards {f['speed_mm_s']:4.1f} mm/s at {f['direction_deg']:5.0f} deg, "
                f"turning {f['turn_deg_s']:+.2f} deg/s | backwards {b['speed_mm_s']:4.1f} mm/s "
                f"at {b['direction_deg']:5.0f} deg, turning {b['turn_deg_s']:+.2f} deg/s"
            )
    print(json.dumps({"robot": args.robot, "seed": args.seed, "gaits": rows}))


if __name__ == "__main__":
    main()
