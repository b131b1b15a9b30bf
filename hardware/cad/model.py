"""What a part's CAD gives production: printed pieces, where they lie on the bed, and which
screws of the connector each face carries."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from genome.parts import PartType
from hardware.cad.solids import Solid

# Ways a piece lies on the bed: rotations from the part's frame to the printer's (z up).
FLAT = np.eye(3)
UPSIDE_DOWN = np.diag([1.0, -1.0, -1.0])
# Local -x (the parent face) down on the bed.
PARENT_FACE_DOWN = np.array([[0.0, 0.0, -1.0], [0.0, 1.0, 0.0], [1.0, 0.0, 0.0]])
# Local +x (the far face) down on the bed.
FAR_FACE_DOWN = np.array([[0.0, 0.0, 1.0], [0.0, 1.0, 0.0], [-1.0, 0.0, 0.0]])


@dataclass(frozen=True, eq=False)
class Piece:
    """One printed piece: its solid in the part's frame (mm, at rest) and its bed rotation."""

    name: str
    solid: Solid
    print_rotation: NDArray[np.float64]
    note: str = ""


@dataclass(frozen=True, eq=False)
class PartGeometry:
    """The printed pieces of one part and the connector screws on its faces."""

    part_type: PartType
    params: tuple[float, ...]
    pieces: tuple[Piece, ...]
    parent_screws: frozenset[int]
    slot_screws: dict[int, frozenset[int]]

    def union(self) -> Solid:
        """All pieces together, in the part's frame (the assembled part at rest)."""
        out = self.pieces[0].solid
        for piece in self.pieces[1:]:
            out = out + piece.solid
        return out
