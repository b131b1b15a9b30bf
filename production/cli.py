"""`python -m production build GENOME --out DIR`: the build pack of a genome file or zoo name."""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence
from pathlib import Path

from firmware.config import ConfigError
from genome.formats import read_genome
from genome.formats.common import GenomeFileError
from hardware.cad.dims import DEFAULT_PI, PI_BOARDS
from production.pack import PackOptions, build_pack


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="python -m production", description=__doc__)
    sub = parser.add_subparsers(dest="command", required=True)
    build = sub.add_parser("build", help="write the build pack of a robot")
    build.add_argument("genome", help="genome file (.txt, .json, .yaml) or zoo name (spider9)")
    build.add_argument("--out", required=True, type=Path, help="folder for the build pack")
    build.add_argument(
        "--marker", type=int, default=0, help="ArUco DICT_4X4_50 id (0..49), default 0"
    )
    build.add_argument(
        "--pi", choices=sorted(PI_BOARDS), default=DEFAULT_PI, help="the core's Raspberry Pi"
    )
    build.add_argument(
        "--name", help="robot name (default: the genome's own, else the file's stem)"
    )
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; returns the exit status."""
    args = _parser().parse_args(argv)
    try:
        genome = read_genome(args.genome)
        name = args.name or genome.name or Path(args.genome).stem
        summary = build_pack(genome, args.out, PackOptions(args.marker, args.pi, name))
    except GenomeFileError as err:
        print(err, file=sys.stderr)
        return 2
    except (ConfigError, ValueError, OSError) as err:
        print(f"{args.genome}: {err}", file=sys.stderr)
        return 1
    plan = summary.plan
    copies = sum(item.count for item in plan.items)
    print(
        f"{plan.name}: {len(plan.items)} STLs ({copies} prints), {len(plan.wiring)} servos, "
        f"{summary.mass_g:.0f} g PLA, about {summary.time_s / 3600:.1f} h -> {args.out}"
    )
    return 0
