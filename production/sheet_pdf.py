"""assembly.pdf (fpdf2, A4): the drawing, the sheet's sections, and the marker at scale."""

from __future__ import annotations

from pathlib import Path

from fpdf import FPDF

from production.drawing import Outline, extent, light
from production.sheet import Section

_PAGE_W = 210.0
_MARGIN = 15.0
_TEXT_W = _PAGE_W - 2 * _MARGIN


def _latin(text: str) -> str:
    """The core fonts are Latin-1: replace what they cannot draw."""
    return text.replace("->", "to").encode("latin-1", "replace").decode("latin-1")


def _drawing(pdf: FPDF, outlines: list[Outline]) -> None:
    x0, y0, x1, y1 = extent(outlines)
    scale = min(_TEXT_W / (x1 - x0 + 1e-9), 170.0 / (y1 - y0 + 1e-9))
    left, top = _MARGIN, pdf.get_y() + 2

    def at(x: float, y: float) -> tuple[float, float]:
        return (left + (x - x0) * scale, top + (y1 - y) * scale)

    pdf.set_draw_color(50, 50, 50)
    pdf.set_line_width(0.2)
    for o in outlines:
        pdf.set_fill_color(*light(o.rgb))
        pdf.polygon([at(x, y) for x, y in o.polygon], style="DF")
    pdf.set_font("Helvetica", size=max(4.0, min(8.0, 2.5 * scale)))
    for o in outlines:
        cx, cy = at(*o.centre)
        w = pdf.get_string_width(o.part_id)
        pdf.text(cx - w / 2, cy + 1, o.part_id)
    pdf.set_y(top + (y1 - y0) * scale + 6)


def _table(pdf: FPDF, header: tuple[str, ...], rows: tuple[tuple[str, ...], ...]) -> None:
    pdf.set_font("Helvetica", size=7)
    with pdf.table(text_align="LEFT", line_height=3.6, first_row_as_headings=True) as table:
        for row in (header, *rows):
            r = table.row()
            for cell in row:
                r.cell(_latin(cell))


def _section(pdf: FPDF, s: Section) -> None:
    pdf.set_font("Helvetica", style="B", size=12)
    pdf.multi_cell(_TEXT_W, 6, _latin(s.title), new_x="LMARGIN", new_y="NEXT")
    pdf.set_font("Helvetica", size=9)
    for p in s.paragraphs:
        pdf.multi_cell(_TEXT_W, 4.5, _latin(p), new_x="LMARGIN", new_y="NEXT")
        pdf.ln(1)
    for i, text in enumerate(s.numbered, 1):
        pdf.multi_cell(_TEXT_W, 4.2, _latin(f"{i}. {text}"), new_x="LMARGIN", new_y="NEXT")
    if s.table:
        _table(pdf, s.table.header, s.table.rows)
    pdf.ln(3)


def assembly_pdf(
    path: Path,
    title: str,
    intro: str,
    outlines: list[Outline],
    sections: list[Section],
    marker_png: Path,
    marker_mm: float,
) -> None:
    """Write the PDF; the marker page prints at true size at 100 % scale."""
    pdf = FPDF(format="A4")
    pdf.set_margins(_MARGIN, _MARGIN)
    pdf.set_auto_page_break(True, _MARGIN)
    pdf.set_title(_latin(title))
    pdf.add_page()
    pdf.set_font("Helvetica", style="B", size=16)
    pdf.multi_cell(_TEXT_W, 8, _latin(title), new_x="LMARGIN", new_y="NEXT")
    pdf.set_font("Helvetica", size=9)
    pdf.multi_cell(_TEXT_W, 4.5, _latin(intro), new_x="LMARGIN", new_y="NEXT")
    pdf.set_font("Helvetica", style="B", size=12)
    pdf.multi_cell(
        _TEXT_W,
        6,
        "The robot from above (rest pose, front = -y at the bottom)",
        new_x="LMARGIN",
        new_y="NEXT",
    )
    _drawing(pdf, outlines)
    for s in sections:
        _section(pdf, s)
    pdf.add_page()
    pdf.set_font("Helvetica", size=10)
    pdf.multi_cell(
        _TEXT_W,
        5,
        _latin(
            f"Marker {marker_png.name}: print at 100 %; the paper square is {marker_mm:.0f} mm."
        ),
        new_x="LMARGIN",
        new_y="NEXT",
    )
    pdf.image(
        str(marker_png), x=(_PAGE_W - marker_mm) / 2, y=pdf.get_y() + 10, w=marker_mm, h=marker_mm
    )
    pdf.output(str(path))
