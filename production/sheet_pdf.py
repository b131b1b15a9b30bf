"""assembly.pdf (fpdf2, A4): the drawing at its laid-out size, the sheet's sections with a
picture per build step, and the marker at scale."""

from __future__ import annotations

from pathlib import Path

from fpdf import FPDF
from PIL import Image

from production.drawing import LABEL_PT, TopView, arrow_head, light
from production.sheet import Section

_PAGE_W = 210.0
_MARGIN = 15.0
_TEXT_W = _PAGE_W - 2 * _MARGIN
STEP_PICTURE_W = 90.0  # mm on the page
_AXIS_RGB = (176, 0, 30)
_PASSIVE_AXIS_RGB = (102, 102, 102)


def _latin(text: str) -> str:
    """The core fonts are Latin-1: replace what they cannot draw."""
    return text.replace("->", "to").encode("latin-1", "replace").decode("latin-1")


def _drawing(pdf: FPDF, view: TopView) -> None:
    left, top = _MARGIN, pdf.get_y() + 2
    pdf.set_draw_color(50, 50, 50)
    pdf.set_line_width(0.2)
    for o in view.outlines:
        pdf.set_fill_color(*light(o.rgb))
        pdf.polygon([(left + x, top + y) for x, y in o.polygon], style="DF")
    pdf.set_line_width(0.35)
    for axis in view.axes:
        pdf.set_draw_color(*(_AXIS_RGB if axis.active else _PASSIVE_AXIS_RGB))
        (x0, y0), (x1, y1) = axis.ends
        if axis.vertical:
            pdf.set_dash_pattern()
            pdf.circle(left + x0, top + y0, 1.8)
            pdf.set_fill_color(*(_AXIS_RGB if axis.active else _PASSIVE_AXIS_RGB))
            pdf.circle(left + x0, top + y0, 0.45, style="F")
        else:
            pdf.set_dash_pattern(dash=2.4 if axis.active else 1.0, gap=0.8)
            pdf.line(left + x0, top + y0, left + x1, top + y1)
    pdf.set_dash_pattern()
    pdf.set_draw_color(0, 0, 0)
    pdf.set_font("Helvetica", size=LABEL_PT)
    step = view.label_mm * 1.2
    pdf.set_fill_color(255, 255, 255)
    for label in view.labels:
        x, y = label.at
        if label.at != label.anchor:
            ax, ay = label.anchor
            pdf.set_line_width(0.2)
            pdf.line(left + ax, top + ay, left + x, top + y)
            pdf.set_fill_color(50, 50, 50)
            pdf.circle(left + ax, top + ay, 0.5, style="F")
            pdf.set_fill_color(255, 255, 255)
        bx, by, bw, bh = label.box(view.label_mm)
        with pdf.local_context(fill_opacity=0.8):
            pdf.rect(left + bx, top + by, bw, bh, style="F")
        n = len(label.lines)
        for i, line in enumerate(label.lines):
            dy = (i - (n - 1) / 2) * step
            w = pdf.get_string_width(line)
            # Baseline a third of the size below the centre: the line is centred on it.
            pdf.text(left + x - w / 2, top + y + dy + view.label_mm / 3, line)
    (tx, ty), (hx, hy) = view.arrow
    pdf.set_line_width(0.6)
    pdf.line(left + tx, top + ty, left + hx, top + hy - 2.5)
    pdf.set_fill_color(0, 0, 0)
    pdf.polygon([(left + x, top + y) for x, y in arrow_head((tx, ty), (hx, hy))], style="F")
    pdf.set_font("Helvetica", style="B", size=LABEL_PT)
    pdf.text(left + hx + 2.5, top + hy - 1.5 + view.label_mm / 3, "front")
    pdf.set_line_width(0.2)
    pdf.set_y(top + view.height_mm + 2)
    pdf.set_font("Helvetica", size=LABEL_PT)
    pdf.multi_cell(_TEXT_W, 3.6, _latin(view.caption()), new_x="LMARGIN", new_y="NEXT")
    pdf.ln(3)


def _table(pdf: FPDF, header: tuple[str, ...], rows: tuple[tuple[str, ...], ...]) -> None:
    pdf.set_font("Helvetica", size=7)
    # Columns as wide as their longest text wants, a long one at most 40 characters.
    widths = tuple(
        6 + min(40, max(len(row[i]) for row in (header, *rows))) for i in range(len(header))
    )
    with pdf.table(
        text_align="LEFT", line_height=3.6, first_row_as_headings=True, col_widths=widths
    ) as table:
        for row in (header, *rows):
            r = table.row()
            for cell in row:
                r.cell(_latin(cell))


def _numbered(pdf: FPDF, s: Section, pack: Path) -> None:
    for i, text in enumerate(s.numbered):
        picture_h = 0.0
        if s.pictures:
            with Image.open(pack / s.pictures[i]) as picture:
                picture_h = STEP_PICTURE_W * picture.height / picture.width
        if pdf.will_page_break(4.2 * 3 + picture_h):
            pdf.add_page()
        pdf.multi_cell(_TEXT_W, 4.2, _latin(f"{i + 1}. {text}"), new_x="LMARGIN", new_y="NEXT")
        if s.pictures:
            pdf.image(str(pack / s.pictures[i]), x=_MARGIN + 5, w=STEP_PICTURE_W)
            pdf.ln(2)


def _section(pdf: FPDF, s: Section, pack: Path) -> None:
    pdf.set_font("Helvetica", style="B", size=12)
    pdf.multi_cell(_TEXT_W, 6, _latin(s.title), new_x="LMARGIN", new_y="NEXT")
    pdf.set_font("Helvetica", size=9)
    for p in s.paragraphs:
        pdf.multi_cell(_TEXT_W, 4.5, _latin(p), new_x="LMARGIN", new_y="NEXT")
        pdf.ln(1)
    _numbered(pdf, s, pack)
    if s.table:
        _table(pdf, s.table.header, s.table.rows)
    pdf.ln(3)


def assembly_pdf(
    path: Path,
    title: str,
    intro: str,
    view: TopView,
    sections: list[Section],
    marker_png: Path,
    marker_mm: float,
    preview_glb: str,
) -> None:
    """Write the PDF into the pack folder (the step pictures' paths are relative to it); the
    marker page prints at true size at 100 % scale."""
    pack = path.parent
    pdf = FPDF(format="A4")
    pdf.set_margins(_MARGIN, _MARGIN)
    pdf.set_auto_page_break(True, _MARGIN)
    pdf.set_title(_latin(title))
    pdf.add_page()
    pdf.set_font("Helvetica", style="B", size=16)
    pdf.multi_cell(_TEXT_W, 8, _latin(title), new_x="LMARGIN", new_y="NEXT")
    pdf.set_font("Helvetica", size=9)
    pdf.multi_cell(_TEXT_W, 4.5, _latin(intro), new_x="LMARGIN", new_y="NEXT")
    pdf.write(4.5, "3D preview: ")
    pdf.set_text_color(0, 0, 180)
    pdf.write(4.5, preview_glb, link=preview_glb)
    pdf.set_text_color(0, 0, 0)
    pdf.write(4.5, " (beside this PDF: the assembled robot at rest, glTF; any glTF viewer).")
    pdf.ln(6)
    pdf.set_font("Helvetica", style="B", size=12)
    pdf.multi_cell(
        _TEXT_W,
        6,
        "The robot from above (rest pose, front at the bottom)",
        new_x="LMARGIN",
        new_y="NEXT",
    )
    _drawing(pdf, view)
    for s in sections:
        _section(pdf, s, pack)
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
