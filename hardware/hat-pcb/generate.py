"""Generate the robot hat's KiCad 9 project (libraries, schematic, routed board) into this folder.

Usage: .venv/bin/python hardware/hat-pcb/generate.py [--out DIR] [--schematic-only]

The board's copper pours are filled by fill_zones.py, run with the system Python that ships
KiCad's pcbnew module (/usr/bin/python3 on Debian); without it the pours stay unfilled.
"""

from __future__ import annotations

import argparse
import shutil
import subprocess
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parents[1]))

from hardware.hat.circuit import build_circuit  # noqa: E402
from hardware.hat.project import write_board, write_project  # noqa: E402

SYSTEM_PYTHON = Path("/usr/bin/python3")


def fill_zones(board: Path) -> bool:
    """Fill the board's zones with KiCad's own filler; False when pcbnew is not available."""
    if not SYSTEM_PYTHON.exists() or shutil.which("kicad-cli") is None:
        return False
    done = subprocess.run(
        [str(SYSTEM_PYTHON), str(HERE / "fill_zones.py"), str(board)],
        capture_output=True,
        text=True,
        check=False,
    )
    if done.returncode != 0:
        print(done.stderr.strip(), file=sys.stderr)
    return done.returncode == 0


def main(argv: list[str] | None = None) -> int:
    """Write the project; exit status 1 when a connection could not be routed."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=HERE, help="project folder (default: here)")
    parser.add_argument("--schematic-only", action="store_true", help="skip routing the board")
    args = parser.parse_args(argv)
    circuit = build_circuit()
    written = write_project(args.out, circuit)
    print(f"wrote {len(written)} project files to {args.out}")
    if args.schematic_only:
        return 0
    board, missed = write_board(args.out, circuit)
    print(f"wrote {board}")
    if not fill_zones(board):
        print(
            "warning: zones not filled (needs KiCad's pcbnew in /usr/bin/python3)", file=sys.stderr
        )
    for net, x, y in missed:
        print(f"unrouted: {net} pad at ({x:.2f}, {y:.2f}) mm", file=sys.stderr)
    return 1 if missed else 0


if __name__ == "__main__":
    sys.exit(main())
