"""A sheet a student can build from: a picture per build step with the added part highlighted,
a top drawing legible on A4 (labels, hinge axes, servo channels, a front arrow) and the 3D
preview linked."""

from __future__ import annotations

import re
import zlib
from pathlib import Path
from xml.etree import ElementTree

import numpy as np
import pytest
from PIL import Image

from genome.formats import read_genome
from production.drawing import HINGES, PT_MM, top_view
from production.pack import PackOptions, PackSummary, build_pack
from production.step_views import (
    PICTURE_PX,
    SUPERSAMPLE,
    camera_for,
    part_triangles,
    step_picture_path,
)

MIN_LABEL_PT = 7.0
A4_TEXT_WIDTH_MM = 180.0
SVG = "{http://www.w3.org/2000/svg}"
_PDF_TEXT = re.compile(rb"/F\d+ ([0-9.]+) Tf|\(((?:[^()\\]|\\.)*)\) Tj")


@pytest.fixture(scope="module")
def spider(tmp_path_factory: pytest.TempPathFactory) -> tuple[PackSummary, Path]:
    out = tmp_path_factory.mktemp("spider9")
    return build_pack(read_genome("spider9"), out, PackOptions(marker_id=3)), out


def _orange(image: Image.Image) -> np.ndarray:
    rgb = np.asarray(image.convert("RGB")).astype(int)
    r, g, b = rgb[..., 0], rgb[..., 1], rgb[..., 2]
    # Highlight hue at any shading: red well above green, green well above blue.
    return (r > g + 40) & (g > b + 20)


def test_a_picture_per_build_step_highlights_the_added_part(
    spider: tuple[PackSummary, Path],
) -> None:
    summary, out = spider
    plan = summary.plan
    pictures = sorted((out / "steps").glob("*.png"))
    assert [p.relative_to(out).as_posix() for p in pictures] == [
        step_picture_path(s.number) for s in plan.steps
    ]
    triangles = part_triangles(plan)
    big = (PICTURE_PX[0] * SUPERSAMPLE, PICTURE_PX[1] * SUPERSAMPLE)
    camera = camera_for(np.concatenate([t.reshape(-1, 3) for t in triangles.values()]), big)
    drawn_before = 0
    for connection, path in zip(plan.connections, pictures, strict=True):
        image = Image.open(path)
        assert image.size == PICTURE_PX
        orange = _orange(image)
        assert orange.sum() > 20, path
        # The orange is where the added part is: its centre projects into the orange's box.
        cx, cy = camera.pixels(triangles[connection.child.id].reshape(-1, 3).mean(axis=0))
        ys, xs = np.nonzero(orange)
        margin = 6
        assert xs.min() - margin <= cx / SUPERSAMPLE <= xs.max() + margin, path
        assert ys.min() - margin <= cy / SUPERSAMPLE <= ys.max() + margin, path
        # What is built so far only grows, and everything else is grey.
        grey = np.asarray(image.convert("RGB")).astype(int)
        drawn = int((grey.min(axis=2) < 250).sum())
        assert drawn >= drawn_before
        drawn_before = drawn
    first = np.asarray(Image.open(pictures[0]).convert("RGB")).astype(int)
    later = np.asarray(Image.open(pictures[-1]).convert("RGB")).astype(int)
    was_orange = _orange(Image.fromarray(first.astype(np.uint8)))
    assert _orange(Image.fromarray(later.astype(np.uint8)))[was_orange].mean() < 0.05
    # Both sheets show them.
    html = (out / "assembly.html").read_text()
    for step in plan.steps:
        assert f"src='{step_picture_path(step.number)}'" in html
    assert (out / "assembly.pdf").read_bytes().count(b"/Subtype /Image") >= len(plan.steps) + 1


def _svg(html: str) -> ElementTree.Element:
    start = html.index("<svg")
    return ElementTree.fromstring(html[start : html.index("</svg>", start) + len("</svg>")])


def test_the_top_drawing_is_legible_on_a4(spider: tuple[PackSummary, Path]) -> None:
    summary, out = spider
    plan = summary.plan
    svg = _svg((out / "assembly.html").read_text())
    # Printed at 100 %, the drawing is its stated size in mm and fits the A4 text width.
    width_mm = float(svg.attrib["width"].removesuffix("mm"))
    assert width_mm <= A4_TEXT_WIDTH_MM
    mm_per_unit = width_mm / float(svg.attrib["viewBox"].split()[2])
    texts = list(svg.iter(f"{SVG}text"))
    for text in texts:
        assert float(text.attrib["font-size"]) * mm_per_unit / PT_MM >= MIN_LABEL_PT
    words = [t.text for t in texts]
    # Every part named (its id, or the #n the caption keys to it), every channel, the front.
    view = top_view(plan)
    shown = set(words) | {part_id for n, part_id in view.numbered if f"#{n}" in words}
    assert {p.id for p in plan.body.parts()} <= shown
    assert all(f"#{n} {part_id}" in view.caption() for n, part_id in view.numbered)
    for w in plan.wiring:
        assert f"ch {w.channel}" in words
    assert "front" in words
    axes = [e for e in svg.iter() if "hinge-axis" in e.attrib.get("class", "")]
    hinges = [p for p in plan.body.parts() if p.type in HINGES]
    assert len(axes) == len(hinges) > 0
    assert [e for e in svg.iter() if e.attrib.get("class") == "front-arrow"]
    # No two labels cover each other.
    boxes = [label.box(view.label_mm) for label in view.labels]
    for i, (x0, y0, w0, h0) in enumerate(boxes):
        for x1, y1, w1, h1 in boxes[i + 1 :]:
            assert x0 + w0 <= x1 or x1 + w1 <= x0 or y0 + h0 <= y1 or y1 + h1 <= y0


def _pdf_texts(pdf: bytes) -> list[tuple[float, str]]:
    """Every (font size in pt, text) the PDF's content streams show."""
    out = []
    for stream in re.findall(rb"stream\r?\n(.*?)\r?\nendstream", pdf, re.DOTALL):
        try:
            content = zlib.decompress(stream)
        except zlib.error:
            continue  # an image
        size = 0.0
        for match in _PDF_TEXT.finditer(content):
            if match.group(1) is not None:
                size = float(match.group(1))
            else:
                out.append((size, match.group(2).decode("latin-1")))
    return out


def test_the_pdf_drawing_has_the_same_labels_at_a_legible_size(
    spider: tuple[PackSummary, Path],
) -> None:
    summary, out = spider
    texts = _pdf_texts((out / "assembly.pdf").read_bytes())
    view = top_view(summary.plan)
    for label in view.labels:
        for line in label.lines:
            sizes = [size for size, text in texts if text == line]
            assert sizes and min(sizes) >= MIN_LABEL_PT, line
    assert any(text == "front" and size >= MIN_LABEL_PT for size, text in texts)


def test_the_3d_preview_is_linked(spider: tuple[PackSummary, Path]) -> None:
    _, out = spider
    assert "<a href='assembly.glb'>" in (out / "assembly.html").read_text()
    assert b"/URI (assembly.glb)" in (out / "assembly.pdf").read_bytes()
    assert (out / "assembly.glb").exists()
