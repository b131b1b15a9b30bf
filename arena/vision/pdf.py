"""A one-page PDF holding a grey image at an exact physical size, plus caption lines.

Written by hand (PDF 1.4, image as a Flate-compressed DeviceGray XObject, captions in the
standard Helvetica font) so that printing a calibration target needs no extra library.
"""

from __future__ import annotations

import zlib
from collections.abc import Sequence
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

POINTS_PER_METRE = 72 / 0.0254


def _escape(text: str) -> str:
    """A PDF literal string body (ASCII; backslash and parentheses escaped)."""
    clean = text.encode("ascii", "replace").decode("ascii")
    return clean.replace("\\", "\\\\").replace("(", "\\(").replace(")", "\\)")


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
    rows, cols = image.shape
    page_w, page_h = (v * POINTS_PER_METRE for v in page_size_m)
    draw_w, draw_h = (v * POINTS_PER_METRE for v in image_size_m)
    if draw_w > page_w or draw_h > page_h:
        raise ValueError(
            f"a {image_size_m[0] * 1000:.0f} x {image_size_m[1] * 1000:.0f} mm image does not "
            f"fit a {page_size_m[0] * 1000:.0f} x {page_size_m[1] * 1000:.0f} mm page"
        )
    left, bottom = (page_w - draw_w) / 2, (page_h - draw_h) / 2
    text = "".join(
        f"BT /F1 9 Tf {left:.2f} {bottom - 14 - 11 * i:.2f} Td ({_escape(line)}) Tj ET\n"
        for i, line in enumerate(captions)
    )
    content = f"q {draw_w:.4f} 0 0 {draw_h:.4f} {left:.4f} {bottom:.4f} cm /Im1 Do Q\n{text}"
    pixels = zlib.compress(np.ascontiguousarray(image).tobytes(), 9)
    objects = [
        b"<< /Type /Catalog /Pages 2 0 R >>",
        b"<< /Type /Pages /Kids [3 0 R] /Count 1 >>",
        (
            f"<< /Type /Page /Parent 2 0 R /MediaBox [0 0 {page_w:.4f} {page_h:.4f}] "
            f"/Resources << /XObject << /Im1 4 0 R >> /Font << /F1 6 0 R >> >> "
            f"/Contents 5 0 R >>"
        ).encode(),
        (
            f"<< /Type /XObject /Subtype /Image /Width {cols} /Height {rows} "
            f"/ColorSpace /DeviceGray /BitsPerComponent 8 /Interpolate false "
            f"/Filter /FlateDecode /Length {len(pixels)} >>\nstream\n"
        ).encode()
        + pixels
        + b"\nendstream",
        f"<< /Length {len(content)} >>\nstream\n{content}endstream".encode(),
        b"<< /Type /Font /Subtype /Type1 /BaseFont /Helvetica >>",
    ]
    out = bytearray(b"%PDF-1.4\n%\xe2\xe3\xcf\xd3\n")
    offsets = []
    for number, body in enumerate(objects, start=1):
        offsets.append(len(out))
        out += f"{number} 0 obj\n".encode() + body + b"\nendobj\n"
    xref = len(out)
    out += f"xref\n0 {len(objects) + 1}\n0000000000 65535 f \n".encode()
    out += b"".join(f"{o:010d} 00000 n \n".encode() for o in offsets)
    out += (
        f"trailer\n<< /Size {len(objects) + 1} /Root 1 0 R >>\nstartxref\n{xref}\n%%EOF\n".encode()
    )
    path.write_bytes(bytes(out))
