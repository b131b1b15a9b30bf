"""Brain and learner figures: tick cost of spline and CPG brains for an 8- and a 16-hinge
robot (spider9 and spider17 of the zoo), and the update cost of each learner.

Run: .venv/bin/python bench/brains_bench.py
"""

from __future__ import annotations

import statistics
import time
from collections.abc import Callable

import numpy as np

from firmware.brains.base import Brain
from firmware.brains.cpg import CPGBrain, CPGNetwork
from firmware.brains.cppn import CPPN, cpg_from_cppn
from firmware.brains.spline import SplineBrain, SplinePolicy
from firmware.learning.es import MuPlusOneES
from firmware.learning.hyperneat import HyperNEAT
from firmware.learning.rlpower import RLPower, RLPowerConfig
from genome.body import Body
from genome.formats import read_zoo

TICK_S = 0.02  # 50 Hz


def tick_us(brain: Brain, ticks: int = 20_000) -> float:
    """Mean microseconds per brain.step at 50 Hz."""
    brain.reset()
    start = time.perf_counter()
    for k in range(ticks):
        brain.step(k * TICK_S, TICK_S)
    return (time.perf_counter() - start) / ticks * 1e6


def update_ms(
    ask: Callable[[], object], tell: Callable[[float], None], rounds: int
) -> tuple[float, float, float]:
    """Median, p99 and max milliseconds for one ask + tell with a random fitness."""
    rng = np.random.default_rng(0)
    times = []
    for _ in range(rounds):
        start = time.perf_counter()
        ask()
        tell(float(rng.uniform(0.0, 1.0)))
        times.append((time.perf_counter() - start) * 1e3)
    return statistics.median(times), statistics.quantiles(times, n=100)[-1], max(times)


def brains(body: Body) -> dict[str, Brain]:
    """A spline brain and a CPG brain for the body's active hinges."""
    n = len(body.active_hinges())
    rng = np.random.default_rng(1)
    policy = SplinePolicy(rng.uniform(0.0, 1.0, (n, 20)), 1.0)
    network = CPGNetwork.for_body(body)
    return {"spline": SplineBrain(policy), "cpg": CPGBrain(network)}


def main() -> None:
    """Print the figures with their targets."""
    for name in ("spider9", "spider17"):
        body = read_zoo(name).body
        n = len(body.active_hinges())
        for kind, brain in brains(body).items():
            print(
                f"{kind:6s} brain tick, {name} ({n} hinges): {tick_us(brain):6.1f} us"
                "  (target <= 50 us for 8 hinges)"
            )
    body = read_zoo("spider9").body
    n = len(body.active_hinges())
    for variant in "ABCD":
        rl = RLPower(n, 3, RLPowerConfig(variant=variant))
        med, p99, worst = update_ms(rl.ask, rl.tell, 1000)
        print(
            f"RL PoWER {variant} update (1000 evaluations, growth to 100 points): "
            f"median {med:.3f} ms, p99 {p99:.3f} ms, max {worst:.3f} ms  (target <= 5 ms)"
        )
    es = MuPlusOneES.for_splines(n, 20, np.random.default_rng(4))
    med, p99, worst = update_ms(es.ask, es.tell, 1000)
    print(
        f"(mu+1)-ES update (spline genome): median {med:.3f} ms, p99 {p99:.3f} ms, "
        f"max {worst:.3f} ms"
    )
    hn = HyperNEAT(np.random.default_rng(5))

    def hn_ask() -> object:
        genome = hn.ask()
        return cpg_from_cppn(CPPN.from_json(genome), body)

    med, p99, worst = update_ms(hn_ask, hn.tell, 300)
    print(
        f"HyperNEAT update incl. CPPN -> CPG decoding (30 generations): "
        f"median {med:.3f} ms, p99 {p99:.3f} ms, max {worst:.3f} ms  (target <= 5 ms)"
    )


if __name__ == "__main__":
    main()
