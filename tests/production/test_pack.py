"""Build packs: every zoo robot, the files, the numbers in them, and the command line."""

from __future__ import annotations

import csv
import math
import re
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest
import trimesh
from PIL import Image

from firmware.config import load_config
from genome import zoo
from genome.formats import read_genome
from genome.geometry import bounding_box
from genome.parts import PartType
from genome.variation import VariationConfig, random_genome
from hardware.cad.checks import BED_MM
from hardware.cad.dims import MARKER_PAPER
from production.bom import estimate_piece
from production.cli import main
from production.drawing import top_view
from production.pack import PackOptions, PackSummary, build_pack
from production.print_settings import PRINT_SETTINGS, SLICER_CONFIG_FILE

BOUNDS_TOLERANCE_MM = 0.01


def _svg_texts(html: str) -> list[str]:
    svg = html[html.index("<svg") : html.index("</svg>")]
    return re.findall(r"<text [^>]*>([^<]*)</text>", svg)


def _check_pack(summary: PackSummary, out: Path) -> None:
    plan = summary.plan
    body = plan.body
    # One STL per printed item, each a closed mesh that fits the bed.
    stls = sorted(out.glob("*/*.stl"))
    assert len(stls) == len(plan.items)
    for path in stls:
        mesh = trimesh.load_mesh(path)
        assert mesh.is_watertight and mesh.volume > 0, path
        assert all(e <= b for e, b in zip(sorted(mesh.extents), sorted(BED_MM), strict=True))
        assert mesh.bounds[0][2] == pytest.approx(0.0, abs=1e-6)
    # Identical parts counted, not repeated: copies add up to the parts' pieces.
    copies = sum(item.count for item in plan.items)
    assert copies == sum(len(plan.geometry[p.id].pieces) for p in body.parts())
    # The preview's box is the genome's.
    lo, hi = bounding_box(body)
    got_lo, got_hi = summary.preview_bounds_mm
    assert np.allclose(got_lo, lo * 1000, atol=BOUNDS_TOLERANCE_MM)
    assert np.allclose(got_hi, hi * 1000, atol=BOUNDS_TOLERANCE_MM)
    scene = trimesh.load(out / "assembly.glb")
    assert np.allclose(scene.bounds, np.array([lo, hi]), atol=BOUNDS_TOLERANCE_MM / 1000)
    # robot.toml: servos in depth-first hinge order, the marker id.
    config = load_config(out / "robot.toml")
    hinges = [h.id for h in body.active_hinges()]
    assert [s.hinge for s in config.hardware.servos] == hinges
    assert [w.hinge_id for w in plan.wiring] == hinges
    assert [w.channel for w in plan.wiring] == [
        s.calibration.channel for s in config.hardware.servos
    ]
    assert config.marker_id == plan.marker_id
    # bom.csv agrees with the body.
    rows = list(csv.DictReader((out / "bom.csv").open()))
    printed = {(r["file"]): int(r["quantity"]) for r in rows if r["category"] == "printed"}
    assert sum(printed.values()) == copies
    servos = [r for r in rows if r["category"] == "servo"]
    assert sum(int(r["quantity"]) for r in servos) == body.count(PartType.ACTIVE_HINGE)
    # The sheet's drawing names every part (by id, or by the step number its caption keys).
    html = (out / "assembly.html").read_text()
    view = top_view(plan)
    key = dict(view.numbered)
    shown = {key.get(int(t[1:]), t) if t.startswith("#") else t for t in _svg_texts(html)}
    assert {part.id for part in body.parts()} <= shown
    assert (out / "assembly.pdf").read_bytes().startswith(b"%PDF")
    assert summary.mass_g > 0 and summary.time_s > 0


@pytest.mark.parametrize("name", zoo.names())
def test_zoo_build_packs(name: str, tmp_path: Path) -> None:
    summary = build_pack(read_genome(name), tmp_path, PackOptions(marker_id=7))
    _check_pack(summary, tmp_path)


def test_random_robot_with_every_part_type(tmp_path: Path) -> None:
    for seed in range(40):
        genome = random_genome(np.random.default_rng(seed), VariationConfig(), target_parts=30)
        types = {p.type for p in genome.body.parts()}
        if PartType.PARAMETRIC_JOINT in types and len(types) >= 4:
            break
    summary = build_pack(genome, tmp_path, PackOptions(name="random30"))
    _check_pack(summary, tmp_path)


def test_identical_parts_share_one_file(tmp_path: Path) -> None:
    summary = build_pack(read_genome("spider9"), tmp_path)
    by_file = {f"{i.colour}/{i.piece.name}": i for i in summary.plan.items}
    assert by_file["BLUE/FixedBrick"].count == 8
    assert len(by_file["BLUE/ActiveHingeFrame"].part_ids) == 8
    assert (tmp_path / "blue" / "FixedBrick.stl").exists()


def test_marker_image_prints_at_its_stated_size(tmp_path: Path) -> None:
    build_pack(read_genome("snake5"), tmp_path, PackOptions(marker_id=12))
    image = Image.open(tmp_path / "marker-DICT_4X4_50-12.png")
    dpi = image.info["dpi"][0]
    assert image.size[0] / dpi * 25.4 == pytest.approx(MARKER_PAPER, abs=0.2)
    import cv2

    detector = cv2.aruco.ArucoDetector(cv2.aruco.getPredefinedDictionary(cv2.aruco.DICT_4X4_50))
    _, ids, _ = detector.detectMarkers(np.asarray(image.convert("L")))
    assert ids is not None and ids.ravel().tolist() == [12]


def test_cli_builds_and_reports(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["build", "gecko7", "--out", str(tmp_path), "--marker", "3"]) == 0
    assert "gecko7:" in capsys.readouterr().out
    assert load_config(tmp_path / "robot.toml").marker_id == 3


def test_cli_errors_name_the_place(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    bad = tmp_path / "bad.txt"
    bad.write_text("0 CoreComponent Core 0\n\t5 FixedBrick B 0\n")
    assert main(["build", str(bad), "--out", str(tmp_path / "o")]) == 2
    assert f"{bad}:2:" in capsys.readouterr().err
    assert main(["build", "spider9", "--out", str(tmp_path / "m"), "--marker", "50"]) == 1
    assert "marker id 50" in capsys.readouterr().err


SLICER = shutil.which("slic3r")
FILAMENT_USED = re.compile(r"^; filament used = ([0-9.]+)mm", re.MULTILINE)
FILAMENT_TOLERANCE = 0.10


@pytest.mark.skipif(SLICER is None, reason="slic3r is not installed (apt-get install slic3r)")
def test_a_real_slicer_accepts_the_stls_and_agrees_on_filament(tmp_path: Path) -> None:
    summary = build_pack(read_genome("spider9"), tmp_path)
    config = tmp_path / SLICER_CONFIG_FILE
    for item in summary.plan.items:
        if item.piece.name in ("ActiveHingeFrame", "FixedBrick", "CoreLid"):
            stl = tmp_path / "blue" / f"{item.piece.name}.stl"
            gcode = tmp_path / f"{item.piece.name}.gcode"
            done = subprocess.run(
                [str(SLICER), "--no-gui", "--load", str(config), str(stl), "-o", str(gcode)],
                capture_output=True,
                text=True,
                timeout=120,
                check=False,
            )
            assert done.returncode == 0, done.stdout + done.stderr
            text = gcode.read_text()
            assert "G1" in text
            # The same filament and settings as the sheet's, read back from the G-code.
            assert f"; filament_diameter = {PRINT_SETTINGS.filament_mm:g}" in text
            assert f"; layer_height = {PRINT_SETTINGS.layer_mm:g}" in text
            found = FILAMENT_USED.search(text)
            assert found is not None, "slic3r printed no 'filament used'"
            slic3r_mm3 = float(found.group(1)) * math.pi * (PRINT_SETTINGS.filament_mm / 2) ** 2
            ours = estimate_piece(item.piece).extruded_mm3
            assert ours == pytest.approx(slic3r_mm3, rel=FILAMENT_TOLERANCE), item.piece.name
