"""The build pack of a genome: STLs by colour, assembled preview, assembly sheet (HTML and
PDF), bom.csv, robot.toml and the marker image."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from firmware.config import config_for_body
from genome.genome import Genome
from hardware.cad.dims import DEFAULT_PI, MARKER_PAPER
from production.bom import bill_of_materials, marker_file, print_totals
from production.drawing import top_view
from production.files import bom_csv, config_text, write_marker, write_preview, write_stls
from production.plan import Plan, make_plan
from production.sheet import sections
from production.sheet_html import assembly_html
from production.sheet_pdf import assembly_pdf


@dataclass(frozen=True)
class PackOptions:
    """Choices a build pack needs beyond the genome."""

    marker_id: int = 0
    board: str = DEFAULT_PI
    name: str | None = None


@dataclass(frozen=True)
class PackSummary:
    """What was written, with the figures the closing line reports."""

    plan: Plan
    files: tuple[Path, ...]
    preview_bounds_mm: tuple[NDArray[np.float64], NDArray[np.float64]]
    mass_g: float
    time_s: float


def build_pack(genome: Genome, out: Path, options: PackOptions = PackOptions()) -> PackSummary:
    """Write the whole build pack of `genome` into `out` (created if needed)."""
    name = options.name or genome.name or "robot"
    config = config_for_body(genome.body, name, options.marker_id)
    channels = [s.calibration.channel for s in config.hardware.servos]
    plan = make_plan(genome.body, name, options.marker_id, options.board, channels)
    out.mkdir(parents=True, exist_ok=True)
    files = write_stls(plan, out)
    bounds = write_preview(plan, out)
    files.append(out / "assembly.glb")
    bom = bill_of_materials(plan)
    (out / "bom.csv").write_text(bom_csv(bom))
    (out / "robot.toml").write_text(config_text(config))
    marker = write_marker(options.marker_id, out)
    totals = print_totals(plan)
    outlines = top_view(plan)
    title = f"Build sheet: {name}"
    intro = (
        f"{len(plan.body)} parts, {len(plan.wiring)} servos, "
        f"marker {marker_file(options.marker_id)}; printed parts {totals.mass_g:.0f} g of PLA, "
        f"about {totals.time_s / 3600:.1f} h of printing."
    )
    content = sections(plan, bom, totals)
    (out / "assembly.html").write_text(
        assembly_html(title, intro, outlines, content, marker.name, MARKER_PAPER)
    )
    assembly_pdf(out / "assembly.pdf", title, intro, outlines, content, marker, MARKER_PAPER)
    files += [out / n for n in ("bom.csv", "robot.toml", "assembly.html", "assembly.pdf")] + [
        marker
    ]
    return PackSummary(plan, tuple(files), bounds, totals.mass_g, totals.time_s)
