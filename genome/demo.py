"""`make genome-demo`: the genome's side of one reproduction of thesis §5.6, on its own.

The blue spider and the green gecko of Listings 5.1 and 5.2 are read and checked, measured and
compared (tree edit distance), and recombined into a child whose colours show which parent each
part came from; the parents and the child are written in all three formats (.txt, .yaml, .json).
`make demo` runs the whole life cycle in the twin instead (`python -m sim life`).
"""

from __future__ import annotations

import argparse
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from genome.formats import format_genome, read_genome, write_genome
from genome.measures import measure
from genome.tree_distance import tree_edit_distance
from genome.variation import VariationConfig, reproduce

KEYS = (
    "parts",
    "active_hinges",
    "branching",
    "limbs",
    "length_of_limbs",
    "coverage",
    "joints",
    "proportion",
    "symmetry",
    "size",
)


def main(argv: Sequence[str] | None = None) -> int:
    """Run the demo; writes the parents and the child into --out."""
    parser = argparse.ArgumentParser(prog="python -m genome.demo", description=__doc__)
    parser.add_argument("--out", default="demo-out", help="folder for the genome files")
    parser.add_argument("--seed", type=int, default=2016)
    args = parser.parse_args(argv)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)

    spider = read_genome("listing-spider")
    gecko = read_genome("listing-gecko")
    print("Parents (thesis Listings 5.1 and 5.2):")
    rows: list[tuple[str, ...]] = [("", *KEYS)]
    for g in (spider, gecko):
        m = measure(g.body)
        rows.append((g.name or "?", *(f"{m[k]:.3g}" for k in KEYS)))
    child = None
    seed = args.seed
    for attempt in range(100):
        result = reproduce(
            spider,
            gecko,
            np.random.default_rng(seed + attempt),
            VariationConfig(),
            child_name="child",
        )
        if result.child is not None:
            child, seed = result.child, seed + attempt
            break
        print(f"  seed {seed + attempt}: no viable child ({result.reason})")
    if child is None:
        print("no viable child in 100 seeds")
        return 1
    m = measure(child.body)
    rows.append(("child", *(f"{m[k]:.3g}" for k in KEYS)))
    widths = [max(len(r[i]) for r in rows) for i in range(len(rows[0]))]
    for r in rows:
        print("  " + "  ".join(c.rjust(w) for c, w in zip(r, widths, strict=True)))
    print(
        f"\nTree edit distance spider-gecko {tree_edit_distance(spider.body, gecko.body)}, "
        f"child-spider {tree_edit_distance(child.body, spider.body)}, "
        f"child-gecko {tree_edit_distance(child.body, gecko.body)}"
    )
    print(f"\nChild (seed {seed}); operations:")
    for op in child.lineage.operations:
        print(f"  {op}")
    print("\nChild genome (RoboGen text; colours show each part's parent):")
    print(format_genome(child, "txt"), end="")
    for g, stem in ((spider, "spider"), (gecko, "gecko"), (child, "child")):
        for ext in ("txt", "yaml", "json"):
            write_genome(g, out / f"{stem}.{ext}")
    print(f"\nWrote parents and child as .txt, .yaml and .json into {out}/")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
