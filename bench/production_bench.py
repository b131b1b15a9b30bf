"""Production figures: seconds to write spider9's build pack (target <= 3 s) and a 30-part
random robot's.

Run: .venv/bin/python bench/production_bench.py   (or `make bench`)
"""

from __future__ import annotations

import statistics
import tempfile
import time
from pathlib import Path

import numpy as np

from genome.formats import read_genome
from genome.genome import Genome
from genome.variation import VariationConfig, random_genome
from production.pack import PackOptions, build_pack

SPIDER_TARGET_S = 3.0


def pack_seconds(genome: Genome, repeats: int = 3) -> float:
    """Median wall time of a whole build pack, written to a fresh temporary folder."""
    times = []
    for _ in range(repeats):
        with tempfile.TemporaryDirectory() as tmp:
            start = time.perf_counter()
            build_pack(genome, Path(tmp), PackOptions(name=genome.name or "random"))
            times.append(time.perf_counter() - start)
    return statistics.median(times)


def main() -> None:
    """Print the figures."""
    spider = read_genome("spider9")
    random30 = random_genome(np.random.default_rng(2016), VariationConfig(), target_parts=30)
    s = pack_seconds(spider)
    r = pack_seconds(random30)
    verdict = "ok" if s <= SPIDER_TARGET_S else "over target"
    print(
        f"spider9 build pack ({len(spider.body)} parts): {s:.2f} s "
        f"({verdict}, target {SPIDER_TARGET_S} s)"
    )
    print(f"random robot build pack ({len(random30.body)} parts, seed 2016): {r:.2f} s")


if __name__ == "__main__":
    main()
