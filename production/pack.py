"""The build pack of a genome: STLs by colour, assembled preview, assembly sheet (HTML and
PDF, with a picture per build step), bom.csv, slic3r.ini, the genome, robot.toml (which names
the genome, so the robot mates) and the marker image."""

from __future__ import annotations

from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from firmware.config import MatingConfig, config_for_body
from genome.genome import Genome
from hardware.cad.dims import DEFAULT_PI, MARKER_PAPER
from production.bom import bill_of_materials, marker_file, print_totals
from production.drawing import top_view
from production.files import (
    GENOME_FILE,
    PREVIEW_FILE,
    bom_csv,
    check_marker_id,
    config_text,
    genome_text,
    write_marker,
    write_preview,
    write_stls,
)
from production.plan import Plan, make_plan
from production.print_settings import PRINT_SETTINGS, SLICER_CONFIG_FILE
from production.sheet import sections
from production.sheet_html import assembly_html
from production.sheet_pdf import assembly_pdf
from production.step_views import step_picture_path, write_step_pictures


@dataclass(frozen=True)
class PackOptions:
    """Choices a build pack needs beyond the genome; `name` defaults to the genome's."""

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
    """Write the whole build pack of `genome` into `out` (created if needed).

    robot.toml's `[mating] genome` is GENOME_FILE, relative to robot.toml, so it finds the
    genome beside it both in the pack and where install.sh puts the two. A genome without a
    name of its own is stored under the robot's.
    """
    name = options.name or genome.name
    if not name:
        raise ValueError("the genome has no name: name the robot (PackOptions.name, --name)")
    check_marker_id(options.marker_id)
    robot_genome = genome if genome.name else replace(genome, name=name)
    config = config_for_body(
        genome.body, name, options.marker_id, mating=MatingConfig(genome=Path(GENOME_FILE))
    )
    channels = [s.calibration.channel for s in config.hardware.servos]
    plan = make_plan(genome.body, name, options.marker_id, options.board, channels)
    out.mkdir(parents=True, exist_ok=True)
    files = write_stls(plan, out)
    bounds = write_preview(plan, out)
    files.append(out / PREVIEW_FILE)
    bom = bill_of_materials(plan)
    (out / "bom.csv").write_text(bom_csv(bom))
    (out / SLICER_CONFIG_FILE).write_text(PRINT_SETTINGS.slicer_config())
    (out / GENOME_FILE).write_text(genome_text(robot_genome))
    (out / "robot.toml").write_text(config_text(config))
    marker = write_marker(options.marker_id, out)
    totals = print_totals(plan)
    view = top_view(plan)
    title = f"Build sheet: {name}"
    intro = (
        f"{len(plan.body)} parts, {len(plan.wiring)} servos, "
        f"marker {marker_file(options.marker_id)}; printed parts {totals.mass_g:.0f} g of PLA, "
        f"about {totals.time_s / 3600:.1f} h of printing."
    )
    pictures = write_step_pictures(plan, out)
    content = sections(plan, bom, totals, tuple(step_picture_path(s.number) for s in plan.steps))
    (out / "assembly.html").write_text(
        assembly_html(title, intro, view, content, marker.name, MARKER_PAPER, PREVIEW_FILE)
    )
    assembly_pdf(
        out / "assembly.pdf", title, intro, view, content, marker, MARKER_PAPER, PREVIEW_FILE
    )
    files += pictures
    written = (
        "bom.csv",
        SLICER_CONFIG_FILE,
        GENOME_FILE,
        "robot.toml",
        "assembly.html",
        "assembly.pdf",
    )
    files += [out / n for n in written] + [marker]
    return PackSummary(plan, tuple(files), bounds, totals.mass_g, totals.time_s)
