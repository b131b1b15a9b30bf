"""The print settings every STL is made for, the slicer config shipped in the pack and the
extrusion flows derived from them (as Slic3r computes them).

One set of numbers feeds the sheet's printing paragraph, the pack's `slic3r.ini` and the
filament model (production/filament.py), so the estimate is of the print the student makes.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

SLICER_CONFIG_FILE = "slic3r.ini"
# Slic3r's gap between neighbouring bridge threads (Flow.hpp: BRIDGE_EXTRA_SPACING).
BRIDGE_EXTRA_SPACING_MM = 0.05


@dataclass(frozen=True)
class PrintSettings:
    """PLA on a 0.4 mm nozzle: the settings of the sheet and of slic3r.ini (mm unless named)."""

    nozzle_mm: float = 0.4
    filament_mm: float = 1.75
    layer_mm: float = 0.2
    extrusion_width_mm: float = 0.45
    perimeters: int = 3
    top_layers: int = 4
    bottom_layers: int = 4
    infill: float = 0.20
    # Infill reaches this share of a line spacing into the innermost perimeter (Slic3r's
    # infill_overlap), so the two bond.
    infill_overlap: float = 0.55
    # Slic3r makes an infill region smaller than this solid (its solid_infill_below_area).
    solid_below_area_mm2: float = 70.0
    bed_temperature_c: int = 60
    nozzle_temperature_c: int = 210

    @property
    def spacing_mm(self) -> float:
        """Centre-to-centre distance of neighbouring extrusions: a rectangle with semicircular
        ends of this width and the layer's height (Slic3r's Flow::spacing)."""
        return self.extrusion_width_mm - self.layer_mm * (1 - math.pi / 4)

    @property
    def shell_mm(self) -> float:
        """How far the perimeters reach in from a layer's outline: half the outer line's width,
        then one spacing per further perimeter, and half a spacing to the infill's edge."""
        w, s = self.extrusion_width_mm, self.spacing_mm
        return w / 2 + s / 2 + (self.perimeters - 1) * s

    @property
    def bridge_height_mm(self) -> float:
        """Plastic per unit area of a bridging layer, as a height: Slic3r bridges with round
        threads of the nozzle's diameter spaced BRIDGE_EXTRA_SPACING_MM apart."""
        d = self.nozzle_mm
        return math.pi * d * d / 4 / (d + BRIDGE_EXTRA_SPACING_MM)

    def slicer_config(self) -> str:
        """slic3r.ini: the settings in Slic3r's config format (PrusaSlicer imports it too)."""
        width = f"{self.extrusion_width_mm:g}"
        values = {
            "nozzle_diameter": f"{self.nozzle_mm:g}",
            "filament_diameter": f"{self.filament_mm:g}",
            "layer_height": f"{self.layer_mm:g}",
            "first_layer_height": f"{self.layer_mm:g}",
            "extrusion_width": width,
            "first_layer_extrusion_width": width,
            "perimeter_extrusion_width": width,
            "external_perimeter_extrusion_width": width,
            "infill_extrusion_width": width,
            "solid_infill_extrusion_width": width,
            "top_infill_extrusion_width": width,
            "perimeters": str(self.perimeters),
            "top_solid_layers": str(self.top_layers),
            "bottom_solid_layers": str(self.bottom_layers),
            "fill_density": f"{self.infill * 100:g}%",
            "fill_pattern": "rectilinear",
            "infill_overlap": f"{self.infill_overlap * 100:g}%",
            "solid_infill_below_area": f"{self.solid_below_area_mm2:g}",
            "support_material": "0",
            "skirts": "0",
            "brim_width": "0",
            "temperature": str(self.nozzle_temperature_c),
            "first_layer_temperature": str(self.nozzle_temperature_c),
            "bed_temperature": str(self.bed_temperature_c),
            "first_layer_bed_temperature": str(self.bed_temperature_c),
        }
        lines = ["# Triangle of Life print settings (production/print_settings.py): PLA."]
        lines += [f"{key} = {value}" for key, value in values.items()]
        return "\n".join(lines) + "\n"

    def words(self) -> str:
        """The settings in a sentence for the sheet."""
        return (
            f"PLA, {self.nozzle_mm:g} mm nozzle, {self.layer_mm:g} mm layers, "
            f"{self.extrusion_width_mm:g} mm extrusion width, {self.perimeters} perimeters, "
            f"{self.top_layers} top and {self.bottom_layers} bottom solid layers, "
            f"{self.infill * 100:.0f} % rectilinear infill, no supports"
        )


PRINT_SETTINGS = PrintSettings()
