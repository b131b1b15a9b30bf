"""The printed lid marker is one size everywhere: CAD, tracker, twin renderer and docs."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from arena.vision.synthetic import MarkerPose
from arena.vision.tracker import ROBOT_MARKER_SIZE
from hardware.cad.dims import MARKER_PAPER, MARKER_SIDE
from sim.media.render import MARKER_BORDER_M, MARKER_SIZE_M

ROOT = Path(__file__).resolve().parents[3]
# "80 mm white", "80 mm matte paper", "paper square 80 mm": the lid marker's paper square.
PAPER = re.compile(r"(\d+) mm (?:white|matte paper)|paper square (\d+) mm")


def test_the_twin_and_the_tracker_use_the_cad_marker() -> None:
    assert pytest.approx(MARKER_SIDE) == MARKER_SIZE_M * 1000
    assert pytest.approx(MARKER_PAPER) == MARKER_BORDER_M * 1000
    assert pytest.approx(MARKER_SIDE) == ROBOT_MARKER_SIZE * 1000
    assert MarkerPose(1, 0.0, 0.0, 0.0).size == ROBOT_MARKER_SIZE


def test_every_doc_gives_the_cad_paper_size() -> None:
    docs = [ROOT / "README.md", *ROOT.glob("*/README.md"), *ROOT.glob("docs/*.md")]
    sizes = {
        f"{doc.relative_to(ROOT)}: {match.group(0)}"
        for doc in docs
        for match in PAPER.finditer(doc.read_text().replace("\n", " "))
        if float(match.group(1) or match.group(2)) != MARKER_PAPER
    }
    assert sizes == set()
