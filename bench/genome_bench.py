"""Genome figures: files parsed+validated per second, offspring per second for 30-part
parents, and the tree edit distance time for two 30-part bodies.

Run: .venv/bin/python bench/genome_bench.py   (or `make bench`)
"""

from __future__ import annotations

import statistics
import time

import numpy as np

from genome import zoo
from genome.formats import format_genome, parse_text, read_genome
from genome.genome import Genome
from genome.tree_distance import tree_edit_distance
from genome.validation import body_errors
from genome.variation import VariationConfig, random_genome, reproduce


def files_per_second(seconds: float = 2.0) -> float:
    """Parse + validate every zoo file in memory, round-robin, for `seconds`."""
    texts = [(name, zoo.path(name).read_text()) for name in zoo.names()]
    count = 0
    start = time.perf_counter()
    while time.perf_counter() - start < seconds:
        for name, text in texts:
            parsed = parse_text(text, "txt", name)
            assert not body_errors(parsed.genome.body, zoo.ZOO_LIMITS)
            count += 1
    return count / (time.perf_counter() - start)


def thirty_part_genomes(rng: np.random.Generator, n: int) -> list[Genome]:
    """Random valid genomes of exactly 30 parts."""
    config = VariationConfig()
    out: list[Genome] = []
    while len(out) < n:
        g = random_genome(rng, config, target_parts=30)
        if len(g.body) == 30:
            out.append(g)
    return out


def offspring_per_second(parents: list[Genome], seconds: float = 3.0) -> tuple[float, float]:
    """Children per second (and the share of attempts that gave a child) for 30-part parents."""
    rng = np.random.default_rng(1)
    config = VariationConfig()
    made = tries = 0
    start = time.perf_counter()
    while time.perf_counter() - start < seconds:
        i, j = rng.choice(len(parents), size=2, replace=False)
        result = reproduce(parents[i], parents[j], rng, config)
        tries += 1
        made += result.child is not None
    elapsed = time.perf_counter() - start
    return made / elapsed, made / tries


def distance_ms(parents: list[Genome], pairs: int = 100) -> tuple[float, float, float]:
    """Median, p90 and max milliseconds for the tree edit distance of two 30-part bodies."""
    times = []
    for k in range(pairs):
        a, b = parents[k % len(parents)], parents[(k + 1) % len(parents)]
        start = time.perf_counter()
        tree_edit_distance(a.body, b.body)
        times.append((time.perf_counter() - start) * 1e3)
    return statistics.median(times), statistics.quantiles(times, n=10)[-1], max(times)


def main() -> None:
    """Print the figures with their targets."""
    rate = files_per_second()
    print(f"zoo files parsed+validated: {rate:,.0f} files/s  (target >= 2,000/s)")
    parents = thirty_part_genomes(np.random.default_rng(0), 20)
    kids, share = offspring_per_second(parents)
    print(
        f"offspring of 30-part parents: {kids:,.0f} children/s, {share:.0%} of attempts viable"
        "  (target >= 1,000/s)"
    )
    median, p90, worst = distance_ms(parents)
    print(
        f"tree edit distance, 30 vs 30 parts: median {median:.2f} ms, p90 {p90:.2f} ms, "
        f"max {worst:.2f} ms  (target <= 20 ms)"
    )
    spider = read_genome("spider9")
    print(f"(spider9 canonical text is {len(format_genome(spider, 'txt'))} bytes)")


if __name__ == "__main__":
    main()
