"""How much plastic a piece takes: a layer-by-layer model of what Slic3r extrudes.

The piece is turned onto its printing face and cut at every layer's mid-height (manifold3d's
exact cross-sections). In each layer:
- perimeters fill the band `shell_mm` deep inside the outline (walls thinner than two bands
  come out solid, as gap fill makes them); what is left, less necks narrower than a line,
  is infill;
- the rest is infill: solid where the layer is within `top_layers` / `bottom_layers` of a
  surface (some layer within that reach has no plastic above or below it), or where an infill
  island is smaller than `solid_below_area_mm2`; sparse (the infill fraction) elsewhere;
  solid slivers narrower than three lines (the shells under a sloped surface) are widened by
  three lines into the infill, as Slic3r does so that they do not collapse;
- infill reaches `infill_overlap` of a spacing into the innermost perimeter (solid beside
  solid infill, sparse beside sparse);
- solid infill laid over the previous layer's sparse infill is a bridge, with bridge flow.
Plastic = area x layer height per layer (a spacing-wide line of the layer's height carries
exactly that), bridges at `bridge_height_mm`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from manifold3d import CrossSection, JoinType

from hardware.cad.model import Piece
from hardware.cad.solids import Solid
from production.print_settings import PRINT_SETTINGS, PrintSettings

# Cut just above mid-layer so a face lying exactly at a cut height is not ambiguous.
_CUT_NUDGE_MM = 1e-5


@dataclass(frozen=True)
class LayerPlastic:
    """The plastic of one layer (mm3), by what lays it."""

    perimeters: float
    solid: float
    sparse: float

    @property
    def total(self) -> float:
        """All of it."""
        return self.perimeters + self.solid + self.sparse


def on_the_bed(piece: Piece) -> Solid:
    """The piece turned to its printing face with its lowest point at z = 0."""
    m = np.zeros((3, 4))
    m[:, :3] = piece.print_rotation
    turned = piece.solid.transform(m)
    low_z = float(turned.bounding_box()[2])
    return turned.translate((0.0, 0.0, -low_z))


def _cuts(solid: Solid, settings: PrintSettings) -> list[CrossSection]:
    height = float(solid.bounding_box()[5])
    count = max(1, round(height / settings.layer_mm))
    return [solid.slice((k + 0.5) * settings.layer_mm + _CUT_NUDGE_MM) for k in range(count)]


def _covered(cuts: list[CrossSection], k: int, settings: PrintSettings) -> CrossSection:
    """Where layer k has plastic in every layer within the top and bottom shell reach."""
    low, high = k - settings.bottom_layers, k + settings.top_layers
    if low < 0 or high >= len(cuts):
        return CrossSection()
    out = cuts[low]
    for j in range(low + 1, high + 1):
        if j != k:
            out = out ^ cuts[j]
    return out


def layer_plastic(piece: Piece, settings: PrintSettings = PRINT_SETTINGS) -> list[LayerPlastic]:
    """The model's plastic per layer, from the bed up."""
    cuts = _cuts(on_the_bed(piece), settings)
    h = settings.layer_mm
    out: list[LayerPlastic] = []
    overlap = settings.infill_overlap * settings.spacing_mm
    neck = settings.spacing_mm / 2
    below_sparse = CrossSection()
    for k, outline in enumerate(cuts):
        # An opening by half a line: necks narrower than one infill line vanish, as in Slic3r.
        infill = outline.offset(-settings.shell_mm - neck, JoinType.Miter).offset(
            neck, JoinType.Miter
        )
        solid = infill - _covered(cuts, k, settings)
        # Shell slivers narrower than three lines (sloped surfaces) grow by that much.
        margin = 3 * settings.extrusion_width_mm
        narrow = solid - solid.offset(-margin, JoinType.Miter).offset(margin, JoinType.Miter)
        if not narrow.is_empty():
            solid = solid + (narrow.offset(margin, JoinType.Miter) ^ infill)
        sparse = infill - solid
        islands = [p for p in sparse.decompose() if p.area() < settings.solid_below_area_mm2]
        if islands:
            small = CrossSection.compose(islands)
            solid, sparse = solid + small, sparse - small
        bridge = (solid ^ below_sparse).area()
        # The infill's overlap into the perimeters, solid next to solid infill.
        ring = (infill.offset(overlap, JoinType.Miter) ^ outline) - infill
        solid_ring = (ring ^ solid.offset(2 * overlap, JoinType.Miter)).area()
        sparse_ring = ring.area() - solid_ring
        out.append(
            LayerPlastic(
                perimeters=h * (outline.area() - infill.area()),
                solid=h * (solid.area() - bridge + solid_ring) + settings.bridge_height_mm * bridge,
                sparse=h * settings.infill * (sparse.area() + sparse_ring),
            )
        )
        below_sparse = sparse
    return out


def extruded_mm3(piece: Piece, settings: PrintSettings = PRINT_SETTINGS) -> float:
    """The plastic one copy of a piece takes (mm3)."""
    return math.fsum(layer.total for layer in layer_plastic(piece, settings))
