"""Parametric, manifold-by-construction geometry of every printed part (manifold3d, mm)."""

from hardware.cad.catalogue import part_geometry
from hardware.cad.model import PartGeometry, Piece

__all__ = ["PartGeometry", "Piece", "part_geometry"]
