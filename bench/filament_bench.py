"""Filament: our layer model against Slic3r's own 'filament used', per printed piece, with the
build pack's slic3r.ini. Covers every piece design of spider9 and of random robots that hold
every part type.

Run: .venv/bin/python bench/filament_bench.py   (needs /usr/bin/slic3r: apt-get install slic3r)
"""

from __future__ import annotations

import math
import re
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

from genome.formats import read_genome
from genome.genome import Genome
from genome.parts import PartType
from genome.variation import VariationConfig, random_genome
from production.bom import estimate_piece, stl_path
from production.pack import PackOptions, build_pack
from production.print_settings import PRINT_SETTINGS, SLICER_CONFIG_FILE

FILAMENT_USED = re.compile(r"^; filament used = ([0-9.]+)mm", re.MULTILINE)


def slic3r_mm3(slicer: str, stl: Path, config: Path) -> float:
    """Slic3r's 'filament used' for one STL, as a volume (mm3)."""
    gcode = stl.with_suffix(".gcode")
    subprocess.run(
        [slicer, "--no-gui", "--load", str(config), str(stl), "-o", str(gcode)],
        capture_output=True,
        check=True,
        timeout=300,
    )
    found = FILAMENT_USED.search(gcode.read_text())
    if found is None:
        raise RuntimeError(f"{gcode}: no 'filament used' line")
    return float(found.group(1)) * math.pi * (PRINT_SETTINGS.filament_mm / 2) ** 2


def robots() -> list[Genome]:
    """spider9, and random robots until every part type has been seen."""
    out = [read_genome("spider9")]
    seen = {p.type for p in out[0].body.parts()}
    every_type = VariationConfig(part_types=tuple(PartType))
    for seed in range(200):
        genome = random_genome(np.random.default_rng(seed), every_type, target_parts=30)
        types = {p.type for p in genome.body.parts()}
        if types - seen:
            out.append(genome)
            seen |= types
        if seen == set(PartType):
            break
    return out


def main() -> None:
    """Print ours, Slic3r's and the ratio per piece design, and the worst ratio."""
    slicer = shutil.which("slic3r")
    if slicer is None:
        sys.exit("slic3r is not installed (apt-get install slic3r)")
    done: set[str] = set()
    ratios = []
    print(f"{'piece':28s} {'ours mm3':>9s} {'slic3r mm3':>10s} {'ratio':>6s}")
    with tempfile.TemporaryDirectory() as tmp:
        for k, genome in enumerate(robots()):
            out = Path(tmp) / f"robot{k}"
            plan = build_pack(genome, out, PackOptions(name=genome.name or f"random{k}")).plan
            for item in plan.items:
                if item.piece.name in done:
                    continue
                done.add(item.piece.name)
                ours = estimate_piece(item.piece).extruded_mm3
                theirs = slic3r_mm3(slicer, out / stl_path(item), out / SLICER_CONFIG_FILE)
                ratios.append(ours / theirs)
                print(f"{item.piece.name:28s} {ours:9.0f} {theirs:10.0f} {ours / theirs:6.3f}")
    worst = max(ratios, key=lambda r: abs(r - 1))
    print(f"{len(ratios)} piece designs; worst ratio {worst:.3f} ({abs(worst - 1) * 100:.1f} %)")


if __name__ == "__main__":
    main()
