"""A one-page PDF (fpdf2) holding a grey image at an exact physical size, plus caption lines."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np
from fpdf import FPDF
from numpy.typing import NDArray
from PIL import Image

POINTS_PER_METRE = 72 / 0.0254
# Captions: 9 pt Helvetica, the first baseline 14 pt under the image, then one every 11 pt.
CAPTION_PT, CAPTION_GAP_PT, CAPTION_LEADING_PT = 9, 14, 11


def write_image_pdf(
    path: Path,
    image: NDArray[np.uint8],
    image_size_m: tuple[float, float],
    page_size_m: tuple[float, float],
    captions: Sequence[str] = (),
) -> None:
    """Write `image` (grey) centred on a page, printed `image_size_m` wide x high."""
    if image.ndim != 2 or image.dtype != np.uint8:
        raise ValueError("the PDF image must be 8-bit grey")
    page_w, page_h = (v * POINTS_PER_METRE for v in page_size_m)
    draw_w, draw_h = (v * POINTS_PER_METRE for v in image_size_m)
    if draw_w > page_w or draw_h > page_h:
        raise ValueError(
            f"a {image_size_m[0] * 1000:.0f} x {image_size_m[1] * 1000:.0f} mm image does not "
            f"fit a {page_size_m[0] * 1000:.0f} x {page_size_m[1] * 1000:.0f} mm page"
        )
    left, top = (page_w - draw_w) / 2, (page_h - draw_h) / 2
    pdf = FPDF(unit="pt", format=(page_w, page_h))
    pdf.set_margin(0)
    pdf.set_auto_page_break(False)
    pdf.add_page()
    pdf.image(Image.fromarray(np.ascontiguousarray(image), mode="L"), left, top, draw_w, draw_h)
    pdf.set_font("helvetica", size=CAPTION_PT)
    for i, line in enumerate(captions):
        baseline = top + draw_h + CAPTION_GAP_PT + CAPTION_LEADING_PT * i
        pdf.text(left, baseline, line.encode("ascii", "replace").decode("ascii"))
    pdf.output(str(path))
