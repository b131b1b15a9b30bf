"""`tol-arena serve|calibrate|track|synthetic ...` (also `python -m arena`): the arena PC."""

from __future__ import annotations

import argparse
from collections.abc import Sequence

from arena import server_commands
from arena.vision import commands as vision_commands
from arena.vision import synthetic_command


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of `tol-arena`; each package registers its own commands."""
    parser = argparse.ArgumentParser(prog="tol-arena", description=__doc__)
    sub = parser.add_subparsers(dest="command", required=True)
    server_commands.register(sub)
    vision_commands.register(sub)
    synthetic_command.register(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run an arena command; returns the exit status."""
    args = build_parser().parse_args(argv)
    status: int = args.run(args)
    return status
