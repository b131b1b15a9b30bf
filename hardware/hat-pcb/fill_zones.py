"""Fill the copper zones of a KiCad board in place (run with the Python that ships pcbnew)."""

from __future__ import annotations

import sys

import pcbnew  # type: ignore[import-not-found]


def main(path: str) -> int:
    """Load, fill every zone, save; prints how many zones were filled."""
    board = pcbnew.LoadBoard(path)
    zones = board.Zones()
    pcbnew.ZONE_FILLER(board).Fill(zones)
    pcbnew.SaveBoard(path, board)
    print(f"filled {len(zones)} zones in {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1]))
